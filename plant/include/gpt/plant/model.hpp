// gpt/plant/model.hpp — the virtual plant's dynamics as a pure function.
//
//   xdot = f(t, x, u; p)        (derivative(), no state of its own)
//   g    = events(t, x, u; p)   (root functions: cable stretch, shaft speed)
//
// State x (ModelState indices, SI units):
//   θ  shaft angle [rad] (+ unwinds)      ω  shaft speed [rad/s]
//   x  pelvis/hand position along the walk, from the device [m]
//   v  pelvis speed [m/s] (+ away)
//   φ  brake field torque above inherent friction [N·m] (first-order lag of
//      the hysteretic current→torque curve, separate rise/decay τ)
// The coil current i_b and the motor current i_m are first-order lags of
// commands that are constant over a control period, so they are solved in
// closed form, i(t) = i_cmd + (i(t0) − i_cmd)·e^(−(t−t0)/τ) (coil_current_A(),
// motor_current_A()), not integrated: 5 states instead of 7 (benchmark).
//
// Input u (ModelInput): everything that is piecewise constant over a control
// period (actuator commands, attach/snap flags, brake hysteresis memory) plus
// the external force on the pelvis as a function of time (the walker's GRF
// or the hand's impedance), evaluated by a callback so f stays pure.
//
// Equations (docs/plant.md has the full list and sources):
//   shaft   J ω̇ = r F − τ_b − (τ_mf + τ_bearing)·sg(ω) − b ω + K_t i_m (§2.3.2 eq. 2.3.3, §3.3.2)
//           (a disconnected actuator, Fig. 2.3c, contributes neither torque nor friction)
//   brake   τ_b = (τ_0 + φ)(1 + s_os(t)·e^(−(ω/ω_s)²)) · sg(ω)      (§3.3.2, §3.3.3)
//   cable   F_path = max(0, k s + c ṡ·min(1, s/s_ε)),  k = EA/L       (Hunt–Crossley style, NOTES)
//   pelvis  m v̇ = F_ext(t, x, v) − F_path
// where sg(ω) = tanh(ω/ω_ε) is a regularised sign (Coulomb friction that
// creeps at |ω| ≲ ω_ε: the "equivalent of a stuck mode", see docs/plant.md).
// The load cell reads the cable tension T = F_path / cos α (§3.7).
#pragma once

#include <array>
#include <cstdint>

#include "gpt/plant/scenario.hpp"

namespace gpt::plant {

enum ModelState : int { kTheta = 0, kOmega, kPos, kVel, kField, kStateCount };
using StateVec = std::array<double, kStateCount>;

/// Monotone (Fritsch–Carlson PCHIP) current→torque curve of the brake,
/// τ(i) including the inherent friction at i = 0. Fixed capacity, no heap.
class BrakeCurve {
 public:
  static constexpr int kMaxPoints = 12;
  BrakeCurve() = default;
  /// Points must have strictly increasing i and non-decreasing τ; throws std::invalid_argument.
  BrakeCurve(const double* current_A, const double* torque_Nm, int n);
  /// [control thread] τ(i), clamped to the end points.
  double torque_Nm(double current_A) const noexcept;
  int size() const noexcept { return n_; }
  double current_at(int k) const noexcept { return i_[k]; }
  double torque_at(int k) const noexcept { return t_[k]; }

 private:
  int n_ = 0;
  std::array<double, kMaxPoints> i_{}, t_{}, m_{};
};

/// eq. 3.3.2: the controller's inverse model i(τ) of the GPT brake (seed fit).
double gpt_inverse_brake_model_A(double torque_Nm) noexcept;

/// The digital-twin calibration of the GPT brake (docs/plant.md §Calibration):
/// at each intended force F_k of Table 3.3 the controller commands
/// i_k = eq. 3.3.2(F_k r); the true torque there is chosen so the cable force
/// in steady walking equals the force the seed measured.
BrakeCurve calibrated_gpt_brake_curve(const RigParams& rig);
/// Force-display brake (§2.3.1, Fig. 2.4a): the rising branch, from the
/// inverse of eq. 2.3.1.
BrakeCurve force_display_brake_curve(const RigParams& rig);

/// Plant parameters derived once from RigParams/SubjectParams (truth values).
struct ModelParams {
  double r_m = 0.0159;
  double J_kgm2 = 1.0e-4;
  double b_Nms = 7.45e-5;
  double kt_Nm_A = 0.076;
  double motor_friction_Nm = 0.021;
  double motor_lag_s = 0.0005;
  double motor_max_A = 3.94;
  double brake_friction_Nm = 0.11;     ///< τ_0, torque at zero current
  double brake_max_Nm = 6.78;
  double coil_rise_s = 0.020;          ///< coil current lag with the current amplifier (rising)
  double coil_decay_s = 0.010;         ///< coil current lag (falling)
  double field_rise_s = 0.060;         ///< field (torque) lag, rising
  double field_decay_s = 0.040;        ///< field lag, decaying
  double hysteresis = 0.15;            ///< falling-branch lift η (peak-memory play operator)
  /// §3.3.3: after the current jumps from zero the freshly formed particle
  /// chains hold a higher static torque: breakaway capacity × (1 + a·e^(−t/τ)
  /// ·e^(−(ω/ω_s)²)) — only near standstill, fading with time.
  double overshoot_amp = 0.5;          ///< a, for a jump of ≥ 0.1 A (scaled below)
  double overshoot_tau_s = 0.3;        ///< τ
  double overshoot_speed_rad_s = 10.0; ///< ω_s (0.16 m/s of cable at r = 1.59 cm)
  double omega_eps_rad_s = 0.01;       ///< Coulomb regularisation speed
  double EA_N = 10000.0;
  double zeta = 0.1;
  double s_eps_m = 0.002;              ///< Hunt–Crossley damping engagement stretch
  double min_length_m = 0.3;           ///< k = EA / max(L, this)
  double L0_m = 1.0;                   ///< cable out at θ = 0
  double mass_kg = 70.0;               ///< pelvis (or hand) mass
  double cos_alpha = 1.0;              ///< §3.7 walking angle
  double drag_N_per_m = 0.001;         ///< detached cable dragged on the floor: N per metre out
  bool brake_on_shaft = true;          ///< RigParams::shaft (Fig. 2.3c): brake coupled to the shaft
  bool motor_on_shaft = true;          ///< RigParams::shaft: motor coupled to the shaft
  double bearing_friction_Nm = 0.0;    ///< support bearing (one actuator only, Fig. 2.3c)
  bool energy_consistent = true;       ///< add ½F s/L to the spool torque (exact energy, docs/plant.md)
  BrakeCurve curve;
};

ModelParams make_model_params(const RigParams& rig, const SubjectParams& subject);

/// External force on the pelvis/hand: F(t, x, v) [N, + away from the device].
struct ExternalForce {
  using Fn = double (*)(const void* ctx, double t_s, double x_m, double v_m_s) noexcept;
  Fn fn = nullptr;
  const void* ctx = nullptr;
  double operator()(double t, double x, double v) const noexcept { return fn ? fn(ctx, t, x, v) : 0.0; }
};

/// Piecewise-constant input over one control period.
struct ModelInput {
  double brake_cmd_A = 0.0;       ///< coil current command (≥ 0)
  double motor_cmd_A = 0.0;       ///< motor current command (driver saturates at ±motor_max_A)
  double t0_s = 0.0;              ///< start of the period (closed-form current lags)
  double brake_i0_A = 0.0;        ///< coil current at t0
  double motor_i0_A = 0.0;        ///< motor current at t0
  double brake_peak_A = 0.0;      ///< hysteresis memory: peak of the current rising branch
  double overshoot0 = 0.0;        ///< overshoot fraction at t_overshoot_s
  double t_overshoot_s = -1e9;
  bool attached = true;           ///< harness on the cable
  bool snapped = false;           ///< cable snapped: tension 0
  double x_attach_m = 0.0;        ///< pelvis position at attach
  double theta_attach_rad = 0.0;  ///< shaft angle at attach (stretch 0 there)
  ExternalForce ext;
};

/// Everything derived from (t, x, u) that recording and sensors need.
struct ModelOutputs {
  double stretch_m = 0.0;
  double length_m = 0.0;        ///< unstretched cable out
  double path_force_N = 0.0;    ///< cable force along the walk on the pelvis
  double tension_N = 0.0;       ///< load cell (T = F_path / cos α)
  double brake_torque_Nm = 0.0; ///< signed, applied to the shaft
  double brake_capacity_Nm = 0.0;
  double motor_torque_Nm = 0.0;
  double coil_current_A = 0.0;
  double motor_current_A = 0.0;
  double motor_friction_Nm = 0.0;   ///< signed, applied to the shaft
  double bearing_friction_Nm = 0.0; ///< signed, applied to the shaft (support bearing, Fig. 2.3c)
  double cable_torque_Nm = 0.0;     ///< torque of the cable on the shaft (+ unwinds)
  double ext_force_N = 0.0;
  double energy_J = 0.0;        ///< ½ m v² + ½ J ω² + ½ EA s²/L (attached, not snapped)
};

/// [control thread] Coil / motor current at t within the period (closed-form first-order lags).
double coil_current_A(double t_s, const ModelInput& u, const ModelParams& p) noexcept;
double motor_current_A(double t_s, const ModelInput& u, const ModelParams& p) noexcept;
/// [control thread] Move the current lags' reference to t1 (call at every period boundary).
void advance_currents(ModelInput& u, const ModelParams& p, double t1_s) noexcept;
/// [control thread] Brake torque target for coil current i (hysteresis by peak memory).
double brake_target_torque_Nm(const ModelParams& p, double current_A, double peak_A) noexcept;
/// [control thread] f(t, x, u).
void derivative(double t_s, const double* x, const ModelInput& u, const ModelParams& p, double* xdot) noexcept;
/// [control thread] Outputs at (t, x, u).
ModelOutputs outputs(double t_s, const double* x, const ModelInput& u, const ModelParams& p) noexcept;
/// [control thread] Root functions: g[0] = cable stretch s (slack/taut), g[1] = ω (spool stops).
inline constexpr int kEventCount = 2;
void events(double t_s, const double* x, const ModelInput& u, const ModelParams& p, double* g) noexcept;

}  // namespace gpt::plant
