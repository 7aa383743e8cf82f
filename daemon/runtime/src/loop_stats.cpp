#include "gpt/runtime/loop_stats.hpp"

#include <algorithm>
#include <cmath>

namespace gpt::runtime {

int Histogram::bin_of(double v_s) noexcept {
  if (!(v_s > 0.0)) return 0;  // negative, zero and NaN land in the first bin
  const double fine_end = kFineBins * kFineWidth_s;
  if (v_s < fine_end) return static_cast<int>(v_s / kFineWidth_s);
  const double k = (v_s - fine_end) / kCoarseWidth_s;
  if (k < kCoarseBins) return kFineBins + static_cast<int>(k);
  return kBins - 1;
}

double Histogram::upper_edge(int bin) noexcept {
  if (bin < kFineBins) return (bin + 1) * kFineWidth_s;
  return kFineBins * kFineWidth_s + (bin - kFineBins + 1) * kCoarseWidth_s;
}

// [control thread]
void Histogram::add(double v_s) noexcept {
  if (!std::isfinite(v_s)) return;
  if (v_s < 0.0) v_s = 0.0;
  ++counts_[static_cast<std::size_t>(bin_of(v_s))];
  if (count_ == 0) {
    min_s_ = max_s_ = v_s;
  } else {
    min_s_ = std::min(min_s_, v_s);
    max_s_ = std::max(max_s_, v_s);
  }
  ++count_;
  sum_s_ += v_s;
}

// [control thread]
void Histogram::reset() noexcept {
  counts_.fill(0);
  count_ = 0;
  sum_s_ = min_s_ = max_s_ = 0.0;
}

double Histogram::quantile(double q) const noexcept {
  if (count_ == 0) return 0.0;
  q = std::clamp(q, 0.0, 1.0);
  // smallest bin whose cumulative count reaches ceil(q·n) (at least 1)
  auto need = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
  if (need == 0) need = 1;
  std::uint64_t cum = 0;
  for (int b = 0; b < kBins; ++b) {
    cum += counts_[static_cast<std::size_t>(b)];
    if (cum >= need) {
      if (b == kBins - 1) return max_s_;
      return std::min(upper_edge(b), max_s_);
    }
  }
  return max_s_;
}

StatsSummary Histogram::summary() const noexcept {
  StatsSummary s;
  s.count = count_;
  if (count_ == 0) return s;
  s.min_s = min_s_;
  s.max_s = max_s_;
  s.mean_s = sum_s_ / static_cast<double>(count_);
  s.p50_s = quantile(0.50);
  s.p99_s = quantile(0.99);
  s.p999_s = quantile(0.999);
  return s;
}

LoopStats::LoopStats(std::uint64_t window_ticks) noexcept : window_ticks_(window_ticks < 1 ? 1 : window_ticks) {}

// [control thread]
bool LoopStats::record(double latency_s, double exec_s) noexcept {
  lat_window_.add(latency_s);
  exec_window_.add(exec_s);
  lat_total_.add(latency_s);
  exec_total_.add(exec_s);
  if (std::isfinite(latency_s)) snap_.max_latency_s = std::max(snap_.max_latency_s, latency_s);
  if (std::isfinite(exec_s)) snap_.max_exec_s = std::max(snap_.max_exec_s, exec_s);
  if (++in_window_ < window_ticks_) return false;
  snap_.latency = lat_window_.summary();
  snap_.exec = exec_window_.summary();
  ++snap_.window_index;
  lat_window_.reset();
  exec_window_.reset();
  in_window_ = 0;
  return true;
}

// [control thread]
void LoopStats::overrun(std::uint64_t missed) noexcept {
  ++snap_.overruns;
  snap_.missed_cycles += missed;
}

}  // namespace gpt::runtime
