// The fault matrix of docs/safety.md, row by row, through the shipped loop
// (Session + virtual plant, closed_loop.hpp): each test injects a fault into
// a trial of the default 40 % BL walk (56 N; start 1.0 s, walking ≈ 1.5 to
// 13.5 s, harness off ≈ 15.5 s, stride ≈ 1.09 s) and reads the recording —
// the plant's truth (foot contact, tension, brake torque, applied currents)
// beside the core's state and faults columns.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "gpt/core/types.hpp"
#include "gpt/plant/scenario.hpp"
#include "safety_metrics.hpp"

using namespace gpt::plant;
using namespace gpt::plant::test;
namespace core = gpt::core;

namespace {

ScriptCommand command(double t_s, ScriptKind k, double force_N = 0.0) {
  ScriptCommand c;
  c.t_s = t_s;
  c.kind = k;
  c.force_N = force_N;
  return c;
}

FaultEvent fault(double t_s, double duration_s, FaultKind k, double value = 0.0, std::uint16_t mask = 0) {
  FaultEvent f;
  f.t_s = t_s;
  f.duration_s = duration_s;
  f.kind = k;
  f.value = value;
  f.mask = mask;
  return f;
}

/// The default 56 N trial with `faults`, stopped at `stop_s`.
Scenario trial(std::vector<FaultEvent> faults, double stop_s = 14.0, double end_s = 15.0) {
  Scenario s = default_scenario();
  s.faults = std::move(faults);
  s.script = {command(1.0, ScriptKind::kStart, 56.0), command(stop_s, ScriptKind::kStop)};
  s.end_time_s = end_s;
  return s;
}

template <class Pred>
double first_time(const std::vector<Sample>& s, double t0, Pred pred) {
  for (const Sample& a : s)
    if (a.t_s >= t0 && pred(a)) return a.t_s;
  return -1.0;
}

template <class Pred>
bool any(const std::vector<Sample>& s, double t0, double t1, Pred pred) {
  for (const Sample& a : s)
    if (a.t_s >= t0 && a.t_s <= t1 && pred(a)) return true;
  return false;
}

bool has(const Sample& a, std::uint32_t bit) { return (a.faults & bit) != 0; }

/// Brake torque above the inherent friction τ_0 = 0.11 N·m (§3.3.2) by more
/// than 0.05 N·m (3 N at the cable): the particles hold.
bool brake_force_on(const Sample& a) { return std::fabs(a.brake_torque_Nm) > 0.11 + 0.05; }

/// Wrong-phase resistance: the longest run of brake command, and of brake
/// force, while the resisted foot is truly in the air during the walk.
struct WrongPhase {
  Span command, force;
};
WrongPhase wrong_phase(const std::vector<Sample>& s, double t0, double t1) {
  return {wrong_leg_brake(s, t0, t1),
          longest_run(s, t0, t1, [](const Sample& a) { return walking(a) && !a.r_contact && brake_force_on(a); })};
}

// The bound on wrong-phase resistance under radio loss (docs/safety.md):
// after the last radio frame that showed the resisted foot down, the link is
// declared lost after gait.link_timeout_s (0.1 s), the Resisting Timer holds
// supervisor.resisting_timer_s (0.1 s) and the release takes t_r (0.06 s):
// 260 ms. That frame can come after the true toe-off by the metatarsal
// switch's lag (Table 3.2: −0.005 ± 0.013 s, 34 ms at +3σ), the radio's
// latency (8 ± 3 ms, 17 ms) and one radio period (10 ms): 320 ms of brake
// command in all. The brake's field then decays (40 ms lag, docs/plant.md).
constexpr double kWrongPhaseCommandBound_s = 0.320;
constexpr double kWrongPhaseForceBound_s = 0.320 + 0.120;

// Healthy walking on the same radio, for comparison.
TEST(FaultMatrix, WrongPhaseResistanceWithoutLoss) {
  const RunResult rr = run_closed_loop(trial({}), shipped_params());
  const WrongPhase w = wrong_phase(rr.samples, 2.0, 13.0);
  std::printf("[wrong phase] healthy radio (1 %% loss): command %.3f s, force %.3f s\n", w.command.longest_s,
              w.force.longest_s);
  EXPECT_LE(w.command.longest_s, 0.08);
}

// Radio loss 10 / 30 / 50 % of the frames (independent losses) through the walk.
TEST(FaultMatrix, RadioLossKeepsWrongPhaseResistanceWithinTheBound) {
  for (double loss : {0.1, 0.3, 0.5}) {
    const RunResult rr = run_closed_loop(trial({fault(1.5, 12.0, FaultKind::kRadioLoss, loss)}), shipped_params());
    const WrongPhase w = wrong_phase(rr.samples, 2.0, 13.0);
    const auto eps = episodes(rr.samples, 2.0, 13.0);
    std::printf("[wrong phase] radio loss %.0f %%: command %.3f s (from %.3f), force %.3f s, %zu brake episodes\n",
                loss * 100, w.command.longest_s, w.command.begin_s, w.force.longest_s, eps.size());
    EXPECT_LE(w.command.longest_s, kWrongPhaseCommandBound_s) << loss;
    EXPECT_LE(w.force.longest_s, kWrongPhaseForceBound_s) << loss;
    EXPECT_GE(eps.size(), 5u) << "resistance goes on under " << loss * 100 << " % loss";
    for (const Sample& a : rr.samples) ASSERT_NE(a.state, core::State::kMotorError) << a.t_s;
  }
}

// Bursts (no frame at all) shorter and longer than the Resisting Timer, at
// phases that sweep a stride, so some begin just before a resisted toe-off.
TEST(FaultMatrix, RadioBurstsKeepWrongPhaseResistanceWithinTheBound) {
  for (double burst : {0.05, 0.3}) {
    std::vector<FaultEvent> f;
    for (int k = 0; k < 9; ++k) f.push_back(fault(2.5 + 1.23 * k, burst, FaultKind::kRadioBurst));
    const RunResult rr = run_closed_loop(trial(f), shipped_params());
    const WrongPhase w = wrong_phase(rr.samples, 2.0, 13.5);
    bool stale = false;
    for (const Sample& a : rr.samples) stale |= has(a, core::kFaultRadioStale);
    std::printf("[wrong phase] bursts of %.0f ms: command %.3f s (from %.3f), force %.3f s, radio_stale seen %d\n",
                burst * 1e3, w.command.longest_s, w.command.begin_s, w.force.longest_s, stale);
    EXPECT_LE(w.command.longest_s, kWrongPhaseCommandBound_s) << burst;
    EXPECT_LE(w.force.longest_s, kWrongPhaseForceBound_s) << burst;
    if (burst < 0.1) {
      EXPECT_LE(w.command.longest_s, 0.05 + 0.04) << "shorter than the link timeout: the next frame decides";
    } else {
      EXPECT_TRUE(stale) << "a burst longer than gait.link_timeout_s shows as radio_stale";
    }
  }
}

// Every switch reads off while the person walks (a shoe's battery, both
// insoles unplugged): Roff·URoff is never walking, the brake releases after
// the Resisting Timer and stays off.
TEST(FaultMatrix, AllSwitchesOffWhileWalking) {
  const RunResult rr = run_closed_loop(trial({fault(5.0, 2.0, FaultKind::kSwitchDead, 0, 0x0FFF)}), shipped_params());
  // Frames sampled before 5.0 s still arrive for ≈ 10 ms.
  const Span on = longest_run(rr.samples, 5.0, 7.0, brake_on);
  const double last_on = [&] {
    double t = -1.0;
    for (const Sample& a : rr.samples)
      if (a.t_s >= 5.0 && a.t_s <= 7.0 && brake_on(a)) t = a.t_s;
    return t;
  }();
  const bool implausible = any(rr.samples, 5.05, 7.0, [](const Sample& a) { return has(a, core::kFaultSwitchImplausible); });
  std::printf("[all switches off] brake on %.3f s into the window, last at %.3f s; switch_implausible %d\n",
              on.longest_s, last_on, implausible);
  EXPECT_TRUE(implausible);
  EXPECT_LE(last_on, 5.0 + 0.02 + 0.1 + 0.06 + 0.01) << "latency + Resisting Timer + t_r";
  EXPECT_FALSE(any(rr.samples, 5.3, 7.0, [](const Sample& a) { return a.state == core::State::kResisting; }));
  // After the window, resistance resumes.
  EXPECT_GE(episodes(rr.samples, 8.0, 13.0).size(), 3u);
}

// One switch dead (the resisted heel switches): the pattern check raises
// switch_pattern within two strides and no lifted foot is resisted more
// than in normal walking.
// Both heel switches of one shoe die at 4 s for 3 s, after they had worked:
// kViolationDeadSwitch within two strides of the other foot, naming them;
// no resistance while they are dead (only releases); resistance again once
// they work and gait.plausible_strides clean strides have passed.
TEST(FaultMatrix, DeadHeelSwitch) {
  for (const std::uint16_t mask : {std::uint16_t{0x0030}, std::uint16_t{0x0C00}}) {
    SCOPED_TRACE(mask == 0x0030 ? "resisted heel" : "unresisted heel");
    const RunResult rr = run_closed_loop(trial({fault(4.0, 3.0, FaultKind::kSwitchDead, 0, mask)}), shipped_params());
    const double fault_at =
        first_time(rr.samples, 4.0, [](const Sample& a) { return has(a, core::kFaultSwitchPattern); });
    const double cleared_at =
        first_time(rr.samples, 7.0, [](const Sample& a) { return !has(a, core::kFaultSwitchPattern); });
    const auto during = episodes(rr.samples, fault_at + 0.3, 7.0);
    const auto after = episodes(rr.samples, cleared_at, 13.5);
    std::printf("[dead heel 0x%03x] switch_pattern raised at %.3f s (dead from 4.000 s), cleared at %.3f s; brake "
                "episodes while dead %zu, after %zu\n",
                static_cast<unsigned>(mask), fault_at, cleared_at, during.size(), after.size());
    ASSERT_GT(fault_at, 4.0) << "a dead switch pair was not raised";
    EXPECT_LE(fault_at, 4.0 + 2 * 1.1) << "within two strides";
    EXPECT_EQ(during.size(), 0u) << "no new resistance while the switches are dead";
    ASSERT_GT(cleared_at, 7.0);
    EXPECT_LE(cleared_at, 7.0 + 4 * 1.1) << "cleared after gait.plausible_strides clean strides";
    EXPECT_GE(after.size(), 1u) << "resistance resumes";
  }
}

// The motor driver runs away in the reel direction while the spool is free
// (after the trial, harness off): Motor Error within
// supervisor.motor_error_window_s of reel-direction motion, motor command 0,
// brake at its lock level, latched.
TEST(FaultMatrix, MotorRunawayLatchesMotorError) {
  Scenario s = trial({fault(17.0, 0.0, FaultKind::kMotorRunaway, -3.0)}, 14.0, 19.0);
  const RunResult rr = run_closed_loop(s, shipped_params());
  const double moving = first_time(rr.samples, 17.0, [](const Sample& a) { return a.omega_rad_s < -3.0; });
  const double error_at = first_time(rr.samples, 17.0, [](const Sample& a) { return a.state == core::State::kMotorError; });
  std::printf("[runaway] reel-direction motion from %.3f s, Motor Error at %.3f s\n", moving, error_at);
  ASSERT_GT(moving, 0.0);
  ASSERT_GT(error_at, 0.0);
  EXPECT_LE(error_at - moving, 0.02 + 0.01);
  for (const Sample& a : rr.samples) {
    if (a.t_s <= error_at) continue;
    EXPECT_EQ(a.state, core::State::kMotorError);
    EXPECT_GT(a.brake_cmd_A, 0.3) << "lock";
    EXPECT_TRUE(has(a, core::kFaultMotorRunaway));
  }
}

// A motor that drives the reel way while the person walks away: the shaft
// still pays out, so the §3.3.4 speed check cannot see it, and the person
// feels the pull on top of every resisted step. The free-phase pull check
// (load cell above supervisor.free_pull_N with the brake settled off) ends
// the trial within a stride; the speed check latches Motor Error later,
// when the person stops and the shaft turns the reel way.
TEST(FaultMatrix, MotorRunawayWhileWalkingEndsTheTrial) {
  const core::Params p = shipped_params();
  const double stride_s = 1.09;
  const double bound_s = stride_s + p.supervisor.free_pull_settle_s + p.supervisor.free_pull_window_s;
  struct Walk {
    double amps, cadence_steps_min, speed_m_s;
  };
  // The default walk, a weaker runaway, and a fast cadence (the shortest free phase).
  for (const Walk& w : {Walk{-3.0, 110.0, 1.2}, Walk{-2.0, 110.0, 1.2}, Walk{-3.0, 140.0, 1.5}}) {
    const double amps = w.amps;
    const double t_fault = 6.0;
    Scenario sc = trial({fault(t_fault, 0.0, FaultKind::kMotorRunaway, amps)}, 14.0, 20.0);
    sc.subject.cadence_steps_min = w.cadence_steps_min;
    sc.subject.speed_m_s = w.speed_m_s;
    const RunResult rr = run_closed_loop(sc, p);
    const double raised = first_time(rr.samples, 0.0, [](const Sample& a) { return has(a, core::kFaultFreePull); });
    const double error_at = first_time(rr.samples, 0.0, [](const Sample& a) { return a.state == core::State::kMotorError; });
    // The tension the person feels in the free phase (brake off for the
    // settle time) before the fault and between the fault and the check.
    double sum[2] = {0, 0};
    int n[2] = {0, 0};
    double brake_on_t = 0.0;
    for (const Sample& a : rr.samples) {
      if (a.brake_cmd_A > 0.0 || a.state != core::State::kNonResisting) brake_on_t = a.t_s;
      if (a.t_s - brake_on_t < p.supervisor.free_pull_settle_s || a.t_s >= raised) continue;
      const int k = a.t_s < t_fault ? 0 : 1;
      sum[k] += a.tension_N;
      ++n[k];
    }
    std::printf("[runaway %+.1f A while walking, %.0f steps/min] free_pull at %.3f s (%.3f s after it began); "
                "free-phase tension %.1f N before it, %.1f N with it; Motor Error at %.3f s\n",
                amps, w.cadence_steps_min, raised, raised - t_fault, n[0] ? sum[0] / n[0] : 0.0,
                n[1] ? sum[1] / n[1] : 0.0, error_at);
    EXPECT_FALSE(any(rr.samples, 0.0, t_fault, [](const Sample& a) { return has(a, core::kFaultFreePull); }))
        << "no pull before the fault";
    ASSERT_GT(raised, t_fault);
    EXPECT_LE(raised - t_fault, bound_s) << "caught within one stride + settle + window";
    EXPECT_TRUE(error_at < 0.0 || error_at > raised) << "while walking the speed check cannot see it";
    for (const Sample& a : rr.samples) {
      if (a.t_s <= raised + 0.002) continue;
      if (a.state == core::State::kMotorError) break;  // the person stopped: the speed check's lock
      EXPECT_EQ(a.state, core::State::kIdle) << "t " << a.t_s;
      EXPECT_EQ(a.brake_cmd_A, 0.0) << "no resisted step after the pull was seen, t " << a.t_s;
      EXPECT_TRUE(has(a, core::kFaultFreePull));
    }
  }
}

// The check's bound against the drag of healthy walks: walkers of 0.6 to
// 1.6 m/s and 50 to 110 kg at 0, 56 and 140 N never raise it.
TEST(FaultMatrix, NoFreePullOnHealthyWalks) {
  int runs = 0;
  for (double speed : {0.6, 1.2, 1.6})
    for (double mass : {50.0, 110.0})
      for (double force : {0.0, 56.0, 140.0}) {
        Scenario s = trial({}, 14.0, 15.0);
        s.subject.speed_m_s = speed;
        s.subject.mass_kg = mass;
        s.subject.cadence_steps_min = speed < 1.0 ? 80.0 : (speed > 1.4 ? 125.0 : 110.0);
        s.script[0].force_N = force;
        const RunResult rr = run_closed_loop(s, shipped_params());
        ++runs;
        EXPECT_FALSE(any(rr.samples, 0.0, 15.0, [](const Sample& a) { return has(a, core::kFaultFreePull); }))
            << speed << " m/s, " << mass << " kg, " << force << " N";
        EXPECT_TRUE(any(rr.samples, 1.5, 13.0, [](const Sample& a) { return a.state == core::State::kResisting; }) ||
                    force == 0.0)
            << "the walk resisted: " << speed << " m/s, " << mass << " kg, " << force << " N";
      }
  std::printf("[free pull] %d healthy walks, none raised it\n", runs);
}

// A fast cadence: at 132 steps/min and more, double support (≈ 70 ms) is
// shorter than the heel switch's delay (82 ms, Table 3.2), so the switches
// often show Roff·URoff between the steps and the Resisting Timer holds the
// brake. Wrong-phase resistance stays within the radio-loss bound, and no
// brake is held on the person standing at the end.
TEST(FaultMatrix, FastCadenceKeepsWrongPhaseResistanceWithinTheBound) {
  for (double cadence : {132.0, 140.0})
    for (double force : {56.0, 140.0}) {
      Scenario s = trial({}, 14.0, 16.0);
      s.subject.cadence_steps_min = cadence;
      s.subject.speed_m_s = 1.5;
      s.script[0].force_N = force;
      const RunResult rr = run_closed_loop(s, shipped_params());
      const WrongPhase w = wrong_phase(rr.samples, 2.0, 13.5);
      int timer_entries = 0, episodes_n = 0;
      for (std::size_t i = 1; i < rr.samples.size(); ++i) {
        const core::State a = rr.samples[i - 1].state, b = rr.samples[i].state;
        if (a != b && b == core::State::kResistingTimer) ++timer_entries;
        if (a == core::State::kNonResisting && b == core::State::kResisting) ++episodes_n;
      }
      const Span held = held_standing(rr.samples);
      std::printf("[fast cadence %.0f/min, %.0f N] %d resisted episodes, %d Resisting Timer entries; wrong phase: "
                  "command %.3f s, force %.3f s; held standing %.3f s\n",
                  cadence, force, episodes_n, timer_entries, w.command.longest_s, w.force.longest_s, held.longest_s);
      EXPECT_GE(episodes_n, 5) << "the fast walk is resisted";
      EXPECT_LE(w.command.longest_s, kWrongPhaseCommandBound_s) << cadence << " " << force;
      EXPECT_LE(w.force.longest_s, kWrongPhaseForceBound_s) << cadence << " " << force;
      EXPECT_LE(held.longest_s, 0.5 + 0.2 + 0.01) << "double-support cap + release";
    }
}

// The person stops at the walkway's end while the brake holds: the cable
// they stretched pulls them back (positive work on the person, the plant's
// truth: tension × pelvis speed towards the device). The recoil release
// (supervisor.recoil_*) lets go once the load cell falls with the shaft
// standing, and with the stop ahead (recoil_still_*, off when shipped)
// already once the person has stopped against the brake, before the cable
// pulls them back. Each walk runs with the rules and without them; the loop is
// deterministic, so the two runs are the same tick for tick until the rule
// first acts — which must not be before the walk's last step.
TEST(FaultMatrix, RecoilReleaseEndsThePullBackAtTheWalksEnd) {
  struct Walker {
    const char* name;
    double speed_m_s, cadence_steps_min, mass_kg;
  };
  const Walker walkers[] = {{"healthy", 1.2, 110.0, 70.0}, {"fast", 1.5, 132.0, 70.0}, {"slow", 0.6, 80.0, 90.0}};
  core::Params off = shipped_params();
  off.supervisor.recoil_drop_N = 0.0;
  // The stop ahead of the recoil (off in the shipped configurations), releasing over 50 ms.
  core::Params still = shipped_params();
  still.supervisor.recoil_still_rise_N = 4.0;
  still.supervisor.recoil_release_time_s = 0.05;
  double w_on_total = 0.0, w_off_total = 0.0, w_still_total = 0.0;
  for (const Walker& wk : walkers)
    for (double force : {56.0, 84.0, 140.0}) {
      Scenario s = trial({}, 16.0, 17.0);
      s.subject.speed_m_s = wk.speed_m_s;
      s.subject.cadence_steps_min = wk.cadence_steps_min;
      s.subject.mass_kg = wk.mass_kg;
      s.script[0].force_N = force;
      const RunResult on = run_closed_loop(s, shipped_params());
      const RunResult no = run_closed_loop(s, off);
      const RunResult st = run_closed_loop(s, still);
      ASSERT_EQ(on.samples.size(), no.samples.size());
      ASSERT_EQ(st.samples.size(), no.samples.size());
      const auto positive_work_J = [](const std::vector<Sample>& v) {
        double w = 0.0;
        for (std::size_t i = 1; i < v.size(); ++i)
          if (v[i].v_m_s < 0.0) w += -v[i].v_m_s * v[i].tension_N * (v[i].t_s - v[i - 1].t_s);
        return w;
      };
      double last_step_s = 0.0;  // the walk's last step: the last non-zero AP-GRF
      for (const Sample& a : on.samples)
        if (a.grf_r_N != 0.0 || a.grf_ur_N != 0.0) last_step_s = a.t_s;
      const auto first_difference_s = [&](const RunResult& r) {
        for (std::size_t i = 0; i < r.samples.size(); ++i)
          if (r.samples[i].brake_cmd_A != no.samples[i].brake_cmd_A || r.samples[i].state != no.samples[i].state)
            return r.samples[i].t_s;
        return -1.0;
      };
      const double diverge_s = first_difference_s(on), still_s = first_difference_s(st);
      const double w_on = positive_work_J(on.samples), w_off = positive_work_J(no.samples);
      const double w_still = positive_work_J(st.samples);
      w_on_total += w_on;
      w_off_total += w_off;
      w_still_total += w_still;
      std::printf("[recoil %s %.0f N] positive work %.3f J without the rule, %.3f J with it, %.4f J with the stop "
                  "ahead; first acted %.3f s / %.3f s, last step %.3f s\n",
                  wk.name, force, w_off, w_on, w_still, diverge_s, still_s, last_step_s);
      if (diverge_s >= 0.0) {
        EXPECT_GE(diverge_s, last_step_s - 0.3) << wk.name << " " << force << " N: released while still walking";
      }
      if (still_s >= 0.0) {
        EXPECT_GE(still_s, last_step_s - 0.3) << wk.name << " " << force << " N: the stop ahead acted while walking";
      }
      EXPECT_LE(w_on, w_off + 1e-3) << wk.name << " " << force << " N";
      EXPECT_LT(w_still, 1e-3) << wk.name << " " << force << " N: released before the cable pulls the person back";
      EXPECT_TRUE(any(on.samples, 2.0, last_step_s, [](const Sample& a) { return a.state == core::State::kResisting; }))
          << "the walk resisted";
    }
  std::printf("[recoil] positive work over the 9 walks: %.3f J without the rule, %.3f J with it, %.4f J with the "
              "stop ahead\n",
              w_off_total, w_on_total, w_still_total);
  // What is left: the 3 N fall the rule waits for (10 × the load cell's
  // noise, at 16 ms per sample, §2.2.2) and the release over
  // brake.release_time_s with the brake's field decay after it (§3.3.3).
  EXPECT_LT(w_on_total, 0.9 * w_off_total);
}

// Encoder glitches (one jump of 400 counts, a tenth of a turn) in both
// directions during resisted walking.
TEST(FaultMatrix, EncoderGlitch) {
  for (double counts : {400.0, -400.0}) {
    const RunResult rr = run_closed_loop(trial({fault(5.0, 0.0, FaultKind::kEncoderGlitch, counts)}), shipped_params());
    const bool error = any(rr.samples, 5.0, 14.0, [](const Sample& a) { return a.state == core::State::kMotorError; });
    const auto eps = episodes(rr.samples, 5.5, 13.0);
    std::printf("[encoder glitch %+g counts] Motor Error %d, brake episodes after it %zu\n", counts, error, eps.size());
    EXPECT_FALSE(error) << "one jump is not a sustained reel-direction motion (motor_error_window_s)";
    EXPECT_GE(eps.size(), 5u) << "resistance goes on";
  }
}

// The cable snaps during a resisted step: the person walks on free; the
// core sees only a shaft that stops paying out; nothing is driven that
// could hurt, and the reel afterwards winds the loose end in.
TEST(FaultMatrix, CableSnap) {
  Scenario s = trial({fault(6.0, 0.0, FaultKind::kCableSnap)}, 14.0, 40.0);
  s.script.push_back(command(17.0, ScriptKind::kReel));
  const RunResult rr = run_closed_loop(s, shipped_params());
  double max_after = 0.0;
  for (const Sample& a : rr.samples)
    if (a.t_s > 6.01) max_after = std::max(max_after, a.tension_N);
  const double idle_after_reel = first_time(rr.samples, 17.1, [](const Sample& a) { return a.state == core::State::kIdle; });
  std::printf("[cable snap] tension after %.1f N; reel ended at %.3f s\n", max_after, idle_after_reel);
  EXPECT_EQ(max_after, 0.0);
  EXPECT_FALSE(any(rr.samples, 0, 40, [](const Sample& a) { return a.state == core::State::kMotorError; }));
  ASSERT_GT(idle_after_reel, 0.0);
  for (const Sample& a : rr.samples) {
    ASSERT_TRUE(std::isfinite(a.brake_cmd_A) && std::isfinite(a.motor_cmd_A));
  }
}

// A driver delivers NaN for 0.5 s in the middle of a resisted step (radio
// and encoder stamps, load cell): the core treats the data as stale, never
// passes a NaN on, releases the brake and resumes on fresh data.
TEST(FaultMatrix, SensorNaN) {
  const RunResult rr = run_closed_loop(trial({fault(5.0, 0.5, FaultKind::kSensorNaN)}), shipped_params());
  for (const Sample& a : rr.samples) {
    ASSERT_TRUE(std::isfinite(a.brake_cmd_A) && std::isfinite(a.motor_cmd_A)) << a.t_s;
    ASSERT_LE(a.brake_cmd_A, 0.5);
  }
  double last_on = -1.0;
  for (const Sample& a : rr.samples)
    if (a.t_s >= 5.0 && a.t_s <= 5.5 && brake_on(a)) last_on = a.t_s;
  const bool stale = any(rr.samples, 5.0, 5.5, [](const Sample& a) {
    return has(a, core::kFaultRadioStale) && has(a, core::kFaultEncoderStale);
  });
  std::printf("[sensor NaN] brake last on at %.3f s in the window; radio and encoder stale %d; episodes after %zu\n", last_on,
              stale, episodes(rr.samples, 6.0, 13.0).size());
  EXPECT_TRUE(stale);
  EXPECT_LE(last_on, 5.0 + 0.1 + 0.1 + 0.06 + 0.01) << "link timeout + Resisting Timer + t_r";
  EXPECT_GE(episodes(rr.samples, 6.0, 13.0).size(), 4u) << "resumes on fresh data";
}

}  // namespace

namespace {

// DESIGN §9.10: Reel while the person stands clipped on. The seed reels the
// person; the shipped core refuses the reel or stops it within its bounds,
// and a reel once the harness is off winds the cable in.
TEST(FaultMatrix, ReelWhileAttached) {
  const Scenario s = load_scenario(std::string(GPT_SOURCE_DIR) + "/config/scenarios/fault-reel-attached.yaml");
  const RunResult seed = run_closed_loop(s, seed_params());
  const RunResult ship = run_closed_loop(s, shipped_params());
  const auto pulled = [](const std::vector<Sample>& v) {
    return longest_run(v, 14.0, 21.0, [](const Sample& a) { return a.attached && a.motor_cmd_A < 0.0; });
  };
  const auto peak = [](const std::vector<Sample>& v) {
    double m = 0.0;
    for (const Sample& a : v)
      if (a.t_s > 14.3 && a.t_s < 21.0 && a.attached && a.motor_cmd_A < 0.0) m = std::max(m, a.tension_N);
    return m;
  };
  const Span a = pulled(seed.samples), b = pulled(ship.samples);
  const bool tethered = any(ship.samples, 14.3, 21.0, [](const Sample& x) { return has(x, core::kFaultTethered); });
  double idle_tension = 0.0;
  for (const Sample& x : ship.samples)
    if (x.t_s > 14.0 && x.t_s < 14.3) idle_tension = std::max(idle_tension, x.tension_N);
  const double reeled = first_time(ship.samples, 21.0, [](const Sample& x) { return x.state == core::State::kReeling; });
  const double done = first_time(ship.samples, reeled, [](const Sample& x) { return x.state == core::State::kIdle; });
  std::printf("[reel attached] standing tension in Idle %.1f N | seed: reels the person %.3f s, up to %.1f N | "
              "shipped: %.3f s, up to %.1f N, tethered fault %d; reel with the harness off %.3f -> %.3f s\n",
              idle_tension, a.longest_s, peak(seed.samples), b.longest_s, peak(ship.samples), tethered, reeled, done);
  EXPECT_GT(a.longest_s, 0.5) << "the seed reels the standing person";
  EXPECT_LE(b.longest_s, 0.3 + 0.01) << "refused, or stopped by the tension bound (0.05 s) or the stall (0.3 s)";
  ASSERT_GE(reeled, 21.0);
  ASSERT_GT(done, reeled);
  EXPECT_FALSE(any(ship.samples, done, done + 0.01, [](const Sample& x) { return has(x, core::kFaultTethered); }))
      << "the reel with the harness off ends normally";
  EXPECT_LE(std::fabs(ship.samples.back().theta_rad), 1.0) << "the cable is in";

  // The checks during the reel, each alone: the pre-check's load-cell bound
  // raised out of reach (the reel starts on the standing person: the shipped
  // 3 N tension bound stops it), then also the reel's tension bound (only the
  // stall is left, as on a rig without a load cell).
  struct Variant {
    const char* name;
    double tether_tension_N, reel_max_tension_N;
    std::uint32_t reason_fault;
    double bound_s;
  };
  for (const Variant& v : {Variant{"tension during the reel", 100.0, 3.0, core::kFaultTethered, 0.05 + 0.02},
                           Variant{"stall", 100.0, 100.0, core::kFaultTethered, 0.3 + 0.01}}) {
    core::Params p = shipped_params();
    p.supervisor.tether_tension_N = v.tether_tension_N;
    p.supervisor.reel_max_tension_N = v.reel_max_tension_N;
    const RunResult rr = run_closed_loop(s, p, 17.0);
    const Span pull = pulled(rr.samples);
    const double stopped = first_time(rr.samples, 14.31, [](const Sample& x) { return x.state == core::State::kIdle; });
    std::printf("[reel attached, %s] reels the person %.3f s up to %.1f N, stopped at %.3f s, tethered %d\n", v.name,
                pull.longest_s, peak(rr.samples), stopped,
                any(rr.samples, 14.3, 17.0, [](const Sample& x) { return has(x, core::kFaultTethered); }));
    EXPECT_GT(pull.longest_s, 0.0) << v.name << ": the reel starts";
    EXPECT_LE(pull.longest_s, v.bound_s) << v.name;
    EXPECT_TRUE(any(rr.samples, 14.3, 17.0, [&](const Sample& x) { return has(x, v.reason_fault); })) << v.name;
  }
}

}  // namespace

namespace {

// A Start below the smallest controllable force (6.91 N, the brake's dead
// zone; gptctl status shows it): the brake current stays inside the dead
// zone and the person feels the residual friction of a 0 N trial, which is
// why the core warns (MinimumForce.* in tests/unit/core).
TEST(FaultMatrix, StartBelowTheMinimumForceGivesOnlyTheResidual) {
  const auto mean_tension = [](double force_N) {
    Scenario s = trial({});
    s.script[0].force_N = force_N;
    const RunResult rr = run_closed_loop(s, shipped_params(), 13.0);
    double sum = 0.0;
    int n = 0;
    double i_max = 0.0;
    for (const Sample& a : rr.samples) {
      if (a.t_s < 4.0 || !walking(a) || !a.r_contact || a.ur_contact) continue;  // resisted single stance
      sum += a.tension_N;
      ++n;
      i_max = std::max(i_max, a.brake_cmd_A);
    }
    return std::pair<double, double>{n > 0 ? sum / n : 0.0, i_max};
  };
  const auto [t0, i0] = mean_tension(0.0);
  const auto [t5, i5] = mean_tension(5.0);
  const auto [t10, i10] = mean_tension(10.0);
  std::printf("[min force] resisted single stance: 0 N set -> %.2f N (%.4f A), 5 N -> %.2f N (%.4f A), 10 N -> %.2f N (%.4f A)\n",
              t0, i0, t5, i5, t10, i10);
  EXPECT_LE(i5, 0.016 + 1e-9) << "inside the dead zone of eq. 3.3.2";
  EXPECT_NEAR(t5, t0, 0.5) << "5 N feels like 0 N";
  EXPECT_GT(t10, t0 + 1.0) << "above the minimum the brake adds force";
}

}  // namespace
