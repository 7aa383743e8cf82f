// Operator command rules; see gpt/core/command_check.hpp.
#include "gpt/core/command_check.hpp"

#include <cmath>

#include "gpt/core/operator_params.hpp"

namespace gpt::core {

namespace {
bool fin(double x) noexcept { return std::isfinite(x); }
bool brake_only(const Params& p) noexcept {
  return p.profile == DeviceProfile::kForceDisplay && p.force_display.actuators == Actuators::kBrakeOnly;
}
bool motor_only(const Params& p) noexcept {
  return p.profile == DeviceProfile::kForceDisplay && p.force_display.actuators == Actuators::kMotorOnly;
}
}  // namespace

bool command_allowed_in(CommandKind k, State s) noexcept {
  if (s == State::kMotorError) return false;  // §3.3.4: latched until restart
  const bool walking = s == State::kNonResisting || s == State::kResisting || s == State::kResistingTimer;
  const bool reeling = s == State::kReeling || s == State::kManualReel;
  switch (k) {
    case CommandKind::kStart:            // System Idle --Start--> Non-Resisting
    case CommandKind::kReel:             // Idle --Reel--> Reeling
    case CommandKind::kManualReelStart:  // Idle --Manual Reel--> Manual Reel
      return s == State::kIdle;
    case CommandKind::kStop: return walking || reeling;
    case CommandKind::kManualReelStop: return s == State::kManualReel;
    case CommandKind::kSetParam: return true;
    case CommandKind::kNone: return true;
  }
  return false;
}

RejectReason check_command_fields(const OperatorCommand& c, const Params& p) noexcept {
  switch (c.kind) {
    case CommandKind::kNone:
    case CommandKind::kStop:
    case CommandKind::kManualReelStop:
      return RejectReason::kNone;
    case CommandKind::kReel:
    case CommandKind::kManualReelStart:
      // §2.5.1: "the brake does not have the ability to gather unwound cable".
      return brake_only(p) ? RejectReason::kActuatorDisconnected : RejectReason::kNone;
    case CommandKind::kStart: {
      if (!fin(c.force_N)) return RejectReason::kNotFinite;
      if (c.subject < 0 || !(c.force_N >= 0.0 && c.force_N <= p.supervisor.max_force_N))
        return RejectReason::kOutOfRange;
      if (p.profile == DeviceProfile::kForceDisplay) {
        if (!fin(c.stiffness_N_m) || !fin(c.damping_Ns_m)) return RejectReason::kNotFinite;
        if (static_cast<std::uint8_t>(c.haptic) > static_cast<std::uint8_t>(HapticKind::kDamper) ||
            !(c.stiffness_N_m >= 0.0 && c.stiffness_N_m <= kStiffnessMax_N_m) ||
            !(c.damping_Ns_m >= 0.0 && c.damping_Ns_m <= kDampingMax_Ns_m))
          return RejectReason::kOutOfRange;
        if (motor_only(p)) {
          // §2.5.1: the motor alone "cannot continuously generate large
          // forces due to its maximum steady-state current of 3.94 A, which
          // corresponds to an output force of 27.56 N" (0.35 N·m / 1.27 cm).
          const bool constant = c.haptic == HapticKind::kConstantForce;
          if (constant && c.force_N * p.spool.radius_m > p.motor.continuous_torque_Nm)
            return RejectReason::kBeyondMotorAlone;
          // Below that the motor could, but it never resists (it would pull
          // the user toward the base, DESIGN §9.1): every element but free
          // space needs the brake.
          const bool resists = (constant && c.force_N > 0.0) ||
                               (c.haptic == HapticKind::kSpring && c.stiffness_N_m > 0.0) ||
                               (c.haptic == HapticKind::kDamper && c.damping_Ns_m > 0.0);
          if (resists) return RejectReason::kActuatorDisconnected;
        }
      }
      return RejectReason::kNone;
    }
    case CommandKind::kSetParam: {
      const OperatorParamInfo* info = find_operator_param(c.param);
      if (info == nullptr) return RejectReason::kUnknownCommand;
      if (!fin(c.value)) return RejectReason::kNotFinite;
      return operator_bound(*info, p).contains(c.value) ? RejectReason::kNone : RejectReason::kOutOfRange;
    }
  }
  return RejectReason::kUnknownCommand;
}

RejectReason check_command(const OperatorCommand& c, State s, const Params& p) noexcept {
  if (c.kind == CommandKind::kNone) return RejectReason::kNone;
  if (s == State::kMotorError) return RejectReason::kMotorErrorLatched;
  const RejectReason fields = check_command_fields(c, p);
  if (fields == RejectReason::kUnknownCommand) return fields;
  if (!command_allowed_in(c.kind, s)) return RejectReason::kNotAllowedInState;
  return fields;
}

}  // namespace gpt::core
