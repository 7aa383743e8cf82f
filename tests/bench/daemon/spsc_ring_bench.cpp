// Google Benchmark of the SPSC ring: one push+pop of a TelemetrySample on
// one thread (the control thread's cost of publishing), and a two-thread
// producer/consumer throughput of 64-bit values.
#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdint>
#include <thread>

#include "gpt/rt/spsc_ring.hpp"
#include "gpt/runtime/telemetry.hpp"

using namespace gpt::runtime;
using namespace gpt::rt;

static void BM_TelemetryPushPop(benchmark::State& st) {
  TelemetryRing ring(1024);
  TelemetrySample s{}, out{};
  for (auto _ : st) {
    s.tick++;
    benchmark::DoNotOptimize(ring.try_push(s));
    benchmark::DoNotOptimize(ring.try_pop(out));
  }
  st.counters["sample_bytes"] = sizeof(TelemetrySample);
}
BENCHMARK(BM_TelemetryPushPop);

static void BM_TwoThreadThroughput(benchmark::State& st) {
  for (auto _ : st) {
    SpscRing<std::uint64_t> ring(1024);
    constexpr std::uint64_t kN = 1u << 20;
    std::thread prod([&] {
      for (std::uint64_t i = 0; i < kN; ++i)
        while (!ring.try_push(i)) std::this_thread::yield();
    });
    std::uint64_t got = 0, v = 0, sum = 0;
    while (got < kN) {
      if (ring.try_pop(v)) {
        sum += v;
        ++got;
      } else {
        std::this_thread::yield();
      }
    }
    prod.join();
    benchmark::DoNotOptimize(sum);
    st.SetItemsProcessed(static_cast<std::int64_t>(kN) + st.items_processed());
  }
}
BENCHMARK(BM_TwoThreadThroughput)->Unit(benchmark::kMillisecond)->Iterations(3);

BENCHMARK_MAIN();
