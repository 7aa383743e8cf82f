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
  /// Parameters of the running trial (force, subject) for recording.
  double trial_force_N() const noexcept;
  std::int32_t trial_subject() const noexcept;

 private:
  struct Impl;
  Impl* impl_;  // allocated once in the constructor, never in step()
};

}  // namespace gpt::core
