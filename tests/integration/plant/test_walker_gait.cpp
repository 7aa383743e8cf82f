// The simulated walker's gait as a whole, in the closed loop (plant + control
// core): a slow walker decelerates in early stance but never walks
// backwards (the braking lobe is bounded by speed), every walk covers the
// walkway, a longer paretic stance can be expressed, Stop brings the person
// to a halt, and a sudden release gives a bounded forward lurch and a quick
// balance step that the truth columns show (docs/plant.md §Walker).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "analysis.hpp"
#include "safety_metrics.hpp"
#include "gpt/plant/scenario.hpp"

using namespace gpt::plant;
using namespace gpt::plant::test;

namespace {

Scenario load(const char* file) { return load_scenario(std::string(GPT_SOURCE_DIR) + "/config/scenarios/" + file); }

/// The hemiparetic example walking slowly (0.35 m/s, 60 steps/min) with no
/// resistance, one trial.
Scenario slow_hemiparetic() {
  Scenario s = load("hemiparetic-example.yaml");
  s.subject.speed_m_s = 0.35;
  s.subject.cadence_steps_min = 60;
  for (auto& c : s.script)
    if (c.kind == ScriptKind::kStart) c.force_N = 0.0;
  s.end_time_s = 90.0;
  return s;
}

struct WalkFigures {
  double min_v_m_s = 1e9;        ///< slowest pelvis speed while walking, after the first stride
  double backwards_s = 0.0;      ///< time with the pelvis below −0.05 m/s while walking
  double hold_x_m = NAN;         ///< pelvis position when the person stands still at the end
  double walk_end_s = NAN;
};

WalkFigures walk_figures(const std::vector<Sample>& v, double t_from, double stride_s) {
  WalkFigures f;
  double t_dep = NAN;
  const double dt = v[1].t_s - v[0].t_s;
  for (const Sample& a : v) {
    if (a.t_s < t_from) continue;
    if (std::isnan(t_dep) && a.mode == WalkerMode::kWalking) t_dep = a.t_s;
    if (a.mode == WalkerMode::kWalking && a.t_s > t_dep + stride_s) {
      f.min_v_m_s = std::min(f.min_v_m_s, a.v_m_s);
      if (a.v_m_s < -0.05) f.backwards_s += dt;
    }
    if (!std::isnan(t_dep) && a.mode == WalkerMode::kHold) {
      f.hold_x_m = a.x_m;
      f.walk_end_s = a.t_s;
      break;
    }
  }
  return f;
}

// A 0.35 m/s hemiparetic walker at 0 N: the pelvis slows in early stance but
// does not reverse (before the braking bound: below −0.05 m/s for ~3 s per
// trial, minimum −0.167 m/s).
TEST(WalkerGait, SlowWalkerNeverWalksBackwards) {
  const Scenario s = slow_hemiparetic();
  const RunResult rr = run_closed_loop(s, seed_params(), 45.0);
  ASSERT_EQ(rr.stats.failures, 0u);
  const WalkFigures f = walk_figures(rr.samples, 0.0, 120.0 / s.subject.cadence_steps_min);
  std::printf("[slow hemiparetic 0.35 m/s] min pelvis speed %.3f m/s, backwards %.3f s, walk end x %.2f m\n",
              f.min_v_m_s, f.backwards_s, f.hold_x_m - s.walk.start_x_m);
  EXPECT_GT(f.min_v_m_s, 0.0);
  EXPECT_EQ(f.backwards_s, 0.0);
}

// Every walker covers the walkway: the person stands still at the end no
// nearer than distance_m − 5 cm and not more than half a step beyond
// (before: ~0.4 m short).
TEST(WalkerGait, WalkCoversTheWalkway) {
  struct Case {
    const char* name;
    Scenario s;
  };
  std::vector<Case> cases;
  cases.push_back({"healthy 1.2 m/s, 0 N", load("verification-0bl.yaml")});
  cases.push_back({"healthy 1.2 m/s, 84 N", load("verification-60bl.yaml")});
  cases.push_back({"hemiparetic 0.5 m/s, 28 N", load("hemiparetic-example.yaml")});
  cases.push_back({"hemiparetic 0.35 m/s, 0 N", slow_hemiparetic()});
  Scenario longer = load("hemiparetic-example.yaml");
  longer.subject.paretic_stance_scale = 1.15;
  cases.push_back({"hemiparetic, paretic stance × 1.15", longer});
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const double stride_s = 120.0 / c.s.subject.cadence_steps_min;
    const RunResult rr = run_closed_loop(c.s, seed_params(), 50.0);
    ASSERT_EQ(rr.stats.failures, 0u);
    const WalkFigures f = walk_figures(rr.samples, 0.0, stride_s);
    const double covered = f.hold_x_m - c.s.walk.start_x_m;
    std::printf("[%s] walked %.3f m of %.1f m, walk end T0+%.1f s\n", c.name, covered, c.s.walk.distance_m,
                f.walk_end_s - c.s.script.front().t_s);
    ASSERT_FALSE(std::isnan(covered)) << "the walk did not end";
    EXPECT_GE(covered, c.s.walk.distance_m - 0.05);
    EXPECT_LE(covered, c.s.walk.distance_m + 0.5 * c.s.subject.speed_m_s * stride_s + 0.05);
  }
}

// paretic_stance_scale > 1: the paretic (here resisted) stance is longer than
// the other leg's by that factor, and both feet are never off the ground.
TEST(WalkerGait, LongerPareticStance) {
  Scenario s = load("hemiparetic-example.yaml");
  s.subject.paretic_stance_scale = 1.2;
  s.subject.stride_variability = 0.0;
  const RunResult rr = run_closed_loop(s, seed_params(), 30.0);
  const auto& v = rr.samples;
  Stat st[2];
  double t_on[2] = {NAN, NAN};
  double flight_s = 0.0;
  const double dt = v[1].t_s - v[0].t_s;
  for (std::size_t k = 1; k < v.size(); ++k) {
    if (v[k].mode != WalkerMode::kWalking) continue;
    const bool c[2] = {v[k].r_contact, v[k].ur_contact};
    const bool p[2] = {v[k - 1].r_contact, v[k - 1].ur_contact};
    for (int leg = 0; leg < 2; ++leg) {
      if (c[leg] && !p[leg]) t_on[leg] = v[k].t_s;
      if (!c[leg] && p[leg] && !std::isnan(t_on[leg])) st[leg].add(v[k].t_s - t_on[leg]);
    }
    if (!c[0] && !c[1]) flight_s += dt;
  }
  const double stride_s = 120.0 / s.subject.cadence_steps_min;
  std::printf("[paretic stance × 1.2] stance R %.3f s (n %ld), UR %.3f s (n %ld), flight %.3f s\n", st[0].mean(),
              st[0].n, st[1].mean(), st[1].n, flight_s);
  ASSERT_GE(st[0].n, 5);
  ASSERT_GE(st[1].n, 5);
  EXPECT_NEAR(st[1].mean(), s.subject.stance_fraction * stride_s, 0.01);
  EXPECT_NEAR(st[0].mean() / st[1].mean(), 1.2, 0.02);
  EXPECT_EQ(flight_s, 0.0);
}

// Stop pressed mid-walk: the person comes to a halt within two steps (about
// one stride) and stands; before, the simulated person walked on to the end.
TEST(WalkerGait, StopBringsThePersonToAHalt) {
  Scenario s = load("verification-0bl.yaml");
  s.script.resize(1);  // the first Start only
  ScriptCommand stop;
  stop.kind = ScriptKind::kStop;
  stop.t_s = 5.0;
  s.script.push_back(stop);
  const RunResult rr = run_closed_loop(s, seed_params(), 12.0);
  const double stride_s = 120.0 / s.subject.cadence_steps_min;
  double t_hold = NAN, x_stop = NAN, x_hold = NAN;
  for (const Sample& a : rr.samples) {
    if (std::isnan(x_stop) && a.t_s >= 5.0) x_stop = a.x_m;
    if (a.t_s > 5.0 && a.mode == WalkerMode::kHold) {
      t_hold = a.t_s;
      x_hold = a.x_m;
      break;
    }
  }
  std::printf("[stop at 5 s] standing %.2f s later, %.2f m on, at %.2f m of the walkway\n", t_hold - 5.0,
              x_hold - x_stop, x_hold - s.walk.start_x_m);
  ASSERT_FALSE(std::isnan(t_hold)) << "the person did not stop";
  EXPECT_LE(t_hold - 5.0, 2.0 * stride_s);
  EXPECT_LT(x_hold - s.walk.start_x_m, s.walk.distance_m - 3.0);
}

struct Lurch {
  double jolt_m_s2 = 0.0;       ///< largest rise of the pelvis's net forward acceleration within 20 ms, in the 300 ms after the release
  double v_max_m_s = 0.0;       ///< fastest pelvis speed in those 300 ms
  double first_step_s = NAN;    ///< time from the release to the next heel strike
  double step_s = NAN;          ///< that heel strike after the one before it
};

// Truth columns only: the net horizontal force on the pelvis (AP-GRF of
// both legs minus the cable's pull) over the body mass, the pelvis speed and
// the true contacts.
Lurch lurch(const std::vector<Sample>& v, double t_rel, double mass_kg) {
  Lurch l;
  double last_hs = NAN;
  const double dt = v[1].t_s - v[0].t_s;
  const std::size_t lag = static_cast<std::size_t>(std::lround(0.02 / dt));
  auto accel = [&](const Sample& a) { return (a.grf_r_N + a.grf_ur_N - a.path_force_N) / mass_kg; };
  for (std::size_t k = lag; k < v.size(); ++k) {
    const Sample& a = v[k];
    const bool hs = (a.r_contact && !v[k - 1].r_contact) || (a.ur_contact && !v[k - 1].ur_contact);
    if (a.t_s < t_rel) {
      if (hs) last_hs = a.t_s;
      continue;
    }
    if (a.t_s <= t_rel + 0.3) {
      l.jolt_m_s2 = std::max(l.jolt_m_s2, accel(a) - accel(v[k - lag]));
      l.v_max_m_s = std::max(l.v_max_m_s, a.v_m_s);
    }
    if (hs && std::isnan(l.first_step_s)) {
      l.first_step_s = a.t_s - t_rel;
      l.step_s = a.t_s - last_hs;
    }
  }
  return l;
}

// Stop inside a resisted single stance at 140 N (the unresisted foot in the
// air): with the seed's Stop (the brake dropped in one tick) the person,
// still pushing against a tension that has gone, is jolted forward (the net
// force on the pelvis jumps by the lost tension) and puts the swing foot
// down early; with the shipped release ramp (0.2 s) the jolt is a fraction
// of that and the step normal. The person's top speed stays bounded, and
// the person stops.
TEST(WalkerGait, SuddenReleaseGivesABoundedLurchAndABalanceStep) {
  Scenario s = load("fault-stop-at-peak.yaml");
  const double t_stop = 4.95;
  for (auto& c : s.script)
    if (c.kind == ScriptKind::kStop) c.t_s = t_stop;
  const RunResult seed = run_closed_loop(s, seed_params(), 9.0);
  const RunResult ship = run_closed_loop(s, shipped_params(), 9.0);
  const Lurch a = lurch(seed.samples, t_stop, s.subject.mass_kg);
  const Lurch b = lurch(ship.samples, t_stop, s.subject.mass_kg);
  const ReleaseFigures ra = release_figures(seed.samples, t_stop);
  const ReleaseFigures rb = release_figures(ship.samples, t_stop);
  const double half_stride_s = 60.0 / s.subject.cadence_steps_min;
  std::printf("[release] seed drop from %.1f N: jolt %.2f m/s² in 20 ms, top speed %.3f m/s, next heel strike "
              "+%.3f s (step %.3f s) | shipped ramp from %.1f N: jolt %.2f m/s², top speed %.3f m/s, +%.3f s "
              "(step %.3f s); nominal step %.3f s, preferred speed %.2f m/s\n",
              ra.tension_before_N, a.jolt_m_s2, a.v_max_m_s, a.first_step_s, a.step_s, rb.tension_before_N,
              b.jolt_m_s2, b.v_max_m_s, b.first_step_s, b.step_s, half_stride_s, s.subject.speed_m_s);
  ASSERT_GT(ra.tension_before_N, 120.0) << "the Stop must fall inside a full-force resisted step";
  ASSERT_GT(rb.tension_before_N, 120.0);
  EXPECT_GT(a.jolt_m_s2, 1.5 * b.jolt_m_s2) << "a dropped brake jolts the person more than a ramped one";
  for (const Lurch* l : {&a, &b})
    EXPECT_LT(l->v_max_m_s, 1.25 * s.subject.speed_m_s) << "bounded lurch: at most 25 % above the preferred speed";
  EXPECT_LT(a.step_s, 0.85 * half_stride_s) << "the seed's drop makes the next step a quick balance step";
  EXPECT_GT(b.step_s, 0.9 * half_stride_s) << "the ramp does not";
  for (const RunResult* rr : {&seed, &ship}) {
    bool halted = false;
    for (const Sample& x : rr->samples) halted |= x.t_s > t_stop && x.t_s < t_stop + 2.5 && x.mode == WalkerMode::kHold;
    EXPECT_TRUE(halted) << "the person stops after Stop";
  }
}

// Adaptation across trials (SubjectParams::adaptation_rate, off by default):
// three trials at 60 % BL, then two at 0 N. Off, the 0 N trials are as
// symmetric as ever; on, the resisted leg keeps part of the push-off it
// learned (an after-effect, as the seed's post-training θ, §3.5.2).
TEST(WalkerGait, AdaptationCarriesPushOffIntoLaterTrials) {
  Scenario s = load("pilot-60bl.yaml");
  for (auto& c : s.script)
    if (c.kind == ScriptKind::kStart && c.t_s > 150.0) c.force_N = 0.0;
  auto theta_after = [](const std::vector<Sample>& v, double t0) {
    double pr = 0.0, pu = 0.0;
    for (const Sample& a : v)
      if (a.t_s >= t0 && a.mode == WalkerMode::kWalking) {
        pr += std::max(0.0, a.grf_r_N);
        pu += std::max(0.0, a.grf_ur_N);
      }
    return (pr - pu) / (pr + pu);
  };
  const double off = theta_after(run_closed_loop(s, seed_params()).samples, 181.0);
  s.subject.adaptation_rate = 0.5;
  const double on = theta_after(run_closed_loop(s, seed_params()).samples, 181.0);
  std::printf("[adaptation] θ of the two 0 N trials after three at 60 %% BL: off %+.3f, rate 0.5 %+.3f\n", off, on);
  EXPECT_LT(std::fabs(off), 0.03) << "no carry-over when off (the subject's unresisted share is 0.49)";
  EXPECT_GT(on, off + 0.03);
}

}  // namespace
