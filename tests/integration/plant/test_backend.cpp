// VirtualPlant behaviour: determinism, wall-clock stepping, repeated trials and
// Start at any time, faults acting on the dynamics, the §3.3.3 overshoot, the
// hand-held user of §2.5. Open-loop drivers (no controller) unless noted.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>
#include <string>

#include "analysis.hpp"
#include "gpt/plant/virtual_plant.hpp"

using namespace gpt::plant;
using namespace gpt::plant::test;

namespace {

Scenario load(const char* file) { return load_scenario(std::string(GPT_SOURCE_DIR) + "/config/scenarios/" + file); }

// One walking trial without the controller: motor at the seed's 0.75 A
// friction compensation (§3.3.3), brake from `brake(t)`.
template <class BrakeFn>
std::vector<double> open_loop_tension(const Scenario& s, double t_end, BrakeFn brake, VirtualPlant** keep = nullptr) {
  auto* be = new VirtualPlant(s, 1e-3);
  be->configure();
  be->activate();
  be->cue(gpt::OperatorCue::kStart, 0.0);
  std::vector<double> T;
  gpt::SensorFrame f;
  const long n = std::lround(t_end / 1e-3);
  for (long k = 1; k <= n; ++k) {
    const double t = static_cast<double>(k) * 1e-3;
    be->read(t, f);
    T.push_back(be->outputs().tension_N);
    be->write(gpt::ActuatorCommand{brake(t), 0.75});
  }
  if (keep) *keep = be; else delete be;
  return T;
}

template <class T>
bool bits_eq(const T& x, const T& y) {
  return std::memcmp(&x, &y, sizeof(T)) == 0;
}

bool same_bits(const Sample& x, const Sample& y) {
  return bits_eq(x.t_s, y.t_s) && x.r_contact == y.r_contact && x.ur_contact == y.ur_contact &&
         x.wearable == y.wearable && bits_eq(x.tension_N, y.tension_N) && bits_eq(x.path_force_N, y.path_force_N) &&
         bits_eq(x.v_m_s, y.v_m_s) && bits_eq(x.x_m, y.x_m) && bits_eq(x.brake_cmd_A, y.brake_cmd_A) &&
         bits_eq(x.motor_cmd_A, y.motor_cmd_A) && bits_eq(x.omega_rad_s, y.omega_rad_s) &&
         bits_eq(x.theta_rad, y.theta_rad) && bits_eq(x.grf_r_N, y.grf_r_N) && bits_eq(x.grf_ur_N, y.grf_ur_N) &&
         x.state == y.state && x.mode == y.mode && x.attached == y.attached && x.faults == y.faults &&
         bits_eq(x.force_des_N, y.force_des_N) && bits_eq(x.brake_torque_Nm, y.brake_torque_Nm);
}

/// Per brake release (the command falling to 0): time until the true tension is below 4.5 N.
std::vector<double> release_to_residual_s(const std::vector<Sample>& v) {
  std::vector<double> out;
  for (std::size_t k = 1; k < v.size(); ++k) {
    if (!(v[k - 1].brake_cmd_A > 0.0 && v[k].brake_cmd_A <= 0.0) || v[k].mode != WalkerMode::kWalking) continue;
    std::size_t j = k;
    while (j < v.size() && v[j].tension_N >= 4.5) ++j;
    if (j < v.size()) out.push_back(v[j].t_s - v[k].t_s);
  }
  return out;
}

TEST(VirtualPlant, DeterministicSameSeedSameBytes) {
  Scenario s = load("verification-40bl.yaml");
  const RunResult a = run_closed_loop(s, seed_params(), 30.0);
  const RunResult b = run_closed_loop(s, seed_params(), 30.0);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  // Field by field, bit for bit (a memcmp of whole Samples would also compare
  // their padding bytes, which hold whatever was on the stack).
  std::size_t differ_at = a.samples.size();
  for (std::size_t k = 0; k < a.samples.size() && differ_at == a.samples.size(); ++k)
    if (!same_bits(a.samples[k], b.samples[k])) differ_at = k;
  EXPECT_EQ(differ_at, a.samples.size()) << "first difference at t " << a.samples[std::min(differ_at, a.samples.size() - 1)].t_s;
  EXPECT_EQ(a.stats.rhs_evals, b.stats.rhs_evals);
  s.seed += 1;  // a different seed changes the run (the test above could fail)
  const RunResult c = run_closed_loop(s, seed_params(), 30.0);
  bool differ = false;
  for (std::size_t k = 0; k < a.samples.size() && !differ; ++k) differ = a.samples[k].tension_N != c.samples[k].tension_N;
  EXPECT_TRUE(differ);
}

TEST(VirtualPlant, DefaultToleranceAgreesWithTightTolerance) {
  // rtol 1e-4 (the default, for speed) vs 1e-6 on one 40 % BL trial.
  // Onsets and terminations are compared episode by episode: the tension
  // before an onset and after a release hovers at the ≈ 4.3–4.9 N residual,
  // right at the 4.5 N detection level, so in a rare episode the two
  // tolerances cross it tens of ms apart (an onset whose tension grazed
  // 4.503 N against 4.494 N was detected 31 ms later; one such flip moves a
  // mean over 8 releases by ~6 ms). At most one such onset and one such
  // release; every other within 2 ms.
  const Scenario s = load("verification-40bl.yaml");
  const RunResult ra = run_closed_loop(s, seed_params(), 25.0, true, 1e-4);
  const RunResult rb = run_closed_loop(s, seed_params(), 25.0, true, 1e-6);
  const Verification a = analyse(ra.samples);
  const Verification b = analyse(rb.samples);
  std::printf("rtol 1e-4: %.3f N, %.4f s; rtol 1e-6: %.3f N, %.4f s\n", a.active_tension_N.mean(), a.termination_s.mean(),
              b.active_tension_N.mean(), b.termination_s.mean());
  ASSERT_GT(a.episodes, 5);
  EXPECT_NEAR(a.active_tension_N.mean(), b.active_tension_N.mean(), 0.01 * b.active_tension_N.mean());
  // Episodes whose two delays differ by more than 2 ms.
  auto flips = [](const char* what, const std::vector<double>& x, const std::vector<double>& y) {
    int n = 0;
    for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
      std::printf("  %s %zu: %.3f s vs %.3f s\n", what, i, x[i], y[i]);
      if (std::fabs(x[i] - y[i]) > 0.002) ++n;
    }
    return n;
  };
  ASSERT_EQ(a.onset_each_s.size(), b.onset_each_s.size());
  EXPECT_LE(flips("onset", a.onset_each_s, b.onset_each_s), 1);
  const std::vector<double> ta = release_to_residual_s(ra.samples), tb = release_to_residual_s(rb.samples);
  ASSERT_EQ(ta.size(), tb.size());
  ASSERT_GE(ta.size(), 6u);
  EXPECT_LE(flips("release", ta, tb), 1);
}

TEST(VirtualPlant, WallClockIrregularReadsMatchVirtualTime) {
  // now_s arbitrary and increasing (a real-time `gptd --sim`): reads every
  // 0.3–2.9 ms; the plant integrates in ≤ 1 ms chunks with the command held.
  Scenario s = load("verification-0bl.yaml");
  VirtualPlant be(s, 1e-3);
  be.configure();
  be.activate();
  be.cue(gpt::OperatorCue::kStart, 0.0);
  gpt::SensorFrame f;
  double t = 0.0, sum = 0.0;
  long n = 0;
  unsigned lcg = 12345;
  while (t < 8.0) {
    lcg = lcg * 1103515245u + 12345u;
    t += 0.0003 + 0.0026 * ((lcg >> 16) % 1000) / 1000.0;
    ASSERT_EQ(be.read(t, f), gpt::BackendStatus::kOk);
    EXPECT_NEAR(be.time_s(), t, 1e-12);
    be.write(gpt::ActuatorCommand{0.0, 0.75});
    if (be.walker().mode() == WalkerMode::kWalking) { sum += be.outputs().tension_N; ++n; }
  }
  ASSERT_GT(n, 1000);
  EXPECT_GT(be.state()[kPos], 5.0) << "the person walked";
  EXPECT_NEAR(sum / static_cast<double>(n), 4.9, 1.0) << "same residual as in virtual time";
  EXPECT_GT(be.stats().periods, 8000u) << "chunks of at most one control period";
}

TEST(VirtualPlant, RepeatedTrialsAndStartWhileReturning) {
  // Closed loop: trial 1 as shipped; Start again (right after the Stop)
  // while the walker is still walking back: the person finishes returning,
  // is re-attached and walks again.
  Scenario s = load("verification-20bl.yaml");
  s.script.resize(2);  // start at 1 s, stop at 21 s
  ScriptCommand again;
  again.t_s = 21.5;  // the walker is on its way back
  again.kind = ScriptKind::kStart;
  again.force_N = 28.0;
  s.script.push_back(again);
  const RunResult rr = run_closed_loop(s, seed_params(), 45.0);
  EXPECT_EQ(rr.trials_started, 2);
  double t_back = -1, t_walk2 = -1, x_max2 = 0;
  for (const auto& a : rr.samples) {
    if (a.t_s > 21.5 && t_back < 0 && a.mode == WalkerMode::kWaiting) t_back = a.t_s;
    if (t_back > 0 && t_walk2 < 0 && a.mode == WalkerMode::kWalking) t_walk2 = a.t_s;
    if (t_walk2 > 0) x_max2 = std::max(x_max2, a.x_m);
  }
  ASSERT_GT(t_back, 21.5) << "second Start honoured after the walker came back";
  EXPECT_GT(t_walk2, t_back);
  EXPECT_GT(x_max2, 8.0) << "second walk reached the far end";
}

TEST(VirtualPlant, CableSnapDropsTensionForGood) {
  Scenario s = load("verification-0bl.yaml");
  FaultEvent snap;
  snap.t_s = 4.0;
  snap.kind = FaultKind::kCableSnap;
  s.faults = {snap};
  const auto T = open_loop_tension(s, 8.0, [](double) { return 0.1; });
  double before = 0, after = 0;
  for (std::size_t k = 2500; k < 3990; ++k) before = std::max(before, T[k]);
  for (std::size_t k = 4001; k < 8000; ++k) after = std::max(after, T[k]);
  EXPECT_GT(before, 20.0);
  EXPECT_EQ(after, 0.0);
}

TEST(VirtualPlant, MotorRunawayAddsReelCurrent) {
  Scenario s = load("verification-0bl.yaml");
  FaultEvent f;
  f.t_s = 0.5;
  f.duration_s = 1.0;
  f.kind = FaultKind::kMotorRunaway;
  f.value = -2.0;
  s.faults = {f};
  VirtualPlant be(s, 1e-3);
  be.configure();
  be.activate();
  gpt::SensorFrame fr;
  double w_min = 0, t_before = 0, t_during = 0;
  for (int k = 1; k <= 2000; ++k) {
    be.read(k * 1e-3, fr);
    be.write(gpt::ActuatorCommand{-1.0, 0.0});  // brake current clamped to ≥ 0
    if (k == 1000) {
      EXPECT_DOUBLE_EQ(be.applied_command().motor_current_A, -2.0);
      EXPECT_DOUBLE_EQ(be.applied_command().brake_current_A, 0.0);
    }
    w_min = std::min(w_min, be.state()[kOmega]);
    if (k < 500) t_before = std::max(t_before, be.outputs().tension_N);
    else if (k < 1500) t_during = std::max(t_during, be.outputs().tension_N);
  }
  EXPECT_DOUBLE_EQ(be.applied_command().motor_current_A, 0.0) << "fault window over";
  // The standing person is attached: the runaway motor pulls on them
  // (K_t·2 A = 0.15 N·m, minus friction) — what Motor Error must catch.
  EXPECT_LT(w_min, -0.5) << "the runaway turns the spool in the reel direction";
  EXPECT_LT(t_before, 0.5);
  EXPECT_GT(t_during, 1.0);
}

TEST(VirtualPlant, StepFromZeroOvershootsRampDoesNot) {
  // §3.3.3: a brake current jump from 0 A behaves like static friction: "an
  // initial load torque higher than the steady-state torque is needed to
  // start the shaft rotation"; the 60 ms ramp avoids it. The brake is applied
  // while the spool stands (the person waits, reaction_time_s = 0.5 s) and the
  // person then walks off: peak tension at breakaway, step vs ramp.
  const Scenario s = load("verification-0bl.yaml");
  const double t0 = 0.35, i = 0.1445;
  auto step = [&](double t) { return (t >= t0 && t < t0 + 0.6) ? i : 0.0; };
  auto ramp = [&](double t) { return (t >= t0 && t < t0 + 0.6) ? i * std::min(1.0, (t - t0) / 0.06) : 0.0; };
  const auto Ts = open_loop_tension(s, 1.0, step);
  const auto Tr = open_loop_tension(s, 1.0, ramp);
  double ps = 0, pr = 0;
  for (std::size_t k = 350; k < 950; ++k) { ps = std::max(ps, Ts[k]); pr = std::max(pr, Tr[k]); }
  std::printf("peak tension: step %.1f N, ramp %.1f N\n", ps, pr);
  EXPECT_GT(ps, 1.08 * pr) << "without the overshoot model the two peaks agree within ~1 %";
}

TEST(VirtualPlant, HandHeldUserForceDisplay) {
  // §2.5: the chapter-2 rig, a hand moving away and back at 0.3 m/s. With a
  // constant brake current the tension away from the base is the curve's
  // torque over r; moving back the cable goes slack (no motor).
  Scenario s;
  s.rig.kind = RigKind::kForceDisplay;
  s.rig.spool_radius_m = 0.0127;        // §2.2.1
  s.rig.brake_friction_Nm = 0.034;      // §2.2.1
  s.rig.brake_max_torque_Nm = 1.69;     // §2.2.1
  s.rig.inertia_kgm2 = 8.03e-5;         // Table 2.1 hybrid device
  s.walk.kind = SubjectKind::kHand;
  s.walk.start_x_m = 0.3;
  VirtualPlant be(s, 1e-3);
  be.configure();
  be.activate();
  be.cue(gpt::OperatorCue::kStart, 0.0);
  gpt::SensorFrame f;
  double sum = 0, x_max = 0, t_back_max = 0;
  int n = 0;
  for (int k = 1; k <= 14000; ++k) {
    const double t = k * 1e-3;
    be.read(t, f);
    be.write(gpt::ActuatorCommand{0.1217, 0.0});  // eqs. 2.3.1: 60 N rising (NOTES reference value)
    if (t > 1.5 && t < 4.5) { sum += be.outputs().tension_N; ++n; }
    if (t > 7.0 && t < 10.0) t_back_max = std::max(t_back_max, be.outputs().tension_N);
    x_max = std::max(x_max, be.state()[kPos]);
  }
  const double mean = sum / n;
  std::printf("hand: mean tension away %.1f N, x_max %.2f m, back max %.2f N\n", mean, x_max, t_back_max);
  EXPECT_NEAR(x_max, 0.3 + 1.5, 0.1);
  EXPECT_NEAR(mean, 60.0, 6.0) << "eq. 2.3.1 is the rising branch of this rig's curve";
  EXPECT_LT(t_back_max, 1.0);
  EXPECT_NEAR(be.state()[kPos], 0.3, 0.05) << "back and stopped";
}

}  // namespace

TEST(VirtualPlant, SteadyInputsLetCvodeStepFarYetAChangeArrivesOnTime) {
  // docs/plant.md, Stepping: while no input changes (a standing person, brake
  // off, a constant motor current) CVODE's steps are not bounded by two
  // periods; the first change after such a stretch, even one too small to be
  // a discontinuity, must still reach the plant at its period boundary. The
  // reference is the same plant stepped by fixed-step RK4 (inputs applied
  // exactly at the boundaries) at a step short enough for the stuck spool.
  const Scenario s = load("verification-0bl.yaml");
  VirtualPlant cv(s, 1e-3), rk(s, 1e-3);
  rk.use_fixed_step_rk4(2e-6);
  for (VirtualPlant* p : {&cv, &rk}) {
    p->configure();
    p->activate();
  }
  // The motor pulls the standing person's cable taut, then a little harder
  // (0.08 A: below the 0.1 A that re-initialises CVODE as a jump).
  auto motor_A = [](double t) { return t < 1.0 ? -1.2 : -1.28; };
  gpt::SensorFrame f;
  std::uint64_t steps_at_0_5 = 0, steps_at_1 = 0;
  double worst_N = 0.0, moved_N = 0.0, tension_before_N = 0.0;
  for (int k = 1; k <= 1150; ++k) {
    const double t = k * 1e-3;
    for (VirtualPlant* p : {&cv, &rk}) {
      p->read(t, f);
      p->write(gpt::ActuatorCommand{0.0, motor_A(t)});
    }
    if (k == 500) steps_at_0_5 = cv.stats().steps;
    if (k == 1000) {
      steps_at_1 = cv.stats().steps;
      tension_before_N = rk.outputs().tension_N;
    }
    if (k > 1000) {
      worst_N = std::max(worst_N, std::fabs(cv.outputs().tension_N - rk.outputs().tension_N));
      moved_N = std::max(moved_N, std::fabs(rk.outputs().tension_N - tension_before_N));
    }
  }
  const double steps_per_period = static_cast<double>(steps_at_1 - steps_at_0_5) / 500.0;
  std::printf("steady 0.5-1 s: %.3f CVODE steps per period; after the change: tension moved %.3f N, "
              "CVODE - RK4 at most %.4f N\n", steps_per_period, moved_N, worst_N);
  EXPECT_LT(steps_per_period, 0.2) << "with the two-period bound CVODE takes 0.5 steps per period";
  EXPECT_GT(moved_N, 0.03) << "the change must move the tension for the comparison to mean anything";
  EXPECT_LT(worst_N, 0.05 * moved_N) << "the change reached the CVODE plant late";
}
