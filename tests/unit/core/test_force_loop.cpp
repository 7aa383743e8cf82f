// Unit tests of the controller options beyond the seed (gpt/core/force_loop.hpp)
// on a synthetic brake: a gain error on eq. 3.3.2 seen through the load cell.
#include <gtest/gtest.h>

#include <cmath>

#include "gpt/core/brake_controller.hpp"
#include "gpt/core/force_loop.hpp"

using namespace gpt::core;

namespace {

Params plus_params() {
  Params p;
  p.force_loop.enabled = true;
  p.release_boost.torque_Nm = 0.3;
  p.drag_comp.torque_Nm = 0.105;
  return p;
}

ForceLoopInput resisting(const Params& p, double t, double force_N) {
  ForceLoopInput in;
  in.t_s = t;
  in.dt_s = 0.001;
  in.resist = true;
  in.friction_comp = true;
  in.force_N = force_N;
  in.min_force_N = 6.91;
  in.torque_des_Nm = force_N * p.spool.radius_m;
  in.ramp_time_s = 0.06;
  in.seed_comp_Nm = 0.06;
  in.omega_rad_s = 60.0;
  return in;
}

// Steps of 0.4 s against a brake that gives `gain` × the torque eq. 3.3.2 is
// asked for; the load cell (every 16 ms) reads that torque over r.
double run_steps(ForceLoop& fl, const Params& p, double force_N, double gain, int steps, double* last_ratio) {
  double t = 0.0;
  double T = 0.0;
  for (int s = 0; s < steps; ++s) {
    double sum = 0;
    int n = 0;
    ForceLoopInput in = resisting(p, t, force_N);
    in.restart_ramp = true;
    for (int k = 0; k < 400; ++k, t += 0.001) {
      in.t_s = t;
      const ForceLoopOutput o = fl.step(in);
      in.restart_ramp = false;
      // Invert eq. 3.3.2 numerically: the torque whose model current is o.brake_current_A.
      double lo = 0, hi = 7;
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (power_model_current_A(p.brake.gpt, mid) < o.brake_current_A ? lo : hi) = mid;
      }
      T = gain * lo / p.spool.radius_m;
      if (k % 16 == 0) {
        in.tension_fresh = true;
        in.tension_N = T;
        in.tension_stamp_s = t;
      }
      if (k > 300) {
        sum += T;
        ++n;
      }
    }
    *last_ratio = sum / n / force_N;
    ForceLoopInput off = in;
    off.resist = false;
    off.t_s = t;
    (void)fl.step(off);  // the step ends: the loop learns
    t += 0.001;
  }
  return T;
}

}  // namespace

TEST(ForceLoop, LearnsAGainErrorOfTheInverseModel) {
  Params p = plus_params();
  p.force_loop.plateau_ratio = 1.0;
  p.force_loop.trim_gain_Nm_N = 0.0;  // the brake alone
  ForceLoop fl(p);
  double ratio = 0;
  run_steps(fl, p, 56.0, 1.33, 1, &ratio);
  EXPECT_GT(ratio, 1.2) << "first step: eq. 3.3.2 as printed";
  run_steps(fl, p, 56.0, 1.33, 8, &ratio);
  EXPECT_NEAR(ratio, 1.0, 0.02) << "after eight steps";
  EXPECT_NEAR(fl.correction_at(56.0), 1.0 / 1.33, 0.05);
}

TEST(ForceLoop, MotorTorqueIsForwardAndBounded) {
  const Params p = plus_params();
  ForceLoop fl(p);
  ForceLoopInput in = resisting(p, 0.0, 56.0);
  for (int k = 0; k < 2000; ++k) {
    in.t_s = k * 0.001;
    in.resist = (k / 500) % 2 == 0;
    in.omega_rad_s = 60.0 + 40.0 * std::sin(k * 0.09);
    in.tension_fresh = true;
    in.tension_N = 90.0 + 30.0 * std::sin(k * 0.05);  // far above the set force: the trim saturates
    in.tension_stamp_s = in.t_s;
    const ForceLoopOutput o = fl.step(in);
    EXPECT_GE(o.motor_torque_Nm, 0.0) << k;
    EXPECT_LE(o.motor_torque_Nm, p.motor.continuous_torque_Nm + 1e-12) << k;
    if (!in.resist && k % 500 > p.release_boost.time_s * 1000 + 1) {
      EXPECT_LE(o.motor_torque_Nm, 0.95 * p.drag_comp.friction_Nm + 1e-12) << "drag compensation below friction, k " << k;
    }
  }
}

TEST(ForceLoop, ReleaseBoostIsBoundedInTimeAndEndsWhenTheSpoolRunsAhead) {
  const Params p = plus_params();
  ForceLoop fl(p);
  ForceLoopInput in = resisting(p, 0.0, 56.0);
  for (int k = 0; k < 300; ++k) {
    in.t_s = k * 0.001;
    (void)fl.step(in);
  }
  in.resist = false;
  in.tension_fresh = false;  // no load cell: the time and the speed bound end it
  int boosted = 0;
  for (int k = 300; k < 400; ++k) {
    in.t_s = k * 0.001;
    const ForceLoopOutput o = fl.step(in);
    if (o.motor_torque_Nm > 0.2) ++boosted;
  }
  EXPECT_GE(boosted, 35);
  EXPECT_LE(boosted, 41) << "release_boost.time_s = 40 ms";
  // Again, and the spool runs ahead (ω rises past the bound): the boost ends at once.
  ForceLoop fl2(p);
  in = resisting(p, 0.0, 56.0);
  for (int k = 0; k < 300; ++k) {
    in.t_s = k * 0.001;
    (void)fl2.step(in);
  }
  in.resist = false;
  in.t_s = 0.300;
  EXPECT_GT(fl2.step(in).motor_torque_Nm, 0.2);
  in.t_s = 0.301;
  in.omega_rad_s = 60.0 + p.release_boost.overspeed_rad_s + 1.0;
  EXPECT_LT(fl2.step(in).motor_torque_Nm, 0.2);
}

TEST(ForceLoop, ReleaseBoostScalesWithTheSetForceBelowTheReference) {
  // The boost (motor torque with it − without it, same inputs) on the first
  // tick after a step at `force_N`.
  auto boost_after = [](double force_N, double reference_N) {
    Params with = plus_params();
    with.release_boost.torque_Nm = 0.24;  // with the seed's 0.06 N·m, below the motor's continuous torque
    with.release_boost.reference_force_N = reference_N;
    with.drag_comp.torque_Nm = 0.0;  // the boost replaces the drag compensation while it runs
    Params without = with;
    without.release_boost.torque_Nm = 0.0;
    ForceLoop a(with), b(without);
    ForceLoopInput in = resisting(with, 0.0, force_N);
    in.tension_fresh = false;
    for (int k = 0; k < 300; ++k) {
      in.t_s = k * 0.001;
      (void)a.step(in);
      (void)b.step(in);
    }
    in.resist = false;
    in.t_s = 0.300;
    return a.step(in).motor_torque_Nm - b.step(in).motor_torque_Nm;
  };
  EXPECT_NEAR(boost_after(28.0, 84.0), 0.08, 1e-12);
  EXPECT_NEAR(boost_after(56.0, 84.0), 0.16, 1e-12);
  EXPECT_NEAR(boost_after(84.0, 84.0), 0.24, 1e-12);
  EXPECT_NEAR(boost_after(140.0, 84.0), 0.24, 1e-12) << "never above torque_Nm";
  EXPECT_NEAR(boost_after(28.0, 0.0), 0.24, 1e-12) << "reference 0: torque_Nm at every force";
}

TEST(ForceLoop, WalkingAngleShareScalesTheTorque) {
  EXPECT_DOUBLE_EQ(brake_torque_for_force_Nm(56.0, 0.0159, 0.0, 0.5), 56.0 * 0.0159);
  EXPECT_DOUBLE_EQ(brake_torque_for_force_Nm(56.0, 0.0159, 1.0, 0.5),
                   brake_torque_for_force_Nm(56.0, 0.0159, true, 0.5));
  EXPECT_NEAR(brake_torque_for_force_Nm(56.0, 0.0159, 0.5, 0.5), 56.0 * 0.0159 * (0.5 + 0.5 * std::cos(0.5)), 1e-15);
}

namespace {

// Steps of 0.4 s resisting and 0.3 s released against a brake that gives
// `gain` × the torque eq. 3.3.2 is asked for through a first-order lag of
// lag_s; the load cell samples every 16 ms. Returns the last step's Table 3.3
// segment mean over its set force: the samples from the first at or above
// 4.5 N to the last before the tension falls below it after the release.
double run_segments(ForceLoop& fl, const Params& p, double force_N, double gain, double lag_s, int steps) {
  double t = 0.0, torque = 0.0, ratio = 0.0;
  for (int s = 0; s < steps; ++s) {
    double sum = 0.0;
    int n = 0;
    bool in_seg = false, done = false;
    ForceLoopInput in = resisting(p, t, force_N);
    in.restart_ramp = true;
    for (int k = 0; k < 700; ++k, t += 0.001) {
      in.t_s = t;
      in.resist = k < 400;
      const ForceLoopOutput o = fl.step(in);
      in.restart_ramp = false;
      double target = 0.0;
      if (in.resist) {
        double lo = 0, hi = 7;
        for (int i = 0; i < 60; ++i) {
          const double mid = 0.5 * (lo + hi);
          (power_model_current_A(p.brake.gpt, mid) < o.brake_current_A ? lo : hi) = mid;
        }
        target = gain * lo;
      }
      torque += (target - torque) * 0.001 / lag_s;
      const double T = torque / p.spool.radius_m;
      if (k % 16 == 0) {
        in.tension_fresh = true;
        in.tension_N = T;
        in.tension_stamp_s = t;
        if (!done) {
          if (!in_seg && T >= 4.5) in_seg = true;
          if (in_seg && k >= 400 && T < 4.5) done = true;
          if (in_seg && !done) {
            sum += T;
            ++n;
          }
        }
      }
    }
    ratio = n > 0 ? sum / n / force_N : 0.0;
  }
  return ratio;
}

}  // namespace

TEST(ForceLoop, LearnsThePlateauAimFromTheSegmentMean) {
  // The rise and the decay through the brake's lag take a share of the
  // Table 3.3 segment: a plateau at the set force leaves the segment mean
  // below it. With learn_aim the plateau aim rises until the segment mean
  // is the set force; the brake's gain error is the correction's to learn.
  Params p = plus_params();
  p.force_loop.plateau_ratio = 1.0;
  p.force_loop.trim_gain_Nm_N = 0.0;
  p.force_loop.active_damping_Nms = 0.0;
  ForceLoop fixed(p);
  const double without = run_segments(fixed, p, 56.0, 1.2, 0.04, 20);
  EXPECT_LT(without, 0.96) << "a plateau at the set force: the segment mean is below it";
  p.force_loop.learn_aim = true;
  ForceLoop learning(p);
  const double with = run_segments(learning, p, 56.0, 1.2, 0.04, 20);
  EXPECT_NEAR(with, 1.0, 0.02);
  EXPECT_GT(learning.aim_at(56.0), 1.03);
  EXPECT_GE(learning.segments_learned(), 15);
  EXPECT_NEAR(learning.correction_at(56.0), 1.0 / 1.2, 0.08) << "the gain error stays the correction's";
  // The aim stays within its bounds.
  p.force_loop.aim_max = 1.02;
  ForceLoop capped(p);
  (void)run_segments(capped, p, 56.0, 1.2, 0.04, 20);
  EXPECT_LE(capped.aim_at(56.0), 1.02 + 1e-12);
}
