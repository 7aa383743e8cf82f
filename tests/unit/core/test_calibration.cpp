// The brake calibration run of §2.3.1 (gpt/core/calibration.hpp): the current
// schedule, and the run through the whole core (Start, the schedule's end,
// Stop, a force above the limit, a device fault, the gait ignored).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "gpt/core/calibration.hpp"
#include "gpt/core/controller.hpp"
#include "gpt/core/params_fields.hpp"
#include "rig.hpp"

namespace gpt::core {
namespace {

using test::Rig;

CalibrationParams schedule() {
  CalibrationParams c;
  c.enabled = true;
  c.start_current_A = 0.02;
  c.max_current_A = 0.08;
  c.steps = 4;  // 0.02 0.04 0.06 0.08 0.06 0.04 0.02
  c.dwell_s = 0.5;
  return c;
}

Params calibration_params() {
  Params p;
  p.calibration = schedule();
  return p;
}

TEST(CalibrationSchedule, RisesThenFallsWithOneDwellPerLevel) {
  const CalibrationParams c = schedule();
  EXPECT_EQ(calibration_level_count(c), 7);
  EXPECT_DOUBLE_EQ(calibration_duration_s(c), 3.5);
  const double expect[] = {0.02, 0.04, 0.06, 0.08, 0.06, 0.04, 0.02};
  for (int k = 0; k < 7; ++k) {
    EXPECT_NEAR(calibration_level_current_A(c, k), expect[k], 1e-12) << k;
    EXPECT_EQ(calibration_level(c, 0.5 * k), k);
    EXPECT_EQ(calibration_level(c, 0.5 * k + 0.499), k);
    EXPECT_NEAR(calibration_current_A(c, 0.5 * k + 0.25), expect[k], 1e-12);
  }
  EXPECT_EQ(calibration_level(c, 3.5), -1);   // over
  EXPECT_EQ(calibration_level(c, -0.001), -1);
  EXPECT_EQ(calibration_current_A(c, 3.6), 0.0);
  EXPECT_EQ(calibration_level(c, std::nan("")), -1);
}

TEST(CalibrationSchedule, ConfigurationRulesNameTheField) {
  Params p = calibration_params();
  p.calibration.max_current_A = 0.6;  // above brake.max_current_A (0.5 A)
  p.calibration.start_current_A = 0.7;
  std::vector<std::string> keys;
  check_params_consistency(p, [&](const char* sec, const char* key, const char*) {
    keys.push_back(std::string(sec) + "." + key);
  });
  ASSERT_EQ(keys.size(), 3u);
  EXPECT_EQ(keys[0], "calibration.start_current_A");
  EXPECT_EQ(keys[1], "calibration.max_current_A");  // above brake.max_current_A
  EXPECT_EQ(keys[2], "calibration.max_current_A");  // above the model's current at max_force_N
}

TEST(CalibrationSchedule, TopLevelBoundedByTheForceLimitThroughTheModel) {
  Params p = calibration_params();
  p.calibration.max_current_A = 0.15;
  int n = 0;
  const auto count = [&](const char*, const char*, const char*) { ++n; };
  check_params_consistency(p, count);
  EXPECT_EQ(n, 0);  // eq. 3.3.2 gives 0.19 A at 140 N · 1.59 cm
  p.supervisor.max_force_N = 50.0;  // eq. 3.3.2: 0.107 A at 50 N
  check_params_consistency(p, count);
  EXPECT_EQ(n, 1);
  EXPECT_NEAR(power_model_current_A(p.brake.gpt, 50.0 * 0.0159), 0.107, 0.002);
}

/// Start the run; returns the output of the Start tick.
ControlOutput start(Rig& r) {
  const OperatorCommand c = r.cmd(CommandKind::kStart);
  const ControlOutput o = r.tick(c);
  bool ok = false;
  EXPECT_EQ(test::command_events(o, c.seq, &ok), 1);
  EXPECT_TRUE(ok);
  return o;
}

long reason_of_change(const ControlOutput& o, State to) {
  for (int i = 0; i < o.n_events; ++i) {
    const Event& e = o.events[i];
    if (e.kind == EventKind::kStateChanged && e.b == static_cast<std::uint8_t>(to)) return e.bits;
  }
  return -1;
}

TEST(CalibrationRun, FollowsTheScheduleOpenLoopThenReleasesToIdle) {
  Rig r(calibration_params());
  r.switches = test::kNone;  // nobody wears the foot switches: the gait is not used
  r.omega_true = 15.0;       // the experimenter pulls the cable out steadily
  start(r);
  EXPECT_EQ(r.c.state(), State::kResisting);
  EXPECT_TRUE(r.c.calibrating());
  const double expect[] = {0.02, 0.04, 0.06, 0.08, 0.06, 0.04, 0.02};
  for (int k = 0; k < 7; ++k) {
    // Mid-level: the command is the schedule's current, not a force law.
    ControlOutput o{};
    for (int i = 0; i < 250; ++i) o = r.tick();
    EXPECT_EQ(o.state, State::kResisting) << k;
    EXPECT_NEAR(o.brake_current_A, expect[k], 1e-12) << k;
    EXPECT_EQ(o.force_des_N, 0.0);
    EXPECT_GT(o.motor_current_A, 0.0) << "friction compensation (§3.3.3)";
    EXPECT_EQ(o.faults & (kFaultRadioStale | kFaultSwitchImplausible), 0u) << "no gait faults in the run";
    for (int i = 0; i < (k < 6 ? 250 : 249); ++i) o = r.tick();  // the last level's final tick
  }
  EXPECT_EQ(r.c.state(), State::kResisting);
  // The schedule is over: a release over brake.release_time_s (0.2 s), then Idle.
  bool released = false, idle = false;
  double last_A = 0.02;
  for (int i = 0; i < 400 && !idle; ++i) {
    const ControlOutput& o = r.tick();
    if (reason_of_change(o, State::kNonResisting) == kReasonCalibrationDone) released = true;
    if (o.state == State::kNonResisting) {
      EXPECT_LE(o.brake_current_A, last_A + 1e-12) << "the release never rises";
      last_A = o.brake_current_A;
    }
    if (reason_of_change(o, State::kIdle) == kReasonReleaseDone) idle = true;
  }
  EXPECT_TRUE(released);
  EXPECT_TRUE(idle);
  EXPECT_EQ(r.c.state(), State::kIdle);
  EXPECT_FALSE(r.c.calibrating());
  EXPECT_EQ(r.tick().brake_current_A, 0.0);
  EXPECT_STREQ(transition_reason_name(kReasonCalibrationDone), "calibration_done");
}

TEST(CalibrationRun, StopEndsItWithTheRampedRelease) {
  Rig r(calibration_params());
  r.omega_true = 15.0;
  start(r);
  r.run(1.2);  // level 2: 0.06 A
  ASSERT_NEAR(r.tick().brake_current_A, 0.06, 1e-12);
  const ControlOutput& o = r.tick(r.cmd(CommandKind::kStop));
  EXPECT_EQ(reason_of_change(o, State::kNonResisting), kReasonStopRelease);
  EXPECT_GT(o.brake_current_A, 0.0);  // no step to 0 A (DESIGN §9.8)
  EXPECT_LT(o.brake_current_A, 0.06);
  r.run(0.25);
  EXPECT_EQ(r.c.state(), State::kIdle);
}

TEST(CalibrationRun, ForceAboveTheLimitEndsIt) {
  Params p = calibration_params();
  p.supervisor.max_force_N = 100.0;
  Rig r(p);
  r.omega_true = 15.0;
  start(r);
  r.run(0.3);
  r.f.load_cell_N = 101.0;  // the cable tension passes supervisor.max_force_N
  r.f.load_cell_stamp_s = r.t + r.dt;
  const ControlOutput& o = r.tick();
  EXPECT_EQ(reason_of_change(o, State::kNonResisting), kReasonCalibrationForce);
  r.run(0.25);
  EXPECT_EQ(r.c.state(), State::kIdle);
}

TEST(CalibrationRun, TheGaitDoesNotLeaveIt) {
  Rig r(calibration_params());
  r.omega_true = 15.0;
  start(r);
  // Patterns that would end a walking trial's resistance: Roff·URon, no switches, a silent radio.
  r.switches = test::kUR;
  r.run(0.4);
  r.switches = test::kNone;
  r.run(0.4);
  r.radio_alive = false;
  const ControlOutput& o = r.run(1.5);  // longer than the stance bounds of DESIGN §9.7
  EXPECT_EQ(o.state, State::kResisting);
  EXPECT_GT(o.brake_current_A, 0.0);
}

TEST(CalibrationRun, DeviceFaultReleasesTheBrake) {
  Rig r(calibration_params());
  r.omega_true = 15.0;
  start(r);
  r.run(0.8);
  r.f.backend_flags = gpt::kBackendDeviceFault;  // a device stops delivering
  const ControlOutput& o = r.tick();
  EXPECT_EQ(reason_of_change(o, State::kNonResisting), kReasonDeviceFault);
  EXPECT_EQ(o.motor_current_A, 0.0);
  r.run(0.25);
  EXPECT_EQ(r.c.state(), State::kIdle);
}

TEST(CalibrationRun, RunawayStillLatchesMotorError) {
  Rig r(calibration_params());
  start(r);
  r.omega_true = -80.0;  // fast reel-direction motion nobody commanded
  const ControlOutput& o = r.run(0.5);
  EXPECT_EQ(o.state, State::kMotorError);
  EXPECT_EQ(o.motor_current_A, 0.0);
}

TEST(CalibrationRun, DisabledStartIsAWalkingTrial) {
  Rig r;  // calibration.enabled is false by default
  start(r);
  EXPECT_EQ(r.c.state(), State::kNonResisting);
  EXPECT_FALSE(r.c.calibrating());
}

}  // namespace
}  // namespace gpt::core
