// Stable names for the core's enums (recordings, telemetry, logs).
#include "gpt/core/types.hpp"

#include "gpt/core/operator_params.hpp"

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
  if (p == ParamId::kNone) return "none";
  const OperatorParamInfo* info = find_operator_param(p);
  return info != nullptr ? info->name : "unknown";
}

const char* to_string(RejectReason r) noexcept {
  switch (r) {
    case RejectReason::kNone: return "None";
    case RejectReason::kNotAllowedInState: return "NotAllowedInState";
    case RejectReason::kOutOfRange: return "OutOfRange";
    case RejectReason::kNotFinite: return "NotFinite";
    case RejectReason::kUnknownCommand: return "UnknownCommand";
    case RejectReason::kMotorErrorLatched: return "MotorErrorLatched";
    case RejectReason::kDeviceFault: return "DeviceFault";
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

const char* fault_name(std::uint32_t bit) noexcept {
  switch (bit) {
    case kFaultMotorRunaway: return "motor_runaway";
    case kFaultNonFinite: return "non_finite";
    case kFaultRadioStale: return "radio_stale";
    case kFaultEncoderStale: return "encoder_stale";
    case kFaultSwitchImplausible: return "switch_implausible";
    case kFaultReelTimeout: return "reel_timeout";
    case kFaultBackend: return "backend";
    case kFaultSonarStale: return "sonar_stale";
    case kFaultLoopStall: return "loop_stall";
    case kFaultSwitchPattern: return "switch_pattern";
    default: return "unknown";
  }
}

const char* transition_reason_name(std::uint32_t r) noexcept {
  switch (r) {
    case kReasonNone: return "none";
    case kReasonStopRelease: return "stop_release";
    case kReasonSingleStanceBound: return "single_stance_bound";
    case kReasonDoubleSupportBound: return "double_support_bound";
    case kReasonSwitchPattern: return "switch_pattern";
    case kReasonDeviceFault: return "device_fault";
    case kReasonReleaseDone: return "release_done";
    case kReasonEpisodeBound: return "episode_bound";
    default: return "unknown";
  }
}

}  // namespace gpt::core
