// gpt/core/interval_history.hpp — the last few durations of one kind of gait
// interval (a phase's length, a stride's timing), kept in a fixed ring.
//
// The supervisor's stance bounds take the median of the person's own phases
// (DESIGN §9.7) and the gait predictor the mean and spread of stride
// intervals (docs/control-core.md, "Predictive gait timing"); both keep
// them here. No allocation: at most kMax values, the capacity chosen at
// construction (clamped to 1..kMax).
#pragma once

#include <cmath>

namespace gpt::core {

class IntervalHistory {
 public:
  static constexpr int kMax = 8;

  explicit IntervalHistory(int capacity = kMax) noexcept
      : capacity_(capacity < 1 ? 1 : (capacity > kMax ? kMax : capacity)) {}

  void clear() noexcept { n_ = next_ = 0; }
  /// Add x, replacing the oldest value once the ring is full.
  void push(double x) noexcept {
    v_[next_] = x;
    next_ = (next_ + 1) % capacity_;
    if (n_ < capacity_) ++n_;
  }
  int size() const noexcept { return n_; }
  int capacity() const noexcept { return capacity_; }

  double mean() const noexcept {
    if (n_ == 0) return 0.0;
    double s = 0.0;
    for (int k = 0; k < n_; ++k) s += v_[k];
    return s / static_cast<double>(n_);
  }
  /// Sample standard deviation (0 below two values).
  double sd() const noexcept {
    if (n_ < 2) return 0.0;
    const double m = mean();
    double s = 0.0;
    for (int k = 0; k < n_; ++k) s += (v_[k] - m) * (v_[k] - m);
    return std::sqrt(s / static_cast<double>(n_ - 1));
  }
  /// Median (0 when empty); the ring keeps its order.
  double median() const noexcept {
    if (n_ == 0) return 0.0;
    double a[kMax];
    for (int i = 0; i < n_; ++i) {
      const double x = v_[i];
      int j = i;
      for (; j > 0 && a[j - 1] > x; --j) a[j] = a[j - 1];
      a[j] = x;
    }
    return (n_ % 2) != 0 ? a[n_ / 2] : 0.5 * (a[n_ / 2 - 1] + a[n_ / 2]);
  }

 private:
  double v_[kMax] = {};
  int capacity_;
  int n_ = 0;     ///< values stored (≤ capacity)
  int next_ = 0;  ///< ring position of the next push
};

}  // namespace gpt::core
