// bench_core_step — one gpt::core::Controller::step at 1 kHz in a walking-like
// pattern: a 1.1 s stride (stance 60 %, double support 10 % each, §3.2 / NOTES
// gait), radio frames at 100 Hz, encoder at every tick, the person walking away
// at ~1 m/s of cable (63 rad/s at r = 1.59 cm) with resistance on.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "gpt/core/controller.hpp"

namespace {

using namespace gpt;
using namespace gpt::core;

std::vector<SensorFrame> walking_frames(int n, double dt) {
  std::vector<SensorFrame> v;
  v.reserve(static_cast<std::size_t>(n));
  SensorFrame f;
  double theta = 0.0;
  const double stride_s = 1.1;
  for (int k = 0; k < n; ++k) {
    const double t = 1.0 + k * dt;
    const double phase = std::fmod(t, stride_s) / stride_s;  // 0 = resisted heel strike
    const bool r_on = phase < 0.6;
    const bool ur_on = phase < 0.1 || phase >= 0.5;
    if (k % 10 == 0) {  // 100 Hz radio
      f.switches = static_cast<std::uint16_t>((r_on ? 0x0031 : 0) | (ur_on ? 0x0C40 : 0));
      f.switches_stamp_s = t;
      ++f.radio_frames;
    }
    theta += 63.0 * (0.8 + 0.4 * std::sin(6.283185307 * phase)) * dt;
    f.t_s = t;
    f.encoder_counts = static_cast<std::int32_t>(theta * 4000 / 6.283185307179586);
    f.encoder_stamp_s = t;
    v.push_back(f);
  }
  return v;
}

void BM_ControllerStepWalking(benchmark::State& state) {
  const double dt = 0.001;
  const std::vector<SensorFrame> frames = walking_frames(11000, dt);  // 10 strides
  Controller c(Params{});
  OperatorCommand start;
  start.kind = CommandKind::kStart;
  start.seq = 1;
  start.force_N = 56.0;
  c.step(frames[0], start, dt);
  std::size_t k = 1;
  const OperatorCommand none;
  double sink = 0.0;
  std::int64_t resisting_ticks = 0;
  std::int64_t ticks = 0;
  // The 11 s pattern repeats with time, counts and frame numbers carried on.
  double t_offset = 0.0;
  std::int32_t count_offset = 0;
  std::uint32_t frame_offset = 0;
  const SensorFrame& last = frames.back();
  for (auto _ : state) {
    SensorFrame f = frames[k];
    f.t_s += t_offset;
    f.switches_stamp_s += t_offset;
    f.encoder_stamp_s += t_offset;
    f.encoder_counts += count_offset;
    f.radio_frames += frame_offset;
    const ControlOutput& o = c.step(f, none, dt);
    sink += o.brake_current_A;
    resisting_ticks += (o.state == State::kResisting || o.state == State::kResistingTimer) ? 1 : 0;
    ++ticks;
    benchmark::DoNotOptimize(sink);
    if (++k == frames.size()) {
      k = 0;
      t_offset += last.t_s - frames[0].t_s + dt;
      count_offset += last.encoder_counts;
      frame_offset += last.radio_frames;
    }
  }
  // Share of ticks spent resisting (single-limb stance ≈ 40 % of the stride).
  state.counters["resisting_share"] = ticks ? static_cast<double>(resisting_ticks) / static_cast<double>(ticks) : 0.0;
}

}  // namespace

BENCHMARK(BM_ControllerStepWalking);
BENCHMARK_MAIN();
