// gpt/core/motor_controller.hpp — DC motor torque laws (sign: + unwinds, − reels).
// Every function here is pure and runs on the control thread: [control thread].
//
//  * Friction compensation (§3.3.3): τ = +friction_comp_Nm (0.06 N·m) forward
//    in Non-Resisting and Resisting / Resisting Timer.
//  * Reel speed regulator (eq. 3.3.1). DECISION: eq. 3.3.1 as printed,
//    τ_m = τ_m0 + K(v − v_des), raises the torque as the speed rises (positive
//    feedback). We implement the regulator reading: reel torque magnitude
//    |τ| = τ_m0 + K(v_des − v), v = −ω the reel speed (rad/s, > 0 reeling),
//    applied in the reel (negative) direction, τ_motor = −|τ|; |τ| is floored
//    at 0 (the reel law never pushes the cable out). i = τ/k_t (eq. 3.3.1,
//    k_t = 0.08 N·m/A); the SafetyStage clamps at ±max_current_A (3.94 A).
//  * Force display reel strategy (§2.4.2): discrepancy δ = θ − x/r (eq. 2.4.1);
//    reel only when the user moves toward the base AND δ > δ_th (3 rad), with
//    the PD of eq. 2.3.4 towards θ_des = x/r using Ĵ, b̂, τ_f of
//    ForceDisplayParams; the result is limited to the reel direction (≤ 0).
#pragma once

#include "gpt/core/params.hpp"

namespace gpt::core {

/// §3.3.3 forward friction compensation torque [N·m] (≥ 0).
double friction_comp_torque_Nm(double friction_comp_Nm) noexcept;

/// eq. 3.3.1 (regulator reading, see above): motor torque [N·m], ≤ 0.
/// omega_rad_s is the signed shaft speed (+ unwinding), v = −ω.
double reel_torque_Nm(double tau0_Nm, double gain_Nms, double v_des_rad_s, double omega_rad_s) noexcept;

/// Motor current for a torque: i = τ/k_t (eq. 3.3.1).
double motor_current_for_torque_A(double torque_Nm, double kt_Nm_A) noexcept;

/// eq. 2.4.1: δ = θ − x/r.
double reel_discrepancy_rad(double theta_rad, double x_m, double radius_m) noexcept;

struct DisplayReelInput {
  double theta_rad = 0.0;     ///< shaft angle since Start
  double omega_rad_s = 0.0;   ///< shaft speed
  double x_m = 0.0;           ///< user distance from the base (sonar)
  double v_m_s = 0.0;         ///< user speed (+ away from the base)
  bool sonar_fresh = false;
};

struct DisplayReelOutput {
  bool reeling = false;
  double torque_Nm = 0.0;     ///< ≤ 0
  double discrepancy_rad = 0.0;
};

/// [control thread] §2.4.2 reel strategy with the eq. 2.3.4 PD (θ̈_des = 0,
/// θ̇_des = ẋ/r): τ = Ĵ(K_d ė + K_p e) + b̂θ̇ + τ_f sgn θ̇, e = x/r − θ.
DisplayReelOutput display_reel(const ForceDisplayParams& p, double radius_m,
                               const DisplayReelInput& in) noexcept;

}  // namespace gpt::core
