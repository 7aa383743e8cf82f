// Safety additions to Fig. 3.6 (DESIGN §9.7–§9.9): releases that ramp
// (Stop, device fault, stance bounds, switch-pattern fault), the gentle
// start, the stance bounds and the switch-pattern plausibility — and that
// the seed's behaviour stays reachable by config.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "gpt/core/brake_controller.hpp"
#include "gpt/core/gait_detector.hpp"
#include "rig.hpp"

namespace gpt::core {
namespace {

using test::kBoth;
using test::kNone;
using test::kR;
using test::kUR;
using test::Rig;

// Per-switch masks (gpt/backend/frame.hpp layout).
constexpr std::uint16_t kRMeta = 0x001, kRHeel = 0x010, kURMeta = 0x040, kURHeel = 0x400;

Params no_gentle() {
  Params p;
  p.supervisor.gentle_start_steps = 1;
  return p;
}

void start(Rig& r, double force_N = 56.0) {
  r.switches = kBoth;
  r.run(0.02);
  r.tick(r.cmd(CommandKind::kStart, force_N));
  r.run(0.01);
}

/// Everything one walking tick showed.
struct Tick {
  double t;
  bool r_air;  ///< the resisted foot is truly in the air
  ControlOutput o;
};

/// Walk `strides` strides of a healthy gait (heel strike, flat foot, heel
/// rise, toe off; §3.3.2), starting with the resisted single stance:
/// single stance `ss_s`, double support `ds_s`. `stuck` is ORed into every
/// frame (a switch stuck closed).
std::vector<Tick> walk(Rig& r, int strides, std::uint16_t stuck = 0, double ss_s = 0.45, double ds_s = 0.05,
                       std::uint16_t dead = 0) {
  std::vector<Tick> v;
  auto phase = [&](double secs, std::uint16_t early, std::uint16_t late, bool r_air) {
    const int n = static_cast<int>(std::lround(secs / r.dt));
    for (int k = 0; k < n; ++k) {
      r.switches = static_cast<std::uint16_t>(((k < n / 2 ? early : late) | stuck) & ~dead);
      const ControlOutput& o = r.tick();
      v.push_back(Tick{r.t, r_air, o});
    }
  };
  for (int s = 0; s < strides; ++s) {
    phase(ss_s, kRHeel | kRMeta, kRMeta, false);                 // resisted single stance, UR swing
    phase(ds_s, kRMeta | kURHeel, kRMeta | kURHeel, false);      // double support: UR heel strike
    phase(ss_s, kURHeel | kURMeta, kURMeta, true);               // UR single stance, resisted swing
    phase(ds_s, kURMeta | kRHeel, kURMeta | kRHeel, false);      // double support: resisted heel strike
  }
  return v;
}

double max_force_in_episode(const std::vector<Tick>& v, int episode) {
  int e = -1;
  State prev = State::kNonResisting;
  double m = 0.0;
  for (const Tick& k : v) {
    if (k.o.state == State::kResisting && prev == State::kNonResisting) ++e;
    if (e == episode) m = std::fmax(m, k.o.force_des_N);
    prev = k.o.state;
  }
  return m;
}

bool has_state_event(const ControlOutput& o, State to, std::uint32_t reason) {
  for (int i = 0; i < o.n_events; ++i) {
    const Event& e = o.events[i];
    if (e.kind == EventKind::kStateChanged && e.b == static_cast<std::uint8_t>(to) && e.bits == reason) return true;
  }
  return false;
}

TEST(GentleStart, FirstThreeResistedStepsFadeIn) {
  Rig r;
  start(r, 56.0);
  const auto v = walk(r, 5);
  EXPECT_NEAR(max_force_in_episode(v, 0), 56.0 / 3, 1e-9);
  EXPECT_NEAR(max_force_in_episode(v, 1), 2 * 56.0 / 3, 1e-9);
  EXPECT_NEAR(max_force_in_episode(v, 2), 56.0, 1e-9);
  EXPECT_NEAR(max_force_in_episode(v, 4), 56.0, 1e-9);
  // A new trial fades in again.
  r.tick(r.cmd(CommandKind::kStop));
  r.run(0.3);
  ASSERT_EQ(r.c.state(), State::kIdle);
  start(r, 56.0);
  EXPECT_NEAR(max_force_in_episode(walk(r, 1), 0), 56.0 / 3, 1e-9);
}

TEST(GentleStart, OneStepIsTheSeed) {
  Rig r(no_gentle());
  start(r, 56.0);
  EXPECT_NEAR(max_force_in_episode(walk(r, 2), 0), 56.0, 1e-9);
}

TEST(Release, StopWhileResistingRampsThenIdle) {
  Rig r(no_gentle());
  start(r);
  r.switches = kR;
  r.run(0.1);
  ASSERT_EQ(r.c.state(), State::kResisting);
  const double i0 = r.tick().brake_current_A;
  ASSERT_NEAR(i0, 0.1146, 1e-4);
  const ControlOutput& o = r.tick(r.cmd(CommandKind::kStop));
  EXPECT_EQ(o.state, State::kNonResisting);
  EXPECT_TRUE(has_state_event(o, State::kNonResisting, kReasonStopRelease));
  double prev = o.brake_current_A;
  EXPECT_NEAR(prev, i0 - i0 * 0.001 / 0.2, 1e-12);
  int ticks = 1;
  while (r.c.state() != State::kIdle && ticks < 1000) {
    const ControlOutput& k = r.tick();
    ++ticks;
    if (k.state == State::kIdle) {
      EXPECT_TRUE(has_state_event(k, State::kIdle, kReasonReleaseDone));
      EXPECT_EQ(k.brake_current_A, 0.0);
      EXPECT_EQ(k.motor_current_A, 0.0);
      break;
    }
    EXPECT_LE(prev - k.brake_current_A, i0 * 0.001 / 0.2 + 1e-12);  // linear over release_time_s
    EXPECT_LE(k.brake_current_A, prev);
    EXPECT_NEAR(k.motor_current_A, 0.75, 1e-12);  // friction compensation continues
    prev = k.brake_current_A;
  }
  EXPECT_EQ(ticks, 201);  // 0.2 s of release, then Idle
  EXPECT_EQ(prev, 0.0);
}

TEST(Release, StopWithReleaseTimeZeroIsTheSeed) {
  Params p = no_gentle();
  p.brake.release_time_s = 0.0;
  Rig r(p);
  start(r);
  r.switches = kR;
  r.run(0.1);
  const ControlOutput& o = r.tick(r.cmd(CommandKind::kStop));
  EXPECT_EQ(o.state, State::kIdle);
  EXPECT_EQ(o.brake_current_A, 0.0);
}

TEST(Release, StopWithBrakeOffIsImmediate) {
  Rig r;
  start(r);
  const ControlOutput& o = r.tick(r.cmd(CommandKind::kStop));
  EXPECT_EQ(o.state, State::kIdle);
}

TEST(Release, DeviceFaultWhileResistingReleasesWithMotorOff) {
  Rig r(no_gentle());
  start(r);
  r.switches = kR;
  r.run(0.1);
  const double i0 = r.tick().brake_current_A;
  r.t += r.dt;
  SensorFrame f = r.frame();
  f.backend_flags = kBackendDeviceFault;
  const ControlOutput& o = r.c.step(f, OperatorCommand{}, r.dt);
  EXPECT_EQ(o.state, State::kNonResisting);
  EXPECT_TRUE(has_state_event(o, State::kNonResisting, kReasonDeviceFault));
  EXPECT_GT(o.brake_current_A, 0.99 * i0);
  EXPECT_EQ(o.motor_current_A, 0.0);
  EXPECT_TRUE(o.faults & kFaultBackend);
  OperatorCommand c = r.cmd(CommandKind::kStart, 28.0);
  bool acc = true;
  int ticks = 1;
  for (int k = 0; k < 250 && r.c.state() != State::kIdle; ++k, ++ticks) {
    r.t += r.dt;
    f = r.frame();
    f.backend_flags = kBackendDeviceFault;
    const ControlOutput& x = r.c.step(f, k == 5 ? c : OperatorCommand{}, r.dt);
    if (k == 5) test::command_events(x, c.seq, &acc);
    EXPECT_EQ(x.motor_current_A, 0.0);
  }
  EXPECT_FALSE(acc) << "nothing may start while a device is down";
  EXPECT_EQ(r.c.state(), State::kIdle);
  EXPECT_EQ(ticks, 201);  // 0.2 s of release, then Idle
}

TEST(StanceBound, DoubleSupportWithoutHistoryReleasesAtTheCap) {
  Rig r(no_gentle());
  start(r);
  r.switches = kR;
  r.run(0.3);
  r.switches = kBoth;  // the person stops with both feet down
  const double t0 = r.t;
  double released = -1.0;
  for (int k = 0; k < 2000 && released < 0; ++k) {
    const ControlOutput& o = r.tick();
    if (o.state == State::kNonResisting) {
      released = r.t;
      EXPECT_TRUE(has_state_event(o, State::kNonResisting, kReasonDoubleSupportBound));
      EXPECT_GT(o.brake_current_A, 0.1);  // released over 0.2 s, not dropped
    }
  }
  EXPECT_NEAR(released - t0, 0.5, 0.0015);
  EXPECT_EQ(r.run(0.25).brake_current_A, 0.0);
  EXPECT_EQ(r.run(1.0).state, State::kNonResisting);  // standing: no new resistance
}

TEST(StanceBound, DoubleSupportBoundLearnsThePersonsStrides) {
  Rig r(no_gentle());
  start(r);
  walk(r, 4);  // double support 50 ms: bound = max(0.15, 1.5 × 0.05) = 0.15 s
  r.switches = kRMeta;
  r.run(0.3);
  ASSERT_EQ(r.c.state(), State::kResisting);
  r.switches = kRMeta | kURHeel;
  const double t0 = r.t;
  while (r.c.state() == State::kResisting && r.t - t0 < 1.0) r.tick();
  EXPECT_NEAR(r.t - t0, 0.15, 0.0015);
}

TEST(StanceBound, SingleStanceReleasesAndWaitsForTheGait) {
  Rig r(no_gentle());
  start(r);
  walk(r, 4);  // single stance 0.45 s: bound = 1.5 × 0.45 = 0.675 s
  r.switches = kRMeta;  // standing on the resisted leg
  const double t0 = r.t;
  while (r.c.state() != State::kResisting && r.t - t0 < 0.1) r.tick();
  const double t1 = r.t;
  while (r.c.state() == State::kResisting && r.t - t0 < 3.0) r.tick();
  EXPECT_NEAR(r.t - t1, 0.675, 0.003);
  EXPECT_EQ(r.run(1.0).state, State::kNonResisting) << "not re-entered while the pattern stays Ron·URoff";
  walk(r, 1);
  EXPECT_EQ(r.c.state(), State::kNonResisting);
  r.switches = kRMeta;
  EXPECT_EQ(r.run(0.05).state, State::kResisting) << "a new single stance is resisted again";
}

TEST(SwitchPattern, StuckHeelNeverResistsTheLiftedFoot) {
  Rig r;
  start(r);
  walk(r, 3);  // fade-in done
  const auto v = walk(r, 4, kRHeel);
  double fault_t = -1.0;
  for (const Tick& k : v) {
    EXPECT_FALSE(k.r_air && k.o.brake_current_A > 0.0) << "brake on the lifted foot at t " << k.t;
    if (fault_t < 0.0 && (k.o.faults & kFaultSwitchPattern)) fault_t = k.t;
  }
  ASSERT_GT(fault_t, 0.0);
  EXPECT_LE(fault_t - v.front().t, 0.5) << "raised at the first resisted toe-off";
  // While the fault is raised nothing is resisted.
  int resisting_after_fault = 0;
  for (const Tick& k : v)
    if (k.t > fault_t && k.o.state == State::kResisting) ++resisting_after_fault;
  EXPECT_EQ(resisting_after_fault, 0);
  // Free again: resistance resumes after gait.plausible_strides = 2 clean strides.
  const auto w = walk(r, 4);
  double cleared = -1.0, resumed = -1.0;
  for (const Tick& k : w) {
    if (cleared < 0.0 && !(k.o.faults & kFaultSwitchPattern)) cleared = k.t;
    if (cleared > 0.0 && resumed < 0.0 && k.o.state == State::kResisting) resumed = k.t;
  }
  EXPECT_GT(cleared - w.front().t, 1.9);
  EXPECT_LT(cleared - w.front().t, 3.1);
  EXPECT_GT(resumed, cleared);
}

TEST(SwitchPattern, StuckHeelWithoutThePlausibilityCheckIsTheSeed) {
  Params p;
  p.gait.check_plausibility = false;
  p.supervisor.double_support_cap_s = 3600.0;
  p.supervisor.double_support_min_s = 3600.0;
  Rig r(p);
  start(r);
  walk(r, 3);
  int lifted_ticks = 0;
  for (const Tick& k : walk(r, 2, kRHeel)) lifted_ticks += (k.r_air && k.o.brake_current_A > 0.0) ? 1 : 0;
  EXPECT_GT(lifted_ticks, 400) << "Fig. 3.6 as printed resists the lifted foot";
}

TEST(SwitchPattern, StuckToeIsRaisedWithinTwoStrides) {
  Rig r;
  start(r);
  walk(r, 3);
  const auto v = walk(r, 3, kRMeta);
  double fault_t = -1.0, lifted_s = 0.0;
  for (const Tick& k : v) {
    if (fault_t < 0.0 && (k.o.faults & kFaultSwitchPattern)) fault_t = k.t;
    if (k.r_air && k.o.brake_current_A > 0.0) lifted_s += r.dt;
  }
  ASSERT_GT(fault_t, 0.0);
  EXPECT_LE(fault_t - v.front().t, 2 * 1.0 + 1e-9) << "within two strides (1.0 s each here)";
  // The double-support bound (0.15 s from the unresisted heel strike) and the
  // 0.2 s release limit the lifted foot's resistance before the fault.
  EXPECT_LE(lifted_s, 2 * (0.15 - 0.05 + 0.2) + 0.01);
}

TEST(SwitchPattern, DeadUnresistedFootIsRaised) {
  Rig r;
  start(r);
  walk(r, 2);
  // Every unresisted switch dead: the unresisted foot always reads off.
  std::vector<Tick> v;
  for (int s = 0; s < 3; ++s) {
    for (auto [secs, m] : {std::pair{0.5, kRMeta}, std::pair{0.5, kNone}}) {
      const int n = static_cast<int>(std::lround(secs / r.dt));
      for (int k = 0; k < n; ++k) {
        r.switches = m;
        v.push_back(Tick{r.t, m == kNone, r.tick()});
      }
    }
  }
  double fault_t = -1.0;
  for (const Tick& k : v)
    if (fault_t < 0.0 && (k.o.faults & kFaultSwitchPattern)) fault_t = k.t;
  ASSERT_GT(fault_t, 0.0);
  EXPECT_LE(fault_t - v.front().t, 2.1);
  EXPECT_NE(v.back().o.state, State::kResisting);
}

// One heel switch of either shoe dies after it has worked: the other
// switches of that shoe still give Ron/URon, but the dead one stays open
// while the other foot strikes the ground (gait.dead_switch_strides = 2):
// kFaultSwitchPattern within two strides, naming the switch, no resistance
// until it works again and gait.plausible_strides clean strides have passed.
TEST(SwitchPattern, ADeadSwitchOfEitherShoeIsRaisedWithinTwoStridesAndNamed) {
  for (const std::uint16_t dead : {kRHeel, kURHeel}) {
    SCOPED_TRACE(dead == kRHeel ? "resisted heel" : "unresisted heel");
    Rig r;
    start(r);
    const auto healthy = walk(r, 4);
    for (const Tick& k : healthy) ASSERT_EQ(k.o.faults & kFaultSwitchPattern, 0u) << "healthy gait at t " << k.t;
    const auto v = walk(r, 4, 0, 0.45, 0.05, dead);
    double fault_t = -1.0;
    std::uint32_t named = 0, rule = 0;
    int resisting_after = 0;
    for (const Tick& k : v) {
      for (int e = 0; e < k.o.n_events; ++e) {
        const Event& ev = k.o.events[e];
        if (ev.kind == EventKind::kFaultRaised && (ev.bits & kFaultSwitchPattern) != 0 && fault_t < 0.0) {
          fault_t = k.t;
          named = ev.seq;
          rule = ev.a;
        }
      }
      if (fault_t > 0.0 && k.t > fault_t + 0.25 && k.o.state == State::kResisting) ++resisting_after;
    }
    ASSERT_GT(fault_t, 0.0) << "a dead switch was not raised";
    EXPECT_LE(fault_t - v.front().t, 2 * 1.0 + 1e-9) << "within two strides (1.0 s each here)";
    EXPECT_EQ(named, dead) << "the event names the dead switch";
    EXPECT_NE(rule & kViolationDeadSwitch, 0u);
    EXPECT_TRUE(v.back().o.faults & kFaultSwitchPattern) << "it stays raised while the switch is dead";
    EXPECT_EQ(resisting_after, 0) << "no resistance while a switch is dead";
    char names[32];
    switch_names(static_cast<std::uint16_t>(named), names, sizeof names);
    EXPECT_STREQ(names, dead == kRHeel ? "R-H1" : "U-H1");
    // Repaired: cleared after gait.plausible_strides clean strides, resistance resumes.
    const auto w = walk(r, 5);
    double cleared = -1.0, resumed = -1.0;
    for (const Tick& k : w) {
      if (cleared < 0.0 && !(k.o.faults & kFaultSwitchPattern)) cleared = k.t;
      if (cleared > 0.0 && resumed < 0.0 && k.o.state == State::kResisting) resumed = k.t;
    }
    EXPECT_GT(cleared, 0.0);
    EXPECT_LT(cleared - w.front().t, 3.1);
    EXPECT_GT(resumed, cleared);
  }
}

TEST(SwitchPattern, ASwitchNeverSeenWorkingIsNotADeadSwitch) {
  // The walker closes only M1 and H1 of each shoe: M2..M4 and H2 never close
  // (not fitted, or dead from power-on); the gait is detected from the others.
  Rig r;
  start(r);
  int resisting = 0;
  for (const Tick& k : walk(r, 6)) {
    ASSERT_EQ(k.o.faults & kFaultSwitchPattern, 0u) << "t " << k.t;
    resisting += k.o.state == State::kResisting ? 1 : 0;
  }
  EXPECT_GT(resisting, 6 * 400) << "every resisted single stance resisted";
}

TEST(SwitchPattern, TheDeadSwitchRuleCanBeTurnedOff) {
  Params p;
  p.gait.dead_switch_strides = 0;
  Rig r(p);
  start(r);
  walk(r, 3);
  // The resisted heel dies; its toes still give Ron in order: no violation.
  for (const Tick& k : walk(r, 4, 0, 0.45, 0.05, kRHeel)) ASSERT_EQ(k.o.faults & kFaultSwitchPattern, 0u) << k.t;
}

TEST(StanceBound, AnEpisodeEndsEvenWhenItsPhasesKeepChanging) {
  // The resisted foot never lifts while the other one steps: the pattern
  // check would raise kFaultSwitchPattern at the second unresisted toe-off
  // (SwitchPattern.StuckToeIsRaisedWithinTwoStrides); switched off here so
  // that the episode bound alone is seen.
  Params p = no_gentle();
  p.gait.check_plausibility = false;
  Rig r(p);
  start(r);
  r.switches = kR;
  r.run(0.02);
  ASSERT_EQ(r.c.state(), State::kResisting);
  // Single stance and double support alternating, each well inside its own
  // bound (0.4 s < 1.0 s cap, 0.2 s < 0.5 s cap): the episode still ends at
  // single_stance_cap_s + double_support_cap_s = 1.5 s.
  const double t0 = r.t;
  bool released = false;
  for (int k = 0; k < 10 && !released; ++k) {
    for (auto [secs, m] : {std::pair{0.4, kR}, std::pair{0.2, kBoth}}) {
      r.switches = m;
      for (int i = 0; i < static_cast<int>(std::lround(secs / r.dt)); ++i) {
        const ControlOutput& o = r.tick();
        if (!released && o.state == State::kNonResisting) {
          released = true;
          EXPECT_TRUE(has_state_event(o, State::kNonResisting, kReasonEpisodeBound));
          EXPECT_NEAR(r.t - t0, 1.5 - 0.02, 0.003);
        }
      }
    }
  }
  EXPECT_TRUE(released);
}

}  // namespace
}  // namespace gpt::core
