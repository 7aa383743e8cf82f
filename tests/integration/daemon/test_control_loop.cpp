// The control loop against a tiny fake backend and the real control core:
// script injection in virtual time, trial flags, backend trial events, safe
// off at the end, fast-mode back-pressure and determinism.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include "gpt/core/controller.hpp"
#include "fake_rig.hpp"
#include "gpt/runtime/control_loop.hpp"

using namespace gpt;
using namespace gpt::runtime;
using namespace gpt::test;

namespace {

/// Walks in place: the resisted foot alternates stance with the other foot
/// every 0.3 s; radio frames every 10 ms (100 Hz, §3.3.1); the encoder
/// unwinds slowly while a trial runs so nothing looks like a runaway.
std::vector<ScriptEntry> start_stop_script() {
  std::vector<ScriptEntry> s(2);
  s[0].t_s = 0.1;
  s[0].cmd.kind = core::CommandKind::kStart;
  s[0].cmd.seq = 1;
  s[0].cmd.subject = 4;
  s[0].cmd.force_N = 56.0;
  s[1].t_s = 1.5;
  s[1].cmd.kind = core::CommandKind::kStop;
  s[1].cmd.seq = 2;
  return s;
}

struct LoopRun {
  std::vector<TelemetrySample> samples;
  FakeRig rig;
};

void run_fast(LoopRun& r, double end_s, std::size_t ring_capacity) {
  core::Controller ctl(core::Params{});
  ctl.reset();
  ASSERT_EQ(r.rig.start(), BackendStatus::kOk);
  TelemetryRing ring(ring_capacity);
  LoopOptions o;
  o.fast = true;
  o.end_time_s = end_s;
  Session session(*r.rig.set, ctl, start_stop_script(), &r.rig.sim, nullptr);
  ControlLoop loop(session, o, ring, nullptr);
  r.samples = run_and_drain(loop, ring);
  EXPECT_EQ(loop.end_reason(), LoopEnd::kEndTime);
  EXPECT_EQ(ring.dropped(), 0u);
}

}  // namespace

TEST(ControlLoop, FastModeInjectsTheScriptAndMarksTheTrial) {
  LoopRun r;
  run_fast(r, 2.0, 64);  // a tiny ring: the fast loop must wait, never drop
  // ticks 0..2000 (t = 2.0 inclusive) plus the final safe-off sample
  ASSERT_EQ(r.samples.size(), 2002u);
  for (std::size_t i = 0; i + 1 < r.samples.size(); ++i) {
    ASSERT_EQ(r.samples[i].tick, i);
    ASSERT_NEAR(r.samples[i].t_s, static_cast<double>(i) * 1e-3, 1e-12);
  }
  // Start accepted at t = 0.1 s opens trial 1
  const auto& begin = r.samples[100];
  EXPECT_TRUE(begin.flags & kSampleTrialBegin);
  EXPECT_EQ(begin.trial, 1u);
  EXPECT_NE(begin.state, core::State::kIdle);
  EXPECT_FALSE(r.samples[99].in_trial());
  EXPECT_EQ(r.samples[99].state, core::State::kIdle);
  // Stop at 1.5 s closes it with an Idle row — at once with the brake off;
  // with the brake on after the release over brake.release_time_s, which is
  // part of the trial (DESIGN §9.8).
  const bool braking = r.samples[1499].brake_cmd_A > 0.0;
  const std::size_t release_ticks = static_cast<std::size_t>(std::lround(core::Params{}.brake.release_time_s / 1e-3));
  const std::size_t expect_end = braking ? 1500u + release_ticks : 1500u;
  std::size_t end_i = 0;
  for (std::size_t i = 0; i < r.samples.size(); ++i)
    if (r.samples[i].flags & kSampleTrialEnd) end_i = i;
  ASSERT_EQ(end_i, expect_end);
  EXPECT_EQ(r.samples[end_i].state, core::State::kIdle);
  EXPECT_FALSE(r.samples[end_i + 1].in_trial());
  for (std::size_t i = 100; i <= end_i; ++i) ASSERT_TRUE(r.samples[i].in_trial()) << i;
  for (std::size_t i = 1500; i < end_i; ++i) ASSERT_EQ(r.samples[i].state, core::State::kNonResisting) << i;
  // the backend heard Start and Stop at their virtual times
  ASSERT_GE(r.rig.sim.n_events, 2);
  EXPECT_EQ(r.rig.sim.events[0].e, OperatorCue::kStart);
  EXPECT_NEAR(r.rig.sim.events[0].t, 0.1, 1e-9);
  EXPECT_EQ(r.rig.sim.events[1].e, OperatorCue::kStop);
  EXPECT_NEAR(r.rig.sim.events[1].t, 1.5, 1e-9);
  // resistance happened during the trial, and the run ended safe off
  bool braked = false;
  for (const auto& s : r.samples) braked = braked || s.brake_cmd_A > 0.0;
  EXPECT_TRUE(braked);
  const auto& fin = r.samples.back();
  EXPECT_TRUE(fin.flags & kSampleFinal);
  EXPECT_EQ(fin.brake_cmd_A, 0.0);
  EXPECT_EQ(fin.motor_cmd_A, 0.0);
  EXPECT_EQ(r.rig.dev->last.brake_current_A, 0.0);
  EXPECT_EQ(r.rig.dev->last.motor_current_A, 0.0);
  EXPECT_TRUE(fin.flags & kSampleFastMode);
  EXPECT_FALSE(fin.degraded());
}

TEST(ControlLoop, FastModeIsDeterministic) {
  LoopRun a, b;
  run_fast(a, 1.0, 16);
  run_fast(b, 1.0, 4096);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    ASSERT_EQ(a.samples[i].state, b.samples[i].state) << i;
    ASSERT_EQ(a.samples[i].brake_cmd_A, b.samples[i].brake_cmd_A) << i;
    ASSERT_EQ(a.samples[i].motor_cmd_A, b.samples[i].motor_cmd_A) << i;
    ASSERT_EQ(a.samples[i].force_des_N, b.samples[i].force_des_N) << i;
  }
}

TEST(ControlLoop, RealTimeStopsOnRequestWithOutputsOff) {
  core::Controller ctl(core::Params{});
  ctl.reset();
  FakeRig be;
  ASSERT_EQ(be.start(), BackendStatus::kOk);
  TelemetryRing ring(1u << 12);
  LoopOptions o;
  o.fast = false;
  o.rt.enable = false;  // keep the test machine's scheduler untouched
  Session session(*be.set, ctl, start_stop_script(), &be.sim, nullptr);
  ControlLoop loop(session, o, ring, nullptr);
  std::thread th([&] { loop.run(); });
  while (loop.ticks() < 300) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  loop.request_stop();
  th.join();
  EXPECT_EQ(loop.end_reason(), LoopEnd::kStopRequested);
  EXPECT_EQ(be.dev->last.brake_current_A, 0.0);
  EXPECT_EQ(be.dev->last.motor_current_A, 0.0);
  TelemetrySample s, last;
  std::uint64_t n = 0, prev_tick = 0;
  bool increasing = true;
  while (ring.try_pop(s)) {
    if (n > 0 && !(s.flags & kSampleFinal) && s.tick <= prev_tick) increasing = false;
    prev_tick = s.tick;
    last = s;
    ++n;
  }
  EXPECT_TRUE(increasing);
  EXPECT_TRUE(last.flags & kSampleFinal);
  EXPECT_TRUE(last.flags & kSampleShutdown);
  EXPECT_FALSE(loop.rt_result().requested);
  // every executed cycle was published and measured; skipped deadlines are
  // counted, never compressed: executed + missed == tick counter
  const auto& st = loop.stats();
  EXPECT_EQ(st.total_exec().count, n - 1);
  EXPECT_EQ(st.total_latency().count, n - 1);
  EXPECT_EQ(st.total_exec().count + st.missed_cycles(), loop.ticks());
  EXPECT_GE(loop.ticks(), 300u);
}

TEST(ControlLoop, StallAfterFreezesTheTickCounter) {
  core::Controller ctl(core::Params{});
  ctl.reset();
  FakeRig be;
  ASSERT_EQ(be.start(), BackendStatus::kOk);
  TelemetryRing ring(1u << 12);
  LoopOptions o;
  o.fast = true;
  o.stall_after_s = 0.5;
  Session session(*be.set, ctl, {}, &be.sim, nullptr);
  ControlLoop loop(session, o, ring, nullptr);
  std::thread th([&] { loop.run(); });
  while (!loop.stalled()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  const auto t1 = loop.ticks();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(loop.ticks(), t1);
  EXPECT_EQ(t1, 500u);
  loop.request_stop();
  th.join();
}

TEST(ControlLoop, ExtraTelemetryRingGetsEverySampleOrCountsTheDrop) {
  core::Controller ctl(core::Params{});
  ctl.reset();
  FakeRig be;
  ASSERT_EQ(be.start(), BackendStatus::kOk);
  TelemetryRing rec(1u << 12), extra(8);
  LoopOptions o;
  o.fast = true;
  o.end_time_s = 0.999;  // ticks 0..999
  Session session(*be.set, ctl, {}, &be.sim, nullptr);
  ControlLoop loop(session, o, rec, nullptr);
  loop.add_telemetry_ring(extra);
  for (int i = 1; i < ControlLoop::kMaxExtraRings; ++i) loop.add_telemetry_ring(extra);
  EXPECT_THROW(loop.add_telemetry_ring(extra), std::length_error);
  loop.run();
  EXPECT_EQ(rec.size(), 1001u);  // 1000 ticks + the final sample
  // the extra ring (registered kMaxExtraRings times) never blocked the fast loop
  EXPECT_EQ(extra.size(), 8u);
  EXPECT_EQ(extra.dropped(), 1001u * ControlLoop::kMaxExtraRings - 8u);
}
