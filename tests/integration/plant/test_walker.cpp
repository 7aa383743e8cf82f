// The simulated walker's steady state in the closed loop (plant + control core
// with the seed's settings): without resistance the person walks at the
// preferred speed (SubjectParams::speed_m_s, stride-mean), sustained resistance
// makes the speed sag and raises the resisted leg's push-off (its stance-phase
// load response) but not the unresisted leg's, and the hemiparetic subject
// keeps its paretic propulsion share (Bowden et al. 2006).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "analysis.hpp"
#include "gpt/plant/scenario.hpp"

using namespace gpt::plant;
using namespace gpt::plant::test;

namespace {

Scenario load(const char* file) { return load_scenario(std::string(GPT_SOURCE_DIR) + "/config/scenarios/" + file); }

struct Steady {
  Stat stride_speed_m_s;  ///< (x(HS) − x(previous HS)) / Δt over whole strides (resisted heel strikes)
  double prop_r_Ns = 0, prop_ur_Ns = 0;  ///< propulsive AP-GRF impulse per leg over those strides
  double brake_r_Ns = 0, brake_ur_Ns = 0;
  int strides = 0;
  double mean() const { return stride_speed_m_s.mean(); }
  double prop_r_per_stride() const { return strides ? prop_r_Ns / strides : 0.0; }
  double paretic_share(bool paretic_is_resisted) const {
    const double p = paretic_is_resisted ? prop_r_Ns : prop_ur_Ns;
    return p / (prop_r_Ns + prop_ur_Ns);
  }
};

// Whole strides while walking away with both heel strikes in
// [start + 3 m, start + distance − 2.5 m]: past gait initiation (the
// regulator has converged) and before the stopping steps are planned.
Steady steady(const std::vector<Sample>& s, const Scenario& sc) {
  Steady r;
  const double dt = s.size() > 1 ? s[1].t_s - s[0].t_s : 1e-3;
  const double x_lo = sc.walk.start_x_m + 3.0, x_hi = sc.walk.start_x_m + sc.walk.distance_m - 2.5;
  const double stride_max = 1.5 * 120.0 / sc.subject.cadence_steps_min;
  long prev = -1;
  for (std::size_t k = 1; k < s.size(); ++k) {
    const bool hs = s[k].r_contact && !s[k - 1].r_contact && s[k].mode == WalkerMode::kWalking;
    if (!hs) continue;
    if (s[k].x_m < x_lo || s[k].x_m > x_hi) {
      prev = -1;
      continue;
    }
    if (prev >= 0 && s[k].t_s - s[static_cast<std::size_t>(prev)].t_s < stride_max) {
      const Sample& a = s[static_cast<std::size_t>(prev)];
      r.stride_speed_m_s.add((s[k].x_m - a.x_m) / (s[k].t_s - a.t_s));
      for (std::size_t j = static_cast<std::size_t>(prev); j < k; ++j) {
        (s[j].grf_r_N > 0 ? r.prop_r_Ns : r.brake_r_Ns) += std::fabs(s[j].grf_r_N) * dt;
        (s[j].grf_ur_N > 0 ? r.prop_ur_Ns : r.brake_ur_Ns) += std::fabs(s[j].grf_ur_N) * dt;
      }
      ++r.strides;
    }
    prev = static_cast<long>(k);
  }
  return r;
}

void print(const char* name, const Scenario& sc, const Steady& st) {
  std::printf("[%s] steady stride-mean speed %.3f±%.3f m/s (preferred %.2f, %d strides) | propulsion per stride "
              "R %.1f N·s UR %.1f N·s (paretic share %.3f) | braking R %.1f UR %.1f N·s\n",
              name, st.mean(), st.stride_speed_m_s.sd(), sc.subject.speed_m_s, st.strides, st.prop_r_per_stride(),
              st.strides ? st.prop_ur_Ns / st.strides : 0.0, st.paretic_share(sc.subject.paretic_is_resisted),
              st.strides ? st.brake_r_Ns / st.strides : 0.0, st.strides ? st.brake_ur_Ns / st.strides : 0.0);
}

Steady run(const char* name, const Scenario& sc) {
  const RunResult rr = run_closed_loop(sc, seed_params());
  EXPECT_EQ(rr.stats.failures, 0u);
  const Steady st = steady(rr.samples, sc);
  print(name, sc, st);
  return st;
}

// Without resistance (brake off, only the ≈ 4.9 N residual of Table 3.3) the
// person walks at the preferred speed: the regulator acts on the step's mean
// speed, not on the speed at heel strike (the top of the within-step swing).
TEST(Walker, SteadySpeedWithoutResistanceIsPreferredSpeed) {
  const Scenario s = load("verification-0bl.yaml");
  const Steady st = run("0 % BL", s);
  ASSERT_GE(st.strides, 10) << "≈ 3 steady strides per trial × 5 trials";
  EXPECT_NEAR(st.mean(), s.subject.speed_m_s, 0.03 * s.subject.speed_m_s);
}

// Sustained resistance: the resisted leg answers the cable load within its own
// stance (docs/plant.md §Walker "Answering resistance"), not all of it, so
// speed sags; the unresisted leg's push-off stays within 10 %.
TEST(Walker, SustainedResistanceLowersSpeedAndRaisesResistedPropulsion) {
  const Scenario s0 = load("verification-0bl.yaml");
  const Scenario s60 = load("verification-60bl.yaml");
  const Steady a = run("0 % BL", s0);
  const Steady b = run("60 % BL", s60);
  ASSERT_GE(a.strides, 10);
  ASSERT_GE(b.strides, 10);
  EXPECT_LT(b.mean(), 0.95 * a.mean()) << "speed sags under 84 N";
  EXPECT_GT(b.mean(), 0.5 * a.mean()) << "but the person keeps walking";
  EXPECT_GT(b.prop_r_per_stride(), 1.1 * a.prop_r_per_stride()) << "resisted-leg propulsion impulse rises";
  const double ur_a = a.prop_ur_Ns / a.strides, ur_b = b.prop_ur_Ns / b.strides;
  EXPECT_NEAR(ur_b, ur_a, 0.10 * ur_a) << "the unresisted leg does not make up the lost speed";
}

// Moderate hemiparesis (Bowden et al. 2006: paretic share 0.36), 0.5 m/s:
// the example's subject walking without resistance reaches its preferred
// speed and keeps its paretic propulsion share; with the example's 20 % BL
// on the paretic leg it walks slower.
TEST(Walker, HemipareticSubjectReachesPreferredSpeedWithPareticShare) {
  Scenario s = load("hemiparetic-example.yaml");
  const Steady resisted = run("hemiparetic, 28 N on the paretic leg", s);
  for (auto& c : s.script)
    if (c.kind == ScriptKind::kStart) c.force_N = 0.0;
  const Steady free = run("hemiparetic, 0 N", s);
  ASSERT_GE(free.strides, 6);
  EXPECT_NEAR(free.mean(), s.subject.speed_m_s, 0.10 * s.subject.speed_m_s);
  EXPECT_NEAR(free.paretic_share(s.subject.paretic_is_resisted), s.subject.paretic_propulsion_share, 0.03);
  ASSERT_GE(resisted.strides, 6);
  EXPECT_LT(resisted.mean(), free.mean());
}

}  // namespace

namespace {

// The shipped operator scripts against the walker they drive (plant + core,
// seed settings): each Stop comes after the walk has ended, each Reel after
// the harness is off, each further Start after the walker is back and the
// cable is in, and every trial starts. Prints the margins (docs/scenarios.md).
TEST(ShippedScripts, FitTheWalker) {
  const char* files[] = {"default.yaml",           "fault-example.yaml",     "hemiparetic-example.yaml",
                         "verification-0bl.yaml",  "verification-20bl.yaml", "verification-30bl.yaml",
                         "verification-40bl.yaml", "verification-50bl.yaml", "verification-60bl.yaml",
                         "pilot-0bl.yaml",         "pilot-20bl.yaml",        "pilot-30bl.yaml",
                         "pilot-40bl.yaml",        "pilot-50bl.yaml",        "pilot-60bl.yaml"};
  for (const char* file : files) {
    SCOPED_TRACE(file);
    const Scenario s = load(file);
    const RunResult rr = run_closed_loop(s, seed_params());
    const auto& v = rr.samples;
    const double dt = v[1].t_s - v[0].t_s;
    auto at = [&](double t) -> const Sample& {  // the tick before the one that carries a command issued at t
      const long k = std::clamp<long>(std::lround(t / dt) - 2, 0, static_cast<long>(v.size()) - 1);
      return v[static_cast<std::size_t>(k)];
    };
    auto first_after = [&](double t, auto pred) {
      for (const Sample& x : v)
        if (x.t_s >= t && pred(x)) return x.t_s;
      return static_cast<double>(NAN);
    };
    int starts = 0;
    double walk_end = NAN, detach = NAN, t_reel = NAN;
    std::printf("[%s]", file);
    for (const ScriptCommand& c : s.script) {
      const Sample& x = at(c.t_s);
      if (c.kind == ScriptKind::kStart) {
        if (starts > 0) {
          const double back = first_after(detach, [](const Sample& y) { return y.mode == WalkerMode::kStandDetached; });
          const double in = first_after(t_reel + 0.1, [](const Sample& y) { return y.state == gpt::core::State::kIdle; });
          EXPECT_EQ(x.mode, WalkerMode::kStandDetached) << "walker not back at Start t " << c.t_s;
          EXPECT_EQ(x.state, gpt::core::State::kIdle) << "cable not in at Start t " << c.t_s;
          std::printf(" | back +%.1f s, in +%.1f s before Start", c.t_s - back, c.t_s - in);
        }
        ++starts;
        walk_end = first_after(c.t_s, [](const Sample& y) { return y.mode == WalkerMode::kHold; });
        detach = first_after(c.t_s, [](const Sample& y) { return y.mode == WalkerMode::kReturning; });
        std::printf(" | start %.0f: walk end T0+%.1f", c.t_s, walk_end - c.t_s);
      } else if (c.kind == ScriptKind::kStop) {
        EXPECT_TRUE(x.mode == WalkerMode::kHold || x.mode == WalkerMode::kReturning ||
                    x.mode == WalkerMode::kStandDetached)
            << "Stop at " << c.t_s << " while " << to_string(x.mode);
        std::printf(", stop +%.1f s after", c.t_s - walk_end);
      } else if (c.kind == ScriptKind::kReel) {
        EXPECT_FALSE(x.attached) << "Reel at " << c.t_s << " with the harness on";
        std::printf(", reel +%.1f s after detach", c.t_s - detach);
        t_reel = c.t_s;
      }
    }
    if (!std::isnan(t_reel)) {
      const double in = first_after(t_reel + 0.1, [](const Sample& y) { return y.state == gpt::core::State::kIdle; });
      std::printf(" | last reel done %.1f s before the end", s.end_time_s - in);
    }
    std::printf("\n");
    EXPECT_EQ(rr.trials_started, starts);
  }
}

}  // namespace
