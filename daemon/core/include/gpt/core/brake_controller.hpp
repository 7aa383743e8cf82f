// gpt/core/brake_controller.hpp — desired cable force → brake coil current.
//
// Chain (all pure, allocation-free):
//   F [N] --(τ = F·r, ·cos α if compensating, §3.7)--> τ [N·m]
//     --(inverse model: eq. 3.3.2 GPT, or eqs. 2.3.1/2.3.2 force display;
//        τ ≤ 0 → 0 A, result floored at 0 A, §3.3.3)--> i_model [A]
//     --(linear onset ramp from 0 A over t_r, §3.3.3 Fig. 3.4)--> i [A]
//   Clamping to [0, max_current_A] and slew limiting are the SafetyStage's.
//
// Hysteresis (force display, §2.3.1): the rising branch eq. 2.3.1 when the
// torque demand increases, the falling branch eq. 2.3.2 when it decreases,
// the last branch when unchanged. A caller may force a branch (the virtual
// damper uses the sign of the shaft acceleration, §2.5.2).
//
// Walking angle (§3.7): with the user at angle α the tension is
// T = τ/(r·cos α), so delivering T_des needs τ = T_des·r·cos α.
// (Dividing by cos α, as a hasty reading of §3.7 suggests, would make the
// error worse: T_des/cos² α. See docs/control-core.md.)
#pragma once

#include <cstdint>

#include "gpt/core/params.hpp"

namespace gpt::core {

/// eq. 3.3.2 / 2.3.1 / 2.3.2: i = c0 + c1 τ^1/2 + c2 τ^1/3 + c3 τ^1/4, floored at 0 A;
/// τ ≤ 0 or non-finite gives 0 A.
double power_model_current_A(const PowerModel& m, double torque_Nm) noexcept;

/// τ = F·r (§2.2.3), times cos α when compensate (§3.7). Non-finite → 0.
/// The smallest cable force the brake can control: the first force (in
/// steps of 0.01 N up to the rated maximum torque) whose model current — eq.
/// 3.3.2, or the rising branch eq. 2.3.1 on the force display — exceeds
/// brake.dead_zone_current_A. Below it the person feels only the residual
/// friction (5 N asks 0.0067 A of eq. 3.3.2, inside the 0.016 A dead zone).
/// Setup time (a scan, no allocation).
double min_controllable_force_N(const BrakeParams& b, double radius_m) noexcept;

double brake_torque_for_force_Nm(double force_N, double radius_m, bool compensate,
                                 double walking_angle_rad) noexcept;
/// τ = F·r·(1 − c + c·cos α) (§3.7), c the share of the compensation in
/// [0, 1] (0: F·r; 1: F·r·cos α). Non-finite → 0; c outside [0, 1] is clamped.
double brake_torque_for_force_Nm(double force_N, double radius_m, double comp_share,
                                 double walking_angle_rad) noexcept;

enum class BrakeBranch : std::uint8_t { kRising = 0, kFalling = 1 };
enum class BranchHint : std::uint8_t { kByDemand = 0, kRising = 1, kFalling = 2 };

class BrakeController {
 public:
  BrakeController(const BrakeParams& p, double radius_m) noexcept : p_(p), radius_m_(radius_m) {}
  void reset() noexcept;

  /// Restart the onset ramp from 0 A (first actuation, §3.3.3; after any fault).
  void restart_ramp() noexcept { ramp_fraction_ = 0.0; }

  /// [control thread] Resisting: current for force F, through the ramp.
  /// comp_share: the share of the §3.7 compensation (operator setting
  /// walking_angle_comp); below 0 = brake.compensate_walking_angle (1 or 0).
  double resist(double force_N, double ramp_time_s, double dt_s, double walking_angle_rad,
                BranchHint hint = BranchHint::kByDemand, double comp_share = -1.0) noexcept;
  /// [control thread] Resisting with the force loop (gpt/core/force_loop.hpp):
  /// the current it computed through eq. 3.3.2 with its own ramp and lead;
  /// torque_des_Nm is the seed's F·r for the record. GPT profile only.
  double resist_current(double current_A, double torque_des_Nm) noexcept;
  /// [control thread] Linear release from the current output to 0 A over
  /// release_time_s: t_r at the end of the Resisting Timer (DESIGN §9.4),
  /// brake.release_time_s for Stop, faults and the stance bounds (§9.8).
  double release(double release_time_s, double dt_s) noexcept;
  /// [control thread] An open-loop current (the calibration run of §2.3.1):
  /// passed through, remembered so that a release starts from it; onset ramp re-armed.
  double hold(double current_A) noexcept;
  /// [control thread] Brake off: 0 A, onset ramp re-armed.
  double off() noexcept;
  /// [control thread] Motor Error lock (§3.3.4): inverse model at lock_torque_Nm.
  double lock() noexcept;

  /// Inverse-model current alone (no ramp), using the branch rule above.
  double model_current_A(double torque_Nm, BranchHint hint) noexcept;

  double torque_des_Nm() const noexcept { return torque_des_Nm_; }
  double last_current_A() const noexcept { return last_A_; }
  double ramp_fraction() const noexcept { return ramp_fraction_; }
  BrakeBranch branch() const noexcept { return branch_; }

 private:
  BrakeParams p_;
  double radius_m_;
  double ramp_fraction_ = 0.0;
  double last_A_ = 0.0;
  double torque_des_Nm_ = 0.0;
  double last_demand_Nm_ = 0.0;
  BrakeBranch branch_ = BrakeBranch::kRising;
  bool releasing_ = false;
  double release_from_A_ = 0.0;
};

}  // namespace gpt::core
