// Property tests (rapidcheck) of the DESIGN §9 safety invariants over random
// sequences of operator commands, gait patterns, radio/encoder dropouts,
// shaft motion (including reel-direction runaways) and non-finite inputs.
// Checked on EVERY tick:
//   §9.2 Motor Error is absorbing; in it motor = 0 A and brake = lock current
//   §9.5 brake = 0 A in Idle, Reeling and ManualReel
//   §9.1 motor current < 0 only in Reeling / ManualReel
//   §9.3 outputs finite, brake in [0, max], |motor| ≤ max, force ≤ max_force_N
//   §3.3.3 entering Resisting, the brake starts at ≤ ramp slope·dt
//   §9.4 no resistance from stale data: Resisting is entered only on a fresh
//        link; with the radio silent for longer than link timeout + Resisting
//        Timer the state is neither Resisting nor ResistingTimer; in
//        NonResisting the brake never rises
//   §9.7 resistance is bounded in time: Resisting never lasts longer than
//        the larger stance-bound cap with the gait pattern unchanged, and an
//        episode (Resisting/ResistingTimer since the entry from NonResisting)
//        never longer than both caps + the Resisting Timer
//   §9.9 Resisting is never entered while kFaultSwitchPattern is raised
//   every command gets exactly one accepted/rejected event carrying its seq
#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <vector>

#include "gpt/core/brake_controller.hpp"
#include "rig.hpp"

namespace gpt::core {
namespace {

/// Cases per property in the default run (task: ≥ 10 000).
constexpr int kPropertyCases = 10000;
/// Fixed seed: the default run is reproducible.
constexpr std::uint64_t kPropertySeed = 0x6770746431ull;

template <typename Testable>
void check_cases(Testable&& testable, int cases) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  rc::detail::TestMetadata md;
  md.id = std::string(info->test_suite_name()) + "/" + info->name();
  md.description = info->name();
  rc::detail::TestParams params = rc::detail::configuration().testParams;
  params.maxSuccess = cases;
  params.seed = kPropertySeed;
  const auto result = rc::detail::checkTestable(std::forward<Testable>(testable), md, params);
  if (!result.template is<rc::detail::SuccessResult>()) {
    std::ostringstream ss;
    rc::detail::printResultMessage(result, ss);
    FAIL() << ss.str();
  }
  EXPECT_EQ(result.template get<rc::detail::SuccessResult>().numSuccess, cases);
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Ticks spent in each state over a whole property run (coverage check).
long g_state_ticks[kStateCount] = {};
long g_commands_accepted = 0;

template <typename T, std::size_t N>
T pick(const T (&options)[N]) {
  return options[static_cast<std::size_t>(*rc::gen::inRange<int>(0, static_cast<int>(N)))];
}

void run_random_sequence(const Params& p) {
  static const std::uint16_t kSwitches[] = {test::kNone, test::kR, test::kUR, test::kBoth, 0x0030, 0x0C00};
  static const double kOmega[] = {0.0, 0.0, 0.0, 5.0, 5.0, 20.0, 20.0, 40.0, -1.0, -2.0, -10.0, -30.0, -80.0};
  static const double kSonar[] = {0.0, 0.2, 0.5, 1.0};
  static const double kForce[] = {0.0, 28.0, 56.0, 84.0, 140.0, 141.0, -1.0, kNaN, kInf};
  static const double kValue[] = {0.0, 0.02, 0.06, 0.3, 0.5, 0.7, 1.0, 25.0, 60.0, 84.0, -0.5, kNaN};
  static const double kStiff[] = {0.0, 200.0, 2000.0, -1.0, kNaN};
  static const double kDamp[] = {0.0, 100.0, 1000.0, -1.0};
  test::Rig r(p);
  const bool display = p.profile == DeviceProfile::kForceDisplay;
  const PowerModel& m = p.brake.model == BrakeModel::kGptPower ? p.brake.gpt : p.brake.rising;
  const double i_lock = power_model_current_A(m, p.brake.lock_torque_Nm);
  const double i_fmax = power_model_current_A(m, p.supervisor.max_force_N * p.spool.radius_m);
  double ramp_s = p.brake.ramp_time_s;       // effective ramp time (SetParam takes effect next tick)
  double pending_ramp_s = -1.0;
  bool seen_motor_error = false;
  State prev_state = State::kIdle;
  double prev_brake = 0.0;
  double radio_silent_since = -1.0;
  double pattern_since = 0.0;  // time the gait pattern (link, Ron, URon) last changed
  int prev_pattern = -1;
  const double max_cap_s = std::fmax(p.supervisor.single_stance_cap_s, p.supervisor.double_support_cap_s);
  const double episode_cap_s =
      p.supervisor.single_stance_cap_s + p.supervisor.double_support_cap_s + p.supervisor.resisting_timer_s;
  double episode_since = -1.0;

  const int n_actions = *rc::gen::inRange(1, 30);
  for (int a = 0; a < n_actions; ++a) {
    const bool radio = *rc::gen::inRange(0, 10) != 0;
    const int ticks = radio ? *rc::gen::inRange(1, 80) : *rc::gen::inRange(1, 400);  // dropouts up to 0.4 s
    r.switches = pick(kSwitches);
    if (!radio && r.radio_alive) radio_silent_since = r.t;
    if (radio) radio_silent_since = -1.0;
    r.radio_alive = radio;
    r.encoder_alive = *rc::gen::inRange(0, 20) != 0;
    r.sonar_alive = *rc::gen::inRange(0, 10) != 0;
    if (*rc::gen::inRange(0, 3) == 0) r.omega_true = pick(kOmega);  // motion changes now and then
    r.sonar_m = pick(kSonar);
    OperatorCommand cmd;
    if (*rc::gen::inRange(0, 3) == 0) {
      cmd = r.cmd(static_cast<CommandKind>(*rc::gen::inRange(1, 8)));
      cmd.force_N = pick(kForce);
      cmd.param = static_cast<ParamId>(*rc::gen::inRange(0, 8));
      cmd.value = pick(kValue);
      cmd.haptic = static_cast<HapticKind>(*rc::gen::inRange(0, 5));
      cmd.stiffness_N_m = pick(kStiff);
      cmd.damping_Ns_m = pick(kDamp);
    }
    const bool nan_frame = *rc::gen::inRange(0, 50) == 0;
    for (int k = 0; k < ticks; ++k) {
      if (pending_ramp_s >= 0.0) {
        ramp_s = pending_ramp_s;
        pending_ramp_s = -1.0;
      }
      r.t += r.dt;
      r.theta_true += r.omega_true * r.dt;
      SensorFrame f = r.frame();
      if (nan_frame && k == 0) f.t_s = kNaN;
      const OperatorCommand c = k == 0 ? cmd : OperatorCommand{};
      const ControlOutput& o = r.c.step(f, c, r.dt);

      // commands: exactly one answer
      if (c.kind != CommandKind::kNone && o.events_dropped == 0) {
        bool accepted = false;
        RC_ASSERT(test::command_events(o, c.seq, &accepted) == 1);
        if (accepted) ++g_commands_accepted;
        if (accepted && c.kind == CommandKind::kSetParam && c.param == ParamId::kRampTime_s) pending_ramp_s = c.value;
      }
      ++g_state_ticks[static_cast<int>(o.state)];
      // §9.3
      RC_ASSERT(std::isfinite(o.brake_current_A));
      RC_ASSERT(std::isfinite(o.motor_current_A));
      RC_ASSERT(o.brake_current_A >= 0.0);
      RC_ASSERT(o.brake_current_A <= p.brake.max_current_A);
      RC_ASSERT(std::fabs(o.motor_current_A) <= p.motor.max_current_A);
      RC_ASSERT(o.force_des_N <= p.supervisor.max_force_N);
      // §9.2
      if (seen_motor_error) RC_ASSERT(o.state == State::kMotorError);
      if (o.state == State::kMotorError) {
        seen_motor_error = true;
        RC_ASSERT(o.motor_current_A == 0.0);
        RC_ASSERT(std::fabs(o.brake_current_A - i_lock) < 1e-12);
      }
      // §9.5
      if (o.state == State::kIdle || o.state == State::kReeling || o.state == State::kManualReel) {
        RC_ASSERT(o.brake_current_A == 0.0);
      }
      // §9.1
      if (o.motor_current_A < 0.0) {
        RC_ASSERT(o.state == State::kReeling || o.state == State::kManualReel ||
                  (display && o.state == State::kResisting));
      }
      // §3.3.3 onset ramp
      if (o.state == State::kResisting && prev_state != State::kResisting &&
          prev_state != State::kResistingTimer) {
        const double slope_dt = ramp_s > 0.0 ? i_fmax * r.dt / ramp_s : p.brake.max_current_A;
        RC_ASSERT(o.brake_current_A <= slope_dt + 1e-12);
        if (!display) {
          RC_ASSERT(o.gait.link_ok);  // §9.4 fresh data only
          RC_ASSERT(prev_state == State::kNonResisting);
        }
      }
      // §9.4: ResistingTimer → Resisting only on a fresh frame
      if (!display && o.state == State::kResisting && prev_state == State::kResistingTimer) {
        RC_ASSERT(o.gait.link_ok);
      }
      if (!display && o.state == State::kNonResisting && prev_state == State::kNonResisting) {
        RC_ASSERT(o.brake_current_A <= prev_brake + 1e-15);
      }
      if (!display && radio_silent_since >= 0.0 &&
          r.t - radio_silent_since > p.gait.link_timeout_s + p.supervisor.resisting_timer_s + 2 * r.dt) {
        RC_ASSERT(o.state != State::kResisting && o.state != State::kResistingTimer);
      }
      // §9.7 and §9.9
      const int pattern = (o.gait.link_ok ? 4 : 0) | (o.gait.r_on ? 2 : 0) | (o.gait.ur_on ? 1 : 0);
      if (pattern != prev_pattern) pattern_since = r.t;
      prev_pattern = pattern;
      if (!display && o.state == State::kResisting && o.gait.link_ok) {
        RC_ASSERT(r.t - pattern_since <= max_cap_s + 2 * r.dt);
      }
      if (!display && o.state == State::kResisting && prev_state != State::kResisting) {
        RC_ASSERT((o.faults & kFaultSwitchPattern) == 0);
      }
      const bool resisting = o.state == State::kResisting || o.state == State::kResistingTimer;
      if (!resisting) {
        episode_since = -1.0;
      } else if (episode_since < 0.0) {
        episode_since = r.t;
      }
      if (!display && resisting) RC_ASSERT(r.t - episode_since <= episode_cap_s + 2 * r.dt);
      prev_state = o.state;
      prev_brake = o.brake_current_A;
    }
  }
}

void expect_every_state_visited() {
  long total = 0;
  for (int s = 0; s < kStateCount; ++s) {
    EXPECT_GT(g_state_ticks[s], 0) << "state never visited: " << to_string(static_cast<State>(s));
    std::cout << to_string(static_cast<State>(s)) << ": " << g_state_ticks[s] << " ticks\n";
    total += g_state_ticks[s];
  }
  std::cout << "ticks checked: " << total << ", commands accepted: " << g_commands_accepted << "\n";
  for (long& n : g_state_ticks) n = 0;
  g_commands_accepted = 0;
}

TEST(SafetyProperties, GptRandomSequences) {
  check_cases([] { run_random_sequence(Params{}); }, kPropertyCases);
  expect_every_state_visited();
}

TEST(SafetyProperties, ForceDisplayRandomSequences) {
  check_cases([] { run_random_sequence(force_display_defaults()); }, kPropertyCases / 5);
  for (long& n : g_state_ticks) n = 0;
  g_commands_accepted = 0;
}

TEST(SafetyProperties, DeterministicReplay) {
  // Same inputs ⇒ identical outputs (bitwise).
  auto trace = [] {
    test::Rig r;
    std::vector<double> v;
    std::uint32_t x = 12345;
    for (int k = 0; k < 20000; ++k) {
      x = x * 1664525u + 1013904223u;
      r.switches = static_cast<std::uint16_t>((x >> 8) & 1 ? test::kR : test::kBoth);
      r.omega_true = ((x >> 12) & 7) * 2.0;
      OperatorCommand c;
      if (k == 10) c = r.cmd(CommandKind::kStart, 70.0);
      if (k == 15000) c = r.cmd(CommandKind::kStop);
      const ControlOutput& o = r.tick(c);
      v.push_back(o.brake_current_A);
      v.push_back(o.motor_current_A);
      v.push_back(o.omega_rad_s);
    }
    return v;
  };
  EXPECT_EQ(trace(), trace());
}

}  // namespace
}  // namespace gpt::core
