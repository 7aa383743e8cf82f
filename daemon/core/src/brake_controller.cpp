// brake_controller.cpp — see gpt/core/brake_controller.hpp
// (eqs. 2.3.1, 2.3.2, 3.3.2; §3.3.3 Fig. 3.4 ramp; §3.7 walking angle).
#include "gpt/core/brake_controller.hpp"

#include <cmath>

namespace gpt::core {

double power_model_current_A(const PowerModel& m, double torque_Nm) noexcept {
  if (!(torque_Nm > 0.0) || !std::isfinite(torque_Nm)) return 0.0;  // τ ≤ 0 → 0 A
  const double i = m.c0_A + m.c1_A * std::sqrt(torque_Nm) + m.c2_A * std::cbrt(torque_Nm) +
                   m.c3_A * std::sqrt(std::sqrt(torque_Nm));
  return i > 0.0 ? i : 0.0;  // §3.3.3: lower bound of 0 A on the brake command
}

double min_controllable_force_N(const BrakeParams& b, double radius_m) noexcept {
  if (!(radius_m > 0.0)) return 0.0;
  const PowerModel& m = b.model == BrakeModel::kGptPower ? b.gpt : b.rising;
  constexpr double kStep_N = 0.01;
  const double f_max = b.max_torque_Nm / radius_m;
  for (double f = kStep_N; f <= f_max; f += kStep_N) {
    if (power_model_current_A(m, f * radius_m) > b.dead_zone_current_A) return f;
  }
  return f_max;
}

double brake_torque_for_force_Nm(double force_N, double radius_m, bool compensate,
                                 double walking_angle_rad) noexcept {
  if (!std::isfinite(force_N) || !std::isfinite(radius_m)) return 0.0;
  double tau = force_N * radius_m;  // τ = F·r (§2.2.3)
  if (compensate && std::isfinite(walking_angle_rad)) tau *= std::cos(walking_angle_rad);  // §3.7
  return tau;
}

double brake_torque_for_force_Nm(double force_N, double radius_m, double comp_share,
                                 double walking_angle_rad) noexcept {
  if (!std::isfinite(force_N) || !std::isfinite(radius_m)) return 0.0;
  const double tau = force_N * radius_m;  // τ = F·r (§2.2.3)
  if (!(comp_share > 0.0) || !std::isfinite(walking_angle_rad)) return tau;
  const double c = comp_share < 1.0 ? comp_share : 1.0;
  return tau * (1.0 - c + c * std::cos(walking_angle_rad));  // §3.7: T = τ/(r cos α)
}

void BrakeController::reset() noexcept {
  ramp_fraction_ = 0.0;
  last_A_ = 0.0;
  torque_des_Nm_ = 0.0;
  last_demand_Nm_ = 0.0;
  branch_ = BrakeBranch::kRising;
  releasing_ = false;
  release_from_A_ = 0.0;
}

double BrakeController::model_current_A(double torque_Nm, BranchHint hint) noexcept {
  if (p_.model == BrakeModel::kGptPower) return power_model_current_A(p_.gpt, torque_Nm);
  // §2.3.1 hysteresis: branch by the direction of the demand (or the caller's hint).
  if (hint == BranchHint::kRising) {
    branch_ = BrakeBranch::kRising;
  } else if (hint == BranchHint::kFalling) {
    branch_ = BrakeBranch::kFalling;
  } else if (torque_Nm > last_demand_Nm_) {
    branch_ = BrakeBranch::kRising;
  } else if (torque_Nm < last_demand_Nm_) {
    branch_ = BrakeBranch::kFalling;
  }  // unchanged: keep the last branch
  last_demand_Nm_ = torque_Nm;
  return power_model_current_A(branch_ == BrakeBranch::kRising ? p_.rising : p_.falling, torque_Nm);
}

// [control thread]
double BrakeController::resist(double force_N, double ramp_time_s, double dt_s,
                               double walking_angle_rad, BranchHint hint, double comp_share) noexcept {
  releasing_ = false;
  const double share = comp_share >= 0.0 ? comp_share : (p_.compensate_walking_angle ? 1.0 : 0.0);
  torque_des_Nm_ = brake_torque_for_force_Nm(force_N, radius_m_, share, walking_angle_rad);
  const double i_model = model_current_A(torque_des_Nm_, hint);
  // §3.3.3 / Fig. 3.4: linear rise from 0 A to the desired level within t_r.
  if (ramp_time_s > 0.0 && dt_s > 0.0) {
    ramp_fraction_ += dt_s / ramp_time_s;
    if (ramp_fraction_ > 1.0) ramp_fraction_ = 1.0;
  } else {
    ramp_fraction_ = 1.0;
  }
  last_A_ = i_model * ramp_fraction_;
  return last_A_;
}

// [control thread]
double BrakeController::resist_current(double current_A, double torque_des_Nm) noexcept {
  releasing_ = false;
  ramp_fraction_ = 1.0;
  torque_des_Nm_ = torque_des_Nm;
  last_A_ = std::isfinite(current_A) && current_A > 0.0 ? current_A : 0.0;
  return last_A_;
}

// [control thread]
double BrakeController::release(double ramp_time_s, double dt_s) noexcept {
  if (!releasing_) {
    releasing_ = true;
    release_from_A_ = last_A_;
  }
  ramp_fraction_ = 0.0;  // any later actuation restarts from 0 A
  torque_des_Nm_ = 0.0;
  last_demand_Nm_ = 0.0;
  const double step = (ramp_time_s > 0.0 && dt_s > 0.0) ? release_from_A_ * dt_s / ramp_time_s
                                                        : release_from_A_;
  last_A_ = last_A_ - step;
  if (last_A_ < 0.5 * step) last_A_ = 0.0;  // the last step lands on 0 A exactly, not on rounding residue
  return last_A_;
}

// [control thread]
double BrakeController::hold(double current_A) noexcept {
  releasing_ = false;
  ramp_fraction_ = 0.0;
  torque_des_Nm_ = 0.0;
  last_demand_Nm_ = 0.0;
  last_A_ = std::isfinite(current_A) ? current_A : 0.0;  // the safety stage clamps and rate-limits it
  return last_A_;
}

// [control thread]
double BrakeController::off() noexcept {
  releasing_ = false;
  ramp_fraction_ = 0.0;
  torque_des_Nm_ = 0.0;
  last_demand_Nm_ = 0.0;
  last_A_ = 0.0;
  return 0.0;
}

// [control thread]
double BrakeController::lock() noexcept {
  releasing_ = false;
  ramp_fraction_ = 0.0;
  torque_des_Nm_ = p_.lock_torque_Nm;
  // §3.3.4: "high magnitude torque" to block the shaft; the rising branch is the
  // conservative one for the hysteresis model (it needs more current).
  const PowerModel& m = p_.model == BrakeModel::kGptPower ? p_.gpt : p_.rising;
  last_A_ = power_model_current_A(m, p_.lock_torque_Nm);
  return last_A_;
}

}  // namespace gpt::core
