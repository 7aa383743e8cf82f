// safety_stage.cpp — see gpt/core/safety_stage.hpp (DESIGN §9.1, §9.2, §9.3).
#include "gpt/core/safety_stage.hpp"

#include <cmath>

#include "gpt/core/types.hpp"

namespace gpt::core {

SafetyStage::SafetyStage(const Params& p) noexcept
    : brake_max_A_(p.brake.max_current_A),
      motor_max_A_(p.motor.max_current_A),
      brake_rate_A_s_(p.brake.rate_limit_A_s),
      motor_rate_A_s_(p.motor.rate_limit_A_s),
      max_force_N_(p.supervisor.max_force_N) {}

void SafetyStage::reset() noexcept {
  last_brake_A_ = 0.0;
  last_motor_A_ = 0.0;
}

// [control thread]
double SafetyStage::clamp_force(double force_N, std::uint32_t& limits) const noexcept {
  if (!std::isfinite(force_N)) {
    limits |= kLimitNonFinite;
    return 0.0;
  }
  if (force_N > max_force_N_) {
    limits |= kLimitForceMax;
    return max_force_N_;
  }
  return force_N < 0.0 ? 0.0 : force_N;
}

// [control thread]
SafetyResult SafetyStage::apply(const SafetyRequest& r, double dt_s) noexcept {
  SafetyResult out;
  double b = r.brake_A;
  double m = r.motor_A;
  const double dt = (std::isfinite(dt_s) && dt_s > 0.0) ? dt_s : 0.0;
  if (!std::isfinite(b)) {
    b = 0.0;
    out.limits |= kLimitNonFinite;
    out.non_finite = true;
  }
  if (!std::isfinite(m)) {
    m = 0.0;
    out.limits |= kLimitNonFinite;
    out.non_finite = true;
  }
  if (m < 0.0 && !r.allow_reel) {  // DESIGN §9.1: no reel outside the reel modes
    m = 0.0;
    out.limits |= kLimitNoReel;
  }
  if (b < 0.0) {
    b = 0.0;
    out.limits |= kLimitBrakeMin;
  } else if (b > brake_max_A_) {
    b = brake_max_A_;
    out.limits |= kLimitBrakeMax;
  }
  if (m > motor_max_A_) {
    m = motor_max_A_;
    out.limits |= kLimitMotorMax;
  } else if (m < -motor_max_A_) {
    m = -motor_max_A_;
    out.limits |= kLimitMotorMin;
  }
  // Slew limits on increases of |i| only.
  if (!r.bypass_brake_rate) {
    const double b_allowed = last_brake_A_ + brake_rate_A_s_ * dt;
    if (b > b_allowed) {
      b = b_allowed;
      out.limits |= kLimitBrakeRate;
    }
  }
  const bool same_sign = (m >= 0.0) == (last_motor_A_ >= 0.0);
  const double base = same_sign ? std::fabs(last_motor_A_) : 0.0;
  const double m_allowed = base + motor_rate_A_s_ * dt;
  if (std::fabs(m) > m_allowed) {
    m = m > 0.0 ? m_allowed : -m_allowed;
    out.limits |= kLimitMotorRate;
  }
  last_brake_A_ = b;
  last_motor_A_ = m;
  out.brake_A = b;
  out.motor_A = m;
  return out;
}

}  // namespace gpt::core
