// CiA 402 state machine helpers; see gpt/canopen/cia402.hpp.
#include "gpt/canopen/cia402.hpp"

namespace gpt::canopen::cia402 {

const char* to_string(State s) noexcept {
  switch (s) {
    case State::kNotReadyToSwitchOn: return "not ready to switch on";
    case State::kSwitchOnDisabled: return "switch on disabled";
    case State::kReadyToSwitchOn: return "ready to switch on";
    case State::kSwitchedOn: return "switched on";
    case State::kOperationEnabled: return "operation enabled";
    case State::kQuickStopActive: return "quick stop active";
    case State::kFaultReactionActive: return "fault reaction active";
    case State::kFault: return "fault";
  }
  return "unknown";
}

State decode_statusword(std::uint16_t sw) noexcept {
  // CiA 402-2 Table 30.
  switch (sw & 0x4F) {
    case 0x00: return State::kNotReadyToSwitchOn;
    case 0x40: return State::kSwitchOnDisabled;
    case 0x0F: return State::kFaultReactionActive;
    case 0x08: return State::kFault;
    default: break;
  }
  switch (sw & 0x6F) {
    case 0x21: return State::kReadyToSwitchOn;
    case 0x23: return State::kSwitchedOn;
    case 0x27: return State::kOperationEnabled;
    case 0x07: return State::kQuickStopActive;
    default: break;
  }
  // Patterns outside the table: treat as not ready (the master waits).
  return State::kNotReadyToSwitchOn;
}

std::uint16_t statusword_bits(State s) noexcept {
  switch (s) {
    case State::kNotReadyToSwitchOn: return 0x0000;
    case State::kSwitchOnDisabled: return 0x0040;
    case State::kReadyToSwitchOn: return 0x0021;
    case State::kSwitchedOn: return 0x0023;
    case State::kOperationEnabled: return 0x0027;
    case State::kQuickStopActive: return 0x0007;
    case State::kFaultReactionActive: return 0x000F;
    case State::kFault: return 0x0008;
  }
  return 0;
}

Command decode_controlword(std::uint16_t cw) noexcept {
  // CiA 402-2 Table 29 (bit 7, fault reset, excluded by the masks where it matters).
  if ((cw & 0x0002) == 0) return Command::kDisableVoltage;        // x x x x x x 0 x
  if ((cw & 0x0006) == 0x0002) return Command::kQuickStop;        // x x x x x 0 1 x
  if ((cw & 0x0007) == 0x0006) return Command::kShutdown;         // x x x x x 1 1 0
  if ((cw & 0x000F) == 0x0007) return Command::kSwitchOn;         // x x x x 0 1 1 1 (= disable operation)
  if ((cw & 0x000F) == 0x000F) return Command::kEnableOperation;  // x x x x 1 1 1 1
  return Command::kNone;
}

State next_state(State s, std::uint16_t cw, std::uint16_t prev_cw) noexcept {
  const bool reset_edge = (cw & kCwFaultReset) != 0 && (prev_cw & kCwFaultReset) == 0;
  if (s == State::kFault) return reset_edge ? State::kSwitchOnDisabled : State::kFault;  // 15
  if ((cw & kCwFaultReset) != 0) return s;  // bit 7 set: no other command is taken
  const Command c = decode_controlword(cw);
  switch (s) {
    case State::kSwitchOnDisabled:
      return c == Command::kShutdown ? State::kReadyToSwitchOn : s;  // 2
    case State::kReadyToSwitchOn:
      if (c == Command::kSwitchOn) return State::kSwitchedOn;                       // 3
      if (c == Command::kEnableOperation) return State::kOperationEnabled;          // 3 + 4
      if (c == Command::kDisableVoltage || c == Command::kQuickStop) return State::kSwitchOnDisabled;  // 7
      return s;
    case State::kSwitchedOn:
      if (c == Command::kEnableOperation) return State::kOperationEnabled;          // 4
      if (c == Command::kShutdown) return State::kReadyToSwitchOn;                  // 6
      if (c == Command::kDisableVoltage || c == Command::kQuickStop) return State::kSwitchOnDisabled;  // 10
      return s;
    case State::kOperationEnabled:
      if (c == Command::kSwitchOn) return State::kSwitchedOn;                       // 5
      if (c == Command::kShutdown) return State::kReadyToSwitchOn;                  // 8
      if (c == Command::kDisableVoltage) return State::kSwitchOnDisabled;           // 9
      if (c == Command::kQuickStop) return State::kQuickStopActive;                 // 11
      return s;
    case State::kQuickStopActive:
      if (c == Command::kDisableVoltage) return State::kSwitchOnDisabled;           // 12
      return s;
    default: return s;
  }
}

std::uint16_t controlword_toward(State s, bool enable, bool reset_faults, std::uint16_t prev_cw) noexcept {
  switch (s) {
    case State::kFault:
      if (!reset_faults) return kCwDisableVoltage;
      // Bit 7 must rise for each reset (transition 15): alternate.
      return (prev_cw & kCwFaultReset) != 0 ? kCwDisableVoltage : kCwFaultReset;
    case State::kSwitchOnDisabled: return kCwShutdown;
    case State::kReadyToSwitchOn: return kCwSwitchOn;
    case State::kSwitchedOn: return enable ? kCwEnableOperation : kCwSwitchOn;
    case State::kOperationEnabled: return enable ? kCwEnableOperation : kCwDisableOperation;
    case State::kQuickStopActive: return kCwDisableVoltage;
    case State::kNotReadyToSwitchOn:
    case State::kFaultReactionActive: return kCwDisableVoltage;
  }
  return kCwDisableVoltage;
}

}  // namespace gpt::canopen::cia402
