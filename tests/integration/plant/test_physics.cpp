// Physics checks of the virtual plant (validation items 4, 5 and
// the reeling speed of eq. 3.3.1 with the controller's defaults).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "closed_loop.hpp"
#include "gpt/plant/model.hpp"
#include "gpt/plant/stepper.hpp"

using namespace gpt::plant;
using namespace gpt::plant::test;

namespace {

Scenario load(const char* file) { return load_scenario(std::string(GPT_SOURCE_DIR) + "/config/scenarios/" + file); }

// Item 4b: no brake, no motor, no friction or damping: the pelvis and the
// spool exchange energy through the cable spring only.
TEST(PlantEnergy, PassiveSpringExchangeConservesEnergy) {
  RigParams rig;
  rig.brake_friction_Nm = 0.0;
  rig.motor_friction_Nm = 0.0;
  rig.damping_Nms = 0.0;
  rig.cable_damping_ratio = 0.0;
  SubjectParams subj;
  ModelParams p = make_model_params(rig, subj);
  ModelInput u;
  u.x_attach_m = 0.5;
  u.attached = true;  // ext = none: no ground force
  StateVec x{};
  x[kPos] = 0.52;     // 2 cm stretch
  x[kVel] = 0.8;
  Stepper st(p, 0.0, x, 1e-8);
  const double e0 = outputs(0.0, st.state().data(), u, p).energy_J;
  double worst = 0.0, max_spring = 0.0;
  for (int k = 1; k <= 3000; ++k) {
    ASSERT_TRUE(st.advance(k * 1e-3, u, false));
    const ModelOutputs o = outputs(k * 1e-3, st.state().data(), u, p);
    worst = std::max(worst, std::fabs(o.energy_J - e0) / e0);
    max_spring = std::max(max_spring, o.path_force_N);
  }
  std::printf("passive: E0 %.6f J, worst relative drift %.3e, peak cable force %.1f N, spool ω %.2f rad/s\n", e0, worst,
              max_spring, st.state()[kOmega]);
  EXPECT_GT(max_spring, 10.0) << "the cable really was loaded";
  EXPECT_GT(st.state()[kOmega], 1.0) << "energy went into the spool";
  EXPECT_LT(worst, 1e-4);
}

// The same passive exchange with the cable's own damping dissipates (sanity: the test above could fail).
TEST(PlantEnergy, CableDampingDissipates) {
  RigParams rig;
  rig.brake_friction_Nm = 0.0;
  rig.motor_friction_Nm = 0.0;
  rig.damping_Nms = 0.0;
  rig.cable_damping_ratio = 0.2;
  ModelParams p = make_model_params(rig, SubjectParams{});
  ModelInput u;
  u.x_attach_m = 0.5;
  StateVec x{};
  x[kPos] = 0.52;
  x[kVel] = 0.8;
  Stepper st(p, 0.0, x, 1e-8);
  const double e0 = outputs(0.0, st.state().data(), u, p).energy_J;
  for (int k = 1; k <= 1000; ++k) ASSERT_TRUE(st.advance(k * 1e-3, u, false));
  const double e1 = outputs(1.0, st.state().data(), u, p).energy_J;
  EXPECT_LT(e1, e0 * (1 - 1e-3));
}

// Item 5: motor-only configuration (§2.3.2): identify J and b from a
// simulated trajectory by least squares, J ω̇ + b ω = K_t i − τ_f sgn ω.
TEST(PlantIdentification, MotorOnlyJandBAreThoseOfSection232) {
  RigParams rig;
  rig.inertia_kgm2 = 5.60e-5;  // §2.3.2 motor alone
  rig.damping_Nms = 7.45e-5;   // §2.3.2
  rig.brake_friction_Nm = 0.0; // no brake on the shaft
  ModelParams p = make_model_params(rig, SubjectParams{});
  p.drag_N_per_m = 0.0;
  ModelInput u;
  u.attached = false;  // no cable
  Stepper st(p, 0.0, StateVec{}, 1e-7);
  const double dt = 1e-3;
  // Normal equations for [J, b].
  double a11 = 0, a12 = 0, a22 = 0, r1 = 0, r2 = 0;
  double w_prev = 0, w_prev2 = 0;
  for (int k = 1; k <= 20000; ++k) {
    const double t = k * dt;
    advance_currents(u, p, t - dt);
    u.motor_cmd_A = 0.8 * std::sin(2 * M_PI * 0.3 * t) + 0.4 * std::sin(2 * M_PI * 1.7 * t) + 0.2;
    ASSERT_TRUE(st.advance(t, u, false));
    const double w = st.state()[kOmega];
    if (k > 2) {
      // Central difference at k-1 (data a real rig would have: encoder speed and commanded current).
      const double wd = (w - w_prev2) / (2 * dt);
      const double wm = w_prev;
      const double y = p.kt_Nm_A * u.motor_cmd_A - p.motor_friction_Nm * std::tanh(wm / p.omega_eps_rad_s);
      a11 += wd * wd; a12 += wd * wm; a22 += wm * wm; r1 += wd * y; r2 += wm * y;
    }
    w_prev2 = w_prev;
    w_prev = w;
  }
  const double det = a11 * a22 - a12 * a12;
  const double J = (r1 * a22 - r2 * a12) / det;
  const double b = (a11 * r2 - a12 * r1) / det;
  std::printf("identified J = %.4e kg·m² (5.60e-5), b = %.4e N·m·s (7.45e-5)\n", J, b);
  EXPECT_NEAR(J, 5.60e-5, 0.05 * 5.60e-5);  // §2.3.2: converged within ±5 %
  EXPECT_NEAR(b, 7.45e-5, 0.05 * 7.45e-5);
}

// Reeling with the controller's defaults (eq. 3.3.1, τ_m0 = 0.14 N·m, see
// MotorParams::reel_tau0_Nm) settles near v_des = 25.13 rad/s.
TEST(PlantReeling, SettlesNearVdes) {
  const Scenario s = load("verification-0bl.yaml");
  const RunResult rr = run_closed_loop(s, seed_params(), 40.0);
  double t_reel = -1;
  for (const auto& a : rr.samples)
    if (a.state == gpt::core::State::kReeling) { t_reel = a.t_s; break; }
  ASSERT_GT(t_reel, 0.0) << "the script reels after the first trial";
  double sum = 0;
  int n = 0;
  for (const auto& a : rr.samples)
    if (a.state == gpt::core::State::kReeling && a.t_s > t_reel + 3.0 && a.t_s < t_reel + 10.0) { sum += -a.omega_rad_s; ++n; }
  ASSERT_GT(n, 1000);
  const double v = sum / n;
  std::printf("reeling: settled speed %.2f rad/s (v_des 25.13)\n", v);
  EXPECT_NEAR(v, 25.13, 0.1 * 25.13);
}

}  // namespace
