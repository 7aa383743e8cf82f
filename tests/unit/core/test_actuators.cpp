// The force display with one actuator off the shaft (Fig. 2.3c,
// force_display.actuators): what the one command check refuses, and why.
#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>

#include "gpt/core/command_check.hpp"
#include "gpt/core/controller.hpp"
#include "gpt/core/params.hpp"

namespace gpt::core {
namespace {

OperatorCommand start(HapticKind h, double force_N, double k = 0.0, double c = 0.0) {
  OperatorCommand cmd;
  cmd.kind = CommandKind::kStart;
  cmd.haptic = h;
  cmd.force_N = force_N;
  cmd.stiffness_N_m = k;
  cmd.damping_Ns_m = c;
  return cmd;
}

Params display(Actuators a) {
  Params p = force_display_defaults();
  p.force_display.actuators = a;
  return p;
}

TEST(Actuators, MotorAloneRefusesAForceItCannotHold) {
  const Params p = display(Actuators::kMotorOnly);
  // §2.5.1: 0.35 N·m continuous over r = 1.27 cm is 27.56 N.
  EXPECT_EQ(check_command_fields(start(HapticKind::kConstantForce, 60.0), p), RejectReason::kBeyondMotorAlone);
  EXPECT_EQ(check_command_fields(start(HapticKind::kConstantForce, 27.7), p), RejectReason::kBeyondMotorAlone);
  // Within what it could hold, the motor still never resists (DESIGN §9.1).
  EXPECT_EQ(check_command_fields(start(HapticKind::kConstantForce, 27.5), p), RejectReason::kActuatorDisconnected);
  EXPECT_EQ(check_command_fields(start(HapticKind::kSpring, 0.0, 40.0), p), RejectReason::kActuatorDisconnected);
  EXPECT_EQ(check_command_fields(start(HapticKind::kDamper, 0.0, 0.0, 50.0), p), RejectReason::kActuatorDisconnected);
  EXPECT_EQ(check_command_fields(start(HapticKind::kFreeSpace, 0.0), p), RejectReason::kNone);
  OperatorCommand reel;
  reel.kind = CommandKind::kReel;
  EXPECT_EQ(check_command_fields(reel, p), RejectReason::kNone);
  // The supervisor's verdict is the same check (in Idle).
  EXPECT_EQ(check_command(start(HapticKind::kConstantForce, 100.0), State::kIdle, p), RejectReason::kBeyondMotorAlone);
}

TEST(Actuators, BrakeAloneCannotReel) {
  const Params p = display(Actuators::kBrakeOnly);
  OperatorCommand reel;
  reel.kind = CommandKind::kReel;
  EXPECT_EQ(check_command(reel, State::kIdle, p), RejectReason::kActuatorDisconnected);
  reel.kind = CommandKind::kManualReelStart;
  EXPECT_EQ(check_command(reel, State::kIdle, p), RejectReason::kActuatorDisconnected);
  EXPECT_EQ(check_command_fields(start(HapticKind::kConstantForce, 100.0), p), RejectReason::kNone);
}

TEST(Actuators, BothOnTheShaftRefuseNothingNew) {
  const Params p = display(Actuators::kBoth);
  EXPECT_EQ(check_command_fields(start(HapticKind::kConstantForce, 100.0), p), RejectReason::kNone);
  OperatorCommand reel;
  reel.kind = CommandKind::kReel;
  EXPECT_EQ(check_command_fields(reel, p), RejectReason::kNone);
}

TEST(Actuators, ReasonsInWords) {
  EXPECT_STREQ(reject_words(7), "beyond what the motor alone can hold (the brake is disconnected)");
  EXPECT_STREQ(reject_words(8), "needs an actuator that is disconnected from the shaft");
  EXPECT_STREQ(to_string(RejectReason::kBeyondMotorAlone), "BeyondMotorAlone");
  EXPECT_STREQ(to_string(RejectReason::kActuatorDisconnected), "ActuatorDisconnected");
}

TEST(Actuators, OnlyTheForceDisplayLosesAnActuator) {
  Params p;  // GPT profile
  p.force_display.actuators = Actuators::kMotorOnly;
  EXPECT_THROW(Controller c(p), std::invalid_argument);
}

}  // namespace
}  // namespace gpt::core
