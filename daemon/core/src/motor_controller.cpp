// motor_controller.cpp — see gpt/core/motor_controller.hpp (§3.3.3, eq. 3.3.1,
// eqs. 2.3.4 and 2.4.1).
#include "gpt/core/motor_controller.hpp"

#include <cmath>

namespace gpt::core {

double friction_comp_torque_Nm(double friction_comp_Nm) noexcept {
  return (std::isfinite(friction_comp_Nm) && friction_comp_Nm > 0.0) ? friction_comp_Nm : 0.0;
}

double reel_torque_Nm(double tau0_Nm, double gain_Nms, double v_des_rad_s, double omega_rad_s) noexcept {
  const double v = -omega_rad_s;                                // reel speed, > 0 while reeling
  double magnitude = tau0_Nm + gain_Nms * (v_des_rad_s - v);    // eq. 3.3.1, regulator reading
  if (!(magnitude > 0.0)) magnitude = 0.0;                      // never unwind from the reel law
  return -magnitude;                                            // reel direction is negative
}

double motor_current_for_torque_A(double torque_Nm, double kt_Nm_A) noexcept {
  if (!(kt_Nm_A > 0.0)) return 0.0;
  return torque_Nm / kt_Nm_A;  // eq. 3.3.1: τ_m = k_t i_m
}

double reel_discrepancy_rad(double theta_rad, double x_m, double radius_m) noexcept {
  return theta_rad - x_m / radius_m;  // eq. 2.4.1
}

// [control thread]
DisplayReelOutput display_reel(const ForceDisplayParams& p, double radius_m,
                               const DisplayReelInput& in) noexcept {
  DisplayReelOutput out;
  if (!in.sonar_fresh || !(radius_m > 0.0)) return out;
  out.discrepancy_rad = reel_discrepancy_rad(in.theta_rad, in.x_m, radius_m);
  const bool toward_base = in.v_m_s < 0.0;
  if (!toward_base || !(out.discrepancy_rad > p.reel_threshold_rad)) return out;  // §2.4.2
  const double e = in.x_m / radius_m - in.theta_rad;         // e = θ_des − θ
  const double e_dot = in.v_m_s / radius_m - in.omega_rad_s;  // ė = θ̇_des − θ̇
  const double sgn = in.omega_rad_s > 0.0 ? 1.0 : (in.omega_rad_s < 0.0 ? -1.0 : 0.0);
  double tau = p.inertia_kgm2 * (p.reel_kd_1_s * e_dot + p.reel_kp_1_s2 * e) +
               p.damping_Nms * in.omega_rad_s + p.friction_Nm * sgn;  // eq. 2.3.4
  if (tau > 0.0) tau = 0.0;  // reel direction only: the motor never pulls the user
  out.reeling = true;
  out.torque_Nm = tau;
  return out;
}

}  // namespace gpt::core
