// The one tick (Session) and its clock (ControlLoop) against a fake rig:
// timers true to time under skipped cycles, a stalled loop, a device that
// fails and comes back.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include "fake_rig.hpp"
#include "gpt/core/controller.hpp"
#include "gpt/runtime/control_loop.hpp"
#include "gpt/runtime/session.hpp"

using namespace gpt;
using namespace gpt::runtime;
using namespace gpt::test;

namespace {

ScriptEntry start_at(double t_s) {
  ScriptEntry e;
  e.t_s = t_s;
  e.cmd.kind = core::CommandKind::kStart;
  e.cmd.seq = 1;
  e.cmd.force_N = 56.0;
  return e;
}

/// Virtual time through the ControlLoop, every sample collected.
/// The fake rig walks in place with both feet switching at once: the seed's
/// Fig. 3.6 without the gait-plausibility and stance bounds of DESIGN §9.7–9.9.
std::vector<TelemetrySample> run_loop(FakeRig& rig, const LoopOptions& o, std::vector<ScriptEntry> script) {
  core::Controller ctl(core::seed_behaviour_params());
  ctl.reset();
  EXPECT_EQ(rig.start(), BackendStatus::kOk);
  Session session(*rig.set, ctl, std::move(script), &rig.sim, nullptr);
  TelemetryRing ring(1024);
  ControlLoop loop(session, o, ring, nullptr);
  return run_and_drain(loop, ring);
}

struct Timing {
  double ramp_s = -1.0;        ///< Resisting entry → brake at its plateau
  double motor_error_s = -1.0; ///< runaway motion begins → Motor Error
};

Timing measure(std::uint32_t skip_every, std::uint32_t skip_cycles) {
  FakeRig rig;
  rig.dev->runaway_from_s = 1.0;  // after the first resisted stance (0.6 .. 0.9 s)
  LoopOptions o;
  o.fast = true;
  o.end_time_s = 1.2;
  o.skip_every = skip_every;
  o.skip_cycles = skip_cycles;
  const auto v = run_loop(rig, o, {start_at(0.1)});
  Timing t;
  double t_on = -1.0, plateau = 0.0;
  for (const auto& s : v)
    if (s.t_s > 0.6 && s.t_s < 0.9) plateau = std::max(plateau, s.brake_cmd_A);
  for (const auto& s : v) {
    if (t_on < 0 && s.state == core::State::kResisting) t_on = s.t_s;
    if (t_on >= 0 && t.ramp_s < 0 && s.brake_cmd_A >= plateau - 1e-9) t.ramp_s = s.t_s - t_on;
    if (t.motor_error_s < 0 && s.state == core::State::kMotorError) t.motor_error_s = s.t_s - 1.0;
  }
  EXPECT_GT(plateau, 0.05);
  return t;
}

}  // namespace

TEST(Session, RampAndMotorErrorWindowKeepTheirTimeUnderSkippedCycles) {
  const Timing steady = measure(0, 0);
  const Timing skipping = measure(7, 3);  // 3 cycles lost after every 7th tick: 30 % of the periods
  ASSERT_GT(steady.ramp_s, 0.0);
  ASSERT_GT(steady.motor_error_s, 0.0);
  EXPECT_NEAR(steady.ramp_s, 0.060, 0.0015) << "brake.ramp_time_s (§3.3.3, Fig. 3.4)";
  // Measured in ticks of the daemon clock (skipped cycles included), the same
  // to within one skip (4 ms).
  EXPECT_NEAR(skipping.ramp_s, steady.ramp_s, 0.004);
  EXPECT_NEAR(skipping.motor_error_s, steady.motor_error_s, 0.004);
  std::printf("ramp %.4f s vs %.4f s; runaway to Motor Error %.4f s vs %.4f s (steady vs skipping)\n",
              steady.ramp_s, skipping.ramp_s, steady.motor_error_s, skipping.motor_error_s);
}

TEST(Session, AStalledLoopRaisesTheFaultAndZeroesTheOutputsOnTheFirstTickBack) {
  LoopOptions o;
  o.fast = false;
  o.end_time_s = 1.2;
  o.rt.enable = false;
  o.pause_at_s = 0.75;  // inside the resisted stance 0.6 .. 0.9 s
  o.pause_s = 0.15;
  // Real time without real-time priority: a loaded machine can itself hold
  // the thread beyond supervisor.max_tick_gap_s before the injected pause,
  // which ends the trial early. Such a run says nothing about the pause, so
  // it is repeated (at most three times) and the machine's stall printed.
  const double gap_s = core::seed_behaviour_params().supervisor.max_tick_gap_s;
  std::vector<TelemetrySample> v;
  for (int attempt = 0; attempt < 3; ++attempt) {
    FakeRig fresh;
    v = run_loop(fresh, o, {start_at(0.1)});
    double own_stall_at_s = -1.0;
    for (const auto& s : v)
      if (s.t_s < o.pause_at_s && s.dt_s > gap_s) {
        own_stall_at_s = s.t_s;
        break;
      }
    if (own_stall_at_s < 0) break;
    std::printf("the machine held the loop beyond %.3f s at t = %.3f s, before the injected pause; run again\n",
                gap_s, own_stall_at_s);
  }
  std::size_t back = 0;
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i].t_s > 0.75 && v[i].dt_s > 0.1) {
      back = i;
      break;
    }
  ASSERT_GT(back, 0u) << "the pause shows as one long measured period";
  EXPECT_GT(v[back - 1].brake_cmd_A, 0.05) << "resisting before the stall";
  EXPECT_EQ(v[back].brake_cmd_A, 0.0);
  EXPECT_EQ(v[back].motor_cmd_A, 0.0);
  EXPECT_EQ(v[back].state, core::State::kIdle);
  EXPECT_NE(v[back].faults & core::kFaultLoopStall, 0u);
  EXPECT_NE(v[back].flags & kSampleTrialEnd, 0u) << "the trial ends with the stall";
  EXPECT_EQ(v[back].trial_end, TrialEnd::kFault);
  EXPECT_STREQ(trial_end_reason(v[back]), "fault");
  for (std::size_t i = back; i < v.size(); ++i) ASSERT_EQ(v[i].brake_cmd_A, 0.0) << "no resistance after a stall";
}

TEST(Session, AFailedDeviceRaisesTheFaultRecoversWithBackoffAndNeedsConsent) {
  FakeRig rig;
  ASSERT_EQ(rig.start(), BackendStatus::kOk);
  core::Controller ctl(core::seed_behaviour_params());
  ctl.reset();
  Session session(*rig.set, ctl, {start_at(0.1)}, &rig.sim, nullptr);
  const double dt = 1e-3;
  std::uint64_t k = 0;
  auto tick = [&] { return session.tick(k, static_cast<double>(k) * dt, dt); };
  for (; k < 700; ++k) tick();
  ASSERT_EQ(ctl.state(), core::State::kResisting);
  // Unplugged: the read fails, the device leaves Active, the core goes safe.
  rig.dev->fail_reads = true;
  rig.dev->plugged = false;
  const TelemetrySample& s = tick();
  ++k;
  EXPECT_NE(s.flags & kSampleBackendError, 0u);
  EXPECT_EQ(rig.set->device(0).state(), LifecycleState::kError);
  EXPECT_EQ(s.state, core::State::kIdle);
  EXPECT_NE(s.faults & core::kFaultBackend, 0u);
  EXPECT_EQ(s.brake_cmd_A, 0.0);
  EXPECT_NE(s.flags & kSampleTrialEnd, 0u);
  EXPECT_STREQ(trial_end_reason(s), "fault") << "a trial a lost device ended did not end by Stop";
  // Recovery fails while unplugged and backs off: 0.1 s, 0.2 s, ...
  EXPECT_EQ(rig.set->service(10.0), 1u);
  EXPECT_EQ(rig.set->service(10.05), 1u);  // within the back-off: no new attempt
  EXPECT_EQ(rig.dev->configures.load(), 2) << "start + one recovery attempt";
  EXPECT_EQ(rig.set->service(10.11), 1u);
  EXPECT_EQ(rig.dev->configures.load(), 3);
  // Plugged back, but without the core's consent the outputs stay off.
  rig.dev->plugged = true;
  rig.dev->fail_reads = false;
  rig.set->set_consent(false);
  EXPECT_EQ(rig.set->service(20.0), 1u);
  EXPECT_EQ(rig.set->device(0).state(), LifecycleState::kInactive);
  EXPECT_NE(tick().faults & core::kFaultBackend, 0u) << "not Active: still a device fault";
  ++k;
  // The tick published the consent (the core is in System Idle): activation.
  EXPECT_EQ(rig.set->service(20.1), 0u);
  EXPECT_EQ(rig.set->device(0).state(), LifecycleState::kActive);
  EXPECT_EQ(tick().faults & core::kFaultBackend, 0u);
  ++k;
  EXPECT_EQ(rig.set->device(0).failures(), 1u);
}

namespace {

/// Ticks a Session in virtual time until `end_s`; every sample.
std::vector<TelemetrySample> tick_session(const core::Params& p, std::vector<ScriptEntry> script, double end_s,
                                          double load_cell_N = -1.0) {
  FakeRig rig;
  rig.dev->load_cell_N = load_cell_N;
  EXPECT_EQ(rig.start(), BackendStatus::kOk);
  core::Controller ctl(p);
  ctl.reset();
  Session session(*rig.set, ctl, std::move(script), &rig.sim, nullptr);
  std::vector<TelemetrySample> v;
  const double dt = 1e-3;
  for (std::uint64_t k = 0; static_cast<double>(k) * dt <= end_s + 1e-9; ++k)
    v.push_back(session.tick(k, static_cast<double>(k) * dt, dt));
  return v;
}

ScriptEntry stop_at(double t_s) {
  ScriptEntry e;
  e.t_s = t_s;
  e.cmd.kind = core::CommandKind::kStop;
  e.cmd.seq = 2;
  return e;
}

/// A short calibration run (§2.3.1): 2 levels up, 1 down, 0.5 s each (1.5 s).
core::Params calibration_params() {
  core::Params p = core::seed_behaviour_params();
  p.calibration.enabled = true;
  p.calibration.steps = 2;
  p.calibration.dwell_s = 0.5;
  return p;
}

/// The trial's closing sample (kSampleTrialEnd); null if none.
const TelemetrySample* trial_end_sample(const std::vector<TelemetrySample>& v) {
  for (const auto& s : v)
    if ((s.flags & kSampleTrialEnd) != 0) return &s;
  return nullptr;
}

}  // namespace

TEST(Session, ACalibrationRunIsFlaggedAndEndsByItsSchedule) {
  const auto v = tick_session(calibration_params(), {start_at(0.1)}, 2.5);
  int calibrating_resisting = 0;
  for (const auto& s : v) {
    if (s.t_s < 0.1 - 1e-9) {
      EXPECT_EQ(s.flags & kSampleCalibrating, 0u) << s.t_s;
    }
    if (s.state == core::State::kResisting && (s.flags & kSampleCalibrating) != 0) ++calibrating_resisting;
  }
  EXPECT_GE(calibrating_resisting, 1490) << "the 1.5 s schedule is flagged as a calibration run";
  const TelemetrySample* end = trial_end_sample(v);
  ASSERT_NE(end, nullptr) << "the run returns to Idle by itself";
  EXPECT_EQ(end->state, core::State::kIdle);
  EXPECT_EQ(end->trial_end, TrialEnd::kCalibrationDone);
  EXPECT_STREQ(trial_end_reason(*end), "calibration-done");
  EXPECT_EQ(v.back().flags & kSampleCalibrating, 0u) << "Idle again: no longer calibrating";
}

TEST(Session, AStopDuringACalibrationRunEndsItByStop) {
  const auto v = tick_session(calibration_params(), {start_at(0.1), stop_at(0.5)}, 2.5);
  const TelemetrySample* end = trial_end_sample(v);
  ASSERT_NE(end, nullptr);
  EXPECT_LT(end->t_s, 1.5) << "ended before the schedule's end (1.6 s)";
  EXPECT_STREQ(trial_end_reason(*end), "stop");
}

TEST(Session, AWalkingTrialEndsByStopAndIsNeverFlaggedCalibrating) {
  const auto v = tick_session(core::seed_behaviour_params(), {start_at(0.1), stop_at(0.8)}, 1.2);
  for (const auto& s : v) ASSERT_EQ(s.flags & kSampleCalibrating, 0u) << s.t_s;
  const TelemetrySample* end = trial_end_sample(v);
  ASSERT_NE(end, nullptr);
  EXPECT_STREQ(trial_end_reason(*end), "stop");
}

TEST(Session, ACalibrationRunAboveTheForceLimitEndsByForceLimit) {
  core::Params p = calibration_params();
  const auto v = tick_session(p, {start_at(0.1)}, 2.5, p.supervisor.max_force_N + 10.0);
  const TelemetrySample* end = trial_end_sample(v);
  ASSERT_NE(end, nullptr);
  EXPECT_LT(end->t_s, 1.5) << "ended before the schedule's end (1.6 s)";
  EXPECT_STREQ(trial_end_reason(*end), "force-limit");
}
