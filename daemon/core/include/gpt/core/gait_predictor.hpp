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
// Method: interval averaging over the detected switch events (GaitStatus
// Ron/URon), anchored at the resisted foot's toe-off (a falling edge of Ron):
//   onset interval   a = t(Ron·URoff begins) − t(Roff before it)
//   release interval b = t(Roff) − t(URoff before it)
// Ron·URoff beginning is what starts Resisting in Fig. 3.6: it is the later
// of the unresisted toe-off and the resisted heel strike as the switches see
// them, and on a fast walker whose double support is shorter than the heel
// switches' delay (Table 3.2: heel strike 82 ± 19 ms) it is the heel strike.
// The next Resisting is predicted at t(Roff) + mean(a), the next resisted
// toe-off at t(URoff) + mean(b), the means over the last history_strides
// intervals of each. Each interval spans about half a stride and is anchored
// at a toe-off, which the switches detect within a few milliseconds (Table
// 3.2: toe-off −5 ± 13 ms).
//
// Trust (trusted()): at least min_strides intervals of each kind since the
// last start, and the standard deviation of each kind's recent intervals at
// most max_sd_s. Anything else is reactive switching:
//   * the first strides of a walk (the history is empty at Start);
//   * irregular steps (the spread bound);
//   * data loss or a switch-pattern fault (update() with usable = false
//     clears the history: the timing starts again once the data are back);
//   * a pause (an interval above max_interval_s clears the history);
//   * a predicted event that did not come: that step's early action is
//     taken back (the caller's), and a second miss in the next step starts
//     the history again (miss()).
//
// Pure: no I/O, no clocks (the frame time comes in), no allocation.
#pragma once

#include "gpt/core/interval_history.hpp"
#include "gpt/core/params.hpp"

namespace gpt::core {

class GaitPredictor {
 public:
  static constexpr int kMaxHistory = IntervalHistory::kMax;

  explicit GaitPredictor(const PredictParams& p) noexcept;
  void reset() noexcept;

  /// [control thread] One tick of the detected gait (GaitStatus r_on/ur_on).
  /// usable = false (the radio stale, a switch-pattern fault, not walking)
  /// clears the history.
  void update(double t_s, bool r_on, bool ur_on, bool usable) noexcept;

  /// [control thread] A predicted event did not come within cancel_tol_s.
  /// Two misses in consecutive steps: the history starts again (reactive
  /// until min_strides intervals more).
  void miss() noexcept;

  /// Both kinds have min_strides intervals whose standard deviation is within max_sd_s.
  bool trusted() const noexcept;
  /// The predicted start of Ron·URoff (the next Resisting), s (frame time);
  /// < 0 when there is none (not waiting for one since the last resisted toe-off).
  double next_onset_s() const noexcept;
  /// The predicted resisted toe-off of the running step, s; < 0 when none.
  double next_release_s() const noexcept;

  int onset_intervals() const noexcept { return on_.size(); }
  int release_intervals() const noexcept { return off_.size(); }
  double onset_mean_s() const noexcept { return on_.mean(); }
  double release_mean_s() const noexcept { return off_.mean(); }
  double onset_sd_s() const noexcept { return on_.sd(); }
  double release_sd_s() const noexcept { return off_.sd(); }

 private:
  void clear() noexcept;

  PredictParams p_;
  IntervalHistory on_, off_;  ///< capacity predict.history_strides
  bool have_prev_ = false;
  bool prev_r_ = false, prev_ur_ = false;
  double last_roff_s_ = -1.0;   ///< last resisted toe-off (< 0: none since the last clear)
  double last_uroff_s_ = -1.0;  ///< last unresisted toe-off after it
  bool awaiting_entry_ = false;    ///< a resisted toe-off came, Ron·URoff not yet
  bool awaiting_release_ = false;  ///< an unresisted toe-off came, the resisted toe-off not yet
  int misses_ = 0;                 ///< misses in consecutive steps
  bool missed_this_step_ = false;  ///< a miss since the last resisted toe-off
};

}  // namespace gpt::core
