// Safe under faults, through the shipped loop (Session + virtual plant):
// what the person on the cable feels — true tension, pelvis speed, brake
// applied while the resisted foot is in the air — with the seed's core
// (seed_params(): Fig. 3.6 as printed) and with the shipped defaults, on the
// shipped fault scenarios config/scenarios/fault-*.yaml (DESIGN §9.7–§9.9).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "gpt/core/types.hpp"
#include "gpt/plant/scenario.hpp"
#include "analysis.hpp"
#include "safety_metrics.hpp"

using namespace gpt::plant;
using namespace gpt::plant::test;
namespace core = gpt::core;

namespace {

Scenario load(const char* file) { return load_scenario(std::string(GPT_SOURCE_DIR) + "/config/scenarios/" + file); }

/// First sample time at or after t0 with pred true (−1: none).
template <class Pred>
double first_time(const std::vector<Sample>& s, double t0, Pred pred) {
  for (const Sample& a : s)
    if (a.t_s >= t0 && pred(a)) return a.t_s;
  return -1.0;
}

// DESIGN §9.8: Stop inside a resisted step at 140 N releases the brake over
// brake.release_time_s; the person leaning into the cable is not thrown.
TEST(SafetyRelease, StopAtPeakIsRamped) {
  const Scenario s = load("fault-stop-at-peak.yaml");
  const double t_stop = 5.2;
  const RunResult seed = run_closed_loop(s, seed_params(), 8.0);
  const RunResult ship = run_closed_loop(s, shipped_params(), 8.0);
  const ReleaseFigures a = release_figures(seed.samples, t_stop);
  const ReleaseFigures b = release_figures(ship.samples, t_stop);
  print("stop@5.2 seed", a);
  print("stop@5.2 shipped", b);
  ASSERT_GT(a.tension_before_N, 150.0) << "the Stop must fall inside a full-force resisted step";
  ASSERT_GT(b.tension_before_N, 150.0) << "the Stop must fall inside a full-force resisted step (after the gentle start)";
  EXPECT_GT(a.max_fall_N_per_ms, 3.0) << "the seed's Stop drops the brake in one tick";
  EXPECT_LE(b.max_fall_N_per_ms, 1.5) << "released over 0.2 s: the tension falls at most 1.5 N/ms";
  EXPECT_LT(b.peak_shaft_speed_rad_s, 0.8 * a.peak_shaft_speed_rad_s) << "the spool does not whip";
  EXPECT_GE(b.brake_zero_after_s, 0.18);
  EXPECT_LE(b.brake_zero_after_s, 0.21);
  // The release is part of the trial: Idle (the trial's end) only once the brake is at 0 A.
  const double idle = first_time(ship.samples, t_stop, [](const Sample& x) { return x.state == core::State::kIdle; });
  ASSERT_GT(idle, 0.0);
  EXPECT_GE(idle, t_stop + 0.19);
  for (const Sample& x : ship.samples) {
    if (x.t_s >= idle) {
      EXPECT_EQ(x.brake_cmd_A, 0.0) << "t " << x.t_s;
      EXPECT_EQ(x.state, core::State::kIdle) << "t " << x.t_s;
    }
    if (x.t_s >= t_stop && x.t_s < idle) {
      EXPECT_EQ(x.state, core::State::kNonResisting) << "t " << x.t_s;
      EXPECT_GT(x.motor_cmd_A, 0.0) << "friction compensation continues while the cable pays out, t " << x.t_s;
    }
  }
}

// DESIGN §9.8 gentle start: at 140 N the seed's first resisted step pushes
// the person back; the shipped core fades the first three steps in.
TEST(SafetyGentleStart, FirstStepsFadeIn) {
  const Scenario s = load("fault-stop-at-peak.yaml");
  const auto a = episodes(run_closed_loop(s, seed_params(), 5.1).samples);
  const auto b = episodes(run_closed_loop(s, shipped_params(), 5.1).samples);
  ASSERT_GE(a.size(), 4u);
  ASSERT_GE(b.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    std::printf("[gentle] step %zu: seed peak %.1f N travel %.3f m vmin %.3f m/s | shipped peak %.1f N travel %.3f m vmin %.3f m/s\n",
                i + 1, a[i].peak_tension_N, a[i].pelvis_travel_m, a[i].min_pelvis_v_m_s, b[i].peak_tension_N,
                b[i].pelvis_travel_m, b[i].min_pelvis_v_m_s);
  }
  EXPECT_LT(b[0].peak_tension_N, 0.6 * a[0].peak_tension_N);
  EXPECT_LT(b[0].peak_tension_N, b[1].peak_tension_N);
  EXPECT_LT(b[1].peak_tension_N, b[2].peak_tension_N);
  EXPECT_NEAR(b[3].peak_tension_N, a[3].peak_tension_N, 0.1 * a[3].peak_tension_N) << "full force from step 3 on";
  EXPECT_LT(a[0].min_pelvis_v_m_s, -0.1) << "the seed's first step pushes the person back";
  EXPECT_GT(b[0].min_pelvis_v_m_s, a[0].min_pelvis_v_m_s + 0.05);
}

// DESIGN §9.7: the person stops with the resisted foot down. The seed holds
// the brake until Stop; the shipped core releases it within the double-support bound.
TEST(SafetyStance, StandingPersonIsReleased) {
  const Scenario s = load("fault-standing-resisted.yaml");
  const RunResult seed = run_closed_loop(s, seed_params(), 85.0);
  const RunResult ship = run_closed_loop(s, shipped_params(), 85.0);
  const Span a = held_standing(seed.samples);
  const Span b = held_standing(ship.samples);
  const auto brake_on_idle_walk = [](const std::vector<Sample>& v) {
    // brake on after the walk ended (holding or detached), until Stop at 81 s
    return longest_run(v, 61.0, 81.0, [](const Sample& x) { return !walking(x) && x.mode != WalkerMode::kWaiting && brake_on(x); });
  };
  const Span a2 = brake_on_idle_walk(seed.samples), b2 = brake_on_idle_walk(ship.samples);
  std::printf("[standing] seed: held %.3f s from %.3f at %.1f N, brake on after the walk %.3f s | shipped: held %.3f s, %.1f N, brake on after the walk %.3f s\n",
              a.longest_s, a.begin_s, held_tension_N(seed.samples), a2.longest_s, b.longest_s,
              held_tension_N(ship.samples), b2.longest_s);
  EXPECT_GE(a.longest_s, 1.9) << "the seed holds the standing person";
  // double support bound (≤ cap 0.5 s, counted from the unresisted heel
  // strike the switches saw) + release 0.2 s
  EXPECT_LE(b2.longest_s, 0.5 + 0.2 + 0.01);
  EXPECT_LE(b.longest_s, 0.5 + 0.2 + 0.01);
}

// DESIGN §9.9: a stuck resisted heel switch. The seed resists the lifted
// foot through the unresisted single stance and raises nothing; the shipped
// core raises switch_pattern at the first toe-off and never resists the lifted foot.
TEST(SafetySwitch, StuckHeelNeverResistsTheLiftedFoot) {
  const Scenario s = load("fault-stuck-heel.yaml");
  const RunResult seed = run_closed_loop(s, seed_params(), 18.0);
  const RunResult ship = run_closed_loop(s, shipped_params(), 18.0);
  const Span normal = wrong_leg_brake(ship.samples, 1.0, 3.0);  // before the fault: toe-lead jitter only
  const Span a = wrong_leg_brake(seed.samples, 3.0, 6.0);
  const Span b = wrong_leg_brake(ship.samples, 3.0, 6.0);
  const double fault_at = first_time(ship.samples, 3.0, [](const Sample& x) { return (x.faults & core::kFaultSwitchPattern) != 0; });
  const double cleared_at =
      first_time(ship.samples, fault_at, [](const Sample& x) { return (x.faults & core::kFaultSwitchPattern) == 0; });
  const double resumed_at = first_time(ship.samples, cleared_at, brake_on);
  bool seed_fault = false;
  for (const Sample& x : seed.samples) seed_fault |= (x.faults & core::kFaultSwitchPattern) != 0;
  double peak_wrong_N = 0.0;
  for (const Sample& x : seed.samples)
    if (x.t_s > 3.0 && x.t_s < 6.0 && walking(x) && !x.r_contact && brake_on(x)) peak_wrong_N = std::max(peak_wrong_N, x.tension_N);
  const auto eps = episodes(ship.samples, fault_at + 0.3, 6.0);
  std::printf("[stuck heel] seed: lifted foot resisted %.3f s (longest, from %.3f; %.3f s in all) up to %.1f N | shipped: %.3f s "
              "(before the fault %.3f s), fault at %.3f, cleared %.3f, resistance resumed %.3f, brake episodes while stuck: %zu\n",
              a.longest_s, a.begin_s, a.total_s, peak_wrong_N, b.longest_s, normal.longest_s, fault_at, cleared_at,
              resumed_at, eps.size());
  EXPECT_GT(a.longest_s, 0.3) << "the seed resists the lifted foot";
  EXPECT_FALSE(seed_fault);
  EXPECT_LE(b.longest_s, normal.longest_s + 0.01) << "no more brake on a lifted foot than in normal walking";
  ASSERT_GT(fault_at, 0.0);
  EXPECT_LE(fault_at, 3.0 + 1.1) << "raised within one stride (1.09 s at 110 steps/min)";
  ASSERT_GT(cleared_at, 6.0) << "stays raised while the switch is stuck";
  EXPECT_LE(cleared_at, 6.0 + 3 * 1.1) << "gait.plausible_strides = 2 strides after the switch is free";
  EXPECT_EQ(eps.size(), 0u) << "no resistance while the switch is stuck";
  EXPECT_GT(resumed_at, cleared_at);
  EXPECT_LE(resumed_at, cleared_at + 1.2);
  // No brake while the fault is raised, apart from the release that the fault began.
  for (const Sample& x : ship.samples) {
    if ((x.faults & core::kFaultSwitchPattern) != 0 && x.t_s > fault_at + 0.21) {
      EXPECT_EQ(x.brake_cmd_A, 0.0) << "t " << x.t_s;
    }
  }
}

// DESIGN §9.7, §9.9: a stuck resisted metatarsal switch shows in no single
// foot; the double-support bound limits the resistance of the lifted foot
// and the pattern check raises the fault within two strides.
TEST(SafetySwitch, StuckToeIsBoundedAndRaised) {
  const Scenario s = load("fault-stuck-toe.yaml");
  const RunResult seed = run_closed_loop(s, seed_params(), 12.0);
  const RunResult ship = run_closed_loop(s, shipped_params(), 12.0);
  const Span a = wrong_leg_brake(seed.samples, 3.0, 9.0);
  const Span b = wrong_leg_brake(ship.samples, 3.0, 9.0);
  // Resistance the lifted foot feels: tension above 20 N (the 56 N set point's
  // onset; the residual is 4.5 N, Table 3.3) while it is in the air.
  const auto strong = [](const std::vector<Sample>& v) {
    return longest_run(v, 3.0, 9.0, [](const Sample& x) { return walking(x) && !x.r_contact && x.tension_N > 20.0; });
  };
  const Span at = strong(seed.samples), bt = strong(ship.samples);
  const double fault_at = first_time(ship.samples, 3.0, [](const Sample& x) { return (x.faults & core::kFaultSwitchPattern) != 0; });
  std::printf("[stuck toe] seed: brake on a lifted foot %.3f s (all %.3f s), tension > 20 N on it %.3f s (all %.3f s) | "
              "shipped: %.3f s (all %.3f s), > 20 N %.3f s (all %.3f s), fault at %.3f\n",
              a.longest_s, a.total_s, at.longest_s, at.total_s, b.longest_s, b.total_s, bt.longest_s, bt.total_s, fault_at);
  EXPECT_GT(a.total_s, 2.0);
  EXPECT_LT(b.total_s, 0.5 * a.total_s);
  EXPECT_LT(bt.total_s, 0.5 * at.total_s);
  ASSERT_GT(fault_at, 0.0);
  EXPECT_LE(fault_at, 3.0 + 2 * 1.1) << "raised within two strides";
}

}  // namespace

namespace {

// The shipped defaults keep Table 3.3 once the gentle start is over: the
// §3.4.1 40 % BL verification with the shipped core, analysed from the third
// resisted step of each trial on (the first two get 1/3 and 2/3 of the force).
TEST(SafetyVerification, ShippedDefaultsKeepTable33AfterTheGentleStart) {
  const Scenario s = load("verification-40bl.yaml");
  const RunResult rr = run_closed_loop(s, shipped_params());
  std::vector<Sample> kept;
  int trial_episodes = 0;
  bool in_trial_walk = false;
  for (std::size_t k = 0; k < rr.samples.size(); ++k) {
    const Sample& x = rr.samples[k];
    if (x.mode == WalkerMode::kWaiting) {
      in_trial_walk = true;
      trial_episodes = 0;
    }
    if (k > 0 && in_trial_walk && brake_on(x) && !brake_on(rr.samples[k - 1])) ++trial_episodes;
    if (trial_episodes >= 3 || !in_trial_walk || !walking(x)) kept.push_back(x);
    if (x.mode == WalkerMode::kHold) in_trial_walk = false;
  }
  const Verification all = analyse(rr.samples);
  const Verification v = analyse(kept);
  print("40bl shipped, all steps", all);
  print("40bl shipped, from step 3", v);
  ASSERT_GT(v.episodes, 20);
  EXPECT_NEAR(v.active_tension_N.mean(), 62.5, 3.8) << "Table 3.3 (40 % BL)";
  EXPECT_NEAR(v.onset_s.mean(), 0.051, 0.022);
  EXPECT_NEAR(v.termination_s.mean(), 0.113, 0.020);
}

}  // namespace

namespace {

/// Median brake-episode length (applied current > 0) while walking.
double median_episode_s(const std::vector<Sample>& v) {
  std::vector<double> d;
  for (const Episode& e : episodes(v)) d.push_back(e.end_s - e.begin_s);
  if (d.empty()) return 0.0;
  std::sort(d.begin(), d.end());
  return d[d.size() / 2];
}

// DESIGN §9.7 must not cut the ordinary steps of a slow hemiparetic walker
// (Bowden et al. 2006 moderate severity, 0.5 m/s; hemiparetic-example.yaml):
// the bounds learn the person's own stance and double support.
TEST(SafetyStance, HemipareticStepsAreNotCut) {
  const Scenario s = load("hemiparetic-example.yaml");
  const RunResult seed = run_closed_loop(s, seed_params());
  const RunResult ship = run_closed_loop(s, shipped_params());
  const auto a = episodes(seed.samples), b = episodes(ship.samples);
  const double ma = median_episode_s(seed.samples), mb = median_episode_s(ship.samples);
  std::printf("[hemiparetic] seed: %zu brake episodes, median %.3f s | shipped: %zu, median %.3f s\n", a.size(), ma,
              b.size(), mb);
  ASSERT_GT(a.size(), 10u);
  EXPECT_NEAR(static_cast<double>(b.size()), static_cast<double>(a.size()), 0.1 * static_cast<double>(a.size()));
  EXPECT_NEAR(mb, ma, 0.05 * ma);
}

}  // namespace
