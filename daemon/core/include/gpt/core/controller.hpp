// gpt/core/controller.hpp — one control step, the whole core in one call.
//
//   SensorFrame + OperatorCommand --step()--> ControlOutput (+ ActuatorCommand)
//
// Pure: no I/O, no clocks (time comes from SensorFrame::t_s and dt_s), no
// heap allocation in step(). Construct (may throw std::invalid_argument on
// bad Params) and reset() outside the control thread.
#pragma once

#include "gpt/backend/frame.hpp"
#include "gpt/core/params.hpp"
#include "gpt/core/types.hpp"

namespace gpt::core {

/// The operator-tunable values in force: the configured defaults as changed
/// by accepted SetParam commands (the GUI fields of Fig. 3.5).
struct OperatorSettings {
  double ramp_time_s = 0.0;        ///< t_r (§3.3.3)
  double reel_speed_rad_s = 0.0;   ///< v_des (eq. 3.3.1)
  double reel_tau0_Nm = 0.0;       ///< τ_m0 (eq. 3.3.1)
  double friction_comp_Nm = 0.0;   ///< forward friction compensation (§3.3.3)
  double force_N = 0.0;            ///< resistance force target of the trial
  double walking_angle_rad = 0.0;  ///< α (§3.7)
};

class Controller {
 public:
  explicit Controller(const Params& p);
  ~Controller();
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  /// Back to System Idle with outputs off. Clears latched faults: the runtime
  /// calls it only at process start (Motor Error is latched until restart).
  void reset() noexcept;

  /// [control thread] One period. `cmd.kind == kNone` means no command.
  /// `dt_s` is the nominal control period. Returns the safe output.
  const ControlOutput& step(const SensorFrame& frame, const OperatorCommand& cmd, double dt_s) noexcept;

  /// The ActuatorCommand that goes to Backend::write for the last step.
  ActuatorCommand actuator_command() const noexcept;

  State state() const noexcept;
  const Params& params() const noexcept;
  /// Subject number of the running trial, for recording.
  std::int32_t trial_subject() const noexcept;
  /// Operator-tunable values in force (config defaults + SetParam).
  OperatorSettings operator_settings() const noexcept;

 private:
  struct Impl;
  Impl* impl_;  // allocated once in the constructor, never in step()
};

}  // namespace gpt::core
