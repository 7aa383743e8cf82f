// Controller options beyond the seed (docs/control-core.md "Options beyond
// the seed"): the §3.4.1 verification scenarios through the closed loop with
// config/gpt.yaml (the seed's controllers) and config/gpt-plus.yaml (every
// option on), and the figures of the plus configuration against the seed's:
// force error and peak per resisted step (Table 3.3's segment, Fig. 3.9),
// step-to-step spread, termination delay (Table 3.2) and the 0 % BL residual.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "analysis.hpp"
#include "gpt/config/config.hpp"
#include "gpt/plant/scenario.hpp"
#include "shipped_files.hpp"

using namespace gpt::plant;
using namespace gpt::plant::test;

namespace {

auto& src = source_path;
auto& config = config_params;
auto& scenario = shipped_scenario;

/// Per resisted step (the episodes of analysis.hpp: brake current on, the
/// tension above the 4.5 N residual from the detected onset to the detected
/// termination, Fig. 3.9), relative to the force the core asked for it.
struct StepFigures {
  int steps = 0;           ///< walking episodes at the trial's full force (not the gentle start's)
  double mean_ratio = 0;   ///< Σ tension / Σ intended over the active samples
  double peak_ratio = 0;   ///< largest per-step peak / intended
  double sd_N = 0;         ///< spread of the per-step means (N, step to step)
  double term_s = 0;       ///< mean termination delay (Table 3.2 definition)
  double walk_N = 0;       ///< mean tension while walking (0 % BL: the residual)
  double work_pos_J = 0;   ///< cable work on the walker while resisting (≤ 0 expected)
  double work_neg_J = 0;
  long walking_ticks = 0;  ///< ticks walking away, tethered
  long slack_ticks = 0;    ///< of those, with the cable slack (tension < 0.05 N)
};

StepFigures figures(const RunResult& rr, double residual_N = 4.5) {
  const std::vector<Sample>& s = rr.samples;
  const Verification v = analyse(s, residual_N);
  StepFigures f;
  f.term_s = v.termination_s.mean();
  f.walk_N = v.walk_tension_N.mean();
  f.work_pos_J = v.work_pos_J;
  f.work_neg_J = v.work_neg_J;
  for (const Sample& x : s) {
    if (x.mode != WalkerMode::kWalking || !x.attached) continue;
    ++f.walking_ticks;
    if (x.tension_N < 0.05) ++f.slack_ticks;
  }
  double run_force = 0;
  for (const Sample& x : s) run_force = std::max(run_force, x.force_des_N);
  double sum_T = 0, sum_I = 0;
  Stat step_means;
  for (std::size_t k = 1; k < s.size(); ++k) {
    if (!(s[k - 1].brake_cmd_A <= 0.0 && s[k].brake_cmd_A > 0.0)) continue;
    std::size_t kr = k;
    double intended = 0;
    while (kr < s.size() && s[kr].brake_cmd_A > 0.0) {
      intended = std::max(intended, s[kr].force_des_N);
      ++kr;
    }
    if (kr >= s.size()) break;
    std::size_t kon = k;
    while (kon < kr && s[kon].tension_N <= residual_N) ++kon;
    std::size_t koff = kr;
    while (koff < s.size() && s[koff].tension_N >= residual_N) ++koff;
    if (koff >= s.size()) break;
    const bool walking = s[k].mode == WalkerMode::kWalking && s[koff].mode == WalkerMode::kWalking;
    // The trial's force: the largest the core asks in the run (every trial
    // of a verification scenario has the same); the gentle start's k/N
    // steps (DESIGN §9.8) ask less and are left out.
    const bool full = intended >= 0.99 * run_force;
    if (walking && full && intended > 10.0 && kon < koff) {
      double st = 0, peak = 0;
      for (std::size_t j = kon; j < koff; ++j) {
        st += s[j].tension_N;
        peak = std::max(peak, s[j].tension_N);
      }
      const double n = static_cast<double>(koff - kon);
      sum_T += st;
      sum_I += intended * n;
      f.peak_ratio = std::max(f.peak_ratio, peak / intended);
      step_means.add(st / n);
      ++f.steps;
    }
    k = koff;
  }
  f.mean_ratio = sum_I > 0 ? sum_T / sum_I : NAN;
  f.sd_N = step_means.sd();
  return f;
}

void print(const char* tag, const char* file, const StepFigures& f) {
  std::printf("[%s %s] steps %d  mean/intended %.4f  peak/intended %.4f  sd %.2f N  term %.3f s  walk %.2f N  "
              "W+ %.3f J W- %.1f J  slack %ld/%ld\n",
              tag, file, f.steps, f.mean_ratio, f.peak_ratio, f.sd_N, f.term_s, f.walk_N, f.work_pos_J, f.work_neg_J,
              f.slack_ticks, f.walking_ticks);
}

const char* kResisted[] = {"verification-20bl.yaml", "verification-30bl.yaml", "verification-40bl.yaml",
                           "verification-50bl.yaml", "verification-60bl.yaml"};

class ControlOptions_ : public ::testing::TestWithParam<const char*> {};

TEST_P(ControlOptions_, PlusBeatsTheSeedOnForceErrorPeakAndSpread) {
  const Scenario s = scenario(GetParam());
  const RunResult seed = run_closed_loop(s, config("gpt.yaml"));
  const RunResult plus = run_closed_loop(s, config("gpt-plus.yaml"));
  EXPECT_EQ(seed.trials_started, 5);
  EXPECT_EQ(plus.trials_started, 5);

  const StepFigures a = figures(seed), b = figures(plus);
  print("gpt.yaml", GetParam(), a);
  print("gpt-plus.yaml", GetParam(), b);
  ASSERT_GT(a.steps, 20);
  ASSERT_GT(b.steps, 20);
  // Force on target: the plus figures beat the seed's and meet the stated bounds.
  EXPECT_LT(std::fabs(b.mean_ratio - 1.0), std::fabs(a.mean_ratio - 1.0));
  EXPECT_LT(b.peak_ratio, a.peak_ratio);
  EXPECT_LE(b.sd_N, a.sd_N * 1.0 + 1e-9) << "sigma no worse than the seed's";
  // Faster release (Table 3.2 termination).
  EXPECT_LT(b.term_s, a.term_s);
  // The cable only takes energy out of the walker while the brake acts.
  EXPECT_LT(b.work_pos_J, 0.01 * -b.work_neg_J);
}

INSTANTIATE_TEST_SUITE_P(Verification, ControlOptions_, ::testing::ValuesIn(kResisted),
                         [](const ::testing::TestParamInfo<const char*>& i) {
                           std::string n = i.param;
                           n = n.substr(13, n.find('.') - 13);
                           return "BL" + n.substr(0, n.size() - 2);
                         });

TEST(ControlOptions, PlusLowersTheResidualDragWithoutSlackOrPositiveWork) {
  const Scenario s = scenario("verification-0bl.yaml");
  const RunResult seed = run_closed_loop(s, config("gpt.yaml"));
  const RunResult plus = run_closed_loop(s, config("gpt-plus.yaml"));

  const StepFigures a = figures(seed), b = figures(plus);
  print("gpt.yaml", "verification-0bl.yaml", a);
  print("gpt-plus.yaml", "verification-0bl.yaml", b);
  EXPECT_LT(b.walk_N, a.walk_N);
  EXPECT_LE(b.walk_N, 2.5) << "residual target";
  // While walking away tethered: the cable never goes slack long, the
  // motor never does positive work on the person (cable force × pelvis
  // speed toward the base), and it never reels.
  long walking = 0, slack = 0;
  double work_on_person_J = 0;
  for (std::size_t k = 1; k < plus.samples.size(); ++k) {
    const Sample& x = plus.samples[k];
    if (x.mode != WalkerMode::kWalking || !x.attached) continue;
    ++walking;
    if (x.tension_N < 0.05) ++slack;
    const double p = -x.path_force_N * x.v_m_s * 1e-3;
    if (p > 0) work_on_person_J += p;
    EXPECT_GE(x.motor_cmd_A, -1e-9) << "t " << x.t_s;
  }
  std::printf("  plus 0 %% BL: walking ticks %ld, slack ticks %ld, positive work on the person %.4f J\n", walking,
              slack, work_on_person_J);
  EXPECT_GT(walking, 10000);
  // The walker's own decelerations leave the seed's cable slack now and
  // then too (a_slack below); less friction may not make that much worse.
  // Over figure 7's five trials (docs/performance.md) ours is slack 0.56 %
  // of the walk against the seed's 0.33 % (1.7×); one trial's count moves by
  // tens of ticks when the integrator's steps change within its tolerance
  // (256 or 275 ticks here against the seed's 165), so the bound is 2×.
  EXPECT_LE(static_cast<double>(b.slack_ticks), 2.0 * static_cast<double>(a.slack_ticks) + 10.0);
  EXPECT_EQ(slack, b.slack_ticks);
  EXPECT_EQ(work_on_person_J, 0.0);
}

/// A rig without a load cell (sensors.load_cell_rate_Hz: 0, no sample ever):
/// the force loop reads the shaft-model estimate (force_loop.source: auto)
/// and cannot learn the eq. 3.3.2 correction (docs/control-core.md), so the
/// brake's inverse model must be calibrated (§2.3.1). Uncalibrated — the
/// plant's brake is 34–48 % stronger than eq. 3.3.2 at steady state — the
/// plus options stay safe but aim too high; with the inverse model that
/// gpt-recalibrate fitted on this plant (docs/analysis.md, the §2.3.1 run:
/// i = −0.32941 + 1.1999 τ^1/2 − 4.1763 τ^1/3 + 3.4026 τ^1/4) they hold the
/// set force without a load cell, steadier and released sooner than the
/// seed's controller.
TEST(ControlOptions, WithoutALoadCellThePlusOptionsNeedTheCalibratedBrake) {
  Scenario s = scenario("verification-40bl.yaml");
  s.sensors.load_cell_rate_Hz = 0.0;
  const gpt::core::PowerModel recalibrated{-0.32941, 1.1999, -4.1763, 3.4026};
  const gpt::core::Params seed_p = config("gpt.yaml");
  gpt::core::Params plus_p = config("gpt-plus.yaml");
  const RunResult seed = run_closed_loop(s, seed_p);
  const RunResult plus = run_closed_loop(s, plus_p);
  plus_p.brake.gpt = recalibrated;
  const RunResult plus_cal = run_closed_loop(s, plus_p);
  const StepFigures a = figures(seed), b = figures(plus), c = figures(plus_cal);
  print("gpt.yaml, no load cell", "verification-40bl.yaml", a);
  print("gpt-plus.yaml, no load cell", "verification-40bl.yaml", b);
  print("gpt-plus.yaml, no load cell, recalibrated brake", "verification-40bl.yaml", c);
  for (const RunResult* rr : {&plus, &plus_cal}) {
    EXPECT_EQ(rr->trials_started, 5);
    std::uint32_t faults = 0;
    for (const Sample& x : rr->samples) {
      faults |= x.faults;
      if (x.mode == WalkerMode::kWalking && x.attached) {
        EXPECT_GE(x.motor_cmd_A, -1e-9) << "t " << x.t_s;
      }
    }
    EXPECT_EQ(faults & ~static_cast<std::uint32_t>(gpt::core::kFaultSwitchImplausible), 0u) << "faults " << faults;
  }
  EXPECT_LT(b.work_pos_J, 0.01 * -b.work_neg_J);
  EXPECT_LT(c.work_pos_J, 0.01 * -c.work_neg_J);
  ASSERT_GT(c.steps, 20);
  EXPECT_LE(std::fabs(c.mean_ratio - 1.0), 0.05) << "calibrated: on the set force without a load cell";
  EXPECT_LT(c.sd_N, a.sd_N);
  EXPECT_LT(c.term_s, a.term_s) << "the release boost and the prediction need no load cell";
  EXPECT_LT(c.peak_ratio, a.peak_ratio);
}

/// §3.7: the person walks at α = 0.5 rad to the device axis; the load cell
/// reads T = τ/(r cos α). The operator tells the core α (SetParam
/// walking_angle_rad) and, in the second run, switches the compensation on
/// from the script (SetParam walking_angle_comp = 1): the brake torque is
/// then F·r·cos α and the tension is back near what α = 0 gives.
TEST(ControlOptions, WalkingAngleCompensationSwitchedFromTheScript) {
  constexpr double kAlpha = 0.5;
  Scenario straight = scenario("verification-40bl.yaml");
  Scenario angled = straight;
  angled.subject.walking_angle_rad = kAlpha;
  ScriptCommand set_alpha;
  set_alpha.t_s = 0.5;
  set_alpha.kind = ScriptKind::kSet;
  set_alpha.param = "walking_angle_rad";
  set_alpha.value = kAlpha;
  angled.script.insert(angled.script.begin(), set_alpha);
  Scenario compensated = angled;
  ScriptCommand comp_on = set_alpha;
  comp_on.t_s = 0.6;
  comp_on.param = "walking_angle_comp";
  comp_on.value = 1.0;
  compensated.script.insert(compensated.script.begin() + 1, comp_on);
  const gpt::core::Params seed = config("gpt.yaml");
  EXPECT_EQ(seed.brake.compensate_walking_angle, false);
  const StepFigures f0 = figures(run_closed_loop(straight, seed));
  const StepFigures fa = figures(run_closed_loop(angled, seed));
  const StepFigures fc = figures(run_closed_loop(compensated, seed));
  const StepFigures fp = figures(run_closed_loop(angled, config("gpt-plus.yaml")));
  print("gpt.yaml α=0", "verification-40bl.yaml", f0);
  print("gpt.yaml α=0.5", "verification-40bl.yaml", fa);
  print("gpt.yaml α=0.5 comp", "verification-40bl.yaml", fc);
  print("gpt-plus.yaml α=0.5", "verification-40bl.yaml", fp);
  // Uncompensated the tension rises by ≈ 1/cos α (1.14); compensated it is
  // within a few per cent of the straight walk; the plus loop is on target.
  EXPECT_GT(fa.mean_ratio / f0.mean_ratio, 1.08);
  EXPECT_NEAR(fc.mean_ratio / f0.mean_ratio, 1.0, 0.04);
  EXPECT_LT(std::fabs(fc.mean_ratio - f0.mean_ratio), std::fabs(fa.mean_ratio - f0.mean_ratio));
  EXPECT_NEAR(fp.mean_ratio, 1.0, 0.04);
}

/// Every shipped scenario of the GPT rig runs with either configuration
/// through gptd (--sim --fast), and gptd's exit code (every scripted command
/// met its expectation, docs/daemon.md) is the same.
TEST(ControlOptions, EveryShippedGptScenarioRunsWithEitherConfig) {
  int ran = 0;
  for (const auto& e : std::filesystem::directory_iterator(src("config/scenarios"))) {
    if (e.path().extension() != ".yaml") continue;
    const Scenario sc = load_scenario(e.path().string());
    if (sc.rig.kind != RigKind::kGpt) continue;  // force-display rigs run config/force-display*.yaml
    int rc[2] = {-1, -1};
    const char* cfgs[2] = {"gpt.yaml", "gpt-plus.yaml"};
    for (int i = 0; i < 2; ++i) {
      const std::string cmd = std::string(GPTD_BIN) + " --sim --fast --no-dds --log-level error --config " +
                              src(std::string("config/") + cfgs[i]) + " --scenario " + e.path().string() +
                              " > /dev/null";
      rc[i] = std::system(cmd.c_str());
    }
    EXPECT_EQ(rc[0], 0) << e.path() << " with config/gpt.yaml";
    EXPECT_EQ(rc[1], 0) << e.path() << " with config/gpt-plus.yaml";
    ++ran;
  }
  EXPECT_GE(ran, 10);
}

}  // namespace
