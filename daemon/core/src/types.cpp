// Stable names for the core's enums (recordings, telemetry, logs).
#include "gpt/core/types.hpp"

#include "gpt/backend/frame.hpp"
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

const char* reject_words(std::uint8_t r) noexcept {
  switch (r) {
    case 0: return "none";
    case 1: return "not allowed in the current state";
    case 2: return "out of range";
    case 3: return "not finite";
    case 4: return "unknown command or parameter";
    case 5: return "Motor Error latched (restart the daemon)";
    case 6: return "a device is down (wait until it is back)";
    case 7: return "beyond what the motor alone can hold (the brake is disconnected)";
    case 8: return "needs an actuator that is disconnected from the shaft";
    case 9: return "the person is still attached (unclip the harness first)";
    case 16: return "duplicate sequence number";
    case 17: return "stale sequence number";
    case 18: return "malformed command (sender or seq)";
    case 19: return "busy (command ring full)";
    case 20: return "rate limited (too many commands from this participant)";
    case 21: return "not authorized (not an operator identity)";
    case 22: return "too many consoles or sender names";
    default: return "unknown reason";
  }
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
    case RejectReason::kBeyondMotorAlone: return "BeyondMotorAlone";
    case RejectReason::kActuatorDisconnected: return "ActuatorDisconnected";
    case RejectReason::kTethered: return "Tethered";
  }
  return "Unknown";
}

const char* warning_words(std::uint8_t code) noexcept {
  switch (code) {
    case 0: return "none";
    case 1: return "force below the smallest controllable force (brake dead zone)";
    default: return "unknown warning";
  }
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
  for (const FaultInfo& f : kFaults)
    if (f.bit == bit) return f.name;
  return "unknown";
}

void switch_names(std::uint16_t mask, char* buf, std::size_t size) noexcept {
  if (size == 0) return;
  buf[0] = '\0';
  std::size_t n = 0;
  for (int b = 0; b < kSwitchCount; ++b) {
    if ((mask & (1u << b)) == 0) continue;
    const int in_shoe = b % kSwitchesPerShoe;  // 0..3 metatarsal, 4..5 heel
    const char name[] = {b < kSwitchesPerShoe ? 'R' : 'U', '-', in_shoe < 4 ? 'M' : 'H',
                         static_cast<char>('1' + (in_shoe < 4 ? in_shoe : in_shoe - 4))};
    for (std::size_t k = (n == 0 ? 1 : 0); k <= sizeof name; ++k) {
      const char c = k == 0 ? ',' : name[k - 1];
      if (n + 1 >= size) return;
      buf[n++] = c;
      buf[n] = '\0';
    }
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
    case kReasonReelTension: return "reel_tension";
    case kReasonReelPulled: return "reel_pulled";
    case kReasonReelStall: return "reel_stall";
    case kReasonCalibrationDone: return "calibration_done";
    case kReasonCalibrationForce: return "calibration_force";
    case kReasonFreePull: return "free_pull";
    case kReasonRecoil: return "recoil";
    default: return "unknown";
  }
}

}  // namespace gpt::core
