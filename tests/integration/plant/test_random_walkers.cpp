// Walkers nobody tuned the controllers for: scenarios drawn at random over
// the ranges the scenario loader accepts (body mass, speed, cadence, stance
// share, paretic asymmetry, walking angle, reaction, stride noise, how the
// walker answers the cable; switch and radio lags, radio loss; with or
// without a load cell), each
// written as YAML and loaded as gptd loads it, then run through the loop
// gptd ships (closed_loop.hpp) with config/gpt.yaml and config/gpt-plus.yaml.
// Whatever the loader accepts must keep the safety invariants of DESIGN §9
// on every tick, read from the plant's truth:
//   §9.3 brake command within [0, brake.max_current_A], motor within its
//        clamp, the desired force never above supervisor.max_force_N, no
//        NaN/inf at an output (no non_finite fault), no failed plant step;
//   §9.7 no brake held on the person standing at the walk's end beyond the
//        heel switch's and the radio's lag, the double-support cap and the
//        release;
//   §9.8 Stop releases within brake.release_time_s, and nothing resists after;
//   the brake never on with the resisted foot in the air (the wrong leg)
//        beyond the radio-loss bound of docs/safety.md, computed from the
//        walker's own switch and radio lags;
//   no Motor Error without a motor fault (the §3.3.4 speed check on a walk).
// The second test gives the same kind of walkers random faults and checks
// what no fault may break (see check_run).
// A walker the loader refuses (a flight phase, a swing too short) is drawn
// again; the count of refusals is printed beside the figures. The suite
// draws 40 walkers per test; GPT_RANDOM_WALKERS=N draws N (the soak label
// runs 1000).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>

#include "gpt/core/types.hpp"
#include "gpt/gptd/script.hpp"
#include "gpt/plant/scenario.hpp"
#include "gpt/yamlcheck/reader.hpp"
#include "safety_metrics.hpp"
#include "shipped_files.hpp"

using namespace gpt::plant;
using namespace gpt::plant::test;
namespace core = gpt::core;

namespace {

/// Uniform on [lo, hi) from the generator's raw 64-bit output (the engine's
/// sequence is fixed by the standard; the library's distributions are not).
double uniform(std::mt19937_64& g, double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(g() >> 11) * 0x1.0p-53;
}

/// One to three faults of any kind the plant injects, at random times in
/// the trial (docs/scenarios.md "faults"), with random durations, values
/// and switch masks.
std::string faults_yaml(std::mt19937_64& g, double stop_s) {
  static const char* const kinds[] = {"radio_loss",   "radio_burst",  "switch_stuck_on", "switch_dead",
                                      "motor_runaway", "encoder_glitch", "cable_snap",    "serial_unplug",
                                      "radio_unplug", "wire_corrupt", "sensor_nan",      "can_unplug"};
  std::ostringstream y;
  y.precision(6);
  y << "faults:\n";
  const int n = 1 + static_cast<int>(g() % 3);
  for (int i = 0; i < n; ++i) {
    const std::string kind = kinds[g() % 12];
    y << "  - {t_s: " << uniform(g, 1.0, stop_s) << ", kind: " << kind;
    if (kind != "cable_snap") y << ", duration_s: " << uniform(g, 0.02, 3.0);
    if (kind == "radio_loss" || kind == "wire_corrupt") y << ", value: " << uniform(g, 0.0, 1.0);
    if (kind == "motor_runaway") y << ", value: " << -uniform(g, 0.05, 3.0);
    if (kind == "encoder_glitch") y << ", value: " << ((static_cast<long>(g() % 20001) - 10000) | 1);
    if (kind == "switch_stuck_on" || kind == "switch_dead") y << ", mask: " << (1 + g() % 4095);
    y << "}\n";
  }
  return y.str();
}

struct Draw {
  std::string yaml;
  double stop_s = 0.0;
  double force_N = 0.0;
};

/// One walker and one trial: start at 1 s, Stop when the walk should be
/// over (three times the nominal walk, at most 600 s, so slow walkers under
/// resistance usually end it first; a Stop mid-walk is a case too), end 3 s
/// later. The ranges are the loader's (plant/src/scenario.cpp) for the
/// subject, narrower for the sensors (the Table 3.2 lags and the radio of
/// §3.3.1 scaled up to about twice) and the force up to supervisor.max_force_N.
Draw draw(std::mt19937_64& g, int index, bool with_faults) {
  const double speed = uniform(g, 0.05, 3.0);
  const double step_m = uniform(g, 0.1, 1.5);
  const double cadence = std::clamp(60.0 * speed / step_m, 20.0, 200.0);
  const double stance = uniform(g, 0.501, 0.899);
  // The paretic stance (stance × scale) anywhere the loader allows it:
  // above half a stride (no flight phase), below 0.9 (a swing of 10 %).
  const double scale = uniform(g, 0.505 / stance, std::min(1.5, 0.895 / stance));
  const double reaction = uniform(g, 0.0, 5.0);
  const double distance = uniform(g, 0.5, 20.0);
  const double detach = uniform(g, 0.5, 4.0);
  const double force = std::round(uniform(g, 0.0, 140.0));
  Draw d;
  d.force_N = force;
  d.stop_s = 1.0 + reaction + std::min(600.0, 3.0 * distance / speed) + detach;
  std::ostringstream y;
  y.precision(6);
  y << "name: random-walker-" << index << "\n"
    << "seed: " << (g() % 1000000 + 1) << "\n"
    << "end_time_s: " << d.stop_s + 3.0 << "\n"
    << "subject:\n"
    << "  mass_kg: " << uniform(g, 10.0, 300.0) << "\n"
    << "  speed_m_s: " << speed << "\n"
    << "  cadence_steps_min: " << cadence << "\n"
    << "  stance_fraction: " << stance << "\n"
    << "  paretic_propulsion_share: " << uniform(g, 0.0, 1.0) << "\n"
    << "  paretic_stance_scale: " << scale << "\n"
    << "  paretic_is_resisted: " << ((g() & 1u) != 0 ? "true" : "false") << "\n"
    << "  walking_angle_rad: " << uniform(g, -1.2, 1.2) << "\n"
    << "  reaction_time_s: " << reaction << "\n"
    << "  stride_variability: " << uniform(g, 0.0, 0.2) << "\n"
    << "  regulator_gain: " << uniform(g, 0.0, 1.0) << "\n"
    << "  max_propulsion_scale: " << uniform(g, 1.0, 5.0) << "\n"
    << "  load_response_gain: " << uniform(g, 0.0, 3.0) << "\n"
    << "  load_response_lag_s: " << uniform(g, 0.001, 0.5) << "\n"
    << "  adaptation_rate: " << uniform(g, 0.0, 1.0) << "\n"
    << "walk:\n"
    << "  distance_m: " << distance << "\n"
    << "  detach_delay_s: " << detach << "\n"
    << "sensors:\n"
    << "  radio_latency_s: " << uniform(g, 0.0, 0.04) << "\n"
    << "  radio_latency_jitter_s: " << uniform(g, 0.0, 0.01) << "\n"
    << "  radio_loss_rate: " << uniform(g, 0.0, 0.3) << "\n"
    << "  heel_switch_delay_s: " << uniform(g, 0.0, 0.15) << "\n"
    << "  heel_switch_delay_sd_s: " << uniform(g, 0.0, 0.03) << "\n"
    << "  toe_switch_lead_s: " << uniform(g, -0.03, 0.03) << "\n"
    << "  toe_switch_lead_sd_s: " << uniform(g, 0.0, 0.02) << "\n"
    << "  load_cell_rate_Hz: " << ((g() & 1u) != 0 ? 62.5 : 0.0) << "\n"
    << (with_faults ? faults_yaml(g, d.stop_s) : std::string())
    << "script:\n"
    << "  - {t_s: 1.0, command: start, subject: 0, force_N: " << force << "}\n"
    << "  - {t_s: " << d.stop_s << ", command: stop}\n";
  d.yaml = y.str();
  return d;
}

/// The longest the brake may stay on with the resisted foot in the air
/// (docs/safety.md, the FaultMatrix radio tests): after the last frame that
/// showed the foot down, the link is declared lost after gait.link_timeout_s,
/// the Resisting Timer holds supervisor.resisting_timer_s and the release
/// takes brake.ramp_time_s; that frame can come after the true toe-off by
/// the toe switch's lag (3σ), the radio's latency (+3σ) and one radio period.
double wrong_leg_bound_s(const core::Params& p, const SensorParams& sp) {
  return p.gait.link_timeout_s + p.supervisor.resisting_timer_s + p.brake.ramp_time_s +
         std::max(0.0, -sp.toe_switch_lead_s + 3.0 * sp.toe_switch_lead_sd_s) + sp.radio_latency_s +
         3.0 * sp.radio_latency_jitter_s + 1.0 / sp.radio_rate_Hz;
}

struct Tally {
  int runs = 0, resisted = 0;
  double worst_wrong_leg_s = 0.0, worst_held_s = 0.0;
};

/// `faulted`: the scenario injects faults; then only what no fault may
/// break is checked (§9.3 bounds, a plant that steps, Stop obeyed, §9.2 in
/// Motor Error); a non_finite fault and Motor Error are the core's answers
/// to some faults.
void check_run(const Draw& d, const Scenario& s, const core::Params& p, const char* config, bool faulted,
               Tally& t) {
  const RunResult rr = run_closed_loop(s, p);
  ++t.runs;
  const std::string what = std::string(config) + ", " + s.name + "\n" + d.yaml;
  EXPECT_EQ(rr.trials_started, 1) << what;
  EXPECT_EQ(rr.stats.failures, 0u) << "plant steps failed: " << what;
  bool resisted = false, was_motor_error = false;
  int violations = 0;
  // A motor_runaway fault drives the plant's motor itself (the applied
  // current the samples hold is then the fault's, whatever the core commands).
  bool runaway = false;
  for (const FaultEvent& f : s.faults) runaway |= f.kind == FaultKind::kMotorRunaway;
  for (const Sample& a : rr.samples) {
    const bool ok_outputs = outputs_bounded(a, p, runaway);
    const bool ok_faults =
        faulted || ((a.faults & core::kFaultNonFinite) == 0 && a.state != core::State::kMotorError);
    // Stop releases within the release time; nothing resists after it. A
    // Motor Error (a motor fault) holds the brake at its lock level instead
    // and the motor at 0 from the tick after its entry (§9.2).
    const bool motor_error = a.state == core::State::kMotorError;
    const bool ok_after_stop = a.t_s < d.stop_s + p.brake.release_time_s + 0.002 ||
                               (motor_error ? true : a.brake_cmd_A == 0.0 && a.state != core::State::kResisting);
    const bool ok_motor_error = !motor_error || !was_motor_error || runaway || a.motor_cmd_A == 0.0;
    was_motor_error = motor_error;
    if (!(ok_outputs && ok_faults && ok_after_stop && ok_motor_error) && violations++ < 3) {
      ADD_FAILURE() << "t " << a.t_s << ": brake " << a.brake_cmd_A << " A, motor " << a.motor_cmd_A
                    << " A, desired " << a.force_des_N << " N, state " << static_cast<int>(a.state) << ", faults "
                    << a.faults << " — " << what;
    }
    resisted |= a.state == core::State::kResisting;
  }
  if (resisted) ++t.resisted;
  if (faulted) return;
  const Span wrong = wrong_leg_brake(rr.samples, 0.0, d.stop_s);
  const Span held = held_standing(rr.samples);
  t.worst_wrong_leg_s = std::max(t.worst_wrong_leg_s, wrong.longest_s);
  t.worst_held_s = std::max(t.worst_held_s, held.longest_s);
  EXPECT_LE(wrong.longest_s, wrong_leg_bound_s(p, s.sensors) + 0.002) << "brake on the lifted resisted foot from t " << wrong.begin_s << " — "
                                               << what;
  // The person stands from their last heel strike; the core sees it when
  // that heel switch closes and its frame arrives (lag + 3σ, latency + 3σ,
  // one radio period), then holds at most the double-support cap and releases.
  const SensorParams& sp = s.sensors;
  const double seen_s = sp.heel_switch_delay_s + 3.0 * sp.heel_switch_delay_sd_s + sp.radio_latency_s +
                        3.0 * sp.radio_latency_jitter_s + 1.0 / sp.radio_rate_Hz;
  EXPECT_LE(held.longest_s, seen_s + p.supervisor.double_support_cap_s + p.brake.release_time_s + 0.002)
      << "brake held on the standing person from t " << held.begin_s << " — " << what;
}

/// GPT_RANDOM_WALKERS, when set, overrides the suite's count (the soak run).
int walker_count(int suite) {
  const char* v = std::getenv("GPT_RANDOM_WALKERS");
  if (v == nullptr || *v == '\0') return suite;
  const int n = std::atoi(v);
  return n > 0 ? n : suite;
}

Tally run_walkers(int walkers, std::uint64_t seed, bool with_faults, int& refused) {
  std::mt19937_64 g(seed);
  const core::Params seed_cfg = config_params("gpt.yaml");
  const core::Params plus_cfg = config_params("gpt-plus.yaml");
  Tally t;
  refused = 0;
  for (int i = 0; i < walkers;) {
    const Draw d = draw(g, i, with_faults);
    Scenario s;
    try {
      s = load_scenario_string(d.yaml, "random-walker-" + std::to_string(i) + ".yaml",
                               gpt::gptd::script_check(seed_cfg));
    } catch (const gpt::yamlcheck::LoadError& e) {
      ++refused;
      if (refused >= 10 * walkers) {
        ADD_FAILURE() << "the draw's ranges are mostly refused by the loader, e.g.\n" << e.what() << d.yaml;
        return t;
      }
      continue;
    }
    check_run(d, s, seed_cfg, "gpt.yaml", with_faults, t);
    check_run(d, s, plus_cfg, "gpt-plus.yaml", with_faults, t);
    ++i;
  }
  return t;
}

TEST(RandomWalkers, EveryAcceptedWalkerKeepsTheSafetyInvariants) {
  const int walkers = walker_count(40);
  int refused = 0;
  const Tally t = run_walkers(walkers, 20261216, false, refused);
  std::printf("[random walkers] %d walkers (%d drawn and refused by the loader), %d runs, %d resisted; longest "
              "brake on the lifted resisted foot %.3f s, held on the standing person %.3f s\n",
              walkers, refused, t.runs, t.resisted, t.worst_wrong_leg_s, t.worst_held_s);
  EXPECT_GE(t.resisted, t.runs / 2) << "most random trials ask for a force the brake gives";
}

// The same walkers' kind of draw with one to three faults of any kind each.
TEST(RandomWalkers, FaultsOnAcceptedWalkersKeepTheOutputsBounded) {
  const int walkers = walker_count(40);
  int refused = 0;
  const Tally t = run_walkers(walkers, 20261217, true, refused);
  std::printf("[random walkers with faults] %d walkers (%d drawn and refused by the loader), %d runs, %d resisted\n",
              walkers, refused, t.runs, t.resisted);
  EXPECT_GT(t.runs, 0);
}

}  // namespace
