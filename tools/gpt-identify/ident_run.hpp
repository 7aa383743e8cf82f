// ident_run.hpp — the adaptive identification of §2.3.2 (eqs. 2.3.3–2.3.6)
// run in closed loop against the virtual plant's shaft: the core's
// AdaptiveIdentifier at the controller rate (100 Hz in the thesis), the
// plant's model (gpt/plant/model.hpp) integrated by its CVODE stepper, the
// quadrature encoder quantised as on the rig.
//
// Per control tick k (period T = 1 / rate):
//   θ_k   = counts_k · 2π / counts_per_rev          (the encoder, §2.2.1)
//   θ̇_k   = the shaft's speed (VelocitySource::kTachometer, default), or
//           (θ_k − θ_{k−1}) / T                    (kEncoderDifference)
//   θ̈_k   = (θ̇_k − θ̇_{k−1}) / T                    (mean acceleration under the held torque)
//   τ_k   = AdaptiveIdentifier::update(kT, θ_k, θ̇_k, θ̈_k, T)   (eq. 2.3.4, 2.3.5)
//   i_k   = τ_k / K_t, held over the period (the motor driver, clamped at its limit)
// The shaft carries only the motor (rig shaft motor_only, no cable, no
// support bearing): eq. 2.3.3's J θ̈ + b θ̇ + τ_f sgn θ̇ = τ, with the motor's
// current lag. The current command uses the torque constant the
// experimenter measured first (§2.3.2, "Torque Constant": K_t = 0.076 N·m/A),
// so the plant's true K_t and the command's agree unless told otherwise.
//
// Why a speed sensor by default: the thesis does not say how θ̇ was
// measured. With the encoder difference, θ̇ lags the speed by T/2 (5 ms at
// 100 Hz) and the estimates converge, but away from the truth (measured on
// this plant: Ĵ +7 %, b̂ +33 %); with the speed itself they converge within
// ±2 % (tests/integration/identify).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "gpt/core/params.hpp"

namespace gpt::identify {

/// The shaft being identified (the virtual plant's truth).
struct ShaftTruth {
  std::string name;
  double J_kgm2 = 5.60e-5;        ///< §2.3.2: motor alone
  double b_Nms = 7.45e-5;         ///< §2.3.2
  double friction_Nm = 0.021;     ///< §2.3.2 τ_f
};

/// §2.3.2 / Fig. 2.5a: the motor alone; Fig. 2.5b: with the shaft coupler.
ShaftTruth motor_alone();
ShaftTruth motor_with_coupler();

/// Where θ̇ comes from (θ̈ is always the change of θ̇ over the last period).
enum class VelocitySource {
  kTachometer = 0,       ///< the shaft's speed at the tick (a speed sensor; the default)
  kEncoderDifference = 1 ///< (θ_k − θ_{k−1}) / T of the quantised encoder
};

struct RunOptions {
  VelocitySource velocity = VelocitySource::kTachometer;
  double rate_Hz = 100.0;             ///< §2.3.2: 100 Hz controller
  double duration_s = 400.0;
  double kt_command_Nm_A = 0.076;     ///< K_t used to turn τ into a current command (§2.3.2)
  double kt_true_Nm_A = 0.076;        ///< the plant's K_t
  double motor_max_current_A = 3.94;  ///< §2.5.1 driver limit
  int encoder_counts_per_rev = 4000;  ///< §2.2.1
};

struct Sample {
  double t_s, theta_des_rad, theta_rad, error_rad, omega_rad_s, torque_Nm, J_hat_kgm2, b_hat_Nms;
};

/// Runs the identification; calls `sink` once per tick. Throws
/// std::invalid_argument for a non-positive rate or duration,
/// std::runtime_error when the integrator fails.
void run(const core::IdentParams& ip, const ShaftTruth& shaft, const RunOptions& o,
         const std::function<void(const Sample&)>& sink);

}  // namespace gpt::identify
