// gpt/core/force_loop.hpp — controller options beyond the seed's §3.3.3 laws:
// force on target (brake), faster release and less drag (motor).
//
// Inputs per tick (ForceLoopInput): the supervisor's brake and motor modes,
// the set force, the operator's t_r, the load cell (§2.2.2, 62.5 Hz) when it
// is fresh, the shaft speed and acceleration, α (§3.7).
// Outputs: the brake torque to command this tick (through the inverse model
// eq. 3.3.2 by BrakeController::current_for_torque), and the motor's forward
// torque (≥ 0 always: these laws never reel, DESIGN §9.1/§9.10).
// State: the learned correction of the inverse model (kept across trials:
// the brake is the same brake), the lag model of the brake's torque, the
// samples of the running step, the release boost's timer.
//
// Force on target. The seed's brake is open loop: τ = F·r through eq. 3.3.2
// and a linear 60 ms ramp (§3.3.3); Table 3.3 shows the result ≈ 10 % above
// the set force at 30–50 % BL, and the brake's current→torque lags make the
// onset late (Table 3.2: 51 ms). Here
//   * the torque asked of eq. 3.3.2 is c·τ, c a correction learned after
//     every resisted step from the tension measured on its plateau:
//     c ← c·(T_target / T_brake)^adapt_rate, T_brake the measured tension
//     plus what the motor trim took off; with no load cell c stays where a
//     calibration put it (the brake's gain is not observable from the shaft
//     alone: the person's force and the brake's torque both act on it);
//   * the plateau aimed at is plateau_ratio × the set force, or with
//     learn_aim an aim learned per force from each step's Table 3.3
//     segment mean (Fig. 3.9, the load cell's samples from the rise above
//     segment_level_N to the fall below it after the release):
//     aim ← aim·(F / mean)^aim_rate;
//   * the ramp φ_d is shaped against a first-order model of the brake's lag
//     (brake_lag_s): the command u = φ̂ + (brake_lag_s/shaped_lag_s)(φ_d − φ̂)
//     makes the modelled torque φ̂ follow φ_d with the shorter shaped_lag_s,
//     u ≤ boost_max·c·τ. The power model (eq. 3.3.2) has a single branch;
//     the hysteresis of the real brake (eqs. 2.3.1/2.3.2 on the force
//     display) only lifts the torque when the current falls, which the
//     shaping does only once the plateau is reached, by at most its lead;
//   * the motor trims what the tension exceeds the plateau by (forward
//     torque, gain trim_gain_Nm_N, at most trim_max_Nm): it acts within a
//     millisecond where the brake's field needs tens. The tension is the
//     load cell's or, without one, the shaft model
//     r·cos α·T̂ = φ̂/c + τ_mf + b ω + J ω̇ − τ_m (§3.7: T = τ/(r cos α)).
// Faster release: for release_boost.time_s after a resisted step ends the
// motor adds release_boost.torque_Nm forward, ending early once a fresh load
// cell reads below end_tension_N.
// Less drag: outside resistance, forward compensation rises from the seed's
// motor.friction_comp_Nm at standstill to drag_comp.torque_Nm at
// full_speed_rad_s of unwinding, always below the friction it cancels, and
// backs off as a fresh load cell's tension falls below min_tension_N.
#pragma once

#include <cstdint>

#include "gpt/core/params.hpp"

namespace gpt::core {

struct ForceLoopInput {
  double t_s = 0.0;
  double dt_s = 0.0;
  bool resist = false;          ///< the brake resists this tick (Resisting / Resisting Timer)
  bool restart_ramp = false;    ///< the supervisor restarts the onset ramp
  bool friction_comp = false;   ///< the motor is in friction compensation this tick
  double force_N = 0.0;         ///< set force (after the safety clamp)
  double min_force_N = 0.0;     ///< below this set force the brake cannot act (dead zone): not resisting
  double torque_des_Nm = 0.0;   ///< the seed's brake torque for it (F·r, §3.7 share applied)
  double ramp_time_s = 0.0;     ///< t_r (§3.3.3)
  double seed_comp_Nm = 0.0;    ///< the operator's friction compensation (§3.3.3)
  bool tension_fresh = false;   ///< load cell sample fresh (§2.2.2)
  double tension_N = 0.0;
  double tension_stamp_s = -1.0;
  double omega_rad_s = 0.0;
  double accel_rad_s2 = 0.0;
  double cos_alpha = 1.0;       ///< §3.7
};

struct ForceLoopOutput {
  double brake_current_A = 0.0;  ///< brake coil current (valid when resist and force_loop.enabled)
  double motor_torque_Nm = 0.0;  ///< forward, ≥ 0 (valid when friction_comp)
};

class ForceLoop {
 public:
  ForceLoop(const Params& p) noexcept;
  void reset() noexcept;

  /// [control thread] One tick.
  ForceLoopOutput step(const ForceLoopInput& in) noexcept;

  /// The correction table: one gain per kNodeSpacing_N of set force (0, 10,
  /// ..., 140 N), interpolated; eq. 3.3.2's error depends on the level.
  static constexpr int kNodes = 15;
  static constexpr double kNodeSpacing_N = 10.0;
  double correction_at(double force_N) const noexcept;
  /// The plateau aimed at, relative to the set force: force_loop.plateau_ratio,
  /// or with learn_aim the learned aim (plateau_ratio within [aim_min,
  /// aim_max] until complete segments have taught it).
  double aim_at(double force_N) const noexcept;
  int segments_learned() const noexcept { return segments_learned_; }
  double tension_estimate_N() const noexcept { return tension_est_N_; }
  int steps_learned() const noexcept { return steps_learned_; }

 private:
  double tension_for_loop(const ForceLoopInput& in) const noexcept;
  void end_step() noexcept;
  void end_segment() noexcept;
  void track_segment(const ForceLoopInput& in, bool resisting, bool new_cell_sample) noexcept;

  ForceLoopParams f_;
  ReleaseBoostParams rb_;
  DragCompParams dc_;
  double radius_m_;
  double motor_cont_Nm_;

  PowerModel model_;
  double correction_[kNodes] = {};
  bool learned_[kNodes] = {};
  double aim_[kNodes] = {};       ///< the plateau aim per node (learn_aim)
  bool aim_learned_[kNodes] = {};
  /// The running (or last) step's Table 3.3 segment: waiting for the tension
  /// to reach segment_level_N, inside it, or none.
  enum class Segment : std::uint8_t { kIdle, kWaiting, kIn };
  Segment seg_state_ = Segment::kIdle;
  double seg_sum_N_ = 0.0;
  int seg_n_ = 0;
  double seg_force_N_ = 0.0;
  double seg_released_s_ = -1.0;  ///< when the segment's step released (< 0: still resisting)
  int segments_learned_ = 0;
  double step_force_N_ = 0.0;    ///< set force of the running step's plateau samples
  double ramp_fraction_ = 0.0;
  double lag_A_ = 0.0;           ///< φ̂: modelled current→torque response, in amperes
  double last_u_A_ = 0.0;
  double brake_model_Nm_ = 0.0;  ///< modelled brake torque (for the estimate)
  double model_true_Nm_ = 0.0;   ///< the last step's target torque, eq. 3.3.2's error removed
  double model_i_A_ = 0.0;       ///< the last step's target current
  double ramp_done_s_ = -1.0;    ///< when the ramp reached 1 in this step (−1: not yet)
  double trim_Nm_ = 0.0;
  double last_motor_Nm_ = 0.0;
  double tension_est_N_ = 0.0;
  double last_stamp_s_ = -1.0;
  double ratio_log_sum_ = 0.0;
  int ratio_n_ = 0;
  int steps_learned_ = 0;
  bool was_resisting_ = false;
  double boost_until_s_ = -1.0;
  double boost_omega_rad_s_ = 0.0;  ///< shaft speed when the step ended
  double resist_force_N_ = 0.0;     ///< the running (or last) step's largest set force
  double trim_T_N_ = 0.0;           ///< low-passed tension of the trim
  double omega_lp_rad_s_ = 0.0;     ///< ω̄ of the drag compensation's damping
};

}  // namespace gpt::core
