// gpt/runtime/status_line.hpp — `gptd --status`: one refreshing terminal line.
//
// A non-real-time thread drains the (decimated, drop-if-full) status ring and
// about 10 times a second rewrites one line on stderr with '\r': time, state,
// gait phase (R/UR stance), commanded force, true tension, walking speed,
// loop latency p99, overruns, degraded flag and trial number.
#pragma once

#include <atomic>
#include <string>
#include <thread>

#include "gpt/runtime/telemetry.hpp"

namespace gpt::runtime {

/// The text of the status line for one sample (no '\r', no newline).
std::string format_status_line(const TelemetrySample& s);

class StatusLine {
 public:
  explicit StatusLine(TelemetryRing& ring, bool enabled);
  ~StatusLine();  // stops, joins, ends the line with a newline
  void stop();

 private:
  void run();
  TelemetryRing& ring_;
  bool enabled_;
  std::atomic<bool> stop_{false};
  std::thread th_;
};

}  // namespace gpt::runtime
