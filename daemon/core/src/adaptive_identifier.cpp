// adaptive_identifier.cpp — see gpt/core/adaptive_identifier.hpp (eqs. 2.3.3–2.3.6).
#include "gpt/core/adaptive_identifier.hpp"

#include <cmath>

namespace gpt::core {

namespace {
constexpr double kSqrt2 = 1.41421356237309504880;
}

AdaptiveIdentifier::AdaptiveIdentifier(const IdentParams& p) noexcept : p_(p) {
  // Lyapunov solution of AᵀP + PA = −I, A = [[0, 1], [−K_p, −K_d]].
  p12_ = p_.kp_1_s2 > 0.0 ? 1.0 / (2.0 * p_.kp_1_s2) : 0.0;
  p22_ = p_.kd_1_s > 0.0 ? (p12_ + 0.5) / p_.kd_1_s : 0.0;
  reset();
}

void AdaptiveIdentifier::reset() noexcept {
  J_ = p_.J0_kgm2 > kMinJ_kgm2 ? p_.J0_kgm2 : kMinJ_kgm2;
  b_ = p_.b0_Nms > 0.0 ? p_.b0_Nms : 0.0;
  e_ = 0.0;
}

double AdaptiveIdentifier::theta_des_rad(double A, double t) noexcept {
  return A * std::sin(t) + A * std::sin(kSqrt2 * t);  // eq. 2.3.6
}
double AdaptiveIdentifier::theta_des_dot_rad_s(double A, double t) noexcept {
  return A * std::cos(t) + A * kSqrt2 * std::cos(kSqrt2 * t);
}
double AdaptiveIdentifier::theta_des_ddot_rad_s2(double A, double t) noexcept {
  return -A * std::sin(t) - 2.0 * A * std::sin(kSqrt2 * t);
}

// [control thread]
double AdaptiveIdentifier::update(double t_s, double theta_rad, double omega_rad_s,
                                  double alpha_rad_s2, double dt_s) noexcept {
  const double A = p_.amplitude_rad;
  const double e = theta_des_rad(A, t_s) - theta_rad;
  const double e_dot = theta_des_dot_rad_s(A, t_s) - omega_rad_s;
  e_ = e;
  const double w_des = theta_des_dot_rad_s(A, t_s);
  const double sgn = w_des > 0.0 ? 1.0 : (w_des < 0.0 ? -1.0 : 0.0);  // sgn θ̇_des (see header)
  // eq. 2.3.4 (with θ̈_des, see header)
  const double tau = J_ * (theta_des_ddot_rad_s2(A, t_s) + p_.kd_1_s * e_dot + p_.kp_1_s2 * e) +
                     b_ * omega_rad_s + p_.friction_Nm * sgn;
  // eq. 2.3.5: d/dt[Ĵ b̂] = Γ Wᵀ Ĵ⁻¹ Bᵀ P E
  // eq. 2.3.5: d/dt[Ĵ b̂] = Γ Wᵀ Ĵ⁻¹ Bᵀ P E, W = [θ̈ θ̇] measured.
  if (std::isfinite(alpha_rad_s2) && std::isfinite(omega_rad_s) && std::isfinite(e) && std::isfinite(e_dot) &&
      dt_s > 0.0) {
    const double s = (p12_ * e + p22_ * e_dot) / J_;
    J_ += dt_s * p_.gamma_J * alpha_rad_s2 * s;
    b_ += dt_s * p_.gamma_b * omega_rad_s * s;
    if (!(J_ > kMinJ_kgm2)) J_ = kMinJ_kgm2;
    if (!(b_ > 0.0)) b_ = 0.0;
  }
  return tau;
}

}  // namespace gpt::core
