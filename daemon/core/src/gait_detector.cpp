// gait_detector.cpp — see gpt/core/gait_detector.hpp (§3.3.1, §3.3.2, Fig. 3.6).
#include "gpt/core/gait_detector.hpp"

#include <cmath>

namespace gpt::core {

void GaitDetector::reset() noexcept {
  status_ = GaitStatus{};
  have_frame_ = false;
  new_frame_ = false;
  last_stamp_s_ = -1.0;
  last_count_ = 0;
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
    const bool r_on = (f.switches & kResistedMask) != 0;     // Fig. 3.6: Ron
    const bool ur_on = (f.switches & kUnresistedMask) != 0;  // Fig. 3.6: URon
    if (have_frame_) {
      if (!status_.r_on && r_on) {  // swing → stance: heel strike (resisted)
        status_.last_r_heel_strike_s = stamp;
        events.push(Event{EventKind::kHeelStrike, stamp, Side::kResisted, 0, 0, 0, 0});
      } else if (status_.r_on && !r_on) {  // stance → swing: toe off
        status_.last_r_toe_off_s = stamp;
        events.push(Event{EventKind::kToeOff, stamp, Side::kResisted, 0, 0, 0, 0});
      }
      if (!status_.ur_on && ur_on) {
        status_.last_ur_heel_strike_s = stamp;
        events.push(Event{EventKind::kHeelStrike, stamp, Side::kUnresisted, 0, 0, 0, 0});
      } else if (status_.ur_on && !ur_on) {
        status_.last_ur_toe_off_s = stamp;
        events.push(Event{EventKind::kToeOff, stamp, Side::kUnresisted, 0, 0, 0, 0});
      }
    }
    status_.r_on = r_on;
    status_.ur_on = ur_on;
    have_frame_ = true;
    new_frame_ = true;
    last_stamp_s_ = stamp;
    last_count_ = f.radio_frames;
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
