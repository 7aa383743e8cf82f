// gait_detector.cpp — see gpt/core/gait_detector.hpp (§3.3.1, §3.3.2, Fig. 3.6;
// plausibility DESIGN §9.9).
#include "gpt/core/gait_detector.hpp"

#include <cmath>

namespace gpt::core {

namespace {
constexpr std::uint16_t kResistedMetaMask = kResistedMask & ~kResistedHeelMask;        // bits 0..3
constexpr std::uint16_t kUnresistedMetaMask = kUnresistedMask & ~kUnresistedHeelMask;  // bits 6..9
/// Both feet down with no edge for this long: the person stands (between
/// trials, at the end of the walkway), so the stride chains restart. A
/// double support while walking is far shorter (supervisor.double_support_cap_s
/// is 0.5 s; the plant's walkers show ≤ 0.1 s at the switches).
constexpr double kStanding_s = 1.0;
}  // namespace

void GaitDetector::reset() noexcept {
  status_ = GaitStatus{};
  feet_[0] = Foot{};
  feet_[1] = Foot{};
  clean_strikes_ = 0;
  last_mask_ = 0;
  seen_open_ = seen_closed_ = 0;
  for (auto& u : unchanged_) u = 0;
  last_edge_s_ = -1.0;
  have_frame_ = false;
  new_frame_ = false;
  last_stamp_s_ = -1.0;
  last_count_ = 0;
}

// [control thread]
std::uint8_t GaitDetector::update_foot(Foot& foot, bool meta, bool heel, bool chained) noexcept {
  std::uint8_t v = 0;
  if (!check_) {
    foot.meta = meta;
    foot.heel = heel;
    foot.on = meta || heel;  // Fig. 3.6 caption: any switch on
    return 0;
  }
  if (!chained) {
    foot.toe_first = false;
  } else if (foot.meta && !meta && heel) {
    foot.toe_first = true;  // toes off before the heel: the heel switch is stuck (§3.3.2 order)
    v |= kViolationToeFirst;
  }
  if (meta || !heel) foot.toe_first = false;  // a new contact, or the heel is free again
  foot.meta = meta;
  foot.heel = heel;
  foot.on = meta || (heel && !foot.toe_first);
  return v;
}

// [control thread]
std::uint8_t GaitDetector::update_switches(std::uint16_t mask, const bool strike[2]) noexcept {
  const std::uint16_t changed = static_cast<std::uint16_t>(mask ^ last_mask_);
  seen_closed_ |= mask;
  seen_open_ |= static_cast<std::uint16_t>(~mask & (kResistedMask | kUnresistedMask));
  const std::uint16_t known = seen_open_ & seen_closed_;  // seen working
  std::uint8_t v = 0;
  for (int b = 0; b < kSwitchCount; ++b) {
    const std::uint16_t bit = static_cast<std::uint16_t>(1u << b);
    const int own = b < kSwitchesPerShoe ? 0 : 1;  // feet_ index of the switch's shoe
    if ((changed & bit) != 0) {
      unchanged_[b] = 0;
    } else if (strike[own] && unchanged_[b] < 255) {
      ++unchanged_[b];
    }
    if (dead_switch_strides_ > 0 && (known & bit) != 0 && unchanged_[b] >= dead_switch_strides_) {
      v |= kViolationDeadSwitch;
      status_.suspect_switches |= bit;
    }
  }
  return v;
}

// [control thread]
const GaitStatus& GaitDetector::update(const SensorFrame& f, EventSink& events) noexcept {
  new_frame_ = false;
  const double stamp = f.switches_stamp_s;
  const bool stamp_valid = std::isfinite(stamp) && stamp >= 0.0 && std::isfinite(f.t_s);
  // A new frame: a valid stamp newer than the last one, or the frame counter moved
  // with a valid stamp (two frames in the same clock tick).
  if (stamp_valid && (!have_frame_ || stamp > last_stamp_s_ ||
                      (stamp == last_stamp_s_ && f.radio_frames != last_count_))) {
    const std::uint16_t m = f.switches;
    // Frames close enough together to follow the gait from one to the next.
    const bool chained = have_frame_ && stamp - last_stamp_s_ <= link_timeout_s_;
    const bool standing = feet_[0].on && feet_[1].on && stamp - last_edge_s_ > kStanding_s;
    if (!chained || standing) {
      for (Foot& ft : feet_) ft.other_toe_offs = ft.other_strikes = 0;
      for (auto& u : unchanged_) u = 0;
    }
    const bool r_was = feet_[0].on, ur_was = feet_[1].on;
    std::uint8_t v = update_foot(feet_[0], (m & kResistedMetaMask) != 0, (m & kResistedHeelMask) != 0, chained);
    v |= update_foot(feet_[1], (m & kUnresistedMetaMask) != 0, (m & kUnresistedHeelMask) != 0, chained);
    const bool r_on = feet_[0].on;    // Fig. 3.6: Ron
    const bool ur_on = feet_[1].on;   // Fig. 3.6: URon
    bool r_strike = false;
    if (have_frame_) {
      if (!r_was && r_on) {  // swing → stance: heel strike (resisted)
        status_.last_r_heel_strike_s = stamp;
        r_strike = true;
        events.push(Event{EventKind::kHeelStrike, stamp, Side::kResisted, 0, 0, 0, 0});
      } else if (r_was && !r_on) {  // stance → swing: toe off
        status_.last_r_toe_off_s = stamp;
        events.push(Event{EventKind::kToeOff, stamp, Side::kResisted, 0, 0, 0, 0});
      }
      if (!ur_was && ur_on) {
        status_.last_ur_heel_strike_s = stamp;
        events.push(Event{EventKind::kHeelStrike, stamp, Side::kUnresisted, 0, 0, 0, 0});
      } else if (ur_was && !ur_on) {
        status_.last_ur_toe_off_s = stamp;
        events.push(Event{EventKind::kToeOff, stamp, Side::kUnresisted, 0, 0, 0, 0});
      }
      if (chained && check_) {
        const bool strike[2] = {!r_was && r_on, !ur_was && ur_on};
        v |= update_switches(m, strike);
        // Each foot against the other's edges (kViolationStuckOn / kViolationDeadFoot).
        const bool was[2] = {r_was, ur_was};
        const bool now[2] = {r_on, ur_on};
        for (int s = 0; s < 2; ++s) {
          Foot& self = feet_[s];
          const int o = 1 - s;
          if (now[s] != was[s]) self.other_toe_offs = self.other_strikes = 0;
          if (was[o] && !now[o] && now[s] && was[s] && ++self.other_toe_offs >= 2) v |= kViolationStuckOn;
          if (!was[o] && now[o] && !now[s] && !was[s] && ++self.other_strikes >= 2) v |= kViolationDeadFoot;
        }
      }
    }
    if (v != 0) {
      status_.pattern_fault = true;
      status_.violations |= v;
      clean_strikes_ = 0;
    } else if (r_strike && status_.pattern_fault && ++clean_strikes_ > plausible_strides_) {
      // plausible_strides whole strides since the last violation
      status_.pattern_fault = false;
      status_.violations = 0;
      status_.suspect_switches = 0;
      clean_strikes_ = 0;
    }
    if (!have_frame_ || r_on != r_was || ur_on != ur_was) last_edge_s_ = stamp;
    status_.r_on = r_on;
    status_.ur_on = ur_on;
    have_frame_ = true;
    new_frame_ = true;
    last_stamp_s_ = stamp;
    last_count_ = f.radio_frames;
    last_mask_ = m;
  }
  if (have_frame_ && std::isfinite(f.t_s)) {
    status_.link_age_s = f.t_s - last_stamp_s_;
    status_.link_ok = status_.link_age_s <= link_timeout_s_;
  } else {
    status_.link_age_s = 1e9;
    status_.link_ok = false;
  }
  return status_;
}

}  // namespace gpt::core
