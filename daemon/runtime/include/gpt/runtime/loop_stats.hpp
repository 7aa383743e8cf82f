// gpt/runtime/loop_stats.hpp — per-cycle timing statistics of the control loop.
//
// Every cycle records its wake-up latency (actual wake − deadline) and its
// execution time (wake → write done). Values go into fixed-size histograms
// (no allocation, O(1) per sample): 1 µs bins up to 1.024 ms, then 64 µs
// bins up to 66.56 ms, then one overflow bin (its values still update max).
// Percentiles are the upper edge of the bin that holds them, so they are
// conservative by at most one bin width.
//
// LoopStats keeps a rolling window (DaemonConfig::stats_window_s) and a
// whole-run total; overruns (a cycle that ended after the next deadline) and
// missed cycles (deadlines skipped forward, never compressed) are counted.
#pragma once

#include <array>
#include <cstdint>

namespace gpt::runtime {

/// min/mean/max/percentiles of one quantity, seconds.
struct StatsSummary {
  std::uint64_t count = 0;
  double min_s = 0.0;
  double mean_s = 0.0;
  double max_s = 0.0;
  double p50_s = 0.0;
  double p99_s = 0.0;
  double p999_s = 0.0;
};

class Histogram {
 public:
  static constexpr int kFineBins = 1024;      ///< 1 µs each: [0, 1.024 ms)
  static constexpr int kCoarseBins = 1024;    ///< 64 µs each: [1.024 ms, 66.56 ms)
  static constexpr double kFineWidth_s = 1e-6;
  static constexpr double kCoarseWidth_s = 64e-6;
  static constexpr int kBins = kFineBins + kCoarseBins + 1;  ///< + overflow

  /// [control thread]
  void add(double v_s) noexcept;
  /// [control thread] bounded: O(kBins)
  void reset() noexcept;
  /// Upper edge of the bin holding quantile q in [0,1] (max for the overflow bin).
  double quantile(double q) const noexcept;
  StatsSummary summary() const noexcept;
  std::uint64_t count() const noexcept { return count_; }

  static int bin_of(double v_s) noexcept;
  static double upper_edge(int bin) noexcept;

 private:
  std::array<std::uint32_t, kBins> counts_{};
  std::uint64_t count_ = 0;
  double sum_s_ = 0.0;
  double min_s_ = 0.0;
  double max_s_ = 0.0;
};

/// What telemetry carries: the last completed window plus running totals.
struct LoopStatsSnapshot {
  std::uint64_t window_index = 0;  ///< completed windows so far (0: none yet)
  StatsSummary latency;            ///< wake-up latency over the last window
  StatsSummary exec;               ///< execution time over the last window
  std::uint64_t overruns = 0;      ///< total cycles that ended after the next deadline
  std::uint64_t missed_cycles = 0; ///< total deadlines skipped forward
  double max_latency_s = 0.0;      ///< whole run
  double max_exec_s = 0.0;         ///< whole run
};

class LoopStats {
 public:
  /// window_ticks: cycles per statistics window (>= 1).
  explicit LoopStats(std::uint64_t window_ticks = 1000) noexcept;

  /// [control thread] one completed cycle; returns true when a window closed
  /// (snapshot() changed).
  bool record(double latency_s, double exec_s) noexcept;
  /// [control thread] a cycle overran and `missed` deadlines were skipped.
  void overrun(std::uint64_t missed) noexcept;

  const LoopStatsSnapshot& snapshot() const noexcept { return snap_; }
  StatsSummary total_latency() const noexcept { return lat_total_.summary(); }
  StatsSummary total_exec() const noexcept { return exec_total_.summary(); }
  std::uint64_t overruns() const noexcept { return snap_.overruns; }
  std::uint64_t missed_cycles() const noexcept { return snap_.missed_cycles; }

 private:
  std::uint64_t window_ticks_;
  std::uint64_t in_window_ = 0;
  Histogram lat_window_, exec_window_, lat_total_, exec_total_;
  LoopStatsSnapshot snap_;
};

}  // namespace gpt::runtime
