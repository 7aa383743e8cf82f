// Tether check before and during reeling (DESIGN §9.10) and the minimum
// controllable force (the brake's dead zone), through the whole core.
#include <gtest/gtest.h>

#include "gpt/core/brake_controller.hpp"
#include "gpt/core/controller.hpp"
#include "rig.hpp"

namespace gpt::core {
namespace {

using test::Rig;
using test::reason_to_idle;
using test::tick_lc;

RejectReason reply(Rig&, const ControlOutput& o, std::uint32_t seq, bool& accepted) {
  RejectReason why = RejectReason::kNone;
  accepted = false;
  EXPECT_EQ(test::command_events(o, seq, &accepted, &why), 1);
  return why;
}

/// Reeling with 20 rad of cable out and the shaft at rest.
void start_reel(Rig& r, double tension_N = 0.0) {
  r.theta_true = 20.0;
  for (int i = 0; i < 300; ++i) tick_lc(r, tension_N);  // the estimate of the jump decays
  const OperatorCommand c = r.cmd(CommandKind::kReel);
  bool ok = false;
  reply(r, tick_lc(r, tension_N, c), c.seq, ok);
  ASSERT_TRUE(ok);
  ASSERT_EQ(r.c.state(), State::kReeling);
}

TEST(Tether, ReelRefusedWhileTheLoadCellShowsTension) {
  Rig r;
  for (int i = 0; i < 50; ++i) tick_lc(r, 5.0);  // a person stands on the cable: 5 N > tether_tension_N
  OperatorCommand c = r.cmd(CommandKind::kReel);
  bool ok = true;
  EXPECT_EQ(reply(r, tick_lc(r, 5.0, c), c.seq, ok), RejectReason::kTethered);
  EXPECT_FALSE(ok);
  EXPECT_EQ(r.c.state(), State::kIdle);
  EXPECT_STREQ(reject_words(static_cast<std::uint8_t>(RejectReason::kTethered)),
               "the person is still attached (unclip the harness first)");
  // Manual Reel obeys the reel's own force bound (2.5 N is not above reel_max_tension_N = 3 N)...
  for (int i = 0; i < 10; ++i) tick_lc(r, 2.5);
  c = r.cmd(CommandKind::kManualReelStart);
  reply(r, tick_lc(r, 2.5, c), c.seq, ok);
  EXPECT_TRUE(ok);
  r.tick(r.cmd(CommandKind::kManualReelStop));
  // ... and is refused above it.
  c = r.cmd(CommandKind::kManualReelStart);
  EXPECT_EQ(reply(r, tick_lc(r, 9.0, c), c.seq, ok), RejectReason::kTethered);
  // Unclipped: the load cell reads its noise only.
  for (int i = 0; i < 10; ++i) tick_lc(r, 0.3);
  c = r.cmd(CommandKind::kReel);
  reply(r, tick_lc(r, 0.3, c), c.seq, ok);
  EXPECT_TRUE(ok);
  EXPECT_EQ(r.c.state(), State::kReeling);
}

TEST(Tether, WithoutALoadCellAShaftThatUnwindsRefusesReel) {
  Rig r;  // no load-cell samples at all
  r.omega_true = 3.0;  // someone pulls the cable out
  r.run(0.2);
  OperatorCommand c = r.cmd(CommandKind::kReel);
  bool ok = true;
  EXPECT_EQ(reply(r, r.tick(c), c.seq, ok), RejectReason::kTethered);
  r.omega_true = 0.0;
  r.run(0.3);
  c = r.cmd(CommandKind::kReel);
  reply(r, r.tick(c), c.seq, ok);
  EXPECT_TRUE(ok);
}

TEST(Tether, TensionDuringTheReelStopsIt) {
  Rig r;
  start_reel(r);
  r.omega_true = -25.13;
  for (int i = 0; i < 100; ++i) ASSERT_EQ(tick_lc(r, 0.5).state, State::kReeling);
  // the cable goes taut on a person: tension above reel_max_tension_N (3 N)
  long why = -1;
  int ticks = 0;
  for (; ticks < 200 && r.c.state() == State::kReeling; ++ticks) why = reason_to_idle(tick_lc(r, 8.0));
  EXPECT_EQ(r.c.state(), State::kIdle);
  EXPECT_EQ(why, kReasonReelTension);
  EXPECT_LE(ticks, 51) << "within supervisor.tether_window_s (0.05 s)";
  EXPECT_GE(ticks, 49);
  const ControlOutput& o = tick_lc(r, 8.0);
  EXPECT_TRUE(o.faults & kFaultTethered);
  EXPECT_EQ(o.motor_current_A, 0.0);
  EXPECT_STREQ(fault_name(kFaultTethered), "tethered");
  EXPECT_STREQ(transition_reason_name(kReasonReelTension), "reel_tension");
}

TEST(Tether, AStalledReelStopsAndTheNextReelClearsTheFault) {
  Rig r;
  start_reel(r);  // the shaft stays at rest: the cable does not come in
  long why = -1;
  int ticks = 1;
  for (; ticks < 1000 && r.c.state() == State::kReeling; ++ticks) why = reason_to_idle(r.tick());
  EXPECT_EQ(why, kReasonReelStall);
  EXPECT_NEAR(ticks * r.dt, 0.3, 0.005) << "supervisor.reel_stall_s";
  EXPECT_TRUE(r.tick().faults & kFaultTethered);
  const OperatorCommand c = r.cmd(CommandKind::kReel);
  bool ok = false;
  const ControlOutput& o = r.tick(c);
  reply(r, o, c.seq, ok);
  EXPECT_TRUE(ok);
  EXPECT_FALSE(o.faults & kFaultTethered);
}

TEST(Tether, APullAgainstTheReelStopsIt) {
  Rig r;
  start_reel(r);
  r.omega_true = -25.13;
  r.run(0.2);
  ASSERT_EQ(r.c.state(), State::kReeling);
  r.omega_true = 4.0;  // the person walks away with the cable
  long why = -1;
  for (int i = 0; i < 300 && r.c.state() == State::kReeling; ++i) why = reason_to_idle(r.tick());
  EXPECT_EQ(why, kReasonReelPulled);
}

TEST(Tether, ManualReelHasNoStallCheckButTheSameForceBound) {
  Rig r;
  OperatorCommand c = r.cmd(CommandKind::kManualReelStart);
  tick_lc(r, 0.0, c);
  ASSERT_EQ(r.c.state(), State::kManualReel);
  for (int i = 0; i < 1000; ++i) tick_lc(r, 0.5);  // shaft at rest for 1 s: the operator judges
  EXPECT_EQ(r.c.state(), State::kManualReel);
  long why = -1;
  for (int i = 0; i < 100 && r.c.state() == State::kManualReel; ++i) why = reason_to_idle(tick_lc(r, 7.0));
  EXPECT_EQ(why, kReasonReelTension);
}

TEST(Tether, TheSeedReelsRegardless) {
  Rig r(seed_behaviour_params());
  r.theta_true = 20.0;
  for (int i = 0; i < 300; ++i) tick_lc(r, 9.0);
  const OperatorCommand c = r.cmd(CommandKind::kReel);
  bool ok = false;
  reply(r, tick_lc(r, 9.0, c), c.seq, ok);
  EXPECT_TRUE(ok);
  for (int i = 0; i < 1000; ++i) tick_lc(r, 9.0);
  EXPECT_EQ(r.c.state(), State::kReeling) << "supervisor.tether_check = false: §3.3.4's reel";
}

/// The kWarning event in this output (nullptr: none).
const Event* warning(const ControlOutput& o) {
  for (int i = 0; i < o.n_events; ++i)
    if (o.events[i].kind == EventKind::kWarning) return &o.events[i];
  return nullptr;
}

TEST(MinimumForce, IsTheDeadZoneOfEq332) {
  const Params p;
  const double f_min = min_controllable_force_N(p.brake, p.spool.radius_m);
  // i(τ_0 = 0.11 N·m) = 0.016 A: τ_0 / r = 6.92 N
  EXPECT_NEAR(f_min, 0.11 / 0.0159, 0.05);
  EXPECT_GT(power_model_current_A(p.brake.gpt, f_min * p.spool.radius_m), p.brake.dead_zone_current_A);
  EXPECT_LE(power_model_current_A(p.brake.gpt, (f_min - 0.01) * p.spool.radius_m), p.brake.dead_zone_current_A);
  EXPECT_NEAR(power_model_current_A(p.brake.gpt, 5.0 * p.spool.radius_m), 0.0067, 0.0001) << "5 N asks 0.0067 A";
  Controller c(p);
  EXPECT_DOUBLE_EQ(c.min_force_N(), f_min);
  Params none = p;
  none.brake.dead_zone_current_A = 0.0;
  EXPECT_LT(min_controllable_force_N(none.brake, none.spool.radius_m), 4.0) << "eq. 3.3.2 is 0 A below ≈ 3.9 N";
}

TEST(MinimumForce, AStartBelowItIsAcceptedWithAWarning) {
  Rig r;
  OperatorCommand c = r.cmd(CommandKind::kStart, 5.0);
  const ControlOutput& o = r.tick(c);
  bool ok = false;
  reply(r, o, c.seq, ok);
  EXPECT_TRUE(ok);
  const Event* w = warning(o);
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->a, static_cast<std::uint8_t>(WarningCode::kForceBelowMinimum));
  EXPECT_EQ(w->seq, c.seq);
  EXPECT_NEAR(w->bits / 1000.0, r.c.min_force_N(), 0.001) << "the event names the minimum (mN)";
  // SetParam force_N below it warns too; 40 N does not.
  c = r.set_param(ParamId::kForce_N, 3.0);
  EXPECT_NE(warning(r.tick(c)), nullptr);
  c = r.set_param(ParamId::kForce_N, 40.0);
  EXPECT_EQ(warning(r.tick(c)), nullptr);
}

TEST(MinimumForce, ZeroAndOrdinaryForcesAreSilent) {
  for (double f : {0.0, 7.0, 56.0}) {
    Rig r;
    const ControlOutput& o = r.tick(r.cmd(CommandKind::kStart, f));
    EXPECT_EQ(r.c.state(), State::kNonResisting);
    EXPECT_EQ(warning(o), nullptr) << f << " N (0 N is the 0 % BL condition)";
  }
}

}  // namespace
}  // namespace gpt::core
