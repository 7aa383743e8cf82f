// The virtual plant's derivative function, outputs and event functions.
// Equations and parameter sources: docs/plant.md; header gpt/plant/model.hpp.
#include "gpt/plant/model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gpt::plant {

// ---------------------------------------------------------------- BrakeCurve

BrakeCurve::BrakeCurve(const double* current_A, const double* torque_Nm, int n) {
  if (n < 2 || n > kMaxPoints) throw std::invalid_argument("BrakeCurve: need 2..12 points");
  n_ = n;
  for (int k = 0; k < n; ++k) {
    i_[k] = current_A[k];
    t_[k] = torque_Nm[k];
    if (k > 0 && !(i_[k] > i_[k - 1])) throw std::invalid_argument("BrakeCurve: currents must increase");
    if (k > 0 && t_[k] < t_[k - 1]) throw std::invalid_argument("BrakeCurve: torques must not decrease");
  }
  // Fritsch–Carlson monotone cubic Hermite slopes.
  std::array<double, kMaxPoints> d{};
  for (int k = 0; k + 1 < n; ++k) d[k] = (t_[k + 1] - t_[k]) / (i_[k + 1] - i_[k]);
  m_[0] = d[0];
  m_[n - 1] = d[n - 2];
  for (int k = 1; k + 1 < n; ++k) {
    if (d[k - 1] * d[k] <= 0.0) {
      m_[k] = 0.0;
    } else {
      const double h0 = i_[k] - i_[k - 1], h1 = i_[k + 1] - i_[k];
      const double w1 = 2.0 * h1 + h0, w2 = h1 + 2.0 * h0;
      m_[k] = (w1 + w2) / (w1 / d[k - 1] + w2 / d[k]);  // weighted harmonic mean
    }
  }
}

// [control thread]
double BrakeCurve::torque_Nm(double i) const noexcept {
  if (n_ == 0) return 0.0;
  if (i <= i_[0]) return t_[0];
  if (i >= i_[n_ - 1]) return t_[n_ - 1];
  int k = 0;
  while (k + 2 < n_ && i > i_[k + 1]) ++k;
  const double h = i_[k + 1] - i_[k];
  const double s = (i - i_[k]) / h;
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * t_[k] + (s3 - 2 * s2 + s) * h * m_[k] + (-2 * s3 + 3 * s2) * t_[k + 1] +
         (s3 - s2) * h * m_[k + 1];
}

// eq. 3.3.2: i = −0.05951 + 0.01538 τ^1/2 + 0.2644 τ^1/3 − 0.09759 τ^1/4, lower bound 0 A.
double gpt_inverse_brake_model_A(double tau) noexcept {
  if (!(tau > 0.0)) return 0.0;
  const double i = -0.05951 + 0.01538 * std::sqrt(tau) + 0.2644 * std::cbrt(tau) - 0.09759 * std::pow(tau, 0.25);
  return std::max(0.0, i);
}

namespace {
// Table 3.3 (140 N baseline): intended and measured forces [N].
constexpr double kIntendedN[5] = {28.0, 42.0, 56.0, 70.0, 84.0};
constexpr double kActualN[5] = {29.6, 47.5, 62.5, 77.7, 85.6};
// The seed's rig ran with 0.06 N·m forward friction compensation commanded
// through k_t = 0.08 N·m/A (§3.3.3, eq. 3.3.1), i.e. 0.75 A on the true
// K_t = 0.076 (§2.3.2): 0.057 N·m actually delivered.
constexpr double kSeedCompCurrentA = 0.06 / 0.08;
// Typical shaft speed while the brake resists: pelvis ≈ 1.0 m/s in single
// stance against resistance, over r.
constexpr double kTypicalResistedSpeedMs = 1.0;
// Table 3.3 is the mean force over the detected-onset→termination segment
// (Fig. 3.9), which includes the rise (60 ms ramp, coil and field lags, the
// cable stretching) and the release. Its mean is therefore below the steady
// plateau, so the steady force at each point is the measured mean × this
// factor. Found by fixed-point iteration on the closed loop (the shipped
// verification scenarios + gpt::core::Controller with the seed settings):
// f ← f · F_table / F_sim, four iterations, last change < 3 % (2026-12-12,
// docs/plant.md §Calibration); re-run after the walker's regulator change
// (mean-speed regulation, 2026-12-12): two more iterations from 1.261, 1.312,
// 1.318, 1.339, 1.329, last change < 0.3 %. Re-run the iteration whenever the
// lags, the cable or the walker change.
constexpr double kSegmentMeanCorrection[5] = {1.272, 1.310, 1.329, 1.356, 1.353};
}  // namespace

BrakeCurve calibrated_gpt_brake_curve(const RigParams& rig) {
  const double r = rig.spool_radius_m;
  const double comp_Nm = rig.motor_kt_Nm_A * kSeedCompCurrentA;
  const double omega = kTypicalResistedSpeedMs / r;
  double ii[BrakeCurve::kMaxPoints], tt[BrakeCurve::kMaxPoints];
  int n = 0;
  ii[n] = 0.0;
  tt[n] = rig.brake_friction_Nm;
  ++n;
  // Dead zone: eq. 3.3.2 itself says the torque reaches the inherent friction
  // only at i(τ_0) = 0.016 A; below that the particles add nothing.
  ii[n] = gpt_inverse_brake_model_A(rig.brake_friction_Nm);
  tt[n] = rig.brake_friction_Nm;
  if (ii[n] > 1e-6) ++n;
  for (int k = 0; k < 5; ++k) {
    ii[n] = gpt_inverse_brake_model_A(kIntendedN[k] * r);
    // Shaft balance in steady unwinding: r F = τ_b + τ_mf + b ω − τ_comp.
    tt[n] = kSegmentMeanCorrection[k] * (kActualN[k] * r) - rig.motor_friction_Nm - rig.damping_Nms * omega + comp_Nm;
    ++n;
  }
  // Rated maximum (§3.3.2) where eq. 3.3.2 puts it; flat beyond.
  ii[n] = gpt_inverse_brake_model_A(rig.brake_max_torque_Nm);
  tt[n] = rig.brake_max_torque_Nm;
  ++n;
  ii[n] = ii[n - 1] + 0.2;
  tt[n] = rig.brake_max_torque_Nm;
  ++n;
  return BrakeCurve(ii, tt, n);
}

BrakeCurve force_display_brake_curve(const RigParams& rig) {
  // eq. 2.3.1 (rising): i = −0.8713 + 2.844 τ^1/2 − 10.48 τ^1/3 + 8.651 τ^1/4.
  auto inv = [](double t) {
    return -0.8713 + 2.844 * std::sqrt(t) - 10.48 * std::cbrt(t) + 8.651 * std::pow(t, 0.25);
  };
  double ii[BrakeCurve::kMaxPoints], tt[BrakeCurve::kMaxPoints];
  int n = 0;
  ii[n] = 0.0;
  tt[n] = rig.brake_friction_Nm;
  ++n;
  const double grid[] = {0.1, 0.2, 0.35, 0.5, 0.7, 0.9, 1.2, 1.45, 1.69};
  for (double t : grid) {
    if (t > rig.brake_max_torque_Nm || t <= tt[n - 1]) continue;
    const double i = inv(t);
    if (i > ii[n - 1] + 1e-4 && n < BrakeCurve::kMaxPoints - 1) {
      ii[n] = i;
      tt[n] = t;
      ++n;
    }
  }
  return BrakeCurve(ii, tt, n);
}

ModelParams make_model_params(const RigParams& rig, const SubjectParams& subject) {
  ModelParams p;
  p.r_m = rig.spool_radius_m;
  p.J_kgm2 = rig.inertia_kgm2;
  p.b_Nms = rig.damping_Nms;
  p.kt_Nm_A = rig.motor_kt_Nm_A;
  p.motor_friction_Nm = rig.motor_friction_Nm;
  p.motor_lag_s = std::max(1e-5, rig.motor_current_lag_s);
  p.motor_max_A = rig.motor_max_current_A;
  p.brake_friction_Nm = rig.brake_friction_Nm;
  p.brake_max_Nm = rig.brake_max_torque_Nm;
  p.EA_N = rig.cable_EA_N;
  p.zeta = rig.cable_damping_ratio;
  p.L0_m = rig.cable_initial_length_m;
  p.mass_kg = subject.mass_kg;
  p.cos_alpha = std::max(0.1, std::cos(subject.walking_angle_rad));
  p.curve = rig.kind == RigKind::kGpt ? calibrated_gpt_brake_curve(rig) : force_display_brake_curve(rig);
  if (rig.kind == RigKind::kForceDisplay) p.hysteresis = 0.08;  // Fig. 2.4a: the branches ~7 % apart at 60 N
  p.brake_on_shaft = rig.shaft != ShaftCoupling::kMotorOnly;
  p.motor_on_shaft = rig.shaft != ShaftCoupling::kBrakeOnly;
  p.bearing_friction_Nm = rig.shaft == ShaftCoupling::kBoth ? 0.0 : rig.bearing_friction_Nm;
  return p;
}

// ------------------------------------------------------------------ dynamics

namespace {
inline double sg(double w, double eps) noexcept { return std::tanh(w / eps); }

struct Cable {
  double s, L, F;
};

// [control thread]
inline Cable cable(const double* x, const ModelInput& u, const ModelParams& p) noexcept {
  Cable c{};
  c.L = std::max(p.min_length_m, p.L0_m + p.r_m * x[kTheta]);
  if (!u.attached || u.snapped) return c;
  c.s = (x[kPos] - u.x_attach_m) - p.r_m * (x[kTheta] - u.theta_attach_rad);
  if (c.s <= 0.0) return c;
  const double k = p.EA_N / c.L;
  const double m_eff = p.J_kgm2 / (p.r_m * p.r_m);
  const double damp = 2.0 * p.zeta * std::sqrt(k * m_eff);
  const double sdot = x[kVel] - p.r_m * x[kOmega];
  c.F = std::max(0.0, k * c.s + damp * sdot * std::min(1.0, c.s / p.s_eps_m));
  return c;
}

inline double overshoot(double t, const ModelInput& u, const ModelParams& p) noexcept {
  if (u.overshoot0 <= 0.0 || t < u.t_overshoot_s) return 0.0;
  return u.overshoot0 * std::exp(-(t - u.t_overshoot_s) / p.overshoot_tau_s);
}
}  // namespace

// [control thread]
double coil_current_A(double t, const ModelInput& u, const ModelParams& p) noexcept {
  const double cmd = std::max(0.0, u.brake_cmd_A);
  const double tau = cmd > u.brake_i0_A ? p.coil_rise_s : p.coil_decay_s;
  return cmd + (u.brake_i0_A - cmd) * std::exp(-(t - u.t0_s) / tau);
}

// [control thread]
double motor_current_A(double t, const ModelInput& u, const ModelParams& p) noexcept {
  const double cmd = std::clamp(u.motor_cmd_A, -p.motor_max_A, p.motor_max_A);
  return cmd + (u.motor_i0_A - cmd) * std::exp(-(t - u.t0_s) / p.motor_lag_s);
}

// [control thread]
void advance_currents(ModelInput& u, const ModelParams& p, double t1) noexcept {
  const double ib = coil_current_A(t1, u, p);
  const double im = motor_current_A(t1, u, p);
  u.brake_i0_A = ib;
  u.motor_i0_A = im;
  u.t0_s = t1;
}

// [control thread]
double brake_target_torque_Nm(const ModelParams& p, double i, double peak) noexcept {
  const double c = p.curve.torque_Nm(i);
  if (i >= peak || peak <= 1e-6) return c;
  const double cp = p.curve.torque_Nm(peak);
  return c + p.hysteresis * (cp - c) * (i / peak);
}

// [control thread]
ModelOutputs outputs(double t, const double* x, const ModelInput& u, const ModelParams& p) noexcept {
  ModelOutputs o;
  const Cable c = cable(x, u, p);
  o.stretch_m = c.s;
  o.length_m = c.L;
  o.path_force_N = c.F;
  o.tension_N = (u.attached && !u.snapped) ? c.F / p.cos_alpha : 0.0;
  const double w = x[kOmega];
  const double os = overshoot(t, u, p);
  const double ws = w / p.overshoot_speed_rad_s;
  o.brake_capacity_Nm = p.brake_on_shaft ? (p.brake_friction_Nm + std::max(0.0, x[kField])) *
                                               (1.0 + (os > 0.0 ? os * std::exp(-ws * ws) : 0.0))
                                         : 0.0;
  o.brake_torque_Nm = -o.brake_capacity_Nm * sg(w, p.omega_eps_rad_s);
  o.coil_current_A = coil_current_A(t, u, p);
  o.motor_current_A = motor_current_A(t, u, p);
  o.motor_torque_Nm = p.motor_on_shaft ? p.kt_Nm_A * o.motor_current_A : 0.0;
  o.motor_friction_Nm = p.motor_on_shaft ? -p.motor_friction_Nm * sg(w, p.omega_eps_rad_s) : 0.0;
  o.bearing_friction_Nm = -p.bearing_friction_Nm * sg(w, p.omega_eps_rad_s);
  if (u.attached && !u.snapped) {
    o.cable_torque_Nm = p.r_m * c.F * (p.energy_consistent ? (1.0 + 0.5 * c.s / c.L) : 1.0);
  } else if (!u.attached) {
    // Cable end lying on the floor: a small drag while it is reeled in (ω < 0).
    const double out_m = std::max(0.0, p.L0_m + p.r_m * x[kTheta]);
    o.cable_torque_Nm = p.r_m * p.drag_N_per_m * out_m * 0.5 * (1.0 - std::tanh(w / 0.5));
  }
  o.ext_force_N = u.ext(t, x[kPos], x[kVel]);
  o.energy_J = 0.5 * p.mass_kg * x[kVel] * x[kVel] + 0.5 * p.J_kgm2 * w * w +
               ((u.attached && !u.snapped && c.s > 0.0) ? 0.5 * p.EA_N * c.s * c.s / c.L : 0.0);
  return o;
}

// [control thread]
void derivative(double t, const double* x, const ModelInput& u, const ModelParams& p, double* xd) noexcept {
  const ModelOutputs o = outputs(t, x, u, p);
  xd[kTheta] = x[kOmega];
  xd[kOmega] = (o.cable_torque_Nm + o.brake_torque_Nm + o.motor_friction_Nm + o.bearing_friction_Nm -
                p.b_Nms * x[kOmega] + o.motor_torque_Nm) /
               p.J_kgm2;
  xd[kPos] = x[kVel];
  xd[kVel] = (o.ext_force_N - ((u.attached && !u.snapped) ? o.path_force_N : 0.0)) / p.mass_kg;
  const double phi_target =
      std::max(0.0, brake_target_torque_Nm(p, std::max(0.0, o.coil_current_A), u.brake_peak_A) - p.brake_friction_Nm);
  xd[kField] = (phi_target - x[kField]) / (phi_target > x[kField] ? p.field_rise_s : p.field_decay_s);
}

// [control thread]
void events(double /*t*/, const double* x, const ModelInput& u, const ModelParams& p, double* g) noexcept {
  g[0] = (x[kPos] - u.x_attach_m) - p.r_m * (x[kTheta] - u.theta_attach_rad);
  g[1] = x[kOmega];
}

}  // namespace gpt::plant
