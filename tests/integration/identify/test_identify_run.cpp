// gpt-identify's runner (tools/gpt-identify/ident_run.hpp): eqs. 2.3.4–2.3.6
// at 100 Hz against the virtual plant's shaft converge as Fig. 2.5 shows:
// the mean of the last 5000 estimates (§2.3.2) within ±5 % of the plant's
// true J and b, and those 5000 estimates inside ±5 % of their mean.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "gpt/core/params.hpp"
#include "ident_run.hpp"

namespace gpt::identify {
namespace {

struct Summary {
  double J_mean = 0, b_mean = 0, J_min = 1, J_max = 0, b_min = 1, b_max = 0;
  double J_first = 0;
  long n = 0;
};

Summary identify(const ShaftTruth& shaft, const RunOptions& o) {
  std::vector<Sample> all;
  run(core::IdentParams{}, shaft, o, [&all](const Sample& s) { all.push_back(s); });
  Summary r;
  const std::size_t from = all.size() > 5000 ? all.size() - 5000 : 0;  // §2.3.2: the last 5000 points
  for (std::size_t k = from; k < all.size(); ++k) {
    r.J_mean += all[k].J_hat_kgm2;
    r.b_mean += all[k].b_hat_Nms;
    r.J_min = std::min(r.J_min, all[k].J_hat_kgm2);
    r.J_max = std::max(r.J_max, all[k].J_hat_kgm2);
    r.b_min = std::min(r.b_min, all[k].b_hat_Nms);
    r.b_max = std::max(r.b_max, all[k].b_hat_Nms);
    ++r.n;
  }
  r.J_mean /= static_cast<double>(r.n);
  r.b_mean /= static_cast<double>(r.n);
  r.J_first = all.front().J_hat_kgm2;
  std::cout << shaft.name << ": J_hat " << r.J_mean << " [" << r.J_min << ", " << r.J_max << "] (true "
            << shaft.J_kgm2 << "), b_hat " << r.b_mean << " [" << r.b_min << ", " << r.b_max << "] (true "
            << shaft.b_Nms << ")\n";
  return r;
}

void expect_converged(const ShaftTruth& shaft, const Summary& r) {
  EXPECT_EQ(r.n, 5000);
  EXPECT_NEAR(r.J_mean, shaft.J_kgm2, 0.05 * shaft.J_kgm2);
  EXPECT_NEAR(r.b_mean, shaft.b_Nms, 0.05 * shaft.b_Nms);
  // Fig. 2.5's dotted lines: ±5 % of the mean.
  EXPECT_GT(r.J_min, 0.95 * r.J_mean);
  EXPECT_LT(r.J_max, 1.05 * r.J_mean);
  EXPECT_GT(r.b_min, 0.95 * r.b_mean);
  EXPECT_LT(r.b_max, 1.05 * r.b_mean);
  // It started elsewhere (the defaults' 3e-5): the estimate moved to the truth.
  EXPECT_GT(std::fabs(r.J_first - shaft.J_kgm2), 0.3 * shaft.J_kgm2);
}

TEST(IdentifyRun, MotorAloneConvergesWithin5Percent) {
  const ShaftTruth s = motor_alone();
  expect_converged(s, identify(s, RunOptions{}));
}

TEST(IdentifyRun, MotorWithCouplerConvergesWithin5Percent) {
  const ShaftTruth s = motor_with_coupler();
  const Summary r = identify(s, RunOptions{});
  expect_converged(s, r);
  // Fig. 2.5b vs 2.5a: the coupler's inertia is seen.
  EXPECT_GT(r.J_mean, motor_alone().J_kgm2);
}

TEST(IdentifyRun, WrongTorqueConstantBiasesTheEstimates) {
  // Commanding with the GPT controller's k_t = 0.08 on a 0.076 plant
  // delivers 5 % less torque than asked, so eq. 2.3.3 seen through the
  // command is (J/0.95) θ̈ + (b/0.95) θ̇ + …: Ĵ comes out ≈ 5 % high. This is
  // why the runner uses the measured K_t (§2.3.2 calibrates K_t first).
  RunOptions o;
  o.kt_command_Nm_A = 0.08;
  const ShaftTruth s = motor_alone();
  const Summary r = identify(s, o);
  EXPECT_GT(r.J_mean, 1.025 * s.J_kgm2);
}

TEST(IdentifyRun, EncoderDifferenceVelocityBiasesTheDamping) {
  // θ̇ from the 100 Hz difference of 4000-count encoder readings lags the
  // speed by half a period: the loop then over-estimates b (measured: J +7 %,
  // b +33 %). This is why the default velocity is the shaft's speed.
  RunOptions o;
  o.velocity = VelocitySource::kEncoderDifference;
  const ShaftTruth s = motor_alone();
  const Summary r = identify(s, o);
  std::cout << "encoder difference: J " << 100 * (r.J_mean / s.J_kgm2 - 1) << " %, b " << 100 * (r.b_mean / s.b_Nms - 1)
            << " %\n";
  EXPECT_GT(r.b_mean, 1.10 * s.b_Nms);
}

TEST(IdentifyRun, RejectsBadOptions) {
  RunOptions o;
  o.rate_Hz = 0.0;
  EXPECT_THROW(run(core::IdentParams{}, motor_alone(), o, [](const Sample&) {}), std::invalid_argument);
  o = RunOptions{};
  o.duration_s = -1.0;
  EXPECT_THROW(run(core::IdentParams{}, motor_alone(), o, [](const Sample&) {}), std::invalid_argument);
}

}  // namespace
}  // namespace gpt::identify
