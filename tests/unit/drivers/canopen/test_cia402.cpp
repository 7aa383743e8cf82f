// CiA 402 statusword decoding, controlword commands and the state machine.
#include <gtest/gtest.h>

#include "gpt/canopen/cia402.hpp"

using namespace gpt::canopen::cia402;

TEST(Cia402, StatuswordTable) {
  // CiA 402-2 Table 30, with unrelated bits (voltage, remote, warning) set.
  EXPECT_EQ(decode_statusword(0x0000), State::kNotReadyToSwitchOn);
  EXPECT_EQ(decode_statusword(0x0250), State::kSwitchOnDisabled);
  EXPECT_EQ(decode_statusword(0x0231), State::kReadyToSwitchOn);
  EXPECT_EQ(decode_statusword(0x0233), State::kSwitchedOn);
  EXPECT_EQ(decode_statusword(0x0237), State::kOperationEnabled);
  EXPECT_EQ(decode_statusword(0x0217), State::kQuickStopActive);
  EXPECT_EQ(decode_statusword(0x021F), State::kFaultReactionActive);
  EXPECT_EQ(decode_statusword(0x0218), State::kFault);
  EXPECT_EQ(decode_statusword(0x02B7), State::kOperationEnabled);  // warning bit 7
  for (int s = 0; s <= 7; ++s)
    EXPECT_EQ(decode_statusword(statusword_bits(static_cast<State>(s))), static_cast<State>(s));
}

TEST(Cia402, ControlwordCommands) {
  EXPECT_EQ(decode_controlword(kCwShutdown), Command::kShutdown);
  EXPECT_EQ(decode_controlword(kCwSwitchOn), Command::kSwitchOn);
  EXPECT_EQ(decode_controlword(kCwEnableOperation), Command::kEnableOperation);
  EXPECT_EQ(decode_controlword(kCwDisableVoltage), Command::kDisableVoltage);
  EXPECT_EQ(decode_controlword(0x0001), Command::kDisableVoltage);  // bit 1 clear
  EXPECT_EQ(decode_controlword(kCwQuickStop), Command::kQuickStop);
  EXPECT_EQ(decode_controlword(0x000B), Command::kQuickStop);  // x0 1x with enable bits
}

TEST(Cia402, DriveTransitions) {
  // 2, 3, 4, 5, 6, 7 ...
  EXPECT_EQ(next_state(State::kSwitchOnDisabled, kCwShutdown, 0), State::kReadyToSwitchOn);
  EXPECT_EQ(next_state(State::kSwitchOnDisabled, kCwEnableOperation, 0), State::kSwitchOnDisabled);
  EXPECT_EQ(next_state(State::kReadyToSwitchOn, kCwSwitchOn, 0), State::kSwitchedOn);
  EXPECT_EQ(next_state(State::kReadyToSwitchOn, kCwEnableOperation, 0), State::kOperationEnabled);
  EXPECT_EQ(next_state(State::kReadyToSwitchOn, kCwDisableVoltage, 0), State::kSwitchOnDisabled);
  EXPECT_EQ(next_state(State::kSwitchedOn, kCwEnableOperation, 0), State::kOperationEnabled);
  EXPECT_EQ(next_state(State::kSwitchedOn, kCwShutdown, 0), State::kReadyToSwitchOn);
  EXPECT_EQ(next_state(State::kSwitchedOn, kCwQuickStop, 0), State::kSwitchOnDisabled);
  EXPECT_EQ(next_state(State::kOperationEnabled, kCwDisableOperation, 0), State::kSwitchedOn);
  EXPECT_EQ(next_state(State::kOperationEnabled, kCwShutdown, 0), State::kReadyToSwitchOn);
  EXPECT_EQ(next_state(State::kOperationEnabled, kCwDisableVoltage, 0), State::kSwitchOnDisabled);
  EXPECT_EQ(next_state(State::kOperationEnabled, kCwQuickStop, 0), State::kQuickStopActive);
  EXPECT_EQ(next_state(State::kQuickStopActive, kCwDisableVoltage, 0), State::kSwitchOnDisabled);
  EXPECT_EQ(next_state(State::kQuickStopActive, kCwEnableOperation, 0), State::kQuickStopActive);
}

TEST(Cia402, FaultResetNeedsARisingEdge) {
  EXPECT_EQ(next_state(State::kFault, kCwFaultReset, 0), State::kSwitchOnDisabled);
  EXPECT_EQ(next_state(State::kFault, kCwFaultReset, kCwFaultReset), State::kFault);  // held high
  EXPECT_EQ(next_state(State::kFault, kCwEnableOperation, 0), State::kFault);
  // Bit 7 set outside Fault: no other command is taken.
  EXPECT_EQ(next_state(State::kSwitchOnDisabled, kCwFaultReset | kCwShutdown, 0), State::kSwitchOnDisabled);
}

TEST(Cia402, MasterWalksTheDriveToOperationEnabled) {
  State s = State::kFault;
  std::uint16_t cw = 0;
  int steps = 0;
  while (s != State::kOperationEnabled && steps < 10) {
    const std::uint16_t next = controlword_toward(s, true, true, cw);
    s = next_state(s, next, cw);
    cw = next;
    ++steps;
  }
  EXPECT_EQ(s, State::kOperationEnabled);
  EXPECT_EQ(steps, 4);  // fault reset, shutdown, switch on, enable operation
  // And back to Switched on (power stage idle) when not enabled.
  const std::uint16_t off = controlword_toward(s, false, true, cw);
  EXPECT_EQ(off, kCwDisableOperation);
  EXPECT_EQ(next_state(s, off, cw), State::kSwitchedOn);
  // Without fault resets the master leaves a faulted drive alone.
  EXPECT_EQ(controlword_toward(State::kFault, true, false, 0), kCwDisableVoltage);
  // Fault reset alternates so every attempt is an edge.
  EXPECT_EQ(controlword_toward(State::kFault, true, true, kCwFaultReset), kCwDisableVoltage);
}
