// dds_daemon_bench — benchmark against the REAL daemon: telemetry
// latency gptd → subscriber on loopback at 1 kHz (p50, p99, max), beside
// `ddsperf ping` measured in the same run, and gptd's control-loop overruns
// while publishing at 1 kHz versus the same daemon with --no-dds.
//
// Runs, alternating so that machine noise shows (A = DDS, B = no DDS):
//   A1  gptd --sim --dds-domain N --config <daemon.telemetry_rate_Hz: 1000> --duration S
//   B1  gptd --sim --no-dds       --config <same>                           --duration S
//   ddsperf ping 1kHz / pong on domain N+1
//   A2, B2, ddsperf, ... (PAIRS times)
// Real time: gptd's control thread gets SCHED_FIFO when run as root.
//
// The subscriber is a thread of this process (SCHED_OTHER): a best-effort
// reader on gpt_telemetry (keep-last 2048, the tools' QoS) woken by a
// waitset; the reception time is read right after dds_take returns.
// Two intervals are measured per sample:
//   write → take : subscriber's CLOCK_REALTIME after dds_take − the sample's
//                  DDS source timestamp, which Cyclone stamps (dds_time(),
//                  CLOCK_REALTIME) on entry to dds_write in gptd's bridge
//                  publisher thread. Same machine, same clock. Covers
//                  serialisation, the UDP hop over lo, the receive thread,
//                  the reader cache and this thread's wake-up. It does NOT
//                  include the control tick → bridge ring hop nor the
//                  publisher's poll sleep (BridgeOptions::poll_period_s).
//   tick → take  : subscriber's CLOCK_MONOTONIC after dds_take − (gptd's t0
//                  + t_s). t_s = tick · period, and gptd logs t0 (CLOCK_MONOTONIC
//                  of t_s = 0) at start, so t0 + t_s is the tick's scheduled
//                  deadline: this adds the control thread's wake-up latency,
//                  the tick's execution, the ring hop and the publisher's poll
//                  sleep to the interval above.
// Samples with t_s < 1 s (discovery) and the final sample are excluded.
// Expected samples = ticks executed between the first and the last sample
// received (tick span − cycles gptd skipped after overruns, from the
// samples' missed_cycles); every tick is published at 1 kHz.
// Overruns and missed cycles are gptd's own counts, from its exit log.
// Numbers are informative; nothing about timing is asserted. Exit 1 only
// when a run did not work (gptd failed, no sample received, log unparsable);
// gptd's logs are then kept in the printed temporary directory.
//
// usage: dds_daemon_bench GPTD [DURATION_S=10] [PAIRS=2] [DOMAIN=177]
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <memory>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <dds/dds.h>
#include <dds/version.h>

#include "bench_common.hpp"
#include "gpt/dds/qos.hpp"
#include "gpt/runtime/telemetry.hpp"

extern char** environ;

namespace {

using gpt::bench::mono_s;
using gpt::bench::pct;

constexpr double kWarmup_s = 1.0;  // discovery; excluded from statistics

struct Rec {
  std::uint64_t tick;
  double t_s;
  std::uint32_t flags;
  std::uint64_t missed;
  std::uint64_t drops;
  dds_time_t src_ts;   // CLOCK_REALTIME ns, stamped by dds_write in gptd
  dds_time_t recv_rt;  // CLOCK_REALTIME ns after dds_take here
  double recv_mono_s;  // CLOCK_MONOTONIC s after dds_take here
};

/// Best-effort telemetry reader in its own participant, on its own thread.
class Subscriber {
 public:
  explicit Subscriber(unsigned domain) {
    pp_ = gpt::dds::check(dds_create_participant(domain, nullptr, nullptr), "dds_create_participant");
    const dds_entity_t tp = gpt::dds::create_topic(pp_, gpt::dds::TopicId::kTelemetry);
    rd_ = gpt::dds::create_reader(pp_, tp, gpt::dds::TopicId::kTelemetry);
    ws_ = gpt::dds::check(dds_create_waitset(pp_), "dds_create_waitset");
    const dds_entity_t rc = gpt::dds::check(dds_create_readcondition(rd_, DDS_ANY_STATE), "dds_create_readcondition");
    gpt::dds::check(dds_waitset_attach(ws_, rc, rd_), "dds_waitset_attach");
    recs_.reserve(100000);
    th_ = std::thread([this] { run(); });
  }
  ~Subscriber() {
    stop();
    dds_delete(pp_);
  }
  void stop() {
    if (th_.joinable()) {
      stop_.store(true);
      th_.join();
    }
  }
  const std::vector<Rec>& recs() const { return recs_; }

 private:
  void run() {
    constexpr int kBatch = 64;
    std::vector<gpt_dds_Telemetry> buf(kBatch);
    void* ptrs[kBatch];
    dds_sample_info_t info[kBatch];
    for (int i = 0; i < kBatch; ++i) ptrs[i] = &buf[static_cast<std::size_t>(i)];
    while (!stop_.load()) {
      (void)dds_waitset_wait(ws_, nullptr, 0, DDS_MSECS(50));
      for (;;) {
        const dds_return_t n = dds_take(rd_, ptrs, info, kBatch, kBatch);
        const dds_time_t now_rt = dds_time();
        const double now_mono = mono_s();
        if (n <= 0) break;
        for (dds_return_t i = 0; i < n; ++i) {
          if (!info[i].valid_data) continue;
          const auto& t = buf[static_cast<std::size_t>(i)];
          recs_.push_back(Rec{t.tick, t.t_s, t.flags, t.missed_cycles, t.telemetry_drops, info[i].source_timestamp,
                              now_rt, now_mono});
        }
      }
    }
  }

  dds_entity_t pp_ = 0, rd_ = 0, ws_ = 0;
  std::thread th_;
  std::atomic<bool> stop_{false};
  std::vector<Rec> recs_;
};

struct RunResult {
  bool dds = false;
  int index = 0;
  bool ok = false;
  std::string problem;
  int exit_code = -1;
  // from gptd's log
  double t0_mono_s = NAN;
  unsigned long long overruns = 0, missed = 0, backend_errors = 0, ticks = 0;
  double wake_p99_us = NAN, wake_max_us = NAN;
  std::string rt;
  // DDS runs
  std::vector<double> lat_write_s, lat_tick_s;
  unsigned long long received = 0, expected = 0, ring_drops = 0;
};

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string after(const std::string& log, const char* key) {
  const auto p = log.find(key);
  if (p == std::string::npos) return {};
  const auto e = log.find('\n', p);
  return log.substr(p + std::strlen(key), e == std::string::npos ? std::string::npos : e - p - std::strlen(key));
}

void parse_log(const std::string& log, RunResult& r) {
  const std::string t0 = after(log, "control loop t0: CLOCK_MONOTONIC ");
  if (!t0.empty()) r.t0_mono_s = std::atof(t0.c_str());
  r.rt = after(log, "control thread: ");
  const std::string ov = after(log, "loop: overruns ");
  if (ov.empty() || std::sscanf(ov.c_str(), "%llu, missed cycles %llu, device errors %llu", &r.overruns, &r.missed,
                                &r.backend_errors) != 3) {
    r.problem = "no 'loop: overruns' line in gptd's log";
    return;
  }
  const std::string wk = after(log, "loop: wake-up latency ");
  if (const auto p = wk.find(" p99 "); p != std::string::npos) r.wake_p99_us = std::atof(wk.c_str() + p + 5);
  if (const auto p = wk.find(" max "); p != std::string::npos) r.wake_max_us = std::atof(wk.c_str() + p + 5);
  const std::string tk = after(log, "loop: ");
  r.ticks = std::strtoull(tk.c_str(), nullptr, 10);
  r.ok = true;
}

RunResult run_gptd(const std::string& gptd, const std::string& dir, const std::string& cfg, bool dds, int index,
                   unsigned domain, double duration_s, std::string& cmd_shown) {
  RunResult r;
  r.dds = dds;
  r.index = index;
  const std::string log = dir + "/gptd-" + (dds ? "A" : "B") + std::to_string(index) + ".log";
  char args[1024];
  std::snprintf(args, sizeof args, "%s --sim %s --config %s --duration %g", gptd.c_str(),
                dds ? ("--dds-domain " + std::to_string(domain)).c_str() : "--no-dds", cfg.c_str(), duration_s);
  cmd_shown = args;
  const std::string sh = std::string("exec ") + args + " > " + log + " 2>&1";

  std::unique_ptr<Subscriber> sub;
  if (dds) sub = std::make_unique<Subscriber>(domain);  // before gptd, so discovery starts at once

  pid_t pid = 0;
  const char* argv[] = {"/bin/sh", "-c", sh.c_str(), nullptr};
  if (posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char* const*>(argv), environ) != 0) {
    r.problem = "posix_spawn failed";
    return r;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  if (sub) sub->stop();

  parse_log(slurp(log), r);
  if (r.exit_code != 0) {
    r.ok = false;
    r.problem = "gptd exited with " + std::to_string(r.exit_code) + " (log " + log + ")";
  }
  if (!dds || !r.ok) return r;
  if (!std::isfinite(r.t0_mono_s)) {
    r.ok = false;
    r.problem = "no 't0' line in gptd's log";
    return r;
  }

  const Rec* first = nullptr;
  const Rec* last = nullptr;
  for (const Rec& x : sub->recs()) {
    if (x.t_s < kWarmup_s || (x.flags & gpt::runtime::kSampleFinal) != 0) continue;
    if (first == nullptr) first = &x;
    last = &x;
    ++r.received;
    r.lat_write_s.push_back(static_cast<double>(x.recv_rt - x.src_ts) * 1e-9);
    r.lat_tick_s.push_back(x.recv_mono_s - (r.t0_mono_s + x.t_s));
  }
  if (first == nullptr) {
    r.ok = false;
    r.problem = "no telemetry received (domain " + std::to_string(domain) + ")";
    return r;
  }
  const unsigned long long span = last->tick - first->tick + 1;
  const unsigned long long skipped = last->missed - first->missed;
  r.expected = span > skipped ? span - skipped : 0;
  r.ring_drops = last->drops;
  return r;
}

struct Lat {
  double p50 = NAN, p99 = NAN, max = NAN;
};
Lat lat_of(std::vector<double> v) {
  Lat l;
  if (v.empty()) return l;
  l.p50 = pct(v, 0.50);
  l.p99 = pct(v, 0.99);
  l.max = v.back();
  return l;
}

}  // namespace

int main(int argc, char** argv) {
  ::setenv("CYCLONEDDS_URI", "file://" GPT_DDS_LOOPBACK_XML, 0);
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s GPTD [DURATION_S=10] [PAIRS=2] [DOMAIN=177]\n", argv[0]);
    return 2;
  }
  const std::string gptd = argv[1];
  const double duration_s = argc > 2 ? std::atof(argv[2]) : 10.0;
  const int pairs = argc > 3 ? std::atoi(argv[3]) : 2;
  const unsigned domain = argc > 4 ? static_cast<unsigned>(std::atoi(argv[4])) : 177;
  const double wall0 = mono_s();

  char tmpl[] = "/tmp/gpt_dds_daemon_bench.XXXXXX";
  const char* dirp = ::mkdtemp(tmpl);
  if (dirp == nullptr) {
    std::perror("mkdtemp");
    return 1;
  }
  const std::string dir = dirp;
  const std::string cfg = dir + "/telemetry-1kHz.yaml";
  {
    std::ofstream f(cfg);
    f << "# dds_daemon_bench: the seed configuration with telemetry at the control rate\n"
         "daemon:\n  telemetry_rate_Hz: 1000\n";
  }

  std::vector<RunResult> runs;
  std::vector<gpt::bench::PerfResult> perfs;
  std::string cmd_a, cmd_b;
  for (int i = 1; i <= pairs; ++i) {
    runs.push_back(run_gptd(gptd, dir, cfg, true, i, domain, duration_s, cmd_a));
    runs.push_back(run_gptd(gptd, dir, cfg, false, i, domain, duration_s, cmd_b));
    perfs.push_back(gpt::bench::ddsperf(domain + 1, 5.0));
  }

  bool ok = true;
  for (const auto& r : runs)
    if (!r.ok) {
      ok = false;
      std::printf("run %c%d: %s\n", r.dds ? 'A' : 'B', r.index, r.problem.c_str());
    }

  std::printf("\ngptd --sim at 1 kHz, real time, %d x (A: DDS telemetry at 1 kHz, B: --no-dds), %.0f s each, "
              "DDS domain %u over lo, Cyclone DDS %s\n",
              pairs, duration_s, domain, DDS_VERSION);
  std::printf("  A: %s\n  B: %s\n  config: %s = 'daemon: {telemetry_rate_Hz: 1000}'\n", cmd_a.c_str(),
              cmd_b.c_str(), cfg.c_str());
  std::printf("\nlatency [us], samples with t_s >= %.0f s            p50      p99      max   received/expected\n",
              kWarmup_s);
  std::vector<double> all_w, all_t;
  unsigned long long all_rx = 0, all_exp = 0;
  for (const auto& r : runs) {
    if (!r.dds) continue;
    const Lat w = lat_of(r.lat_write_s), t = lat_of(r.lat_tick_s);
    std::printf("A%d gptd dds_write -> subscriber take (source ts) %8.1f %8.1f %8.1f   %llu/%llu (ring drops %llu)\n",
                r.index, w.p50 * 1e6, w.p99 * 1e6, w.max * 1e6, r.received, r.expected, r.ring_drops);
    std::printf("A%d gptd tick deadline -> subscriber take        %8.1f %8.1f %8.1f\n", r.index, t.p50 * 1e6,
                t.p99 * 1e6, t.max * 1e6);
    all_w.insert(all_w.end(), r.lat_write_s.begin(), r.lat_write_s.end());
    all_t.insert(all_t.end(), r.lat_tick_s.begin(), r.lat_tick_s.end());
    all_rx += r.received;
    all_exp += r.expected;
  }
  if (pairs > 1) {
    const Lat w = lat_of(all_w), t = lat_of(all_t);
    std::printf("all A  dds_write -> subscriber take             %8.1f %8.1f %8.1f   %llu/%llu\n", w.p50 * 1e6,
                w.p99 * 1e6, w.max * 1e6, all_rx, all_exp);
    std::printf("all A  tick deadline -> subscriber take         %8.1f %8.1f %8.1f\n", t.p50 * 1e6, t.p99 * 1e6,
                t.max * 1e6);
  }
  for (std::size_t i = 0; i < perfs.size(); ++i) {
    const auto& p = perfs[i];
    if (p.ok)
      std::printf("ddsperf ping 1kHz after pair %zu (RTT/2)            %8.1f %8.1f %8.1f   (per-s p50 median, "
                  "worst per-s p99, max; %d s)\n",
                  i + 1, p.p50_s * 1e6, p.p99_s * 1e6, p.max_s * 1e6, p.lines);
    else
      std::printf("ddsperf after pair %zu: %s\n", i + 1, p.note.c_str());
  }

  std::printf("\ncontrol loop (gptd's exit log)   overruns  missed cycles  wake-up p99 [us]  wake-up max [us]\n");
  unsigned long long min_a = ~0ull, max_b = 0, sum_a = 0, sum_b = 0;
  for (const auto& r : runs) {
    std::printf("%c%d %-28s %9llu %14llu %17.1f %17.1f\n", r.dds ? 'A' : 'B', r.index,
                r.dds ? "DDS publishing at 1 kHz" : "--no-dds", r.overruns, r.missed, r.wake_p99_us, r.wake_max_us);
    if (r.dds) {
      min_a = std::min(min_a, r.overruns);
      sum_a += r.overruns;
    } else {
      max_b = std::max(max_b, r.overruns);
      sum_b += r.overruns;
    }
  }
  if (!runs.empty()) std::printf("control thread: %s\n", runs.front().rt.c_str());
  std::printf("Overruns on this shared 2-core VM are scheduling noise unless the A (DDS) runs are consistently "
              "worse than the B (no DDS) runs.\n");
  std::printf("overruns: A (DDS) total %llu, B (no DDS) total %llu: ", sum_a, sum_b);
  if (sum_a == 0 && sum_b == 0)
    std::printf("none in any run.\n");
  else if (pairs > 0 && min_a > max_b)
    std::printf("every DDS run had more than every no-DDS run, so publishing looks CONSISTENTLY WORSE here.\n");
  else
    std::printf("the DDS runs are not consistently worse, so these overruns are scheduling noise, not publishing.\n");
  if (ok) {  // keep gptd's logs only when something did not work
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
    std::printf("benchmark wall time %.1f s\n", mono_s() - wall0);
  } else {
    std::printf("benchmark wall time %.1f s; gptd logs kept in %s\n", mono_s() - wall0, dir.c_str());
  }
  return ok ? 0 : 1;
}
