// dds_latency_bench — telemetry latency producer → subscriber on loopback
// at 1 kHz, printed beside `ddsperf ping` measured in the same run.
//
//   producer thread (stand-in for the control thread, 1 kHz absolute deadlines)
//     → TelemetryRing → gpt::dds::Bridge publisher thread → gpt_telemetry
//     → UDP on lo → subscriber PROCESS (this binary, --subscriber)
// Each sample's t_s is CLOCK_MONOTONIC at the push (system-wide, so valid
// across processes); latency = subscriber's CLOCK_MONOTONIC at take − t_s.
// ddsperf ping reports RTT/2 (one-way estimate; ddsperf.c process_pong).
// Also printed: the producer's overruns while the bridge publishes at 1 kHz
// (target zero caused by publishing; this VM's scheduler noise counts too,
// compare with cyclictest). Numbers are informative; nothing is asserted.
//
// usage: dds_latency_bench [DURATION_S=5] [DOMAIN=175] [POLL_S=BridgeOptions default]
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <dds/version.h>

#include "bench_common.hpp"
#include "gpt/dds/bridge.hpp"
#include "gpt/dds/client.hpp"

namespace {

using gpt::bench::mono_s;
using gpt::bench::pct;

constexpr std::uint64_t kWarmupTicks = 1000;  // 1 s for discovery, excluded from statistics

int subscriber(unsigned domain, double duration_s, std::uint64_t last_tick) {
  gpt::dds::Client cl(domain, gpt::dds::kClientTelemetry);
  std::vector<double> lat;
  lat.reserve(static_cast<std::size_t>(duration_s * 1000) + 16);
  std::uint64_t first = 0, last = 0, n = 0;
  const double t_end = mono_s() + duration_s;
  while (mono_s() < t_end) {
    for (const auto& t : cl.take_telemetry(4096, 0.05)) {
      const double now = mono_s();
      if (t.tick < kWarmupTicks) continue;
      if (n == 0) first = t.tick;
      last = t.tick;
      ++n;
      lat.push_back(now - t.t_s);
    }
    if (last >= last_tick) break;
  }
  const double p50 = pct(lat, 0.50), p99 = pct(lat, 0.99), mx = lat.empty() ? NAN : lat.back();
  std::printf("RESULT %llu %llu %llu %.9f %.9f %.9f\n", static_cast<unsigned long long>(n),
              static_cast<unsigned long long>(first), static_cast<unsigned long long>(last), p50, p99, mx);
  return 0;
}

using gpt::bench::ddsperf;
using gpt::bench::PerfResult;

struct ProducerResult {
  std::uint64_t overruns = 0;  ///< ticks whose push ended after the next deadline
  double max_push_s = 0.0;
};

/// The control thread's side: 1 kHz with absolute deadlines, one push per tick.
ProducerResult produce(gpt::runtime::TelemetryRing& ring, std::uint64_t total_ticks) {
  ProducerResult r;
  timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (std::uint64_t k = 0; k < total_ticks; ++k) {
    next.tv_nsec += 1000000;
    if (next.tv_nsec >= 1000000000) {
      next.tv_nsec -= 1000000000;
      ++next.tv_sec;
    }
    gpt::runtime::TelemetrySample s{};
    s.tick = k;
    const double t0 = mono_s();
    s.t_s = t0;
    s.theta_rad = static_cast<double>(k) * 1e-3;
    ring.push_or_drop(s);
    const double t1 = mono_s();
    r.max_push_s = std::max(r.max_push_s, t1 - t0);
    const double deadline = static_cast<double>(next.tv_sec) + 1e-9 * static_cast<double>(next.tv_nsec);
    if (t1 > deadline) ++r.overruns;
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  ::setenv("CYCLONEDDS_URI", "file://" GPT_DDS_LOOPBACK_XML, 0);
  if (argc >= 5 && std::strcmp(argv[1], "--subscriber") == 0)
    return subscriber(static_cast<unsigned>(std::atoi(argv[2])), std::atof(argv[3]),
                      std::strtoull(argv[4], nullptr, 10));

  const double duration_s = argc > 1 ? std::atof(argv[1]) : 5.0;
  const unsigned domain = argc > 2 ? static_cast<unsigned>(std::atoi(argv[2])) : 175;
  const std::uint64_t total_ticks = kWarmupTicks + static_cast<std::uint64_t>(duration_s * 1000.0);

  const double poll_s = argc > 3 ? std::atof(argv[3]) : gpt::dds::BridgeOptions{}.poll_period_s;

  // Baseline: the same producer with a plain consumer thread, no DDS.
  ProducerResult baseline;
  {
    gpt::runtime::TelemetryRing ring(1024);
    std::atomic<bool> done{false};
    std::thread consumer([&] {
      gpt::runtime::TelemetrySample s;
      while (!done.load()) {
        while (ring.try_pop(s)) {
        }
        std::this_thread::sleep_for(std::chrono::duration<double>(poll_s));
      }
    });
    baseline = produce(ring, total_ticks);
    done.store(true);
    consumer.join();
  }

  char cmd[512];
  std::snprintf(cmd, sizeof cmd, "%s --subscriber %u %.3f %llu", argv[0], domain, duration_s + 5.0,
                static_cast<unsigned long long>(total_ticks - 1));
  std::FILE* sub = ::popen(cmd, "r");
  if (sub == nullptr) {
    std::perror("popen subscriber");
    return 1;
  }

  gpt::runtime::TelemetryRing ring(1024);
  gpt::runtime::CommandRing commands(64);
  gpt::dds::BridgeOptions opt;
  opt.domain_id = domain;
  opt.telemetry_rate_Hz = 1000.0;  // every tick (1 kHz must work)
  opt.software_version = "bench";
  opt.poll_period_s = poll_s;
  gpt::dds::Bridge bridge(opt, ring, commands);
  bridge.start();

  const ProducerResult with_dds = produce(ring, total_ticks);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  bridge.stop();
  const auto c = bridge.counters();

  char line[512] = "";
  unsigned long long n = 0, first = 0, last = 0;
  double p50 = NAN, p99 = NAN, mx = NAN;
  while (std::fgets(line, sizeof line, sub) != nullptr)
    if (std::sscanf(line, "RESULT %llu %llu %llu %lf %lf %lf", &n, &first, &last, &p50, &p99, &mx) == 6) break;
  ::pclose(sub);

  const PerfResult perf = ddsperf(domain + 1, duration_s);

  std::printf("\nDDS telemetry latency on loopback, 1 kHz, %.1f s (after 1 s warm-up), Cyclone DDS %s\n",
              duration_s, DDS_VERSION);
  std::printf("%-44s %10s %10s %10s %10s\n", "", "p50 [us]", "p99 [us]", "max [us]", "samples");
  std::printf("%-44s %10.1f %10.1f %10.1f %10llu\n", "gptd telemetry: ring -> bridge -> subscriber", p50 * 1e6,
              p99 * 1e6, mx * 1e6, n);
  if (perf.ok) {
    std::printf("%-44s %10.1f %10.1f %10.1f %10s\n", "ddsperf ping 1kHz (RTT/2; per-s p50 median,", perf.p50_s * 1e6,
                perf.p99_s * 1e6, perf.max_s * 1e6, "-");
    std::printf("%-44s\n", "  worst per-s p99, overall max)");
  } else {
    std::printf("ddsperf: %s\n", perf.note.c_str());
  }
  const unsigned long long expected = last >= first ? last - first + 1 : 0;
  std::printf("samples lost by best-effort delivery: %llu of %llu\n", expected - std::min(expected, n), expected);
  std::printf("producer (control-thread stand-in), %llu ticks at 1 kHz: overruns %llu with the bridge publishing "
              "every tick, %llu without DDS (baseline, same run); max push %.1f us / %.1f us\n",
              static_cast<unsigned long long>(total_ticks), static_cast<unsigned long long>(with_dds.overruns),
              static_cast<unsigned long long>(baseline.overruns), with_dds.max_push_s * 1e6,
              baseline.max_push_s * 1e6);
  std::printf("bridge publisher poll period %.0f us (an empty ring sleeps this long)\n", poll_s * 1e6);
  std::printf("bridge: %llu samples in, %llu published, ring drops %llu, write errors %llu\n",
              static_cast<unsigned long long>(c.telemetry_in), static_cast<unsigned long long>(c.telemetry_published),
              static_cast<unsigned long long>(ring.dropped()), static_cast<unsigned long long>(c.write_errors));
  return n > 0 ? 0 : 1;
}
