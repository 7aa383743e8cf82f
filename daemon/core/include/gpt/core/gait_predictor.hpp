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
// Ron/URon), each event predicted from two anchors:
//   onset   a  = t(Ron·URoff begins) − t(Roff before it)      (toe-off anchor)
//           a' = t(Ron·URoff begins) − t(Ron before it, after that Roff)
//                                                             (heel anchor)
//   release b  = t(Roff) − t(URoff before it)                 (toe-off anchor)
//           b' = t(Roff) − t(URon before it, after that URoff) (heel anchor)
// Ron·URoff beginning is what starts Resisting in Fig. 3.6: it is the later
// of the unresisted toe-off and the resisted heel strike as the switches see
// them, and on a fast walker whose double support is shorter than the heel
// switches' delay (Table 3.2: heel strike 82 ± 19 ms) it is the heel strike
// (a' = 0). The toe-off anchor spans about half a stride and is seen within
// a few milliseconds (Table 3.2: toe-off −5 ± 13 ms); the heel anchor spans
// only the double support that follows the detected heel strike, so a gait
// whose swing varies from stride to stride (hemiparetic gait: a variable
// paretic swing, a steadier double support) scatters a' and b' far less
// than a and b. An anchor is usable for an event when at least min_strides
// of its intervals are stored, their standard deviation is at most
// max_sd_s and their mean leaves the lead (lead_on_s, lead_off_s) to act
// before the event; of the usable anchors the one with the smaller spread
// predicts: the next event is the anchor's last edge plus the mean of its
// last history_strides intervals.
//
// Trust: onset_trusted() and release_trusted() when an anchor of that event
// is usable; trusted() when both are. Anything else is reactive switching:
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

  /// An anchor of the onset (of the release) is usable: min_strides
  /// intervals whose standard deviation is within max_sd_s and whose mean
  /// exceeds lead_on_s (lead_off_s).
  bool onset_trusted() const noexcept;
  bool release_trusted() const noexcept;
  /// Both are.
  bool trusted() const noexcept { return onset_trusted() && release_trusted(); }
  /// The predicted start of Ron·URoff (the next Resisting), s (frame time),
  /// from the usable anchor with the smaller spread; < 0 when there is none
  /// (no anchor usable, not waiting for the event since the last resisted
  /// toe-off, or the heel anchor's edge not seen yet in this step).
  double next_onset_s() const noexcept;
  /// The predicted resisted toe-off of the running step, s; < 0 when none.
  double next_release_s() const noexcept;
  /// The heel anchor predicts the event (1) or the toe-off anchor (0); −1: neither usable.
  int onset_anchor() const noexcept;
  int release_anchor() const noexcept;

  int onset_intervals() const noexcept { return on_.size(); }
  int release_intervals() const noexcept { return off_.size(); }
  double onset_mean_s() const noexcept { return on_.mean(); }
  double release_mean_s() const noexcept { return off_.mean(); }
  double onset_sd_s() const noexcept { return on_.sd(); }
  double release_sd_s() const noexcept { return off_.sd(); }
  int onset_heel_intervals() const noexcept { return on_heel_.size(); }
  int release_heel_intervals() const noexcept { return off_heel_.size(); }
  double onset_heel_mean_s() const noexcept { return on_heel_.mean(); }
  double release_heel_mean_s() const noexcept { return off_heel_.mean(); }
  double onset_heel_sd_s() const noexcept { return on_heel_.sd(); }
  double release_heel_sd_s() const noexcept { return off_heel_.sd(); }

 private:
  void clear() noexcept;
  void clear_intervals() noexcept;
  bool usable(const IntervalHistory& h, double lead_s) const noexcept;
  static int choose(bool toe_ok, const IntervalHistory& toe, bool heel_ok, const IntervalHistory& heel) noexcept;

  PredictParams p_;
  IntervalHistory on_, off_;            ///< toe-off anchor; capacity predict.history_strides
  IntervalHistory on_heel_, off_heel_;  ///< heel anchor
  bool have_prev_ = false;
  bool prev_r_ = false, prev_ur_ = false;
  double last_roff_s_ = -1.0;   ///< last resisted toe-off (< 0: none since the last clear)
  double last_uroff_s_ = -1.0;  ///< last unresisted toe-off after it
  double last_ron_s_ = -1.0;    ///< resisted heel strike after the last resisted toe-off (< 0: not yet)
  double last_uron_s_ = -1.0;   ///< unresisted heel strike after the last unresisted toe-off (< 0: not yet)
  bool awaiting_entry_ = false;    ///< a resisted toe-off came, Ron·URoff not yet
  bool awaiting_release_ = false;  ///< an unresisted toe-off came, the resisted toe-off not yet
  int misses_ = 0;                 ///< misses in consecutive steps
  bool missed_this_step_ = false;  ///< a miss since the last resisted toe-off
};

}  // namespace gpt::core
