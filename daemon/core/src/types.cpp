// Stable names for the core's enums (recordings, telemetry, logs).
#include "gpt/core/types.hpp"

namespace gpt::core {

const char* to_string(State s) noexcept {
  switch (s) {
    case State::kIdle: return "Idle";
    case State::kNonResisting: return "NonResisting";
    case State::kResisting: return "Resisting";
    case State::kResistingTimer: return "ResistingTimer";
    case State::kReeling: return "Reeling";
    case State::kManualReel: return "ManualReel";
    case State::kMotorError: return "MotorError";
  }
  return "Unknown";
}

const char* to_string(CommandKind k) noexcept {
  switch (k) {
    case CommandKind::kNone: return "None";
    case CommandKind::kStart: return "Start";
    case CommandKind::kStop: return "Stop";
    case CommandKind::kReel: return "Reel";
    case CommandKind::kManualReelStart: return "ManualReelStart";
    case CommandKind::kManualReelStop: return "ManualReelStop";
    case CommandKind::kSetParam: return "SetParam";
  }
  return "Unknown";
}

const char* to_string(ParamId p) noexcept {
  switch (p) {
    case ParamId::kNone: return "None";
    case ParamId::kRampTime_s: return "RampTime_s";
    case ParamId::kReelSpeed_rad_s: return "ReelSpeed_rad_s";
    case ParamId::kReelTau0_Nm: return "ReelTau0_Nm";
    case ParamId::kFrictionComp_Nm: return "FrictionComp_Nm";
    case ParamId::kForce_N: return "Force_N";
    case ParamId::kWalkingAngle_rad: return "WalkingAngle_rad";
  }
  return "Unknown";
}

const char* to_string(RejectReason r) noexcept {
  switch (r) {
    case RejectReason::kNone: return "None";
    case RejectReason::kNotAllowedInState: return "NotAllowedInState";
    case RejectReason::kOutOfRange: return "OutOfRange";
    case RejectReason::kNotFinite: return "NotFinite";
    case RejectReason::kUnknownCommand: return "UnknownCommand";
    case RejectReason::kMotorErrorLatched: return "MotorErrorLatched";
  }
  return "Unknown";
}

const char* to_string(HapticKind h) noexcept {
  switch (h) {
    case HapticKind::kFreeSpace: return "FreeSpace";
    case HapticKind::kConstantForce: return "ConstantForce";
    case HapticKind::kSpring: return "Spring";
    case HapticKind::kDamper: return "Damper";
  }
  return "Unknown";
}

}  // namespace gpt::core
