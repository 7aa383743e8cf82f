// ident_run.cpp — see ident_run.hpp (§2.3.2, eqs. 2.3.3–2.3.6).
#include "ident_run.hpp"

#include <cmath>
#include <stdexcept>

#include "gpt/core/adaptive_identifier.hpp"
#include "gpt/plant/model.hpp"
#include "gpt/plant/scenario.hpp"
#include "gpt/plant/stepper.hpp"

namespace gpt::identify {

namespace {
constexpr double kTwoPi = 6.283185307179586476925;
}

ShaftTruth motor_alone() { return ShaftTruth{"motor", 5.60e-5, 7.45e-5, 0.021}; }
// §2.3.2: "When the shaft coupler is mounted, the estimated inertia increases
// to 5.98e-5 kg m², while the estimated damping coefficient stays almost
// constant at 7.50e-5 N m s".
ShaftTruth motor_with_coupler() { return ShaftTruth{"motor_coupler", 5.98e-5, 7.50e-5, 0.021}; }

void run(const core::IdentParams& ip, const ShaftTruth& shaft, const RunOptions& o,
         const std::function<void(const Sample&)>& sink) {
  if (!(o.rate_Hz > 0.0) || !std::isfinite(o.rate_Hz)) throw std::invalid_argument("rate must be > 0 Hz");
  if (!(o.duration_s > 0.0) || !std::isfinite(o.duration_s)) throw std::invalid_argument("duration must be > 0 s");
  if (!(o.kt_command_Nm_A > 0.0) || !(o.kt_true_Nm_A > 0.0)) throw std::invalid_argument("K_t must be > 0");
  if (o.encoder_counts_per_rev < 4) throw std::invalid_argument("encoder needs at least 4 counts per revolution");

  // The rig of Fig. 2.3c with the brake off the shaft, and no bearing: only
  // the motor (and, for Fig. 2.5b, its coupler) turns.
  plant::RigParams rig;
  rig.kind = plant::RigKind::kForceDisplay;
  rig.shaft = plant::ShaftCoupling::kMotorOnly;
  rig.bearing_friction_Nm = 0.0;
  rig.spool_radius_m = 0.0127;
  rig.inertia_kgm2 = shaft.J_kgm2;
  rig.damping_Nms = shaft.b_Nms;
  rig.motor_friction_Nm = shaft.friction_Nm;
  rig.motor_kt_Nm_A = o.kt_true_Nm_A;
  rig.motor_max_current_A = o.motor_max_current_A;
  rig.brake_friction_Nm = 0.034;
  rig.brake_max_torque_Nm = 1.69;
  plant::ModelParams mp = plant::make_model_params(rig, plant::SubjectParams{});
  mp.drag_N_per_m = 0.0;  // no cable on the spool

  plant::ModelInput u;
  u.attached = false;
  plant::StateVec x0{};
  plant::Stepper stepper(mp, 0.0, x0, 1e-7);

  core::AdaptiveIdentifier id(ip);
  const double T = 1.0 / o.rate_Hz;
  const long ticks = static_cast<long>(std::floor(o.duration_s * o.rate_Hz + 1e-9));
  const double rad_per_count = kTwoPi / o.encoder_counts_per_rev;
  double th1 = 0.0, omega1 = 0.0;  // θ and θ̇ at the last tick
  for (long k = 0; k <= ticks; ++k) {
    const double t = static_cast<double>(k) * T;
    const double counts = std::floor(stepper.state()[plant::kTheta] / rad_per_count);
    const double theta = counts * rad_per_count;
    double omega = 0.0;
    if (o.velocity == VelocitySource::kTachometer) {
      omega = stepper.state()[plant::kOmega];
    } else if (k >= 1) {
      omega = (theta - th1) / T;
    }
    const double alpha = k >= 1 ? (omega - omega1) / T : 0.0;
    const double tau = id.update(t, theta, omega, alpha, T);
    sink(Sample{t, core::AdaptiveIdentifier::theta_des_rad(ip.amplitude_rad, t), theta, id.error_rad(), omega, tau,
                id.J_hat_kgm2(), id.b_hat_Nms()});
    th1 = theta;
    omega1 = omega;
    if (k == ticks) break;
    u.motor_cmd_A = tau / o.kt_command_Nm_A;
    if (!stepper.advance(t + T, u, true)) throw std::runtime_error("the plant's integrator failed at t = " +
                                                                 std::to_string(t) + " s");
    plant::advance_currents(u, mp, t + T);
  }
}

}  // namespace gpt::identify
