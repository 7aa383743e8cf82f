// gpt_bench_step — figure 1 of tools/bench: one control step without the
// plant (sensor frame → Controller::step, the core with its safety stage →
// actuator_command()), in the walking-like pattern of walking_steps.hpp at
// 1 kHz (1.1 s strides, 100 Hz radio, resistance on at 56 N).
//
// Each step is timed on its own with CLOCK_MONOTONIC (two clock reads);
// the reference measured in the same run is the same pair of clock reads
// around nothing, i.e. what the measurement itself costs. Allocations are
// counted by interposing malloc/calloc/realloc (glibc's __libc_* entry
// points) and operator new, and only while steps run.
//
// usage: gpt_bench_step [STEPS=2000000]
// Prints one JSON object on stdout; exit 1 only when the core never resisted
// (the input pattern did not exercise the Resisting states).
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <vector>

#include "gpt/core/controller.hpp"
#include "walking_steps.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define GPT_COUNT_ALLOCS 0  // ASan owns malloc; interposing it too crashes at start-up
#else
#define GPT_COUNT_ALLOCS 1
#endif

namespace {
std::atomic<long> g_allocs{0};
std::atomic<bool> g_counting{false};
inline void count() noexcept {
  if (g_counting.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#if GPT_COUNT_ALLOCS
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  count();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
}
void* operator new(std::size_t n) {
  count();
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
#endif

namespace {

using namespace gpt;
using namespace gpt::core;

inline std::int64_t now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

double pct(std::vector<std::int64_t>& v, double q) {
  if (v.empty()) return NAN;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return static_cast<double>(v[k]);
}

}  // namespace

int main(int argc, char** argv) {
  const long steps = argc > 1 ? std::max(1000L, std::atol(argv[1])) : 2'000'000L;
  const double dt = 0.001;
  const std::vector<SensorFrame> frames = bench::walking_frames(11000, dt);  // 10 strides, repeated
  Controller c(Params{});
  bench::start_walking(c, frames, dt);
  const OperatorCommand none;
  std::vector<std::int64_t> step_ns(static_cast<std::size_t>(steps)), floor_ns(static_cast<std::size_t>(steps));
  double sink = 0.0;
  long i = 0;

  g_allocs.store(0);
  g_counting.store(true);
  const long resisting = bench::drive_walking(
      frames, dt, [&] { return i < steps; },
      [&](const SensorFrame& f) -> const ControlOutput& {
        const std::int64_t a = now_ns();
        const ControlOutput& o = c.step(f, none, dt);
        const ActuatorCommand act = c.actuator_command();
        const std::int64_t b = now_ns();
        step_ns[static_cast<std::size_t>(i)] = b - a;
        sink += act.brake_current_A + act.motor_current_A;
        // The measurement floor: the same two clock reads around nothing.
        const std::int64_t c0 = now_ns();
        const std::int64_t c1 = now_ns();
        floor_ns[static_cast<std::size_t>(i)] = c1 - c0;
        ++i;
        return o;
      });
  g_counting.store(false);
  const long allocs = g_allocs.load();

  const double med = pct(step_ns, 0.5), p99 = pct(step_ns, 0.99);
  const double fmed = pct(floor_ns, 0.5), fp99 = pct(floor_ns, 0.99);
  std::printf(
      "{\"steps\": %ld, \"median_ns\": %.0f, \"p99_ns\": %.0f, \"allocations\": %ld, \"allocations_per_step\": %.6g, "
      "\"allocations_counted\": %s, \"clock_pair_median_ns\": %.0f, \"clock_pair_p99_ns\": %.0f, "
      "\"resisting_share\": %.3f, \"sink\": %.3g}\n",
      steps, med, p99, allocs, static_cast<double>(allocs) / static_cast<double>(steps),
      GPT_COUNT_ALLOCS ? "true" : "false", fmed, fp99, static_cast<double>(resisting) / static_cast<double>(steps),
      sink);
  return resisting > 0 ? 0 : 1;
}
