// gpt/core/velocity_estimator.hpp — shaft speed from encoder samples.
//
// Inputs : raw shaft angle θ_raw = counts·2π/counts_per_rev [rad] and the
//          encoder sample's arrival stamp; the control tick time and period.
// Method : samples are stored only when their stamp changes (the encoder
//          may arrive slower than the control rate, e.g. 175 Hz serial,
//          §2.2.2), in a fixed ring of kCapacity samples (no allocation).
//          ω_raw = backward difference over the newest sample and the newest
//          sample at least kWindow_s = 5 ms older (or the oldest held);
//          ω = first-order low-pass of ω_raw, cut-off kCutoff_Hz = 50 Hz,
//          α_lp = dt/(dt + 1/(2π f_c)) per control tick.
//          Acceleration = difference of the filtered ω, same low-pass.
//          Stale encoder (no sample for > stale_s): ω_raw := 0 (unknown
//          motion is not claimed) and stale() is true.
// Output : omega_rad_s(), accel_rad_s2(), stale().
#pragma once

#include <array>

namespace gpt::core {

class VelocityEstimator {
 public:
  static constexpr int kCapacity = 64;
  static constexpr double kWindow_s = 0.005;
  static constexpr double kCutoff_Hz = 50.0;
  /// Speeds and accelerations below this magnitude are 0 (1e-9 rad/s is one
  /// encoder count, 1.6e-3 rad, in 50 years).
  static constexpr double kZero = 1e-9;

  explicit VelocityEstimator(double stale_s) noexcept : stale_s_(stale_s) {}
  void reset() noexcept;

  /// [control thread] stamp_s < 0 or non-finite: no sample yet.
  void update(double theta_raw_rad, double stamp_s, double t_s, double dt_s) noexcept;

  double omega_rad_s() const noexcept { return omega_; }
  double accel_rad_s2() const noexcept { return accel_; }
  bool stale() const noexcept { return stale_; }

 private:
  struct Sample {
    double t_s;
    double theta_rad;
  };
  double stale_s_;
  std::array<Sample, kCapacity> ring_{};
  int head_ = -1;  // index of newest sample
  int count_ = 0;
  double omega_ = 0.0;
  double accel_ = 0.0;
  bool stale_ = true;
};

}  // namespace gpt::core
