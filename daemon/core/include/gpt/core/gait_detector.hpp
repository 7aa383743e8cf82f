// gpt/core/gait_detector.hpp — foot-switch gait phase detection (§3.3.1, §3.3.2).
//
// Inputs : SensorFrame::switches (12-bit mask, layout in gpt/backend/frame.hpp),
//          switches_stamp_s (arrival time of the newest radio frame), t_s.
// Outputs: GaitStatus — Ron = any resisted-side switch on, Roff = none on;
//          URon/URoff likewise (Fig. 3.6 caption); link age = t_s − stamp;
//          link_ok iff a frame was ever received and age ≤ link_timeout_s.
//          Heel-strike (swing→stance) and toe-off (stance→swing) events per
//          side (§3.3.2, as defined in [89]) stamped with the frame's arrival
//          time, emitted only when a NEW radio frame arrives.
// State  : previous Ron/URon of the last frame seen, last stamp.
#pragma once

#include <cstdint>

#include "gpt/backend/frame.hpp"
#include "gpt/core/event_sink.hpp"
#include "gpt/core/types.hpp"

namespace gpt::core {

class GaitDetector {
 public:
  explicit GaitDetector(double link_timeout_s) noexcept : link_timeout_s_(link_timeout_s) {}
  void reset() noexcept;

  /// [control thread] Evaluate one frame; pushes heel-strike/toe-off events.
  const GaitStatus& update(const SensorFrame& f, EventSink& events) noexcept;

  const GaitStatus& status() const noexcept { return status_; }
  /// True iff the last update() saw a radio frame newer than the one before.
  bool new_frame() const noexcept { return new_frame_; }
  /// Arrival time of the newest radio frame seen (<0: never).
  double last_stamp_s() const noexcept { return last_stamp_s_; }

 private:
  double link_timeout_s_;
  GaitStatus status_{};
  bool have_frame_ = false;
  bool new_frame_ = false;
  double last_stamp_s_ = -1.0;
  std::uint32_t last_count_ = 0;
};

}  // namespace gpt::core
