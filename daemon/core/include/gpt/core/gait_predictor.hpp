// gpt/core/gait_predictor.hpp — stride-by-stride gait timing from the
// detected switch events, for a brake that acts ahead of Fig. 3.6's reactive
// switching (§3.3.3, §3.3.4).
//
// The seed's brake is reactive: Resisting begins when the host sees the
// unresisted toe-off with the resisted foot down (Ron·URoff) and ends at the
// resisted toe-off (Roff·URon). Between the true event and the force lie the
// radio and the processing, the t_r = 60 ms ramp (§3.3.3, Fig. 3.4) and the
// brake's field lag (Table 3.2: onset 51 ms, termination 113 ms).
//
// Method: interval averaging. Every detected toe-off (a falling edge of Ron
// or URon in GaitStatus) closes an interval that began at the other side's
// last toe-off:
//   onset interval   a = t(URoff) − t(Roff before it)   (resisted swing + double support)
//   release interval b = t(Roff)  − t(URoff before it)  (resisted single stance + double support)
// The next unresisted toe-off is predicted at t(Roff) + mean(a), the next
// resisted toe-off at t(URoff) + mean(b), the means over the last
// history_strides intervals of each. Each interval spans about half a stride
// and is anchored at a toe-off, which the switches detect within a few
// milliseconds (Table 3.2: toe-off −5 ± 13 ms), not at a heel strike
// (82 ± 19 ms late): a heel-strike anchor would leave less time than the
// leads need.
//
// Trust (trusted()): at least min_strides intervals on each side since the
// last start, and the spread (largest − smallest) of each side's recent
// intervals at most max_spread_s. Anything else is reactive switching:
//   * the first strides of a walk (the history is empty at Start);
//   * irregular steps (the spread bound);
//   * data loss or a switch-pattern fault (update() with usable = false
//     clears the history: the timing starts again once the data are back);
//   * a pause (an interval above max_interval_s clears the history);
//   * a predicted event that did not come (miss(): the history starts again).
//
// Pure: no I/O, no clocks (the frame time comes in), no allocation.
#pragma once

#include "gpt/core/params.hpp"

namespace gpt::core {

class GaitPredictor {
 public:
  static constexpr int kMaxHistory = 8;

  explicit GaitPredictor(const PredictParams& p) noexcept;
  void reset() noexcept;

  /// [control thread] One tick of the detected gait (GaitStatus r_on/ur_on).
  /// usable = false (the radio stale, a switch-pattern fault, not walking)
  /// clears the history.
  void update(double t_s, bool r_on, bool ur_on, bool usable) noexcept;

  /// [control thread] A predicted toe-off did not come within cancel_tol_s:
  /// the history starts again (reactive until min_strides intervals more).
  void miss() noexcept;

  /// Both sides have min_strides intervals whose spread is within max_spread_s.
  bool trusted() const noexcept;
  /// The predicted unresisted toe-off of the coming step, s (frame time);
  /// < 0 when there is none (no resisted toe-off since the last unresisted one).
  double next_onset_s() const noexcept;
  /// The predicted resisted toe-off of the running step, s; < 0 when none.
  double next_release_s() const noexcept;

  int onset_intervals() const noexcept { return on_.n; }
  int release_intervals() const noexcept { return off_.n; }
  double onset_mean_s() const noexcept { return on_.mean(); }
  double release_mean_s() const noexcept { return off_.mean(); }
  double onset_spread_s() const noexcept { return on_.spread(); }
  double release_spread_s() const noexcept { return off_.spread(); }

 private:
  struct History {
    double v[kMaxHistory] = {};
    int n = 0;     ///< intervals stored (≤ capacity)
    int next = 0;  ///< ring position
    void clear() noexcept { n = next = 0; }
    void push(double x, int capacity) noexcept;
    double mean() const noexcept;
    double spread() const noexcept;
  };
  void clear() noexcept;

  PredictParams p_;
  int capacity_;
  History on_, off_;
  bool have_prev_ = false;
  bool prev_r_ = false, prev_ur_ = false;
  double last_roff_s_ = -1.0;   ///< last resisted toe-off (< 0: none since the last clear)
  double last_uroff_s_ = -1.0;  ///< last unresisted toe-off
  /// Which toe-off came last: the anchor of the next prediction.
  enum class Last : unsigned char { kNone, kResisted, kUnresisted };
  Last last_ = Last::kNone;
};

}  // namespace gpt::core
