// bench_core_step — one gpt::core::Controller::step at 1 kHz in the
// walking-like pattern of walking_steps.hpp, resistance on (Google Benchmark).
#include <benchmark/benchmark.h>

#include "walking_steps.hpp"

namespace {

using namespace gpt;
using namespace gpt::core;

void BM_ControllerStepWalking(benchmark::State& state) {
  const double dt = 0.001;
  const std::vector<SensorFrame> frames = bench::walking_frames(11000, dt);  // 10 strides
  Controller c(Params{});
  bench::start_walking(c, frames, dt);
  const OperatorCommand none;
  double sink = 0.0;
  std::int64_t ticks = 0;
  const long resisting_ticks = bench::drive_walking(
      frames, dt, [&] { return state.KeepRunning(); },
      [&](const SensorFrame& f) -> const ControlOutput& {
        const ControlOutput& o = c.step(f, none, dt);
        sink += o.brake_current_A;
        ++ticks;
        benchmark::DoNotOptimize(sink);
        return o;
      });
  // Share of ticks spent resisting (single-limb stance ≈ 40 % of the stride).
  state.counters["resisting_share"] = ticks ? static_cast<double>(resisting_ticks) / static_cast<double>(ticks) : 0.0;
}

}  // namespace

BENCHMARK(BM_ControllerStepWalking);
BENCHMARK_MAIN();
