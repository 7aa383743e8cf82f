// The recoil release (kReasonRecoil, docs/safety.md): while Resisting with the
// shaft standing, the cable's length is fixed, so a load cell that falls from
// its peak means the pelvis moves back towards the device — the cable the
// person stretched is pulling them back. Before that, with
// supervisor.recoil_still_rise_N > 0 (off in the shipped configurations), a person who has
// stopped against the held brake (the shaft slow, the tension no longer
// rising) is released: the next thing the cable does is pull them back. The
// brake lets go over brake.release_time_s (DESIGN §9.8), or
// supervisor.recoil_release_time_s when that is ≥ 0.
#include <gtest/gtest.h>

#include "gpt/core/controller.hpp"
#include "rig.hpp"

namespace gpt::core {
namespace {

using test::Rig;
using test::tick_lc;

/// The reason of a state change to `to` in this output (-1: none).
long reason_to(const ControlOutput& o, State to) {
  for (int i = 0; i < o.n_events; ++i) {
    const Event& e = o.events[i];
    if (e.kind == EventKind::kStateChanged && e.b == static_cast<std::uint8_t>(to)) return e.bits;
  }
  return -1;
}

/// Start while walking away in double support, then the resisted single
/// stance (Ron·URoff): Resisting, the shaft paying out at `omega` rad/s.
void enter_resisting(Rig& r, double omega = 2.0) {
  r.switches = test::kBoth;
  r.omega_true = 2.0;
  for (int i = 0; i < 100; ++i) tick_lc(r, 3.0);
  tick_lc(r, 3.0, r.cmd(CommandKind::kStart, 56.0));
  ASSERT_EQ(r.c.state(), State::kNonResisting);
  r.switches = test::kR;
  r.omega_true = omega;
  tick_lc(r, 3.0);
  ASSERT_EQ(r.c.state(), State::kResisting);
}

/// Ticks the load cell along `tension(i)` for `n` ticks; the first tick that
/// left Resisting (-1: none) and its reason.
template <class F>
int hold(Rig& r, int n, F tension, long* reason = nullptr) {
  for (int i = 0; i < n; ++i) {
    const ControlOutput& o = tick_lc(r, tension(i));
    if (o.state != State::kResisting) {
      if (reason) *reason = reason_to(o, o.state);
      return i;
    }
  }
  return -1;
}

/// A small deterministic load-cell noise, within ±0.5 N (the plant's is
/// 0.3 N rms, §2.2.2).
double noise(int i) { return 0.5 * std::sin(1.7 * i) * std::cos(0.37 * i); }

TEST(Recoil, TensionFallingWithTheShaftStandingReleasesTheBrake) {
  Rig r;
  const SupervisorParams& s = r.p.supervisor;
  enter_resisting(r, 0.0);  // the brake holds: the shaft stands
  // The person pushes on (tension up to 60 N over 0.2 s), stops, and sways
  // back: the tension falls at 100 N/s.
  EXPECT_EQ(hold(r, 200, [](int i) { return 10.0 + 0.25 * i; }), -1) << "a rising tension is the person pushing on";
  long reason = -1;
  const int k = hold(r, 200, [](int i) { return 60.0 - 0.1 * i; }, &reason);
  ASSERT_GE(k, 0) << "the held cable pulling the person back must release the brake";
  // 3 N at 0.1 N per tick: the 30th tick of the fall (the first is 60 N).
  EXPECT_NEAR(k, s.recoil_drop_N / 0.1, 1.0);
  EXPECT_EQ(reason, static_cast<long>(kReasonRecoil));
  EXPECT_STREQ(transition_reason_name(kReasonRecoil), "recoil");
  EXPECT_EQ(r.c.state(), State::kNonResisting);
  // Released over brake.release_time_s (DESIGN §9.8), not dropped at once,
  // and no new episode while the gait has not moved on (still Ron·URoff).
  const double i0 = tick_lc(r, 50.0).brake_current_A;
  EXPECT_GT(i0, 0.0) << "the release ramps";
  r.run(r.p.brake.release_time_s - 0.02);
  EXPECT_GT(tick_lc(r, 40.0).brake_current_A, 0.0) << "still ramping";
  r.run(0.03);
  EXPECT_EQ(tick_lc(r, 30.0).brake_current_A, 0.0) << "released within brake.release_time_s";
  r.run(0.05);
  const ControlOutput& o = tick_lc(r, 20.0);
  EXPECT_EQ(o.state, State::kNonResisting) << "latched until the gait moves on";
  EXPECT_EQ(o.brake_current_A, 0.0);
  EXPECT_EQ(o.faults, 0u) << "a release, not a fault";
  // The gait moves on (the resisted foot lifts, then lands): resistance again.
  r.switches = test::kUR;
  r.omega_true = 2.0;
  for (int i = 0; i < 50; ++i) tick_lc(r, 3.0);
  r.switches = test::kR;
  tick_lc(r, 3.0);
  EXPECT_EQ(r.c.state(), State::kResisting);
}

TEST(Recoil, RisingOrNoisyTensionAndAShaftThatTurnsAreNotARecoil) {
  Rig r;
  const double drop = r.p.supervisor.recoil_drop_N;
  enter_resisting(r, 0.0);
  // Held at 40 N with noise: peak − reading stays below 1 N.
  EXPECT_EQ(hold(r, 300, [](int i) { return 40.0 + noise(i); }), -1);
  // The brake slips (the shaft pays out at 2 rad/s) while the tension falls
  // by 10 N: the cable is paying out, not pulling the person back.
  r.omega_true = 2.0;
  EXPECT_EQ(hold(r, 100, [](int i) { return 40.0 - 0.1 * i; }), -1);
  // The shaft stands again at 30 N: the peak starts afresh from there, so a
  // fall just short of the drop does not count ...
  r.omega_true = 0.0;
  EXPECT_EQ(hold(r, 100, [](int) { return 30.0; }), -1);  // the speed estimate settles to 0
  EXPECT_EQ(hold(r, 100, [&](int i) { return 30.0 - (drop - 0.5) * i / 99.0; }), -1);
  // ... and the full drop does.
  long reason = -1;
  EXPECT_GE(hold(r, 20, [&](int) { return 30.0 - drop - 0.1; }, &reason), 0);
  EXPECT_EQ(reason, static_cast<long>(kReasonRecoil));
}

TEST(Recoil, NeedsAFreshLoadCellAndEncoder) {
  {
    Rig r;
    enter_resisting(r, 0.0);
    hold(r, 50, [](int) { return 50.0; });
    // The load cell goes silent: its last reading is not used.
    r.run(0.2);
    EXPECT_EQ(r.c.state(), State::kResisting);
  }
  {
    Rig r;
    enter_resisting(r, 0.0);
    hold(r, 50, [](int) { return 50.0; });
    r.encoder_alive = false;  // a stale encoder cannot say the shaft stands
    r.run(0.15);
    long reason = -1;
    hold(r, 100, [](int i) { return 50.0 - 0.2 * i; }, &reason);
    EXPECT_NE(reason, static_cast<long>(kReasonRecoil));
  }
}

/// The stop-ahead rule on, releasing over 50 ms (off by default; docs/safety.md).
Params still_params() {
  Params p;
  p.supervisor.recoil_still_rise_N = 4.0;
  p.supervisor.recoil_release_time_s = 0.05;
  return p;
}

TEST(Recoil, APositiveReleaseTimeReplacesTheBrakesReleaseTime) {
  Params p = still_params();
  ASSERT_LT(p.supervisor.recoil_release_time_s + 0.03, p.brake.release_time_s);
  Rig r(p);
  enter_resisting(r, 0.0);
  hold(r, 100, [](int i) { return 10.0 + 0.5 * i; });
  ASSERT_GE(hold(r, 200, [](int i) { return 60.0 - 0.1 * i; }), 0);
  r.run(p.supervisor.recoil_release_time_s - 0.02);
  EXPECT_GT(tick_lc(r, 40.0).brake_current_A, 0.0) << "a ramp (DESIGN §9.8), not a step";
  r.run(0.03);
  EXPECT_EQ(tick_lc(r, 30.0).brake_current_A, 0.0) << "released within supervisor.recoil_release_time_s";
}

/// Walked into the resisted stance: the shaft paid out at walking speed
/// (30 rad/s ≈ 0.48 m/s of cable) with the brake on, then stands while the
/// stretched cable's tension rises from 20 N at `rise_N_per_tick`.
void walk_in_then_stand(Rig& r, int stand_ticks, double rise_N_per_tick) {
  enter_resisting(r, 30.0);
  for (int i = 0; i < 20; ++i) tick_lc(r, 20.0);
  ASSERT_EQ(r.c.state(), State::kResisting);
  r.omega_true = 0.0;
  ASSERT_EQ(hold(r, stand_ticks, [&](int i) { return 20.0 + rise_N_per_tick * i; }), -1)
      << "a tension rising with the shaft standing is the person moving on";
}

TEST(Recoil, APersonWhoStopsAgainstTheBrakeIsReleasedBeforeTheCablePullsThemBack) {
  Rig r(still_params());
  const SupervisorParams& s = r.p.supervisor;
  // 0.3 N per tick: 12 N in recoil_still_s (40 ms), the pelvis still moving.
  walk_in_then_stand(r, 150, 0.3);
  // The pelvis stops: the tension stays (load-cell noise only), nothing
  // falls yet, so the drop alone would wait. The stop releases it.
  const double held_N = 20.0 + 0.3 * 149;
  long reason = -1;
  const int k = hold(r, 300, [&](int i) { return held_N + noise(i); }, &reason);
  ASSERT_GE(k, 0) << "a person standing against the held brake is released";
  EXPECT_EQ(reason, static_cast<long>(kReasonRecoil));
  EXPECT_NEAR(k * 1e-3, s.recoil_still_s, 0.005) << "after recoil_still_s without a rise of recoil_still_rise_N";
  r.run(s.recoil_release_time_s + 0.01);
  const ControlOutput& o = tick_lc(r, held_N);
  EXPECT_EQ(o.brake_current_A, 0.0) << "released within supervisor.recoil_release_time_s";
  EXPECT_EQ(o.faults, 0u) << "a release, not a fault";
}

TEST(Recoil, AStartFromStandingAndAPersonMovingOnAreNotAStop) {
  {
    // From standing: the first resisted step creeps the shaft out (2 rad/s)
    // under a flat tension; the rule was never armed.
    Rig r(still_params());
    enter_resisting(r, 0.0);
    EXPECT_EQ(hold(r, 300, [](int i) { return 20.0 + noise(i); }), -1);
    r.omega_true = 2.0;
    EXPECT_EQ(hold(r, 300, [](int i) { return 20.0 + noise(i); }), -1);
  }
  {
    // Walked in, and the shaft still pays out faster than
    // recoil_still_speed_rad_s at a flat tension: the brake slips as it should.
    Rig r(still_params());
    enter_resisting(r, 30.0);
    r.omega_true = 2.0 * r.p.supervisor.recoil_still_speed_rad_s;
    EXPECT_EQ(hold(r, 300, [](int i) { return 50.0 + noise(i); }), -1);
  }
  {
    // Walked in, the shaft stands and the tension rises by more than
    // recoil_still_rise_N in every recoil_still_s: moving on.
    Rig r(still_params());
    const SupervisorParams& s = r.p.supervisor;
    const double per_tick = 1.5 * s.recoil_still_rise_N / (s.recoil_still_s * 1e3);
    walk_in_then_stand(r, 400, per_tick);
  }
  {
    // Walked in and stopped, with the rule off (the default): only the drop.
    Rig r;
    ASSERT_EQ(r.p.supervisor.recoil_still_rise_N, 0.0);
    walk_in_then_stand(r, 150, 0.3);
    EXPECT_EQ(hold(r, 300, [](int i) { return 64.7 + noise(i); }), -1);
  }
}

TEST(Recoil, OffInTheSeedAndWithZeroDrop) {
  EXPECT_EQ(seed_behaviour_params().supervisor.recoil_drop_N, 0.0) << "Fig. 3.6 holds the brake until Roff";
  Params p;
  p.supervisor.recoil_drop_N = 0.0;
  Rig r(p);
  enter_resisting(r, 0.0);
  hold(r, 100, [](int i) { return 10.0 + 0.5 * i; });
  EXPECT_EQ(hold(r, 300, [](int i) { return 60.0 - 0.15 * i; }), -1);
}

}  // namespace
}  // namespace gpt::core
