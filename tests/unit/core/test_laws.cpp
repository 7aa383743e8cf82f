// Each law against hand-computed values from the seed's equations.
//   BrakeModel.*            eq. 3.3.2 (GPT), eqs. 2.3.1 / 2.3.2 (force display), §3.3.3 0 A floor
//   BrakeController.*Ramp*  §3.3.3 / Fig. 3.4 linear ramp over t_r; DESIGN §9.4 release
//   BrakeController.Walking §3.7 T = τ/(r cos α)
//   MotorLaws.*             §3.3.3 friction compensation, eq. 3.3.1 (regulator reading), k_t
//   DisplayReel.*           eq. 2.4.1 δ = θ − x/r, δ_th = 3 rad, eq. 2.3.4 PD
//   Haptics.*               §2.5.1 free space / constant force, §2.5.2 spring / damper
//   SafetyStage.*           DESIGN §9.1–9.3 clamps, slew limits, NaN
//   GaitDetector.*          §3.3.1 / Fig. 3.6 Ron/URon, heel strike / toe off, link age
//   VelocityEstimator.*     5 ms backward difference + 50 Hz low-pass
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "gpt/core/brake_controller.hpp"
#include "gpt/core/gait_detector.hpp"
#include "gpt/core/haptics.hpp"
#include "gpt/core/motor_controller.hpp"
#include "gpt/core/safety_stage.hpp"
#include "gpt/core/velocity_estimator.hpp"

namespace gpt::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(BrakeModel, Eq332ReferenceValues) {
  const Params p;
  const double r = 0.0159;  // §3.3.2
  const double forces[] = {28, 42, 56, 70, 84};
  const double expected[] = {0.0729, 0.0959, 0.1146, 0.1305, 0.1445};  // NOTES.md
  for (int k = 0; k < 5; ++k) {
    EXPECT_NEAR(power_model_current_A(p.brake.gpt, forces[k] * r), expected[k], 1e-4) << forces[k] << " N";
  }
}

TEST(BrakeModel, Eq332FloorAtZero) {
  const Params p;
  EXPECT_EQ(power_model_current_A(p.brake.gpt, 0.0), 0.0);
  EXPECT_EQ(power_model_current_A(p.brake.gpt, -1.0), 0.0);
  EXPECT_EQ(power_model_current_A(p.brake.gpt, kNaN), 0.0);
  // Near zero the fit is negative (§3.3.3): floored, not negative.
  const double tiny = 1e-4;
  const double raw = -0.05951 + 0.01538 * std::sqrt(tiny) + 0.2644 * std::cbrt(tiny) - 0.09759 * std::pow(tiny, 0.25);
  ASSERT_LT(raw, 0.0);
  EXPECT_EQ(power_model_current_A(p.brake.gpt, tiny), 0.0);
}

TEST(BrakeModel, Eqs231And232ReferenceValues) {
  const Params p = force_display_defaults();
  const double tau = 60.0 * 0.0127;  // 60 N at r = 1.27 cm
  EXPECT_NEAR(power_model_current_A(p.brake.rising, tau), 0.1217, 1e-4);   // eq. 2.3.1
  EXPECT_NEAR(power_model_current_A(p.brake.falling, tau), 0.1134, 1e-4);  // eq. 2.3.2
}

TEST(BrakeController, HysteresisBranchFollowsDemandDirection) {
  const Params p = force_display_defaults();
  BrakeController b(p.brake, p.spool.radius_m);
  const double tau = 60.0 * 0.0127;
  EXPECT_NEAR(b.model_current_A(tau, BranchHint::kByDemand), 0.1217, 1e-4);  // rising from 0
  EXPECT_EQ(b.branch(), BrakeBranch::kRising);
  EXPECT_NEAR(b.model_current_A(tau, BranchHint::kByDemand), 0.1217, 1e-4);  // unchanged: keep rising
  b.model_current_A(1.0, BranchHint::kByDemand);                             // up
  EXPECT_NEAR(b.model_current_A(tau, BranchHint::kByDemand), 0.1134, 1e-4);  // decreasing: falling
  EXPECT_EQ(b.branch(), BrakeBranch::kFalling);
  EXPECT_NEAR(b.model_current_A(tau, BranchHint::kByDemand), 0.1134, 1e-4);  // unchanged: keep falling
  EXPECT_NEAR(b.model_current_A(tau, BranchHint::kRising), 0.1217, 1e-4);    // forced (§2.5.2 damper)
}

TEST(BrakeController, GptModelIgnoresHysteresis) {
  const Params p;
  BrakeController b(p.brake, p.spool.radius_m);
  EXPECT_NEAR(b.model_current_A(56 * 0.0159, BranchHint::kFalling), 0.1146, 1e-4);
}

TEST(BrakeController, LinearRampOver60ms) {
  const Params p;  // t_r = 0.06 s (§3.3.3)
  BrakeController b(p.brake, p.spool.radius_m);
  const double dt = 0.001;
  const double i_ss = power_model_current_A(p.brake.gpt, 56 * 0.0159);
  b.restart_ramp();
  for (int k = 1; k <= 80; ++k) {
    const double i = b.resist(56.0, 0.06, dt, 0.0);
    const double expected = i_ss * std::fmin(1.0, k * dt / 0.06);
    ASSERT_NEAR(i, expected, 1e-12) << "tick " << k;
  }
  EXPECT_NEAR(b.last_current_A(), 0.1146, 1e-4);
}

TEST(BrakeController, ReleaseIsLinearOverRampTime) {
  const Params p;
  BrakeController b(p.brake, p.spool.radius_m);
  b.restart_ramp();
  for (int k = 0; k < 100; ++k) b.resist(84.0, 0.06, 0.001, 0.0);
  const double held = b.last_current_A();
  ASSERT_NEAR(held, 0.1445, 1e-4);
  for (int k = 1; k <= 60; ++k) {
    const double i = b.release(0.06, 0.001);
    ASSERT_NEAR(i, std::fmax(0.0, held * (1.0 - k / 60.0)), 1e-12);
  }
  EXPECT_EQ(b.release(0.06, 0.001), 0.0);
}

TEST(BrakeController, LockUsesInverseModelAtLockTorque) {
  const Params p;
  BrakeController b(p.brake, p.spool.radius_m);
  // eq. 3.3.2 at 6.78 N·m: −0.05951 + 0.01538·√6.78 + 0.2644·∛6.78 − 0.09759·⁴√6.78 = 0.32349 A
  EXPECT_NEAR(b.lock(), 0.3235, 1e-4);
}

TEST(BrakeController, WalkingAngleSec37) {
  // §3.7: T_actual = τ/(r cos α); delivering T_des needs τ = T_des·r·cos α.
  EXPECT_NEAR(brake_torque_for_force_Nm(70.0, 0.0159, false, 0.5), 70 * 0.0159, 1e-15);
  EXPECT_NEAR(brake_torque_for_force_Nm(70.0, 0.0159, true, 0.5), 70 * 0.0159 * std::cos(0.5), 1e-15);
  const double tau = brake_torque_for_force_Nm(70.0, 0.0159, true, 0.5);
  EXPECT_NEAR(tau / (0.0159 * std::cos(0.5)), 70.0, 1e-12);  // the tension the user feels
}

TEST(MotorLaws, FrictionCompensationSec333) {
  EXPECT_EQ(friction_comp_torque_Nm(0.06), 0.06);
  EXPECT_EQ(friction_comp_torque_Nm(-0.01), 0.0);
  EXPECT_NEAR(motor_current_for_torque_A(0.06, 0.08), 0.75, 1e-15);  // i = τ/k_t
}

TEST(MotorLaws, ReelRegulatorEq331) {
  // |τ| = τ_m0 + K(v_des − v), v = −ω; τ = −|τ|.
  const double tau0 = 0.12, K = 1.27e-4, vdes = 25.13;
  EXPECT_NEAR(reel_torque_Nm(tau0, K, vdes, 0.0), -(0.12 + 1.27e-4 * 25.13), 1e-15);   // at rest
  EXPECT_NEAR(reel_torque_Nm(tau0, K, vdes, -25.13), -0.12, 1e-15);                   // at v_des
  EXPECT_NEAR(reel_torque_Nm(tau0, K, vdes, -35.13), -(0.12 - 1.27e-3), 1e-15);       // too fast: less
  EXPECT_EQ(reel_torque_Nm(tau0, K, vdes, -2000.0), 0.0);  // never pushes the cable out
  // i at rest: −0.12319/0.08 = −1.5399 A
  EXPECT_NEAR(motor_current_for_torque_A(reel_torque_Nm(tau0, K, vdes, 0.0), 0.08), -1.53990, 1e-4);
}

TEST(DisplayReel, ThresholdEq241) {
  const Params p = force_display_defaults();
  const double r = p.spool.radius_m;
  EXPECT_NEAR(reel_discrepancy_rad(10.0, 0.0635, r), 10.0 - 5.0, 1e-12);
  DisplayReelInput in;
  in.sonar_fresh = true;
  in.theta_rad = 10.0;
  in.x_m = 0.0635;  // x/r = 5 rad → δ = 5 rad > 3
  in.v_m_s = -0.1;  // toward the base
  DisplayReelOutput o = display_reel(p.force_display, r, in);
  EXPECT_TRUE(o.reeling);
  // eq. 2.3.4: Ĵ(K_d ė + K_p e) + b̂θ̇ + τ_f sgn θ̇ with e = −5, ė = −0.1/r, θ̇ = 0
  const double e = -5.0, ed = -0.1 / r;
  EXPECT_NEAR(o.torque_Nm, 8.03e-5 * (40 * ed + 400 * e), 1e-12);
  in.x_m = 8.0 * r;  // δ = 2 rad < 3: no reel
  EXPECT_FALSE(display_reel(p.force_display, r, in).reeling);
  in.x_m = 0.0635;
  in.v_m_s = +0.1;  // moving away: no reel
  EXPECT_FALSE(display_reel(p.force_display, r, in).reeling);
  in.v_m_s = -0.1;
  in.sonar_fresh = false;  // stale sonar: no reel
  EXPECT_FALSE(display_reel(p.force_display, r, in).reeling);
}

TEST(Haptics, ElementsSec25) {
  HapticInput in;
  in.free_space_comp_Nm = 0.023;
  in.v_m_s = 0.2;
  HapticOutput o = haptic_element(in);  // free space
  EXPECT_EQ(o.force_N, 0.0);
  EXPECT_EQ(o.motor_torque_Nm, 0.023);
  in.v_m_s = -0.2;  // moving toward the base: no assistance
  EXPECT_EQ(haptic_element(in).motor_torque_Nm, 0.0);
  in.kind = HapticKind::kConstantForce;
  in.force_N = 60.0;
  EXPECT_EQ(haptic_element(in).force_N, 60.0);
  in.kind = HapticKind::kSpring;
  in.stiffness_N_m = 500.0;
  in.x_m = 0.3;
  in.x0_m = 0.1;
  EXPECT_NEAR(haptic_element(in).force_N, 100.0, 1e-12);  // k(x − x0)
  in.x_m = 0.05;
  EXPECT_EQ(haptic_element(in).force_N, 0.0);  // (·)+
  in.kind = HapticKind::kDamper;
  in.damping_Ns_m = 200.0;
  in.v_m_s = 0.25;
  in.accel_rad_s2 = 5.0;
  o = haptic_element(in);
  EXPECT_NEAR(o.force_N, 50.0, 1e-12);
  EXPECT_EQ(o.branch, BranchHint::kRising);   // accelerating → eq. 2.3.1
  in.accel_rad_s2 = -5.0;
  EXPECT_EQ(haptic_element(in).branch, BranchHint::kFalling);  // decelerating → eq. 2.3.2
  in.v_m_s = -0.25;
  EXPECT_EQ(haptic_element(in).force_N, 0.0);
}

TEST(SafetyStage, ClampsAndNaN) {
  Params p;
  SafetyStage s(p);
  SafetyResult r = s.apply(SafetyRequest{kNaN, 1.0, false, false}, 0.001);
  EXPECT_EQ(r.brake_A, 0.0);
  EXPECT_TRUE(r.non_finite);
  EXPECT_TRUE(r.limits & kLimitNonFinite);
  r = s.apply(SafetyRequest{0.1, kInf, false, false}, 0.001);
  EXPECT_EQ(r.motor_A, 0.0);
  EXPECT_TRUE(r.limits & kLimitNonFinite);
  s.reset();
  r = s.apply(SafetyRequest{-0.2, -1.0, false, false}, 0.001);
  EXPECT_EQ(r.brake_A, 0.0);
  EXPECT_EQ(r.motor_A, 0.0);
  EXPECT_TRUE(r.limits & kLimitBrakeMin);
  EXPECT_TRUE(r.limits & kLimitNoReel);
  s.reset();
  r = s.apply(SafetyRequest{2.0, 0.0, false, true}, 0.001);  // bypass (Motor Error lock)
  EXPECT_EQ(r.brake_A, p.brake.max_current_A);
  EXPECT_TRUE(r.limits & kLimitBrakeMax);
  std::uint32_t lim = 0;
  EXPECT_EQ(s.clamp_force(500.0, lim), p.supervisor.max_force_N);
  EXPECT_TRUE(lim & kLimitForceMax);
}

TEST(SafetyStage, RateLimitsOnlyIncreases) {
  Params p;  // brake 1000 A/s, motor 2000 A/s
  SafetyStage s(p);
  SafetyResult r = s.apply(SafetyRequest{0.4, 3.0, false, false}, 0.001);
  EXPECT_NEAR(r.brake_A, 0.4, 1e-12);  // 1000 A/s · 1 ms = 1 A allowed: passes
  EXPECT_NEAR(r.motor_A, 2.0, 1e-12);         // 2000 A/s · 1 ms
  EXPECT_TRUE(r.limits & kLimitMotorRate);
  r = s.apply(SafetyRequest{0.0, 0.0, false, false}, 0.001);  // decreases are immediate
  EXPECT_EQ(r.brake_A, 0.0);
  EXPECT_EQ(r.motor_A, 0.0);
  EXPECT_FALSE(r.limits & (kLimitMotorRate | kLimitBrakeRate));
  s.reset();
  s.apply(SafetyRequest{0.0, 1.0, true, false}, 0.001);
  r = s.apply(SafetyRequest{0.0, -3.0, true, false}, 0.001);  // sign flip passes through 0
  EXPECT_NEAR(r.motor_A, -2.0, 1e-12);
  Params q;
  q.brake.rate_limit_A_s = 10.0;
  SafetyStage s2(q);
  r = s2.apply(SafetyRequest{0.3, 0.0, false, false}, 0.001);
  EXPECT_NEAR(r.brake_A, 0.01, 1e-12);
  EXPECT_TRUE(r.limits & kLimitBrakeRate);
}

TEST(GaitDetector, RonUronAndEvents) {
  GaitDetector g(0.1);
  ControlOutput out;
  EventSink ev(out);
  SensorFrame f;
  f.t_s = 1.0;
  GaitStatus s = g.update(f, ev);  // never received
  EXPECT_FALSE(s.link_ok);
  f.switches = kResistedHeelMask;  // resisted heel only
  f.switches_stamp_s = 1.0;
  f.radio_frames = 1;
  s = g.update(f, ev);
  EXPECT_TRUE(s.r_on);
  EXPECT_FALSE(s.ur_on);
  EXPECT_TRUE(s.link_ok);
  EXPECT_EQ(out.n_events, 0);  // first frame: no transition yet
  f.t_s = 1.01;
  f.switches = 0x0800;  // unresisted heel H2 only: resisted toe-off, unresisted heel strike
  f.switches_stamp_s = 1.005;
  f.radio_frames = 2;
  s = g.update(f, ev);
  EXPECT_FALSE(s.r_on);
  EXPECT_TRUE(s.ur_on);
  ASSERT_EQ(out.n_events, 2);
  EXPECT_EQ(out.events[0].kind, EventKind::kToeOff);
  EXPECT_EQ(out.events[0].side, Side::kResisted);
  EXPECT_EQ(out.events[0].t_s, 1.005);  // stamped with the radio frame's arrival time
  EXPECT_EQ(out.events[1].kind, EventKind::kHeelStrike);
  EXPECT_EQ(out.events[1].side, Side::kUnresisted);
  EXPECT_NEAR(s.link_age_s, 0.005, 1e-12);
  EXPECT_EQ(s.last_r_toe_off_s, 1.005);
  f.t_s = 1.1;  // age 0.095 ≤ 0.1: still ok
  EXPECT_TRUE(g.update(f, ev).link_ok);
  f.t_s = 1.2;
  EXPECT_FALSE(g.update(f, ev).link_ok);
  EXPECT_EQ(out.n_events, 2);  // no new frame, no new events
}

TEST(VelocityEstimator, ConstantSpeedSettles) {
  VelocityEstimator v(0.1);
  const double dt = 0.001;
  for (int k = 0; k < 200; ++k) {
    const double t = k * dt;
    v.update(-12.0 * t, t, t, dt);  // 12 rad/s reel direction
  }
  EXPECT_NEAR(v.omega_rad_s(), -12.0, 1e-6);
  EXPECT_FALSE(v.stale());
  for (int k = 200; k < 400; ++k) v.update(-12.0 * 0.199, 0.199, k * dt, dt);  // samples stop
  EXPECT_TRUE(v.stale());
  EXPECT_NEAR(v.omega_rad_s(), 0.0, 1e-3);
}

TEST(VelocityEstimator, SlowEncoderUsesStamps) {
  VelocityEstimator v(0.1);
  const double dt = 0.001;
  double t_sample = 0.0;
  for (int k = 0; k < 500; ++k) {
    const double t = k * dt;
    if (t - t_sample >= 1.0 / 175.0 - 1e-12) t_sample = t;  // ~175 Hz serial updates (§2.2.2)
    v.update(5.0 * t_sample, t_sample, t, dt);
  }
  EXPECT_NEAR(v.omega_rad_s(), 5.0, 0.05);
}

}  // namespace
}  // namespace gpt::core
