// bench_common.hpp — helpers shared by the DDS benchmarks (label bench):
// percentiles and `ddsperf ping` latency measured in the same run.
#pragma once

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace gpt::bench {

inline double mono_s() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// q-quantile (nearest rank); sorts v.
inline double pct(std::vector<double>& v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::min<double>(static_cast<double>(v.size() - 1),
                                                           std::ceil(q * static_cast<double>(v.size())) - 1));
  return v[i];
}

struct PerfResult {
  bool ok = false;
  double p50_s = NAN, p99_s = NAN, max_s = NAN;
  int lines = 0;
  std::string note;
};

/// Parse "... 50% 23.940us 90% ... 99% 531.586us max 549.465us cnt 902" lines.
inline double field_us(const std::string& line, const char* key) {
  const auto p = line.find(key);
  if (p == std::string::npos) return NAN;
  return std::atof(line.c_str() + p + std::strlen(key)) * 1e-6;
}

/// `ddsperf ping 1kHz` against a `ddsperf pong` on `domain` for duration_s
/// (ddsperf reports RTT/2 as its one-way latency, ddsperf.c process_pong).
/// The pong is ended when the ping is done, so nothing keeps running into
/// the next phase of a benchmark. Reported: the median of the per-second
/// p50s, the worst per-second p99 and the overall max.
inline PerfResult ddsperf(unsigned domain, double duration_s) {
  PerfResult r;
  if (std::system("command -v ddsperf > /dev/null 2>&1") != 0) {
    r.note = "ddsperf not found (package cyclonedds-tools): column skipped";
    return r;
  }
  const int d = static_cast<int>(std::ceil(duration_s));
  char cmd[384];
  std::snprintf(cmd, sizeof cmd,
                "ddsperf -i %u -D %d pong > /dev/null 2>&1 & p=$!; ddsperf -i %u -D %d ping 1kHz 2>&1; "
                "kill $p 2> /dev/null; wait $p 2> /dev/null",
                domain, d + 2, domain, d);
  std::FILE* p = ::popen(cmd, "r");
  if (p == nullptr) {
    r.note = "could not run ddsperf";
    return r;
  }
  std::vector<double> p50s, p99s, maxs;
  char buf[1024];
  while (std::fgets(buf, sizeof buf, p) != nullptr) {
    const std::string line = buf;
    if (line.find(" mean ") == std::string::npos || line.find(" 99% ") == std::string::npos) continue;
    p50s.push_back(field_us(line, " 50% "));
    p99s.push_back(field_us(line, " 99% "));
    maxs.push_back(field_us(line, " max "));
  }
  ::pclose(p);
  r.lines = static_cast<int>(p50s.size());
  if (p50s.empty()) {
    r.note = "ddsperf printed no latency lines (pong not matched?)";
    return r;
  }
  r.p50_s = pct(p50s, 0.5);
  r.p99_s = *std::max_element(p99s.begin(), p99s.end());
  r.max_s = *std::max_element(maxs.begin(), maxs.end());
  r.ok = true;
  return r;
}

}  // namespace gpt::bench
