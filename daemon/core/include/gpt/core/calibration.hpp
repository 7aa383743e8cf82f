// gpt/core/calibration.hpp — the brake calibration run of §2.3.1 (§3.3.2,
// Fig. 3.3) as a procedure of the core.
//
// §2.3.1: "selected currents were applied in sequence. For each current
// value, the experimenter held the force sensor and moved away from the
// prototype to measure the cable tension F and thus the braking torque τ",
// rising then falling (the two branches of eqs. 2.3.1/2.3.2; §3.3.2 fits one
// curve, eq. 3.3.2, to the same kind of run).
//
// Inputs : CalibrationParams (the schedule), the time since the run began.
// Outputs: the brake coil current of the schedule at that time, or "done".
// State  : none; the supervisor keeps the start time.
// Schedule: n = steps levels i_k = start + k·(max − start)/(n − 1), k = 0..n−1
// rising, then k = n−2..0 falling; each held for dwell_s. Total
// (2n − 1)·dwell_s. The step is pure: no I/O, clock or allocation.
#pragma once

namespace gpt::core {

/// `calibration` section of the configuration. With enabled, Start begins a
/// calibration run instead of a walking trial (GPT profile only): the brake
/// follows this schedule open-loop, the motor only cancels friction (§3.3.3),
/// the gait is not used; the run ends by itself through the brake release
/// (brake.release_time_s), or earlier on Stop or a fault.
struct CalibrationParams {
  bool enabled = false;
  double start_current_A = 0.02;   ///< first level (above eq. 3.3.2's 0.016 A dead zone)
  double max_current_A = 0.15;     ///< top level (eq. 3.3.2: 0.1445 A at 84 N, Table 3.3's top force)
  int steps = 8;                   ///< levels on the rising branch (the falling one has steps − 1)
  double dwell_s = 2.0;            ///< time at each level
};

/// Number of levels of the whole run (rising and falling).
int calibration_level_count(const CalibrationParams& c) noexcept;
/// Length of the whole run, s.
double calibration_duration_s(const CalibrationParams& c) noexcept;
/// [control thread] Level index (0 .. count−1) at `since_start_s`; −1 when
/// the run is over (or before it began, since_start_s < 0).
int calibration_level(const CalibrationParams& c, double since_start_s) noexcept;
/// [control thread] Current of level `level` (0 A for an index out of range).
double calibration_level_current_A(const CalibrationParams& c, int level) noexcept;
/// [control thread] Current of the schedule at `since_start_s`, 0 A when over.
double calibration_current_A(const CalibrationParams& c, double since_start_s) noexcept;

}  // namespace gpt::core
