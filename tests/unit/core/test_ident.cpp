// Adaptive identification (eqs. 2.3.3–2.3.6, §2.3.2) in closed loop against
// the in-test model J θ̈ + b θ̇ + τ_f sgn θ̇ = τ (eq. 2.3.3) with the seed's
// identified values J = 5.60e-5 kg·m², b = 7.45e-5 N·m·s, τ_f = 0.021 N·m.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "gpt/core/adaptive_identifier.hpp"

namespace gpt::core {
namespace {

struct IdentRun {
  double J_mean = 0, b_mean = 0, J_min = 1, J_max = 0, b_min = 1, b_max = 0;
};

IdentRun run_ident(const IdentParams& ip, double duration_s, double avg_window_s) {
  constexpr double J = 5.60e-5, b = 7.45e-5, tau_f = 0.021;  // §2.3.2
  constexpr double dt = 0.01;                                 // 100 Hz controller (§2.3.2)
  constexpr int kSub = 100;                                   // plant substeps per tick
  AdaptiveIdentifier id(ip);
  double th = 0, w = 0, w_prev = 0;
  IdentRun r;
  int n = 0;
  const int ticks = static_cast<int>(duration_s / dt);
  const int avg_from = ticks - static_cast<int>(avg_window_s / dt);
  for (int k = 0; k < ticks; ++k) {
    const double t = k * dt;
    const double alpha_meas = k > 0 ? (w - w_prev) / dt : 0.0;  // backward difference of θ̇
    const double tau = id.update(t, th, w, alpha_meas, dt);
    w_prev = w;
    const double h = dt / kSub;
    for (int s = 0; s < kSub; ++s) {  // Euler with Coulomb stiction, torque held (ZOH)
      double w_new;
      if (w == 0.0) {
        w_new = std::fabs(tau) <= tau_f ? 0.0 : h * (tau - tau_f * (tau > 0 ? 1.0 : -1.0)) / J;
      } else {
        w_new = w + h * (tau - b * w - tau_f * (w > 0 ? 1.0 : -1.0)) / J;
        if (w_new * w < 0.0) w_new = 0.0;  // friction stops the shaft at the reversal
      }
      th += 0.5 * h * (w + w_new);
      w = w_new;
    }
    if (k >= avg_from) {
      r.J_mean += id.J_hat_kgm2();
      r.b_mean += id.b_hat_Nms();
      r.J_min = std::fmin(r.J_min, id.J_hat_kgm2());
      r.J_max = std::fmax(r.J_max, id.J_hat_kgm2());
      r.b_min = std::fmin(r.b_min, id.b_hat_Nms());
      r.b_max = std::fmax(r.b_max, id.b_hat_Nms());
      ++n;
    }
  }
  r.J_mean /= n;
  r.b_mean /= n;
  return r;
}

TEST(AdaptiveIdentifier, DesiredTrajectoryIsEq236) {
  EXPECT_NEAR(AdaptiveIdentifier::theta_des_rad(25, 0.0), 0.0, 1e-12);
  EXPECT_NEAR(AdaptiveIdentifier::theta_des_rad(25, 1.0), 25 * std::sin(1.0) + 25 * std::sin(std::sqrt(2.0)),
              1e-12);
  EXPECT_NEAR(AdaptiveIdentifier::theta_des_dot_rad_s(25, 0.0), 25 + 25 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(AdaptiveIdentifier::theta_des_ddot_rad_s2(25, 2.0), -25 * std::sin(2.0) - 50 * std::sin(std::sqrt(2.0) * 2),
              1e-12);
}

TEST(AdaptiveIdentifier, TorqueIsEq234) {
  IdentParams ip;
  AdaptiveIdentifier id(ip);
  // t = 0: θ_des = 0, θ̇_des = 25(1+√2) > 0, θ̈_des = 0. With θ = 0.1, θ̇ = 2:
  const double e = -0.1, ed = 25 * (1 + std::sqrt(2.0)) - 2;
  const double expected = ip.J0_kgm2 * (0 + ip.kd_1_s * ed + ip.kp_1_s2 * e) + ip.b0_Nms * 2 + ip.friction_Nm * 1.0;  // sgn θ̇_des = +1
  EXPECT_NEAR(id.update(0.0, 0.1, 2.0, 0.0, 0.01), expected, 1e-15);
}

TEST(AdaptiveIdentifier, ConvergesWithin5PercentAt100Hz) {
  IdentParams ip;  // defaults: Γ = diag(1e-9, 1e-8), Ĵ0 = b̂0 = 3e-5
  const IdentRun r = run_ident(ip, 400.0, 50.0);
  std::cout << "J_hat mean " << r.J_mean << " [" << r.J_min << ", " << r.J_max << "], b_hat mean " << r.b_mean
            << " [" << r.b_min << ", " << r.b_max << "]\n";
  // The estimates over the last 50 s stay within ±5 % of the true values.
  EXPECT_NEAR(r.J_mean, 5.60e-5, 0.05 * 5.60e-5) << "J range " << r.J_min << " .. " << r.J_max;
  EXPECT_NEAR(r.b_mean, 7.45e-5, 0.05 * 7.45e-5) << "b range " << r.b_min << " .. " << r.b_max;
  EXPECT_GT(r.J_min, 0.95 * 5.60e-5);
  EXPECT_LT(r.J_max, 1.05 * 5.60e-5);
  EXPECT_GT(r.b_min, 0.95 * 7.45e-5);
  EXPECT_LT(r.b_max, 1.05 * 7.45e-5);
}

TEST(AdaptiveIdentifier, JHatStaysAboveFloor) {
  IdentParams ip;
  ip.gamma_J = 1e-3;  // absurd gain: the floor must hold
  AdaptiveIdentifier id(ip);
  for (int k = 0; k < 1000; ++k) {
    id.update(k * 0.01, 0.0, -50.0, 1e4, 0.01);
    ASSERT_GE(id.J_hat_kgm2(), AdaptiveIdentifier::kMinJ_kgm2);
    ASSERT_TRUE(std::isfinite(id.b_hat_Nms()));
  }
}

}  // namespace
}  // namespace gpt::core
