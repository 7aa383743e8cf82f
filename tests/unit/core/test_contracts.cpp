// The core's contracts written once: the operator table, check_command, the
// Params field list; and the faults that the measured period and the device
// seam raise (tick gap, device fault), and the subnormal-free filter.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "gpt/core/command_check.hpp"
#include "gpt/core/operator_params.hpp"
#include "gpt/core/params_fields.hpp"
#include "gpt/core/velocity_estimator.hpp"
#include "rig.hpp"

using namespace gpt;
using namespace gpt::core;
using namespace gpt::core::test;

namespace {

OperatorCommand set_cmd(ParamId id, double v) {
  OperatorCommand c;
  c.kind = CommandKind::kSetParam;
  c.param = id;
  c.value = v;
  return c;
}

/// Walks the field list and records every key with its value and bound.
struct Collect : KeyPath {
  std::set<std::string> keys;
  std::vector<std::string> outside;
  void add(const char* name, bool inside) {
    const std::string k = key(name);
    EXPECT_TRUE(keys.insert(k).second) << "key listed twice: " << k;
    if (!inside) outside.push_back(k);
  }
  void real(const char* key, double v, const Bound& b, const char* unit, const char* src) {
    EXPECT_NE(std::string(unit), "") << key;
    EXPECT_NE(std::string(src), "") << key;
    add(key, b.contains(v));
  }
  void integer(const char* key, int v, const Bound& b, const char*, const char*) {
    add(key, b.contains(static_cast<double>(v)));
  }
  void flag(const char* key, bool, const char*) { add(key, true); }
  template <class E, std::size_t N>
  void choice(const char* key, E v, const std::array<const char*, N>&, const char*) {
    add(key, static_cast<std::size_t>(v) < N);
  }
};

}  // namespace

TEST(OperatorTable, EveryIdOnceNamedAndFoundByName) {
  std::set<int> ids;
  for (const auto& i : kOperatorParams) {
    EXPECT_TRUE(ids.insert(static_cast<int>(i.id)).second);
    ASSERT_EQ(find_operator_param(i.name), &i);
    ASSERT_EQ(find_operator_param(i.id), &i);
    EXPECT_STREQ(to_string(i.id), i.name);
  }
  EXPECT_EQ(find_operator_param("speed"), nullptr);
  EXPECT_EQ(find_operator_param(ParamId::kNone), nullptr);
}

TEST(OperatorTable, SetParamAcceptsEachBoundAndRejectsBeyondThroughTheTable) {
  const Params p;
  for (const auto& i : kOperatorParams) {
    const Bound b = operator_bound(i, p);
    const double lo = b.lo_open ? std::nextafter(b.lo, b.hi) : b.lo;
    const double hi = b.hi_open ? std::nextafter(b.hi, b.lo) : b.hi;
    EXPECT_EQ(check_command_fields(set_cmd(i.id, lo), p), RejectReason::kNone) << i.name;
    EXPECT_EQ(check_command_fields(set_cmd(i.id, hi), p), RejectReason::kNone) << i.name;
    EXPECT_EQ(check_command_fields(set_cmd(i.id, b.lo - 1e-3), p), RejectReason::kOutOfRange) << i.name;
    EXPECT_EQ(check_command_fields(set_cmd(i.id, b.hi + 1e-3), p), RejectReason::kOutOfRange) << i.name;
    EXPECT_EQ(check_command_fields(set_cmd(i.id, std::nan("")), p), RejectReason::kNotFinite) << i.name;
  }
  EXPECT_EQ(operator_bound(*find_operator_param(ParamId::kForce_N), p).hi, p.supervisor.max_force_N);
  EXPECT_EQ(check_command_fields(set_cmd(static_cast<ParamId>(42), 1.0), p), RejectReason::kUnknownCommand);
}

TEST(OperatorTable, EverySettingReachesTheControllerIncludingTheWalkingAngle) {
  for (const auto& i : kOperatorParams) {
    Rig r;
    r.tick(r.cmd(CommandKind::kStart, 40.0));
    const Bound b = operator_bound(i, r.p);
    const double v = b.lo_open ? 0.5 * (b.lo + b.hi) : b.lo + 0.25 * (b.hi - b.lo);
    bool accepted = false;
    const OperatorCommand c = r.set_param(i.id, v);
    ASSERT_EQ(command_events(r.tick(c), c.seq, &accepted), 1);
    ASSERT_TRUE(accepted) << i.name;
    r.tick();  // takes effect from the next tick
    EXPECT_DOUBLE_EQ(r.c.operator_settings().*(i.field), v) << i.name;
  }
}

TEST(CommandCheck, StateRulesAndPriorities) {
  const Params p;
  OperatorCommand start;
  start.kind = CommandKind::kStart;
  start.force_N = 56.0;
  EXPECT_EQ(check_command(start, State::kIdle, p), RejectReason::kNone);
  EXPECT_EQ(check_command(start, State::kResisting, p), RejectReason::kNotAllowedInState);
  EXPECT_EQ(check_command(start, State::kMotorError, p), RejectReason::kMotorErrorLatched);
  start.force_N = p.supervisor.max_force_N + 1.0;
  EXPECT_EQ(check_command(start, State::kIdle, p), RejectReason::kOutOfRange);
  start.force_N = 10.0;
  start.subject = -1;
  EXPECT_EQ(check_command_fields(start, p), RejectReason::kOutOfRange) << "subject numbers are >= 0";
  OperatorCommand stop;
  stop.kind = CommandKind::kStop;
  EXPECT_EQ(check_command(stop, State::kIdle, p), RejectReason::kNotAllowedInState);
  EXPECT_EQ(check_command(stop, State::kReeling, p), RejectReason::kNone);
  OperatorCommand bogus;
  bogus.kind = static_cast<CommandKind>(99);
  EXPECT_EQ(check_command(bogus, State::kIdle, p), RejectReason::kUnknownCommand);
  // Force display: the haptic element's k and c are bounded; the GPT ignores them.
  OperatorCommand spring = start;
  spring.subject = 0;
  spring.haptic = HapticKind::kSpring;
  spring.stiffness_N_m = kStiffnessMax_N_m * 2;
  EXPECT_EQ(check_command_fields(spring, force_display_defaults()), RejectReason::kOutOfRange);
  EXPECT_EQ(check_command_fields(spring, p), RejectReason::kNone);
}

TEST(ParamsFields, EveryDefaultInsideItsBoundForBothProfiles) {
  for (const Params& p : {Params{}, force_display_defaults()}) {
    Collect c;
    visit_params(p, c);
    EXPECT_TRUE(c.outside.empty()) << c.outside.front();
    EXPECT_GT(c.keys.size(), 50u);
    EXPECT_TRUE(c.keys.count("brake.ramp_time_s"));
    EXPECT_TRUE(c.keys.count("supervisor.max_tick_gap_s"));
    int broken = 0;
    check_params_consistency(p, [&](const char*, const char*, const char*) { ++broken; });
    EXPECT_EQ(broken, 0);
  }
}

TEST(ParamsFields, TheCoreRejectsAFieldOutsideItsBoundNamingItsKey) {
  Params p;
  p.brake.ramp_time_s = kRampTimeBound.hi + 0.1;  // the same bound SetParam uses
  try {
    Controller c(p);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("brake.ramp_time_s"), std::string::npos) << e.what();
  }
  Params q;
  q.supervisor.reel_overspeed_rad_s = q.motor.reel_speed_rad_s;  // a rule joining two fields
  EXPECT_THROW(Controller{q}, std::invalid_argument);
}

TEST(TickGap, AStalledPeriodRaisesTheFaultAndZeroesTheOutputsOnThatTick) {
  Rig r;
  r.tick(r.cmd(CommandKind::kStart, 56.0));
  r.switches = kR;  // resisted single stance
  r.run(0.2);
  ASSERT_EQ(r.c.state(), State::kResisting);
  ASSERT_GT(r.c.actuator_command().brake_current_A, 0.05);
  // The loop comes back after 80 ms: the runtime hands the core the measured period.
  r.t += 0.08;
  const ControlOutput& o = r.c.step(r.frame(), OperatorCommand{}, 0.08);
  EXPECT_EQ(o.state, State::kIdle);
  EXPECT_NE(o.faults & kFaultLoopStall, 0u);
  EXPECT_EQ(o.brake_current_A, 0.0);
  EXPECT_EQ(o.motor_current_A, 0.0);
  // The fault stays latched through normal periods (and a period at the bound
  // is no new stall); it clears at the next Start.
  r.run(0.1);
  r.t += r.p.supervisor.max_tick_gap_s;
  const ControlOutput& at_bound = r.c.step(r.frame(), OperatorCommand{}, r.p.supervisor.max_tick_gap_s);
  EXPECT_NE(at_bound.faults & kFaultLoopStall, 0u);
  EXPECT_EQ(at_bound.state, State::kIdle);
  const ControlOutput& s = r.tick(r.cmd(CommandKind::kStart, 56.0));
  EXPECT_EQ(s.faults & kFaultLoopStall, 0u);
  EXPECT_EQ(s.state, State::kNonResisting);
}

TEST(DeviceFault, OutputsOffTrialEndsAndNothingStartsUntilTheDeviceIsBack) {
  Rig r;
  r.tick(r.cmd(CommandKind::kStart, 56.0));
  r.switches = kR;
  r.run(0.2);
  ASSERT_EQ(r.c.state(), State::kResisting);
  const double held_A = r.c.actuator_command().brake_current_A;
  r.f.backend_flags |= kBackendDeviceFault;
  const ControlOutput& o = r.tick();
  EXPECT_NE(o.faults & kFaultBackend, 0u);
  EXPECT_EQ(o.motor_current_A, 0.0) << "motor off at once";
  EXPECT_LT(o.brake_current_A, held_A) << "the brake is released, ramped (DESIGN §9.8)";
  EXPECT_NE(o.state, State::kResisting);
  r.run(r.p.brake.release_time_s + 0.01);
  EXPECT_EQ(r.c.state(), State::kIdle) << "the trial ends once the release is done";
  EXPECT_EQ(r.c.actuator_command().brake_current_A, 0.0);
  RejectReason why{};
  bool accepted = true;
  const OperatorCommand start = r.cmd(CommandKind::kStart, 56.0);
  ASSERT_EQ(command_events(r.tick(start), start.seq, &accepted, &why), 1);
  EXPECT_FALSE(accepted);
  EXPECT_EQ(why, RejectReason::kDeviceFault);
  const OperatorCommand reel = r.cmd(CommandKind::kReel);
  ASSERT_EQ(command_events(r.tick(reel), reel.seq, &accepted, &why), 1);
  EXPECT_EQ(why, RejectReason::kDeviceFault);
  // The device is back: the fault clears and the operator may start again.
  r.f.backend_flags &= ~static_cast<std::uint32_t>(kBackendDeviceFault);
  EXPECT_EQ(r.tick().faults & kFaultBackend, 0u);
  const OperatorCommand again = r.cmd(CommandKind::kStart, 56.0);
  ASSERT_EQ(command_events(r.tick(again), again.seq, &accepted), 1);
  EXPECT_TRUE(accepted);
}

TEST(VelocityEstimator, DecaysToExactZeroNeverThroughSubnormals) {
  VelocityEstimator v(0.1);
  double t = 0.0;
  for (int k = 0; k < 200; ++k, t += 1e-3) v.update(10.0 * t, t, t, 1e-3);  // 10 rad/s
  ASSERT_GT(v.omega_rad_s(), 5.0);
  const double theta = 10.0 * t;
  bool subnormal = false;
  for (int k = 0; k < 200000; ++k, t += 1e-3) {
    v.update(theta, t, t, 1e-3);  // standing still
    subnormal = subnormal || std::fpclassify(v.omega_rad_s()) == FP_SUBNORMAL ||
                std::fpclassify(v.accel_rad_s2()) == FP_SUBNORMAL;
  }
  EXPECT_FALSE(subnormal);
  EXPECT_EQ(v.omega_rad_s(), 0.0);
  EXPECT_EQ(v.accel_rad_s2(), 0.0);
}

TEST(FaultTable, OneEntryPerBitInOrderWithUniqueNames) {
  std::set<std::string> names;
  std::uint32_t prev = 0;
  for (const FaultInfo& f : kFaults) {
    EXPECT_EQ(f.bit & (f.bit - 1), 0u) << f.name << ": one bit";
    EXPECT_GT(f.bit, prev) << f.name << ": bit order";
    prev = f.bit;
    EXPECT_TRUE(names.insert(f.name).second) << f.name;
    EXPECT_NE(std::string(f.words), "");
  }
  EXPECT_EQ(prev, 1u << (kFaultBitCount - 1)) << "the newest fault bit is in the table";
}
