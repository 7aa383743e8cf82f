// Fig. 3.6 (§3.3.4) state machine: every state × every input, expected next
// state and outputs; plus the detailed behaviours (ramp, timer, release,
// Motor Error entry, SetParam timing, stale data, non-finite inputs).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "gpt/core/brake_controller.hpp"
#include "gpt/core/event_sink.hpp"
#include "rig.hpp"

namespace gpt::core {
namespace {

using test::kBoth;
using test::kNone;
using test::kR;
using test::kUR;
using test::Rig;

constexpr double kLockA = 0.32348557;  // eq. 3.3.2 at 6.78 N·m

/// Full trial force from the first resisted step (supervisor.gentle_start_steps
/// = 1, the seed's §3.3.4): for the tests of the ramp and eq. 3.3.2 values.
Params full_force() {
  Params p;
  p.supervisor.gentle_start_steps = 1;
  return p;
}

/// Drive a fresh rig into `s` (GPT profile, trial force 56 N).
void enter(Rig& r, State s) {
  r.theta_true = 0.0;
  r.switches = kBoth;
  r.run(0.02);
  ASSERT_EQ(r.c.state(), State::kIdle);
  switch (s) {
    case State::kIdle:
      return;
    case State::kReeling:
      r.theta_true = 20.0;  // cable out: 20 rad since the zero
      r.run(0.3);  // let the estimate of the jump decay: a shaft that unwinds refuses Reel (tether check)
      r.tick(r.cmd(CommandKind::kReel));
      r.run(0.01);
      break;
    case State::kManualReel:
      r.tick(r.cmd(CommandKind::kManualReelStart));
      r.run(0.01);
      break;
    case State::kMotorError:
      r.omega_true = -10.0;
      r.run(0.05);
      r.omega_true = 0.0;
      r.run(0.05);
      break;
    default:
      r.tick(r.cmd(CommandKind::kStart, 56.0));
      r.run(0.01);
      if (s == State::kNonResisting) break;
      r.switches = kR;  // single-limb stance of the resisted leg
      r.run(0.1);
      if (s == State::kResisting) break;
      r.switches = kNone;
      r.tick();
      break;
  }
  ASSERT_EQ(r.c.state(), s) << "could not reach " << to_string(s);
}

enum class Input {
  kNoCommand, kStart, kStop, kReel, kManualReelStart, kManualReelStop, kSetParam,
  kRonURon, kRonURoff, kRoffURon, kRoffURoff, kLinkStale, kTimerExpiry, kRunaway,
};
constexpr int kInputCount = 14;
const char* name(Input i) {
  static const char* n[] = {"NoCommand", "Start", "Stop", "Reel", "ManualReelStart", "ManualReelStop", "SetParam",
                            "Ron·URon", "Ron·URoff", "Roff·URon", "Roff·URoff", "LinkStale", "TimerExpiry",
                            "Runaway"};
  return n[static_cast<int>(i)];
}

struct Applied {
  ControlOutput out;
  std::uint32_t seq = 0;  // 0: no command
};

Applied apply(Rig& r, State from, Input in) {
  Applied a;
  auto command = [&](CommandKind k) {
    OperatorCommand c = r.cmd(k, 28.0);
    a.seq = c.seq;
    a.out = r.tick(c);
  };
  switch (in) {
    case Input::kNoCommand: a.out = r.tick(); break;
    case Input::kStart: command(CommandKind::kStart); break;
    case Input::kStop: command(CommandKind::kStop); break;
    case Input::kReel: command(CommandKind::kReel); break;
    case Input::kManualReelStart: command(CommandKind::kManualReelStart); break;
    case Input::kManualReelStop: command(CommandKind::kManualReelStop); break;
    case Input::kSetParam: {
      OperatorCommand c = r.set_param(ParamId::kRampTime_s, 0.08);
      a.seq = c.seq;
      a.out = r.tick(c);
      break;
    }
    case Input::kRonURon: r.switches = kBoth; a.out = r.tick(); break;
    case Input::kRonURoff: r.switches = kR; a.out = r.tick(); break;
    case Input::kRoffURon: r.switches = kUR; a.out = r.tick(); break;
    case Input::kRoffURoff: r.switches = kNone; a.out = r.tick(); break;
    case Input::kLinkStale:
      r.radio_alive = false;
      a.out = r.run(0.102);  // just past gait.link_timeout_s = 0.1 s
      break;
    case Input::kTimerExpiry:
      a.out = r.run(0.15);   // past supervisor.resisting_timer_s = 0.1 s, inputs unchanged
      break;
    case Input::kRunaway:
      // Reel-direction motion beyond what the state allows: 10 rad/s (> 3) where
      // no reeling is commanded, 80 rad/s (> 60 overspeed) while reeling.
      r.omega_true = (from == State::kReeling || from == State::kManualReel) ? -80.0 : -10.0;
      a.out = r.run(0.05);
      break;
  }
  return a;
}

// Expected next state for [state][input]. Rows: Idle, NonResisting, Resisting,
// ResistingTimer, Reeling, ManualReel, MotorError. Columns: the Input enum.
// Stop with the brake on (Resisting, ResistingTimer) first releases it in
// NonResisting over brake.release_time_s, then goes Idle (DESIGN §9.8;
// Release.StopWhileResistingRampsThenIdle in test_safety.cpp).
constexpr State I = State::kIdle, N = State::kNonResisting, R = State::kResisting, T = State::kResistingTimer,
                L = State::kReeling, M = State::kManualReel, E = State::kMotorError;
constexpr State kExpected[kStateCount][kInputCount] = {
    //        none Start Stop Reel MRS MRStop Set  RU   R~U  ~RU  ~R~U Stale Timer Runaway
    /* I */ {I,    N,    I,   L,   M,  I,     I,   I,   I,   I,   I,   I,    I,    E},
    /* N */ {N,    N,    I,   N,   N,  N,     N,   N,   R,   N,   N,   N,    N,    E},
    /* R */ {R,    R,    N,   R,   R,  R,     R,   R,   R,   N,   T,   T,    R,    E},
    /* T */ {T,    T,    N,   T,   T,  T,     T,   R,   R,   N,   T,   N,    N,    E},
    /* L */ {L,    L,    I,   L,   L,  L,     L,   L,   L,   L,   L,   L,    L,    E},
    /* M */ {M,    M,    I,   M,   M,  I,     M,   M,   M,   M,   M,   M,    M,    E},
    /* E */ {E,    E,    E,   E,   E,  E,     E,   E,   E,   E,   E,   E,    E,    E},
};

// Which commands are accepted (true) in [state][input] for inputs 1..6.
constexpr bool kAccepted[kStateCount][7] = {
    //       -     Start  Stop   Reel   MRS    MRStop Set
    /* I */ {false, true,  false, true,  true,  false, true},
    /* N */ {false, false, true,  false, false, false, true},
    /* R */ {false, false, true,  false, false, false, true},
    /* T */ {false, false, true,  false, false, false, true},
    /* L */ {false, false, true,  false, false, false, true},
    /* M */ {false, false, true,  false, false, true,  true},
    /* E */ {false, false, false, false, false, false, false},
};

void check_outputs(const ControlOutput& o, const std::string& where) {
  EXPECT_TRUE(std::isfinite(o.brake_current_A) && std::isfinite(o.motor_current_A)) << where;
  switch (o.state) {
    case State::kIdle:
      EXPECT_EQ(o.brake_current_A, 0.0) << where;
      EXPECT_EQ(o.motor_current_A, 0.0) << where;
      break;
    case State::kNonResisting:
      EXPECT_GE(o.motor_current_A, 0.0) << where;
      break;
    case State::kResisting:
    case State::kResistingTimer:
      EXPECT_GE(o.brake_current_A, 0.0) << where;
      EXPECT_GE(o.motor_current_A, 0.0) << where;
      break;
    case State::kReeling:
    case State::kManualReel:
      EXPECT_EQ(o.brake_current_A, 0.0) << where;
      EXPECT_LE(o.motor_current_A, 0.0) << where;
      break;
    case State::kMotorError:
      EXPECT_EQ(o.motor_current_A, 0.0) << where;
      EXPECT_NEAR(o.brake_current_A, kLockA, 1e-6) << where;
      EXPECT_TRUE(o.faults & kFaultMotorRunaway) << where;
      break;
  }
}

TEST(StateMachineTable, EveryStateTimesEveryInput) {
  for (int s = 0; s < kStateCount; ++s) {
    for (int i = 0; i < kInputCount; ++i) {
      Rig r;
      const State from = static_cast<State>(s);
      const Input in = static_cast<Input>(i);
      enter(r, from);
      if (HasFatalFailure()) return;
      const Applied a = apply(r, from, in);
      const std::string where = std::string(to_string(from)) + " × " + name(in);
      EXPECT_EQ(r.c.state(), kExpected[s][i]) << where << " → " << to_string(r.c.state());
      EXPECT_EQ(a.out.state, kExpected[s][i]) << where;
      check_outputs(a.out, where);
      if (i >= 1 && i <= 6) {
        bool accepted = false;
        RejectReason why = RejectReason::kNone;
        EXPECT_EQ(test::command_events(a.out, a.seq, &accepted, &why), 1) << where;
        EXPECT_EQ(accepted, kAccepted[s][i]) << where;
        if (!accepted) {
          EXPECT_EQ(why, from == State::kMotorError ? RejectReason::kMotorErrorLatched
                                                    : RejectReason::kNotAllowedInState)
              << where;
        }
      }
    }
  }
}

TEST(StateMachine, ResistingRampsFromZeroAndReachesEq332) {
  Rig r(full_force());
  enter(r, State::kNonResisting);
  r.switches = kR;
  const ControlOutput& o = r.tick();
  ASSERT_EQ(o.state, State::kResisting);
  const double i_ss = power_model_current_A(r.p.brake.gpt, 56 * 0.0159);
  EXPECT_NEAR(o.brake_current_A, i_ss * 0.001 / 0.06, 1e-9);  // first tick of the 60 ms ramp
  EXPECT_NEAR(o.motor_current_A, 0.06 / 0.08, 1e-9);           // §3.3.3 friction compensation
  const ControlOutput& o2 = r.run(0.1);
  EXPECT_NEAR(o2.brake_current_A, 0.1146, 1e-4);
  EXPECT_NEAR(o2.force_des_N, 56.0, 1e-12);
}

TEST(StateMachine, ResistingTimerHoldsThenReleasesSmoothly) {
  Rig r;
  enter(r, State::kResisting);
  const double held = r.c.step(r.frame(), OperatorCommand{}, r.dt).brake_current_A;
  r.switches = kNone;
  const ControlOutput& o = r.tick();
  ASSERT_EQ(o.state, State::kResistingTimer);
  EXPECT_NEAR(o.brake_current_A, held, 1e-12);  // held
  EXPECT_TRUE(o.faults & kFaultSwitchImplausible);
  r.run(0.099);
  ASSERT_EQ(r.c.state(), State::kResistingTimer);
  const ControlOutput& o2 = r.tick();  // 0.1 s: expired
  ASSERT_EQ(o2.state, State::kNonResisting);
  double prev = o2.brake_current_A;
  EXPECT_LT(prev, held);
  EXPECT_GT(prev, 0.9 * held);  // released smoothly, not dropped
  for (int k = 0; k < 70; ++k) {
    const double b = r.tick().brake_current_A;
    EXPECT_LE(b, prev);
    EXPECT_GE(prev - b, 0.0);
    EXPECT_LE(prev - b, held * 0.001 / 0.06 + 1e-12);  // linear over t_r
    prev = b;
  }
  EXPECT_EQ(prev, 0.0);
}

TEST(StateMachine, ResistingTimerResumesWithoutRampRestart) {
  Rig r;
  enter(r, State::kResisting);
  const double held = r.tick().brake_current_A;
  r.switches = kNone;
  r.run(0.03);
  r.switches = kR;
  const ControlOutput& o = r.tick();
  ASSERT_EQ(o.state, State::kResisting);
  EXPECT_NEAR(o.brake_current_A, held, 1e-12);
}

TEST(StateMachine, LinkLossNeverResumesOnStaleData) {
  Rig r;
  enter(r, State::kResisting);
  r.radio_alive = false;  // last frame said Ron·URoff
  r.run(0.101);
  ASSERT_EQ(r.c.state(), State::kResistingTimer);
  const ControlOutput& o = r.run(0.2);
  EXPECT_EQ(o.state, State::kNonResisting);
  EXPECT_TRUE(o.faults & kFaultRadioStale);
  r.run(0.2);
  EXPECT_EQ(r.c.state(), State::kNonResisting);  // the stale Ron·URoff never resumes resistance
  EXPECT_EQ(r.tick().brake_current_A, 0.0);
  r.radio_alive = true;  // fresh Ron·URoff: resistance restarts from 0 through the ramp
  const ControlOutput& o2 = r.tick();
  EXPECT_EQ(o2.state, State::kResisting);
  EXPECT_LE(o2.brake_current_A, 0.1146 * 0.001 / 0.06 + 1e-9);
  EXPECT_FALSE(o2.faults & kFaultRadioStale);
}

TEST(StateMachine, MotorErrorZeroesMotorInSameTickAndLocksBrake) {
  Rig r;
  enter(r, State::kNonResisting);
  ASSERT_GT(r.tick().motor_current_A, 0.7);
  r.omega_true = -10.0;
  int ticks = 0;
  while (r.c.state() != State::kMotorError && ticks < 100) {
    const ControlOutput& o = r.tick();
    ++ticks;
    if (o.state == State::kMotorError) {
      EXPECT_EQ(o.motor_current_A, 0.0);                 // same tick
      EXPECT_NEAR(o.brake_current_A, kLockA, 1e-6);       // bypasses ramp and slew
      EXPECT_TRUE(o.faults & kFaultMotorRunaway);
    }
  }
  EXPECT_EQ(r.c.state(), State::kMotorError);
  EXPECT_GE(ticks, 20);  // debounced over motor_error_window_s = 20 ms
  EXPECT_LE(ticks, 40);
  r.omega_true = 0.0;
  r.run(1.0);
  EXPECT_EQ(r.c.state(), State::kMotorError);  // latched
  r.c.reset();
  EXPECT_EQ(r.c.state(), State::kIdle);
}

TEST(StateMachine, ShortRecoilDoesNotTripMotorError) {
  Rig r;
  enter(r, State::kResisting);
  r.omega_true = -10.0;
  r.run(0.008);
  r.omega_true = 0.0;
  r.run(0.1);
  EXPECT_NE(r.c.state(), State::kMotorError);
}

TEST(StateMachine, ReelingRegulatesAndStopsAtZero) {
  Rig r;
  enter(r, State::kReeling);
  r.omega_true = -25.13;
  const ControlOutput& o = r.run(0.2);
  // at v = v_des: τ = −τ_m0 = −0.14 N·m → i = −1.75 A
  EXPECT_NEAR(o.motor_current_A, -0.14 / 0.08, 0.01);
  EXPECT_EQ(o.brake_current_A, 0.0);
  int guard = 0;
  while (r.c.state() == State::kReeling && guard++ < 2000) r.tick();
  EXPECT_EQ(r.c.state(), State::kIdle);
  EXPECT_LE(r.tick().theta_rad, 0.5 + 0.05);
}

// The plant showed it: when Reeling ends at the zero angle the unpowered
// spool coasts from v_des to rest in ~20 ms, and the lagging speed estimate
// still reads reel-direction motion after the 20 ms window. Coasting down
// is not a runaway; speeding up after the reel ended is.
static State coast_after_reel(double reel_coast_s) {
  Params p;
  p.supervisor.reel_coast_s = reel_coast_s;
  Rig r(p);
  enter(r, State::kReeling);
  r.omega_true = -25.13;
  r.run(0.2);
  r.c.step(r.frame(), r.cmd(CommandKind::kStop), r.dt);  // motor off; spool still turning
  EXPECT_EQ(r.c.state(), State::kIdle);
  for (int i = 0; i < 40; ++i) {  // decelerate to rest over 40 ms
    r.omega_true = -25.13 * (1.0 - (i + 1) / 40.0);
    r.tick();
  }
  r.run(0.5);
  return r.c.state();
}

TEST(StateMachine, CoastDownAfterReelIsNotARunaway) {
  EXPECT_EQ(coast_after_reel(0.3), State::kIdle);
  // Without the coast window the same coast-down trips Motor Error: the
  // scenario above really exercises the window.
  EXPECT_EQ(coast_after_reel(0.0), State::kMotorError);
}

TEST(StateMachine, SpeedingUpAfterReelIsARunaway) {
  Rig r;
  enter(r, State::kReeling);
  r.omega_true = -25.13;
  r.run(0.2);
  r.c.step(r.frame(), r.cmd(CommandKind::kStop), r.dt);
  ASSERT_EQ(r.c.state(), State::kIdle);
  r.omega_true = -35.0;  // the driver keeps reeling with the motor commanded off
  r.run(0.1);
  EXPECT_EQ(r.c.state(), State::kMotorError);
}

TEST(StateMachine, ReelDirectionMotionAfterCoastWindowIsARunaway) {
  Rig r;
  enter(r, State::kReeling);
  r.omega_true = -25.13;
  r.run(0.2);
  r.c.step(r.frame(), r.cmd(CommandKind::kStop), r.dt);
  r.omega_true = 0.0;
  r.run(0.5);  // beyond reel_coast_s
  ASSERT_EQ(r.c.state(), State::kIdle);
  r.omega_true = -5.0;
  r.run(0.05);
  EXPECT_EQ(r.c.state(), State::kMotorError);
}

// Telemetry and recordings report the values in force, not the defaults.
TEST(StateMachine, OperatorSettingsFollowSetParam) {
  Rig r;
  EXPECT_DOUBLE_EQ(r.c.operator_settings().ramp_time_s, 0.060);
  r.tick(r.set_param(ParamId::kRampTime_s, 0.08));
  r.tick(r.set_param(ParamId::kReelTau0_Nm, 0.12));
  r.tick(r.set_param(ParamId::kReelSpeed_rad_s, 20.0));
  r.tick(r.set_param(ParamId::kFrictionComp_Nm, 0.05));
  r.tick();
  const OperatorSettings o = r.c.operator_settings();
  EXPECT_DOUBLE_EQ(o.ramp_time_s, 0.08);
  EXPECT_DOUBLE_EQ(o.reel_tau0_Nm, 0.12);
  EXPECT_DOUBLE_EQ(o.reel_speed_rad_s, 20.0);
  EXPECT_DOUBLE_EQ(o.friction_comp_Nm, 0.05);
  EXPECT_DOUBLE_EQ(r.c.params().brake.ramp_time_s, 0.060);  // the configuration is untouched
}

TEST(StateMachine, ReelTimeoutRaisesFault) {
  Params p;
  p.supervisor.reel_timeout_s = 0.5;
  Rig r(p);
  enter(r, State::kReeling);
  r.omega_true = -25.13;  // the cable comes in (no stall), but not by the timeout: 20 rad take 0.8 s
  const ControlOutput& o = r.run(0.6);
  EXPECT_EQ(o.state, State::kIdle);
  EXPECT_TRUE(o.faults & kFaultReelTimeout);
}

TEST(StateMachine, StaleEncoderStopsReelAndFrictionComp) {
  Rig r;
  enter(r, State::kReeling);
  r.encoder_alive = false;
  const ControlOutput& o = r.run(0.11);
  EXPECT_EQ(o.state, State::kIdle);
  EXPECT_TRUE(o.faults & kFaultEncoderStale);
  Rig r2;
  enter(r2, State::kNonResisting);
  r2.encoder_alive = false;
  const ControlOutput& o2 = r2.run(0.11);
  EXPECT_EQ(o2.state, State::kNonResisting);
  EXPECT_EQ(o2.motor_current_A, 0.0);
  EXPECT_TRUE(o2.faults & kFaultEncoderStale);
}

TEST(StateMachine, StartZeroesEncoderAndValidatesForce) {
  Rig r;
  r.theta_true = 7.0;
  r.run(0.02);
  bool acc = true;
  RejectReason why{};
  OperatorCommand c = r.cmd(CommandKind::kStart, 141.0);
  EXPECT_EQ(test::command_events(r.tick(c), c.seq, &acc, &why), 1);
  EXPECT_FALSE(acc);
  EXPECT_EQ(why, RejectReason::kOutOfRange);
  c = r.cmd(CommandKind::kStart, std::numeric_limits<double>::quiet_NaN());
  test::command_events(r.tick(c), c.seq, &acc, &why);
  EXPECT_EQ(why, RejectReason::kNotFinite);
  c = r.cmd(CommandKind::kStart, -1.0);
  test::command_events(r.tick(c), c.seq, &acc, &why);
  EXPECT_EQ(why, RejectReason::kOutOfRange);
  c = r.cmd(CommandKind::kStart, 42.0);
  c.subject = 12;
  const ControlOutput& o = r.tick(c);
  EXPECT_EQ(test::command_events(o, c.seq, &acc), 1);
  EXPECT_TRUE(acc);
  EXPECT_NEAR(o.theta_rad, 0.0, 1e-3);
  EXPECT_EQ(r.c.operator_settings().force_N, 42.0);
  EXPECT_EQ(r.c.trial_subject(), 12);
  r.theta_true += 1.0;
  EXPECT_NEAR(r.tick().theta_rad, 1.0, 2e-3);
}

TEST(StateMachine, SetParamTakesEffectNextTickAndForceChangeIsRamped) {
  Rig r(full_force());
  enter(r, State::kResisting);
  r.run(0.1);
  const double i56 = r.tick().brake_current_A;
  ASSERT_NEAR(i56, 0.1146, 1e-4);
  OperatorCommand c = r.set_param(ParamId::kForce_N, 84.0);
  const ControlOutput& o = r.tick(c);
  EXPECT_NEAR(o.brake_current_A, i56, 1e-12);  // not yet
  double prev = o.brake_current_A;
  double max_step = 0.0;
  for (int k = 0; k < 100; ++k) {
    const double b = r.tick().brake_current_A;
    max_step = std::fmax(max_step, b - prev);
    prev = b;
  }
  EXPECT_NEAR(prev, 0.1445, 1e-4);
  EXPECT_LT(max_step, 0.003);  // 28 N spread over 60 ms, never a step
  // Out-of-range and non-finite values are rejected.
  bool acc = true;
  RejectReason why{};
  c = r.set_param(ParamId::kRampTime_s, 0.6);
  test::command_events(r.tick(c), c.seq, &acc, &why);
  EXPECT_EQ(why, RejectReason::kOutOfRange);
  c = r.set_param(ParamId::kReelSpeed_rad_s, 0.5);
  test::command_events(r.tick(c), c.seq, &acc, &why);
  EXPECT_EQ(why, RejectReason::kOutOfRange);
  c = r.set_param(ParamId::kReelTau0_Nm, 0.31);
  test::command_events(r.tick(c), c.seq, &acc, &why);
  EXPECT_EQ(why, RejectReason::kOutOfRange);
  c = r.set_param(ParamId::kFrictionComp_Nm, 0.2);
  test::command_events(r.tick(c), c.seq, &acc, &why);
  EXPECT_EQ(why, RejectReason::kOutOfRange);
  c = r.set_param(ParamId::kForce_N, 141.0);
  test::command_events(r.tick(c), c.seq, &acc, &why);
  EXPECT_EQ(why, RejectReason::kOutOfRange);
  c = r.set_param(ParamId::kWalkingAngle_rad, 1.2);
  test::command_events(r.tick(c), c.seq, &acc, &why);
  EXPECT_EQ(why, RejectReason::kOutOfRange);
  c = r.set_param(ParamId::kFrictionComp_Nm, std::numeric_limits<double>::infinity());
  test::command_events(r.tick(c), c.seq, &acc, &why);
  EXPECT_EQ(why, RejectReason::kNotFinite);
  c = r.set_param(ParamId::kNone, 1.0);
  test::command_events(r.tick(c), c.seq, &acc, &why);
  EXPECT_EQ(why, RejectReason::kUnknownCommand);
  c = r.cmd(static_cast<CommandKind>(99));
  test::command_events(r.tick(c), c.seq, &acc, &why);
  EXPECT_EQ(why, RejectReason::kUnknownCommand);
  // friction compensation change applies from the next tick
  c = r.set_param(ParamId::kFrictionComp_Nm, 0.08);
  EXPECT_NEAR(r.tick(c).motor_current_A, 0.75, 1e-12);
  EXPECT_NEAR(r.tick().motor_current_A, 1.0, 1e-12);
}

TEST(StateMachine, WalkingAngleCompensation) {
  Params p = full_force();
  p.brake.compensate_walking_angle = true;
  Rig r(p);
  enter(r, State::kNonResisting);
  r.tick(r.set_param(ParamId::kWalkingAngle_rad, 0.5));
  r.switches = kR;
  const ControlOutput& o = r.run(0.1);
  ASSERT_EQ(o.state, State::kResisting);
  EXPECT_NEAR(o.brake_torque_des_Nm, 56 * 0.0159 * std::cos(0.5), 1e-12);
  EXPECT_NEAR(o.brake_current_A, power_model_current_A(p.brake.gpt, 56 * 0.0159 * std::cos(0.5)), 1e-12);
}

TEST(StateMachine, NonFiniteTimeGoesIdleWithZeroOutputs) {
  Rig r;
  enter(r, State::kResisting);
  SensorFrame f = r.frame();
  f.t_s = std::numeric_limits<double>::quiet_NaN();
  OperatorCommand c = r.cmd(CommandKind::kStop);
  const ControlOutput& o = r.c.step(f, c, r.dt);
  EXPECT_EQ(o.state, State::kIdle);
  EXPECT_EQ(o.brake_current_A, 0.0);
  EXPECT_EQ(o.motor_current_A, 0.0);
  EXPECT_TRUE(o.limits & kLimitNonFinite);
  EXPECT_TRUE(o.faults & kFaultNonFinite);
  EXPECT_EQ(test::command_events(o, c.seq), 1);
  const ControlOutput& o2 = r.c.step(r.frame(), OperatorCommand{}, std::numeric_limits<double>::infinity());
  EXPECT_EQ(o2.brake_current_A, 0.0);
  EXPECT_TRUE(r.tick().faults & kFaultNonFinite);  // latched
}

TEST(EventSinkTest, OverflowIsCounted) {
  ControlOutput out;
  EventSink ev(out);
  for (int k = 0; k < kMaxEventsPerStep + 3; ++k) ev.push(Event{EventKind::kToeOff, k * 1.0, Side::kResisted, 0, 0, 0, 0});
  EXPECT_EQ(out.n_events, kMaxEventsPerStep);
  EXPECT_EQ(out.events_dropped, 3u);
  EXPECT_EQ(out.events[kMaxEventsPerStep - 1].t_s, kMaxEventsPerStep - 1.0);
}

TEST(ControllerParams, ConstructorValidatesAndNamesField) {
  auto expect_throw = [](Params p, const char* field) {
    try {
      Controller c(p);
      ADD_FAILURE() << "no throw for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  Params p;
  p.spool.radius_m = 0.0;
  expect_throw(p, "spool.radius_m");
  p = Params{};
  p.spool.encoder_counts_per_rev = 0;
  expect_throw(p, "spool.encoder_counts_per_rev");
  p = Params{};
  p.brake.rate_limit_A_s = -1;
  expect_throw(p, "brake.rate_limit_A_s");
  p = Params{};
  p.supervisor.reel_overspeed_rad_s = 20.0;  // below v_des
  expect_throw(p, "supervisor.reel_overspeed_rad_s");
  p = Params{};
  p.control_rate_Hz = std::numeric_limits<double>::quiet_NaN();
  expect_throw(p, "control_rate_Hz");
  p = Params{};
  p.brake.lock_torque_Nm = 10.0;
  expect_throw(p, "brake.lock_torque_Nm");
  EXPECT_NO_THROW(Controller{Params{}});
  EXPECT_NO_THROW(Controller{force_display_defaults()});
}

TEST(Names, ToStringIsStable) {
  EXPECT_STREQ(to_string(State::kResistingTimer), "ResistingTimer");
  EXPECT_STREQ(to_string(State::kMotorError), "MotorError");
  EXPECT_STREQ(to_string(CommandKind::kManualReelStop), "ManualReelStop");
  EXPECT_STREQ(to_string(RejectReason::kMotorErrorLatched), "MotorErrorLatched");
  EXPECT_STREQ(to_string(ParamId::kWalkingAngle_rad), "walking_angle_rad");  // the operator table's name
  EXPECT_STREQ(to_string(HapticKind::kDamper), "Damper");
}

// Force display profile (§2.4, §2.5): Start begins the chosen haptic element.
TEST(ForceDisplay, ConstantForceAndReel) {
  Rig r(force_display_defaults());
  r.run(0.02);
  OperatorCommand c = r.cmd(CommandKind::kStart, 60.0);
  c.haptic = HapticKind::kConstantForce;
  r.sonar_m = 0.0;
  const ControlOutput& o = r.tick(c);
  EXPECT_EQ(o.state, State::kResisting);
  r.omega_true = 20.0;  // user walks away (0.25 m/s): brake resists along eq. 2.3.1 (rising)
  for (int k = 0; k < 500; ++k) {
    r.sonar_m = r.theta_true * 0.0127;
    r.tick();
  }
  const ControlOutput& o2 = r.tick();
  EXPECT_NEAR(o2.brake_current_A, 0.1217, 1e-4);
  EXPECT_NEAR(o2.motor_current_A, 0.023 / 0.08, 1e-9);  // free-space friction cancellation
  // user comes back fast: sonar says x/r well below θ → reel (negative motor current)
  r.omega_true = 0.0;
  bool reeled = false;
  for (int k = 0; k < 300; ++k) {
    r.sonar_m = std::fmax(0.0, r.sonar_m - 0.5 * 0.001);
    if (r.tick().motor_current_A < 0.0) reeled = true;
  }
  EXPECT_TRUE(reeled);
  EXPECT_EQ(r.tick().brake_current_A, 0.0);  // brake off while the motor reels the slack in
  EXPECT_NE(r.c.state(), State::kMotorError);
  bool acc = false;
  c = r.cmd(CommandKind::kStop);
  test::command_events(r.tick(c), c.seq, &acc);
  EXPECT_TRUE(acc);
  EXPECT_EQ(r.c.state(), State::kIdle);
}

// The hand need not start at the base: θ is zeroed at Start, so the reel
// threshold (eq. 2.4.1) must compare θ with the distance moved since Start.
TEST(ForceDisplay, ReelThresholdCountsFromTheStartPosition) {
  Rig r(force_display_defaults());
  r.sonar_m = 0.30;  // hand 30 cm out when Start is pressed
  r.run(0.1);
  OperatorCommand c = r.cmd(CommandKind::kStart, 60.0);
  c.haptic = HapticKind::kConstantForce;
  r.tick(c);
  r.omega_true = 20.0;  // away at 0.254 m/s for 0.5 s: θ = 10 rad
  for (int k = 0; k < 500; ++k) {
    r.sonar_m = 0.30 + r.theta_true * 0.0127;
    r.tick();
  }
  r.omega_true = 0.0;  // the hand comes back 5 cm (3.9 rad of slack): δ > δ_th = 3 rad → reel
  bool reeled = false;
  for (int k = 0; k < 100; ++k) {
    r.sonar_m -= 0.0005;
    if (r.tick().motor_current_A < 0.0) reeled = true;
  }
  EXPECT_TRUE(reeled) << "with x measured from the base, δ = θ − x/r would be 23.6 rad lower and no reel would start";
}

TEST(ForceDisplay, SpringForceFromTheta) {
  Rig r(force_display_defaults());
  r.run(0.02);
  OperatorCommand c = r.cmd(CommandKind::kStart, 0.0);
  c.haptic = HapticKind::kSpring;
  c.stiffness_N_m = 300.0;
  r.tick(c);
  r.omega_true = 10.0;  // 0.127 m/s away
  const ControlOutput& o = r.run(0.5);
  EXPECT_NEAR(o.force_des_N, 300.0 * o.theta_rad * 0.0127, 0.5);
  EXPECT_GT(o.brake_current_A, 0.0);
  c = r.cmd(CommandKind::kStop);
  r.tick(c);
  Rig r2(force_display_defaults());
  c = r2.cmd(CommandKind::kStart, 0.0);
  c.haptic = HapticKind::kSpring;
  c.stiffness_N_m = -1.0;
  bool acc = true;
  RejectReason why{};
  test::command_events(r2.tick(c), c.seq, &acc, &why);
  EXPECT_FALSE(acc);
  EXPECT_EQ(why, RejectReason::kOutOfRange);
}

}  // namespace
}  // namespace gpt::core
