// The free-phase pull check (kFaultFreePull, docs/safety.md): with the brake
// off, a load cell that stays above supervisor.free_pull_N ends the trial —
// the pull a motor driving the reel way makes on a person who walks away,
// which the §3.3.4 speed check cannot see while the shaft still pays out.
#include <gtest/gtest.h>

#include "gpt/core/controller.hpp"
#include "rig.hpp"

namespace gpt::core {
namespace {

using test::Rig;
using test::reason_to_idle;
using test::tick_lc;

/// Walking away (shaft paying out) in double support, so NonResisting stays
/// NonResisting; Start at the returned time.
double start_walking(Rig& r) {
  r.switches = test::kBoth;
  r.omega_true = 2.0;
  for (int i = 0; i < 100; ++i) tick_lc(r, 3.0);
  tick_lc(r, 3.0, r.cmd(CommandKind::kStart, 56.0));
  EXPECT_EQ(r.c.state(), State::kNonResisting);
  return r.t;
}

/// Ticks with `tension_N` until the state leaves NonResisting or `secs` pass;
/// the time it left (-1: it did not) and the reason.
double pull_until_idle(Rig& r, double tension_N, double secs, long* reason = nullptr) {
  const double t_end = r.t + secs;
  while (r.t < t_end) {
    const ControlOutput& o = tick_lc(r, tension_N);
    if (o.state != State::kNonResisting) {
      if (reason) *reason = reason_to_idle(o);
      return r.t;
    }
  }
  return -1.0;
}

TEST(FreePull, APullHeldWithTheBrakeOffEndsTheTrial) {
  Rig r;
  const SupervisorParams& s = r.p.supervisor;
  const double t0 = start_walking(r);
  long reason = -1;
  const double t_idle = pull_until_idle(r, s.free_pull_N + 6.0, 2.0, &reason);
  ASSERT_GT(t_idle, 0.0) << "a pull held with the brake off must end the trial";
  // The brake was off from Start: settle, then the window.
  EXPECT_NEAR(t_idle - t0, s.free_pull_settle_s + s.free_pull_window_s, 2.5 * r.dt);
  EXPECT_EQ(reason, static_cast<long>(kReasonFreePull));
  EXPECT_EQ(r.c.state(), State::kIdle);
  const ControlOutput& o = tick_lc(r, 20.0);
  EXPECT_NE(o.faults & kFaultFreePull, 0u);
  EXPECT_EQ(o.brake_current_A, 0.0);
  EXPECT_EQ(o.motor_current_A, 0.0) << "Idle: the motor is off";
  EXPECT_STREQ(fault_name(kFaultFreePull), "free_pull");
  EXPECT_STREQ(transition_reason_name(kReasonFreePull), "free_pull");
  // The next Start clears it.
  tick_lc(r, 3.0, r.cmd(CommandKind::kStart, 56.0));
  const ControlOutput& o2 = tick_lc(r, 3.0);
  EXPECT_EQ(o2.state, State::kNonResisting);
  EXPECT_EQ(o2.faults & kFaultFreePull, 0u);
}

TEST(FreePull, DragBelowTheBoundAndShortJerksAreNotAPull) {
  Rig r;
  const double bound = r.p.supervisor.free_pull_N;
  start_walking(r);
  EXPECT_LT(pull_until_idle(r, bound - 0.5, 3.0), 0.0) << "drag just below the bound";
  // The cable snapping taut, 50 ms above the bound every 0.2 s.
  for (int k = 0; k < 10; ++k) {
    EXPECT_LT(pull_until_idle(r, bound + 20.0, 0.05), 0.0);
    EXPECT_LT(pull_until_idle(r, bound - 4.0, 0.15), 0.0);
  }
  EXPECT_EQ(r.c.state(), State::kNonResisting);
  EXPECT_EQ(tick_lc(r, 0.0).faults & kFaultFreePull, 0u);
}

TEST(FreePull, CountsOnlyOnceTheBrakeHasSettled) {
  Rig r;
  const SupervisorParams& s = r.p.supervisor;
  start_walking(r);
  // A resisted step: Ron·URoff, then the resisted foot lifts (Roff·URon).
  r.switches = test::kR;
  for (int i = 0; i < 400; ++i) tick_lc(r, 60.0);
  ASSERT_EQ(r.c.state(), State::kResisting);
  r.switches = test::kUR;
  tick_lc(r, 40.0);
  ASSERT_EQ(r.c.state(), State::kNonResisting);
  const double t_off = r.t;
  // The brake's field still holds 20 N after the step: not a pull until settled.
  const double t_idle = pull_until_idle(r, s.free_pull_N + 6.0, 2.0);
  ASSERT_GT(t_idle, 0.0);
  EXPECT_GE(t_idle - t_off, s.free_pull_settle_s + s.free_pull_window_s - 2.5 * r.dt);
  EXPECT_LE(t_idle - t_off, s.free_pull_settle_s + s.free_pull_window_s + 2.5 * r.dt);
}

TEST(FreePull, NeedsALoadCellAndCanBeTurnedOff) {
  {
    Rig r;  // no load-cell samples: the check cannot run
    r.switches = test::kBoth;
    r.omega_true = 2.0;
    r.tick(r.cmd(CommandKind::kStart, 56.0));
    r.run(2.0);
    EXPECT_EQ(r.c.state(), State::kNonResisting);
  }
  {
    Params p;
    p.supervisor.free_pull_N = 0.0;  // off: the seed (§3.3.4)
    Rig r(p);
    start_walking(r);
    EXPECT_LT(pull_until_idle(r, 80.0, 2.0), 0.0);
  }
  {
    Params p = seed_behaviour_params();
    EXPECT_EQ(p.supervisor.free_pull_N, 0.0) << "the seed's behaviour has no free-phase pull check";
  }
}

TEST(FreePull, StaleLoadCellSamplesDoNotCount) {
  Rig r;
  start_walking(r);
  // One 30 N sample, then the load cell goes silent: older than
  // load_cell_timeout_s it is not used.
  tick_lc(r, 30.0);
  r.run(2.0);
  EXPECT_EQ(r.c.state(), State::kNonResisting);
}

}  // namespace
}  // namespace gpt::core
