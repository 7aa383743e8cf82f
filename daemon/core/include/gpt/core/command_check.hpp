// gpt/core/command_check.hpp — the rules an operator command must satisfy,
// written once (Fig. 3.6 transitions, the operator table's bounds, the
// force-display Start fields of §2.5).
//
// The supervisor decides with check_command(); the DDS bridge, scenario
// loading, gptctl and the browser console pre-check with
// check_command_fields() (they do not know the state for certain) and leave
// the final word to the core. Pure, allocation-free, noexcept.
#pragma once

#include "gpt/core/params.hpp"
#include "gpt/core/types.hpp"

namespace gpt::core {

/// Force-display Start fields (§2.5.2 virtual spring and damper).
inline constexpr double kStiffnessMax_N_m = 1e5;
inline constexpr double kDampingMax_Ns_m = 1e4;

/// Fig. 3.6: may a command of this kind be taken in state `s`? (Motor Error
/// takes none; SetParam is taken in every other state.)
bool command_allowed_in(CommandKind k, State s) noexcept;

/// Everything that does not depend on the state: a known kind, finite
/// numbers, bounds (force within [0, supervisor.max_force_N], subject ≥ 0,
/// SetParam value within its table bound, the haptic element and its k and c
/// on the force display; with force_display.actuators brake_only no reel,
/// with motor_only no resisting element: kBeyondMotorAlone for a constant
/// force above motor.continuous_torque_Nm / spool.radius_m, else
/// kActuatorDisconnected). kNone is accepted as "no command".
RejectReason check_command_fields(const OperatorCommand& c, const Params& p) noexcept;

/// The supervisor's verdict: Motor Error latched, then the state rule, then
/// the fields.
RejectReason check_command(const OperatorCommand& c, State s, const Params& p) noexcept;

}  // namespace gpt::core
