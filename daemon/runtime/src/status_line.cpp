#include "gpt/runtime/status_line.hpp"

#include <chrono>
#include <cstdio>

namespace gpt::runtime {

std::string format_status_line(const TelemetrySample& s) {
  const char* phase = s.r_on && s.ur_on ? "double" : s.r_on ? "R-stance" : s.ur_on ? "UR-stance" : "none";
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "t %8.2f s | %-14s | %-9s | F_des %6.1f N | T_true %6.1f N | v %5.2f m/s | p99 %7.1f us | "
                "overruns %llu%s | trial %u",
                s.t_s, core::to_string(s.state), phase, s.force_des_N, s.truth.valid ? s.truth.tension_N : 0.0,
                s.truth.valid ? s.truth.pelvis_v_m_s : 0.0, s.loop.latency.p99_s * 1e6,
                static_cast<unsigned long long>(s.loop.overruns), s.degraded() ? " | DEGRADED" : "", s.trial);
  return buf;
}

StatusLine::StatusLine(TelemetryRing& ring, bool enabled) : ring_(ring), enabled_(enabled) {
  th_ = std::thread([this] { run(); });
}

StatusLine::~StatusLine() { stop(); }

void StatusLine::stop() {
  stop_.store(true);
  if (th_.joinable()) th_.join();
}

void StatusLine::run() {
  TelemetrySample s;
  TelemetrySample latest;
  bool have = false;
  while (!stop_.load()) {
    while (ring_.try_pop(s)) {
      latest = s;
      have = true;
    }
    if (enabled_ && have) {
      std::fprintf(stderr, "\r%s\x1b[K", format_status_line(latest).c_str());
      std::fflush(stderr);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  while (ring_.try_pop(s)) {
    latest = s;
    have = true;
  }
  if (enabled_ && have) std::fprintf(stderr, "\r%s\x1b[K\n", format_status_line(latest).c_str());
}

}  // namespace gpt::runtime
