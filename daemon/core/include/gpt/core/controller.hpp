// gpt/core/controller.hpp — one control step, the whole core in one call.
//
//   SensorFrame + OperatorCommand --step()--> ControlOutput (+ ActuatorCommand)
//
// Pure: no I/O, no clocks (time comes from SensorFrame::t_s and dt_s), no
// heap allocation in step(). Construct (may throw std::invalid_argument on
// bad Params) and reset() outside the control thread.
#pragma once

#include "gpt/backend/frame.hpp"
#include "gpt/core/operator_params.hpp"
#include "gpt/core/params.hpp"
#include "gpt/core/types.hpp"

namespace gpt::core {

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
  /// `dt_s` is the measured period: the frame time of this tick minus that
  /// of the previous one (the runtime passes the nominal period on the first
  /// tick). Every timer of the core runs on the frame clock; a period above
  /// supervisor.max_tick_gap_s is a fault (outputs off on this tick).
  /// Returns the safe output.
  const ControlOutput& step(const SensorFrame& frame, const OperatorCommand& cmd, double dt_s) noexcept;

  /// The ActuatorCommand that goes to Backend::write for the last step.
  ActuatorCommand actuator_command() const noexcept;

  State state() const noexcept;
  const Params& params() const noexcept;
  /// Subject number of the running trial, for recording.
  std::int32_t trial_subject() const noexcept;
  /// Force display: the haptic element of the running Start (§2.5).
  HapticKind haptic() const noexcept;
  /// Operator-tunable values in force (config defaults + SetParam).
  OperatorSettings operator_settings() const noexcept;
  /// The smallest controllable force of the brake (its dead zone), N.
  double min_force_N() const noexcept;
  /// A calibration run (§2.3.1, calibration.enabled) is going on.
  bool calibrating() const noexcept;

 private:
  struct Impl;
  Impl* impl_;  // allocated once in the constructor, never in step()
};

}  // namespace gpt::core
