// velocity_estimator.cpp — see gpt/core/velocity_estimator.hpp.
#include "gpt/core/velocity_estimator.hpp"

#include <cmath>

namespace gpt::core {

void VelocityEstimator::reset() noexcept {
  head_ = -1;
  count_ = 0;
  omega_ = 0.0;
  accel_ = 0.0;
  stale_ = true;
}

// [control thread]
void VelocityEstimator::update(double theta_raw_rad, double stamp_s, double t_s, double dt_s) noexcept {
  const bool valid = std::isfinite(stamp_s) && stamp_s >= 0.0 && std::isfinite(theta_raw_rad);
  if (valid && (count_ == 0 || stamp_s > ring_[static_cast<std::size_t>(head_)].t_s)) {
    head_ = (head_ + 1) % kCapacity;
    ring_[static_cast<std::size_t>(head_)] = Sample{stamp_s, theta_raw_rad};
    if (count_ < kCapacity) ++count_;
  }
  stale_ = count_ == 0 || !std::isfinite(t_s) ||
           (t_s - ring_[static_cast<std::size_t>(head_)].t_s) > stale_s_;
  double omega_raw = 0.0;
  if (!stale_ && count_ >= 2) {
    const Sample& newest = ring_[static_cast<std::size_t>(head_)];
    Sample older = newest;
    for (int k = 1; k < count_; ++k) {
      older = ring_[static_cast<std::size_t>((head_ - k + kCapacity) % kCapacity)];
      if (newest.t_s - older.t_s >= kWindow_s) break;
    }
    const double span = newest.t_s - older.t_s;
    if (span > 0.0) omega_raw = (newest.theta_rad - older.theta_rad) / span;
  }
  const double dt = (std::isfinite(dt_s) && dt_s > 0.0) ? dt_s : 1e-3;
  const double a = dt / (dt + 1.0 / (2.0 * M_PI * kCutoff_Hz));
  const double omega_prev = omega_;
  omega_ += a * (omega_raw - omega_);
  accel_ += a * ((omega_ - omega_prev) / dt - accel_);
  // A first-order filter decays geometrically towards 0 and would pass
  // through subnormal numbers (slow on x86, meaningless here): below
  // kZero the estimate is exactly 0.
  if (std::fabs(omega_) < kZero) omega_ = 0.0;
  if (std::fabs(accel_) < kZero) accel_ = 0.0;
}

}  // namespace gpt::core
