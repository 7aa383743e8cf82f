// Predictive gait timing (predict.enabled, gpt/core/gait_predictor.hpp)
// through the closed loop (the runtime's Session around the virtual plant):
// config/gpt-plus.yaml with and without the prediction on the healthy walker
// (the §3.4.1 verification scenario, 110 steps/min) and the fast one (132
// steps/min, 1.5 m/s), and on an irregular hemiparetic walker
// (stride_variability 0.08): its intervals from the toe-offs scatter beyond
// max_sd_s, so the fallback to reactive switching must engage there, its
// onsets are predicted from the heel strike where that anchor is steady
// enough, and nothing unsafe may happen.
//
// Delays as gpt-analyze measures them (tools/analysis/gpt_analysis/
// verification.py, Table 3.2): per brake episode, the intended onset is the
// true unresisted toe-off nearest to activation in [−0.3, +0.1] s, the
// intended termination the true resisted toe-off nearest to release in the
// same window; onset = first tension above 4.5 N (Table 3.3's residual) −
// intended onset; termination = first tension below 4.5 N after the release
// − intended termination.
//
// Diagnostics (unset in ctest): GPT_PREDICT_DUMP=1 prints the detected
// onset and release intervals and brake episodes of each run (=2: and the
// ticks around short episodes); GPT_PREDICT_SD, _HIST, _MIN, _ON, _OFF, _TOL
// override predict.max_sd_s, history_strides, min_strides, lead_on_s,
// lead_off_s, cancel_tol_s; GPT_PREDICT_SCENARIO replaces the healthy
// walker's verification-40bl.yaml (how the defaults were chosen,
// docs/control-core.md).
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

struct Tick {
  double t;
  bool rc, urc;        ///< true contact
  bool walking;
  double tension_N, brake_A, v_m_s;
  gpt::core::State state;
  std::uint32_t limits, faults;
  bool r_on, ur_on;    ///< detected (the core's Ron / URon)
};

std::vector<Tick> run(const Scenario& s, const gpt::core::Params& params) {
  const double dt = 1.0 / params.control_rate_Hz;
  (void)gpt::rt::flush_denormals();
  gpt::gptd::Rig rig = gpt::gptd::make_sim_rig(s, dt, 1e-4);
  rig.devices->start();
  gpt::core::Controller ctrl(params);
  gpt::runtime::Session session(*rig.devices, ctrl, gpt::gptd::translate_script(s.script, params), rig.sim, nullptr);
  const long n = static_cast<long>(std::llround(s.end_time_s / dt));
  std::vector<Tick> v;
  v.reserve(static_cast<std::size_t>(n + 1));
  for (long k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) * dt;
    const gpt::runtime::TelemetrySample& x = session.tick(static_cast<std::uint64_t>(k), t, dt);
    const gpt::GroundTruth& g = x.truth;
    v.push_back(Tick{t, g.r_contact, g.ur_contact, static_cast<WalkerMode>(g.walker_mode) == WalkerMode::kWalking,
                     g.tension_N, g.brake_applied_A, g.pelvis_v_m_s, x.state, x.limits, x.faults, x.r_on, x.ur_on});
  }
  return v;
}

struct Figures {
  Stat onset_s, term_s;
  Stat onset_pred_s, term_pred_s;  ///< the episodes whose activation / release the prediction made
  double wrong_phase_Ns = 0;   ///< tension outside true resisted single stance while walking
  double resisted_Ns = 0;      ///< tension in true resisted single stance while walking
  long walking = 0, reactive = 0, early = 0;
  long early_outside = 0;      ///< early flags in a state where the brake may not act
  double work_pos_J = 0;       ///< cable work on the walker (pulling them back is negative)
};

double nearest(const std::vector<double>& ev, double t) {
  double best = NAN;
  for (double e : ev)
    if (e >= t - 0.3 && e <= t + 0.1 && (std::isnan(best) || std::fabs(e - t) < std::fabs(best - t))) best = e;
  return best;
}

Figures figures(const std::vector<Tick>& v) {
  Figures f;
  std::vector<double> r_to, ur_to;
  for (std::size_t k = 1; k < v.size(); ++k) {
    if (!v[k].walking) continue;
    if (v[k - 1].rc && !v[k].rc) r_to.push_back(v[k].t);
    if (v[k - 1].urc && !v[k].urc) ur_to.push_back(v[k].t);
  }
  for (std::size_t k = 1; k < v.size(); ++k) {
    const Tick& x = v[k];
    if (!x.walking) continue;
    ++f.walking;
    if (x.limits & gpt::core::kLimitPredictReactive) ++f.reactive;
    if (x.limits & gpt::core::kLimitPredictEarly) {
      ++f.early;
      if (x.state != gpt::core::State::kNonResisting && x.state != gpt::core::State::kResisting &&
          x.state != gpt::core::State::kResistingTimer)
        ++f.early_outside;
    }
    const double dt = x.t - v[k - 1].t;
    (x.rc && !x.urc ? f.resisted_Ns : f.wrong_phase_Ns) += x.tension_N * dt;
    const double p = -x.tension_N * x.v_m_s * dt;  // the tether pulls toward the base
    if (p > 0) f.work_pos_J += p;
  }
  for (std::size_t k = 1; k < v.size(); ++k) {
    if (!(v[k - 1].brake_A <= 0.0 && v[k].brake_A > 0.0)) continue;
    const std::size_t ka = k;
    std::size_t kr = ka;
    while (kr < v.size() && v[kr].brake_A > 0.0) ++kr;
    if (kr >= v.size()) break;
    std::size_t kon = ka;
    while (kon < kr && !(v[kon].tension_N > 4.5)) ++kon;
    std::size_t koff = kr;
    while (koff < v.size() && !(v[koff].tension_N < 4.5)) ++koff;
    if (koff >= v.size()) break;
    k = koff;
    if (!v[ka].walking || !v[koff].walking) continue;
    const double io = nearest(ur_to, v[ka].t), it = nearest(r_to, v[kr].t);
    if (std::getenv("GPT_PREDICT_DUMP")) {
      bool resisted = false;
      double peak = 0;
      for (std::size_t j = ka; j < kr; ++j) {
        resisted |= v[j].state == gpt::core::State::kResisting;
        peak = std::max(peak, v[j].tension_N);
      }
      std::printf("  episode t %.3f len %.3f resisted %d peak %.1f N early-on %d early-off %d\n", v[ka].t,
                  v[kr].t - v[ka].t, resisted, peak, (v[ka].limits & gpt::core::kLimitPredictEarly) != 0,
                  (v[kr].limits & gpt::core::kLimitPredictEarly) != 0);
      if (v[kr].t - v[ka].t < 0.2 && std::getenv("GPT_PREDICT_DUMP")[0] == '2')
        for (std::size_t j = ka - 20; j < kr + 20; j += 5)
          std::printf("    t %.3f state %d r %d ur %d brake %.4f T %.1f limits 0x%x\n", v[j].t,
                      static_cast<int>(v[j].state), v[j].r_on, v[j].ur_on, v[j].brake_A, v[j].tension_N, v[j].limits);
    }
    if (std::isnan(io) || std::isnan(it)) continue;
    if (kon < kr) f.onset_s.add(v[kon].t - io);
    f.term_s.add(v[koff].t - it);
    if (kon < kr && (v[ka].limits & gpt::core::kLimitPredictEarly)) f.onset_pred_s.add(v[kon].t - io);
    if (v[kr].limits & gpt::core::kLimitPredictEarly) f.term_pred_s.add(v[koff].t - it);
  }
  return f;
}

void dump_intervals(const std::vector<Tick>& v) {
  double last_r = -1, last_ur = -1;
  bool await_entry = false, await_rel = false;
  for (std::size_t k = 1; k < v.size(); ++k) {
    const bool entry = !(v[k - 1].r_on && !v[k - 1].ur_on) && (v[k].r_on && !v[k].ur_on);
    if (v[k - 1].r_on && !v[k].r_on) {
      if (await_rel) std::printf("  b %.3f\n", v[k].t - last_ur);
      last_r = v[k].t; await_entry = true; await_rel = false;
    }
    if (v[k - 1].ur_on && !v[k].ur_on) { last_ur = v[k].t; await_rel = true; }
    if (entry && await_entry) {
      std::printf("  a %.3f  t %.3f walking %d  reactive %d\n", v[k].t - last_r, v[k].t, v[k].walking,
                  (v[k].limits & gpt::core::kLimitPredictReactive) != 0);
      await_entry = false;
    }
  }
}

void print(const char* tag, const Figures& f) {
  std::printf("[%s] onset %.4f ± %.4f s (n=%ld)  termination %.4f ± %.4f s (n=%ld)  wrong-phase %.2f N·s  "
              "resisted %.2f N·s  reactive %ld / early %ld of %ld walking ticks  W+ %.4f J\n"
              "    predicted episodes: onset %.4f ± %.4f s (n=%ld)  termination %.4f ± %.4f s (n=%ld)\n",
              tag, f.onset_s.mean(), f.onset_s.sd(), f.onset_s.n, f.term_s.mean(), f.term_s.sd(), f.term_s.n,
              f.wrong_phase_Ns, f.resisted_Ns, f.reactive, f.early, f.walking, f.work_pos_J, f.onset_pred_s.mean(),
              f.onset_pred_s.sd(), f.onset_pred_s.n, f.term_pred_s.mean(), f.term_pred_s.sd(), f.term_pred_s.n);
}

gpt::core::Params plus(bool predict) {
  gpt::core::Params p = config("gpt-plus.yaml");
  p.predict.enabled = predict;
  if (const char* e = std::getenv("GPT_PREDICT_SD")) p.predict.max_sd_s = std::atof(e);
  if (const char* e = std::getenv("GPT_PREDICT_HIST")) p.predict.history_strides = std::atoi(e);
  if (const char* e = std::getenv("GPT_PREDICT_MIN")) p.predict.min_strides = std::atoi(e);
  if (const char* e = std::getenv("GPT_PREDICT_ON")) p.predict.lead_on_s = std::atof(e);
  if (const char* e = std::getenv("GPT_PREDICT_OFF")) p.predict.lead_off_s = std::atof(e);
  if (const char* e = std::getenv("GPT_PREDICT_TOL")) p.predict.cancel_tol_s = std::atof(e);
  return p;
}

Scenario fast(Scenario s) {
  s.subject.cadence_steps_min = 132.0;  // as gpt_analysis/evidence.py's "fast" walker
  s.subject.speed_m_s = 1.5;
  return s;
}

void compare(const Scenario& s, const char* name) {
  const Figures a = figures(run(s, plus(false)));
  const std::vector<Tick> vb = run(s, plus(true));
  if (std::getenv("GPT_PREDICT_DUMP")) dump_intervals(vb);
  const Figures b = figures(vb);
  const std::string ta = std::string(name) + " gpt-plus predict off", tb = std::string(name) + " gpt-plus predict on";
  print(ta.c_str(), a);
  print(tb.c_str(), b);
  ASSERT_GT(a.onset_s.n, 20);
  ASSERT_GT(b.onset_s.n, 20);
  EXPECT_EQ(a.early, 0);
  EXPECT_GT(b.early, 0);
  EXPECT_EQ(b.early_outside, 0);
  // Regular walkers: predicting once the first strides of each walk are
  // over (a verification trial walks ≈ 10 strides, the first 2–3 reactive).
  EXPECT_LT(static_cast<double>(b.reactive), 0.45 * static_cast<double>(b.walking));
  EXPECT_GT(2 * b.onset_pred_s.n, b.onset_s.n) << "most onsets predicted";
  EXPECT_GT(2 * b.term_pred_s.n, b.term_s.n) << "most releases predicted";
  // Where the prediction acted the force is at the true event within a
  // radio frame or two on average (not before it: no resistance in the
  // unresisted foot's stance).
  EXPECT_LT(std::fabs(b.onset_pred_s.mean()), 0.015);
  EXPECT_LT(std::fabs(b.term_pred_s.mean()), 0.015);
  // The onset and termination delays: shorter, and within the targets.
  EXPECT_LT(b.onset_s.mean(), a.onset_s.mean() - 0.015);
  EXPECT_LT(b.term_s.mean(), a.term_s.mean() - 0.015);
  EXPECT_LE(b.onset_s.mean(), 0.025);
  EXPECT_LE(b.term_s.mean(), 0.050);
  // Neither early: the force still rises after the true toe-off on average
  // and the resisted single stance keeps its impulse.
  EXPECT_GT(b.onset_s.mean(), -0.02);
  EXPECT_GT(b.resisted_Ns, 0.9 * a.resisted_Ns);
  EXPECT_LT(b.wrong_phase_Ns, a.wrong_phase_Ns);
  EXPECT_LE(b.work_pos_J, a.work_pos_J + 0.01);
}

TEST(PredictiveTiming, HealthyWalkerOnsetAndTerminationWithAndWithoutPrediction) {
  const char* file = std::getenv("GPT_PREDICT_SCENARIO");  // diagnostics: another verification level
  compare(scenario(file ? file : "verification-40bl.yaml"), "healthy 40 % BL");
}

TEST(PredictiveTiming, FastWalkerOnsetAndTerminationWithAndWithoutPrediction) {
  compare(fast(scenario("verification-40bl.yaml")), "fast 40 % BL");
}

TEST(PredictiveTiming, IrregularWalkerFallsBackSafely) {
  Scenario s = scenario("hemiparetic-example.yaml");
  s.subject.stride_variability = 0.08;  // as gpt_analysis/evidence.py's "hemiparetic" walker
  s.subject.paretic_stance_scale = 1.2;
  const std::vector<Tick> va = run(s, plus(false)), vb = run(s, plus(true));
  if (std::getenv("GPT_PREDICT_DUMP")) dump_intervals(vb);
  const Figures a = figures(va), b = figures(vb);
  print("irregular gpt-plus predict off", a);
  print("irregular gpt-plus predict on", b);
  ASSERT_GT(b.walking, 10000);
  // The fallback engages: on most walking ticks the onset or the release is
  // reactive (the release intervals scatter at both anchors) ...
  EXPECT_GT(static_cast<double>(b.reactive), 0.6 * static_cast<double>(b.walking));
  // ... and the heel anchor predicts some onsets (the double support after
  // the detected heel strike varies far less than the stride).
  EXPECT_GE(b.onset_pred_s.n, 5);
  EXPECT_EQ(b.early_outside, 0);
  // Nothing unsafe: no fault the option alone raises, no Motor Error, the
  // brake never on in Idle or Reeling, no positive work on the person.
  std::uint32_t faults_a = 0, faults_b = 0;
  for (const Tick& x : va) faults_a |= x.faults;
  for (const Tick& x : vb) {
    faults_b |= x.faults;
    EXPECT_NE(x.state, gpt::core::State::kMotorError);
    if (x.state == gpt::core::State::kIdle || x.state == gpt::core::State::kReeling) {
      EXPECT_FALSE(x.limits & gpt::core::kLimitPredictEarly) << "t " << x.t;
    }
  }
  EXPECT_EQ(faults_b & ~faults_a, 0u) << "faults with prediction beyond those without";
  EXPECT_EQ(faults_b & gpt::core::kFaultFreePull, 0u);
  EXPECT_LE(b.work_pos_J, a.work_pos_J + 0.01);
  // And the delays are no worse than reactive switching's on average.
  EXPECT_LE(b.onset_s.mean(), a.onset_s.mean() + 0.005);
  EXPECT_LE(b.term_s.mean(), a.term_s.mean() + 0.005);
}

/// The shipped fault scenarios (config/scenarios/fault-*.yaml: radio loss,
/// stuck switches, standing while resisted, Stop at the peak, a reel while
/// attached) with config/gpt-plus.yaml, prediction off and on: the option
/// adds no fault, never acts while the radio is stale or the switch pattern
/// is faulted, never outside the walking states, and the brake is off in
/// Idle and Reeling.
TEST(PredictiveTiming, FaultScenariosAreNoWorseWithPrediction) {
  int ran = 0;
  for (const auto& e : std::filesystem::directory_iterator(src("config/scenarios"))) {
    const std::string name = e.path().filename().string();
    if (name.rfind("fault-", 0) != 0 || e.path().extension() != ".yaml") continue;
    const Scenario s = load_scenario(e.path().string());
    const std::vector<Tick> va = run(s, plus(false)), vb = run(s, plus(true));
    std::uint32_t fa = 0, fb = 0;
    long early = 0;
    for (const Tick& x : va) fa |= x.faults;
    for (const Tick& x : vb) {
      fb |= x.faults;
      const bool acted = (x.limits & gpt::core::kLimitPredictEarly) != 0;
      early += acted;
      if (acted) {
        EXPECT_EQ(x.faults & (gpt::core::kFaultRadioStale | gpt::core::kFaultSwitchPattern), 0u) << name << " t " << x.t;
        EXPECT_TRUE(x.state == gpt::core::State::kNonResisting || x.state == gpt::core::State::kResisting ||
                    x.state == gpt::core::State::kResistingTimer)
            << name << " t " << x.t;
      }
      if (x.state == gpt::core::State::kIdle || x.state == gpt::core::State::kReeling) {
        EXPECT_EQ(x.brake_A, 0.0) << name << " t " << x.t;
      }
    }
    std::printf("[%s] faults off 0x%x on 0x%x, early ticks %ld\n", name.c_str(), fa, fb, early);
    EXPECT_EQ(fb & ~fa, 0u) << name << ": faults with prediction beyond those without";
    ++ran;
  }
  EXPECT_GE(ran, 5);
}

}  // namespace
