// gpt/core/gait_detector.hpp — foot-switch gait phase detection (§3.3.1, §3.3.2)
// and the plausibility of the switch pattern (DESIGN §9.9).
//
// Inputs : SensorFrame::switches (12-bit mask, layout in gpt/backend/frame.hpp),
//          switches_stamp_s (arrival time of the newest radio frame), t_s.
// Outputs: GaitStatus — Ron = the resisted foot is on the ground, Roff = not;
//          URon/URoff likewise (Fig. 3.6 caption: "any switch on"); link age
//          = t_s − stamp; link_ok iff a frame was ever received and age ≤
//          link_timeout_s. Heel-strike (swing→stance) and toe-off
//          (stance→swing) events per side (§3.3.2, as defined in [89])
//          stamped with the frame's arrival time, emitted only when a NEW
//          radio frame arrives. pattern_fault (below).
// State  : per foot the metatarsal/heel groups of the last frame, the
//          toe-first latch and the plausibility counters; last stamp.
//
// One deviation from "any switch on": a foot whose metatarsal switches
// (bits 0–3 / 6–9) open while a heel switch (4–5 / 10–11) is still closed
// has lifted its toes before its heel — the reverse of a step (heel strike,
// flat foot, heel rise, toe off; §3.3.2). That happens when a heel switch
// is stuck closed at toe-off, so the foot counts as off from that frame until
// its metatarsal switches close again (a violation is also recorded). On a
// healthy foot the heel rises long before the toes leave (heel rise ≈ 31 %
// of the cycle, toe off ≈ 62 %), so this never changes Ron.
//
// Plausibility (violations raise pattern_fault): on consecutive frames (a
// gap longer than link_timeout_s between frames breaks the chain and resets
// the counters, since the gait between them is unknown; so does standing,
// both feet down with no edge for 1 s, since a foot may stay down from one
// walk into the next),
//   kViolationToeFirst   a foot's toes lifted before its heel (above);
//   kViolationStuckOn    a foot stayed on while the other foot toed off
//                        twice: it was "in stance" through the other foot's
//                        whole stance and swing (a stance holds one of them);
//   kViolationDeadFoot   a foot stayed off while the other foot struck the
//                        ground twice (in walking the other foot strikes
//                        while this one is down);
//   kViolationDeadSwitch one switch that has worked (been seen both open and
//                        closed since reset) stayed unchanged while its own
//                        foot, seen by its other switches, struck the ground
//                        `dead_switch_strides` times: every working switch of
//                        a shoe closes in each of its stances and opens in
//                        each swing (§3.3.1: four metatarsal and two heel
//                        switches per shoe; §3.3.2: heel strike, foot flat,
//                        heel rise, toe off), so it changes at least once
//                        between two strikes of its foot. It names the switch
//                        (GaitStatus::suspect_switches). A switch dead from
//                        power-on is not known to work and is not flagged
//                        (its shoe's other switches give Ron); a whole dead
//                        foot is kViolationDeadFoot, a stuck-on switch holds
//                        its foot on (kViolationStuckOn, kViolationToeFirst).
//                        The chains' resets above restart these counts too.
// pattern_fault stays set until `plausible_strides` resisted-side strides
// (heel strike to heel strike) have passed with no violation.
#pragma once

#include <cstdint>

#include "gpt/backend/frame.hpp"
#include "gpt/core/event_sink.hpp"
#include "gpt/core/types.hpp"

namespace gpt::core {

/// GaitStatus::violations bits.
enum PatternViolation : std::uint8_t {
  kViolationToeFirst = 1u << 0,
  kViolationStuckOn = 1u << 1,
  kViolationDeadFoot = 1u << 2,
  kViolationDeadSwitch = 1u << 3,
};

class GaitDetector {
 public:
  /// check = false: the seed's Ron = "any resisted switch on" (Fig. 3.6
  /// caption), no toe-first rule and no pattern_fault.
  explicit GaitDetector(double link_timeout_s, int plausible_strides = 2, bool check = true,
                        int dead_switch_strides = 2) noexcept
      : link_timeout_s_(link_timeout_s),
        plausible_strides_(plausible_strides),
        dead_switch_strides_(dead_switch_strides),
        check_(check) {}
  void reset() noexcept;

  /// [control thread] Evaluate one frame; pushes heel-strike/toe-off events.
  const GaitStatus& update(const SensorFrame& f, EventSink& events) noexcept;

  const GaitStatus& status() const noexcept { return status_; }
  /// True iff the last update() saw a radio frame newer than the one before.
  bool new_frame() const noexcept { return new_frame_; }
  /// Arrival time of the newest radio frame seen (<0: never).
  double last_stamp_s() const noexcept { return last_stamp_s_; }

 private:
  struct Foot {
    bool meta = false;         ///< a metatarsal switch closed (last frame)
    bool heel = false;         ///< a heel switch closed (last frame)
    bool toe_first = false;    ///< toes lifted before the heel: counts as off
    bool on = false;           ///< the foot is on the ground (Ron / URon)
    int other_toe_offs = 0;    ///< the other foot's toe-offs while this one stayed on
    int other_strikes = 0;     ///< the other foot's heel strikes while this one stayed off
  };
  /// [control thread] New group bits of one foot; returns the violations.
  std::uint8_t update_foot(Foot& foot, bool meta, bool heel, bool chained) noexcept;
  /// [control thread] Per-switch counts of its own foot's strikes
  /// (kViolationDeadSwitch); `strike[s]`: foot s struck the ground this frame.
  std::uint8_t update_switches(std::uint16_t mask, const bool strike[2]) noexcept;

  double link_timeout_s_;
  int plausible_strides_;
  int dead_switch_strides_;
  bool check_;
  GaitStatus status_{};
  Foot feet_[2]{};  ///< [0] resisted, [1] unresisted
  int clean_strikes_ = 0;  ///< resisted heel strikes since the last violation
  std::uint16_t last_mask_ = 0;    ///< switches of the last frame
  std::uint16_t seen_open_ = 0;    ///< switches seen open since reset
  std::uint16_t seen_closed_ = 0;  ///< switches seen closed since reset
  std::uint8_t unchanged_[kSwitchCount]{};  ///< own foot's strikes since the switch last changed
  double last_edge_s_ = -1.0;  ///< stamp of the last frame where a foot went on or off
  bool have_frame_ = false;
  bool new_frame_ = false;
  double last_stamp_s_ = -1.0;
  std::uint32_t last_count_ = 0;
};

}  // namespace gpt::core
