// gpt/core/adaptive_identifier.hpp — motor inertia/damping identification
// (§2.3.2, eqs. 2.3.3–2.3.6, after Craig, Hsu & Sastry [26]).
//
// Its own mode (not used by the GPT supervisor). Per control tick:
//   θ_des = A sin t + A sin √2 t                                   (eq. 2.3.6)
//   e = θ_des − θ, ė = θ̇_des − θ̇
//   τ = Ĵ(θ̈_des + K_d ė + K_p e) + b̂ θ̇ + τ_f sgn θ̇_des           (eq. 2.3.4, see below)
//   d/dt [Ĵ b̂]ᵀ = Γ Wᵀ Ĵ⁻¹ Bᵀ P E,  W = [θ̈ θ̇], B = [0 1]ᵀ, E = [e ė]ᵀ (eq. 2.3.5)
// Reading notes: eq. 2.3.4 is printed with θ̇_des inside the bracket; the
// computed-torque law of [26] (and a dimension check: Ĵ·θ̇_des is not a
// torque) needs θ̈_des, which we use. P is the solution of the Lyapunov
// equation AᵀP + PA = −I for the error dynamics A = [[0 1],[−K_p −K_d]]:
// p12 = 1/(2K_p), p22 = (p12 + 1/2)/K_d, so BᵀPE = p12 e + p22 ė. The
// adaptation gain Γ = diag(gamma_J, gamma_b) (IdentParams) scales it. The
// update uses the MEASURED θ̈ in W (here: a backward difference of θ̇ over
// the control period, supplied by the caller). Ĵ is floored at kMinJ_kgm2
// (Ĵ⁻¹ must stay finite, Ĵ > 0 physically); b̂ is floored at 0.
// Sign of eq. 2.3.5 (as printed, correct): with the plant of eq. 2.3.3 the
// error obeys Ė = A E + B Ĵ⁻¹ W Φ̃, Φ̃ = [J − Ĵ, b − b̂]ᵀ; V = EᵀPE + Φ̃ᵀΓ⁻¹Φ̃
// gives V̇ = −EᵀE + 2Φ̃ᵀ(WᵀĴ⁻¹BᵀPE − Γ⁻¹ d/dt Φ̂), zero cross term for eq. 2.3.5.
// Friction term (our change): eq. 2.3.4 prints τ_f sgn θ̇. In the closed-loop
// test against eq. 2.3.3 with Coulomb stiction, sgn θ̇ = 0 at every velocity
// reversal and the shaft sticks until the PD term alone exceeds τ_f; with
// Ĵ·K_p ≈ 5.6e-3 N·m/rad that needs an error of ≈ 3.7 rad, the tracking error
// stays ≈ 1 rad and Ĵ drifts +60 % (measured, at 100 Hz and at 1 kHz). We
// use the feed-forward sgn θ̇_des (the direction the trajectory asks for);
// with it the estimates converge to within 2 % (tests/unit/core/test_ident).
// Integration: forward Euler at the control period.
#pragma once

#include "gpt/core/params.hpp"

namespace gpt::core {

class AdaptiveIdentifier {
 public:
  static constexpr double kMinJ_kgm2 = 1e-7;

  explicit AdaptiveIdentifier(const IdentParams& p) noexcept;
  void reset() noexcept;

  /// eq. 2.3.6 and its derivatives.
  static double theta_des_rad(double amplitude_rad, double t_s) noexcept;
  static double theta_des_dot_rad_s(double amplitude_rad, double t_s) noexcept;
  static double theta_des_ddot_rad_s2(double amplitude_rad, double t_s) noexcept;

  /// [control thread] One tick at time t_s (since the start of identification)
  /// with measured θ, θ̇, θ̈. Returns the motor torque command [N·m] (eq. 2.3.4)
  /// and then advances Ĵ, b̂ by eq. 2.3.5 over dt_s.
  double update(double t_s, double theta_rad, double omega_rad_s, double alpha_rad_s2,
                double dt_s) noexcept;

  double J_hat_kgm2() const noexcept { return J_; }
  double b_hat_Nms() const noexcept { return b_; }
  double error_rad() const noexcept { return e_; }

 private:
  IdentParams p_;
  double p12_ = 0.0;
  double p22_ = 0.0;
  double J_ = 0.0;
  double b_ = 0.0;
  double e_ = 0.0;
};

}  // namespace gpt::core
