// gpt/plant/virtual_plant.hpp — the virtual plant: one device component that
// provides every sensor and actuator of the rig, and the simulation side
// channel (operator cues in, ground truth out).
//
//   write(ActuatorCommand) → held (zero-order hold) → CVODE-integrated model
//   (gpt/plant/model.hpp) with the walker's forces → TruthSample →
//   SensorModel (gpt/plant/sensors.hpp) → read(now_s) → SensorFrame
//
// read(now_s) integrates from the plant's current time to now_s in chunks of
// at most one control period (virtual time: now_s = k·dt; wall-clock time:
// any increasing now_s). Faults from the scenario's timeline act on the
// dynamics here (motor runaway adds its current, cable snap); the sensor
// faults act in SensorModel. The side channel (gpt/backend/sim_link.hpp):
// cue(kStart) makes the person walk, as the operator's word does; truth()
// exposes the true contacts, tension, pelvis, GRFs, torques.
//
// No allocation in read()/write() (everything is built in the constructor).
#pragma once

#include <cstdint>
#include <memory>

#include "gpt/backend/device.hpp"
#include "gpt/backend/sim_link.hpp"
#include "gpt/plant/model.hpp"
#include "gpt/plant/scenario.hpp"
#include "gpt/plant/sensors.hpp"
#include "gpt/plant/stepper.hpp"
#include "gpt/plant/walker.hpp"

namespace gpt::plant {

class VirtualPlant : public gpt::Device, public gpt::SimLink {
 public:
  /// Throws std::invalid_argument for a non-positive period, std::runtime_error if SUNDIALS fails.
  /// `rtol`: CVODE relative tolerance (1e-4 default: the verification
  /// statistics agree with 1e-6 to < 1 %, see tests/integration/plant).
  VirtualPlant(const Scenario& s, double control_period_s, double rtol = 1e-4);
  ~VirtualPlant() override;

  const char* name() const noexcept override { return "sim"; }
  std::uint32_t provides() const noexcept override {
    return kProvidesSwitches | kProvidesEncoder | kProvidesSonar | kProvidesLoadCell | kProvidesBrake | kProvidesMotor;
  }
  /// [control thread] Side channel: an accepted operator command.
  void cue(OperatorCue c, double now_s) noexcept override;
  /// [control thread] Side channel: the truth at the plant's current time.
  void truth(GroundTruth& out) const noexcept override;

  // --- for tests, recording and benchmarks ---
  double time_s() const noexcept;
  const StateVec& state() const noexcept;
  const ModelOutputs& outputs() const noexcept;
  const TruthSample& truth_sample() const noexcept;
  const ModelParams& model_params() const noexcept;
  const Walker& walker() const noexcept;
  StepperStats stats() const noexcept;
  /// Benchmarks only: step the model with fixed-step RK4 of at most h_s
  /// instead of CVODE (Stepper::set_fixed_step_rk4). Setup time only.
  void use_fixed_step_rk4(double h_s) noexcept;
  /// The command the plant actually applies (after clamp and runaway fault).
  ActuatorCommand applied_command() const noexcept;
  /// The switch mask the wearable reads (before the radio), for delay analysis.
  std::uint16_t wearable_switches() const noexcept;
  /// The integrator failed (read() then returns kError).
  bool failed() const noexcept;

 protected:
  BackendStatus do_configure() override { return BackendStatus::kOk; }
  BackendStatus do_activate() override { return BackendStatus::kOk; }
  BackendStatus do_deactivate() override { return BackendStatus::kOk; }
  BackendStatus do_read(double now_s, SensorFrame& out) noexcept override;
  BackendStatus do_write(const ActuatorCommand& cmd) noexcept override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gpt::plant
