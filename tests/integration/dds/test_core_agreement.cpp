// The bridge rejects commands before they reach the control thread; the core
// (gpt::core::Controller) checks them again and is the authority. These
// tests drive the REAL Controller (no DDS) into each state of Fig. 3.6 and
// check that the bridge's state table (dds::command_allowed) and field
// validation (dds::CommandValidator) agree with the core's verdict, so an
// immediate bridge rejection never refuses what the core would accept, and
// the bridge never forwards what the core would reject for the same reason.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "gpt/core/command_check.hpp"
#include "gpt/core/controller.hpp"
#include "gpt/core/supervisor.hpp"
#include "gpt/dds/bridge.hpp"
#include "gpt/dds/qos.hpp"

using gpt::core::CommandKind;
using gpt::core::ParamId;
using gpt::core::State;

namespace {

/// A synthetic rig around the real Controller: fresh radio and encoder
/// frames every 1 ms tick; the test sets the switch mask and encoder counts.
struct Rig {
  gpt::core::Params params{};
  gpt::core::Controller ctl{params};
  gpt::SensorFrame f{};
  double t_s = 0.0;
  std::int32_t counts = 4000;  // one revolution unwound (2π rad) so Reeling does not end at once

  const gpt::core::ControlOutput& tick(const gpt::core::OperatorCommand& cmd = {}) {
    t_s += 1e-3;
    f.t_s = t_s;
    f.switches_stamp_s = t_s;
    ++f.radio_frames;
    f.encoder_counts = counts;
    f.encoder_stamp_s = t_s;
    return ctl.step(f, cmd, 1e-3);
  }
  void ticks(int n) {
    for (int i = 0; i < n; ++i) tick();
  }
  static gpt::core::OperatorCommand command(CommandKind k) {
    gpt::core::OperatorCommand c{};
    c.kind = k;
    c.seq = 1000;
    if (k == CommandKind::kStart) {
      c.force_N = 56.0;  // 40 % of a 140 N baseline (Table 3.3)
      c.subject = 1;
    }
    if (k == CommandKind::kSetParam) {
      c.param = ParamId::kRampTime_s;
      c.value = 0.08;
    }
    return c;
  }
  /// Drive to `s` through the operator commands and switch patterns of Fig. 3.6.
  bool drive_to(State s) {
    f.switches = gpt::kResistedMask | gpt::kUnresistedMask;  // double support
    ticks(20);
    switch (s) {
      case State::kIdle: break;
      case State::kNonResisting:
        tick(command(CommandKind::kStart));
        ticks(5);
        break;
      case State::kResisting:
        tick(command(CommandKind::kStart));
        ticks(5);
        f.switches = gpt::kResistedMask;  // Ron·URoff
        ticks(5);
        break;
      case State::kResistingTimer:
        tick(command(CommandKind::kStart));
        ticks(5);
        f.switches = gpt::kResistedMask;
        ticks(5);
        f.switches = 0;  // Roff·URoff: hold for resisting_timer_s (0.1 s)
        ticks(2);
        break;
      case State::kReeling:
        tick(command(CommandKind::kReel));
        ticks(2);
        break;
      case State::kManualReel:
        tick(command(CommandKind::kManualReelStart));
        ticks(2);
        break;
      case State::kMotorError:
        // Reel-direction motion nobody commanded (≈ −15.7 rad/s) → runaway → Motor Error.
        for (int i = 0; i < 300 && ctl.state() != State::kMotorError; ++i) {
          counts -= 10;
          tick();
        }
        break;
    }
    return ctl.state() == s;
  }
  /// Step `cmd` and return +1 accepted, 0 rejected (reason in *why), -1 no answer.
  int verdict(const gpt::core::OperatorCommand& cmd, std::uint8_t* why = nullptr) {
    const auto& out = tick(cmd);
    for (int i = 0; i < out.n_events; ++i) {
      const auto& e = out.events[i];
      if (e.seq != cmd.seq) continue;
      if (e.kind == gpt::core::EventKind::kCommandAccepted) return 1;
      if (e.kind == gpt::core::EventKind::kCommandRejected) {
        if (why) *why = e.b;
        return 0;
      }
    }
    return -1;
  }
};

gpt_dds_Command wire(const gpt::core::OperatorCommand& c) {
  gpt_dds_Command w{};
  gpt::dds::set_string(w.sender, std::string("agreement"));
  w.seq = 1;
  w.kind = static_cast<std::uint8_t>(c.kind);
  w.subject = c.subject;
  w.force_N = c.force_N;
  w.param = static_cast<std::uint8_t>(c.param);
  w.value = c.value;
  return w;
}

const State kStates[] = {State::kIdle,       State::kNonResisting, State::kResisting, State::kResistingTimer,
                         State::kReeling,    State::kManualReel,   State::kMotorError};
const CommandKind kKinds[] = {CommandKind::kStart,           CommandKind::kStop,           CommandKind::kReel,
                              CommandKind::kManualReelStart, CommandKind::kManualReelStop, CommandKind::kSetParam};

}  // namespace

TEST(BridgeCoreAgreement, StateTableMatchesTheRealCoreInEveryState) {
  for (State s : kStates) {
    for (CommandKind k : kKinds) {
      Rig rig;
      ASSERT_TRUE(rig.drive_to(s)) << "could not reach " << gpt::core::to_string(s) << " (got "
                                   << gpt::core::to_string(rig.ctl.state()) << ")";
      std::uint8_t why = 0;
      const int v = rig.verdict(Rig::command(k), &why);
      ASSERT_NE(v, -1) << gpt::core::to_string(k) << " in " << gpt::core::to_string(s) << ": core did not answer";
      const bool bridge_allows = gpt::dds::command_allowed(k, s);
      EXPECT_EQ(v == 1, bridge_allows) << gpt::core::to_string(k) << " in " << gpt::core::to_string(s);
      // And the validator gives the core's reason when it rejects.
      gpt::dds::CommandValidator val(rig.params);
      const auto r = val.check_fields(wire(Rig::command(k)), s);
      if (v == 1) {
        EXPECT_EQ(r, gpt::dds::Reason::kNone) << gpt::core::to_string(k) << " in " << gpt::core::to_string(s);
      } else {
        EXPECT_EQ(static_cast<int>(r), static_cast<int>(why))
            << gpt::core::to_string(k) << " in " << gpt::core::to_string(s);
      }
    }
  }
}

TEST(BridgeCoreAgreement, FieldBoundsMatchTheRealCoreAtEveryEdge) {
  struct Probe {
    CommandKind kind;
    ParamId param;
    double v;
  };
  const double max_N = gpt::core::Params{}.supervisor.max_force_N;
  const double eps = 1e-9;
  const Probe probes[] = {
      {CommandKind::kStart, ParamId::kNone, 0.0},
      {CommandKind::kStart, ParamId::kNone, -eps},
      {CommandKind::kStart, ParamId::kNone, max_N},
      {CommandKind::kStart, ParamId::kNone, max_N + 1e-6},
      {CommandKind::kStart, ParamId::kNone, std::nan("")},
      {CommandKind::kStart, ParamId::kNone, HUGE_VAL},
      {CommandKind::kSetParam, ParamId::kRampTime_s, 0.0},
      {CommandKind::kSetParam, ParamId::kRampTime_s, gpt::core::kRampTimeBound.hi},
      {CommandKind::kSetParam, ParamId::kRampTime_s, gpt::core::kRampTimeBound.hi + 1e-6},
      {CommandKind::kSetParam, ParamId::kRampTime_s, -eps},
      {CommandKind::kSetParam, ParamId::kReelSpeed_rad_s, gpt::core::kReelSpeedBound.lo},
      {CommandKind::kSetParam, ParamId::kReelSpeed_rad_s, gpt::core::kReelSpeedBound.lo - 1e-6},
      {CommandKind::kSetParam, ParamId::kReelSpeed_rad_s, gpt::core::kReelSpeedBound.hi},
      {CommandKind::kSetParam, ParamId::kReelSpeed_rad_s, gpt::core::kReelSpeedBound.hi + 1e-6},
      {CommandKind::kSetParam, ParamId::kReelTau0_Nm, 0.12},  // eq. 3.3.1 seed value
      {CommandKind::kSetParam, ParamId::kReelTau0_Nm, gpt::core::kReelTau0Bound.hi},
      {CommandKind::kSetParam, ParamId::kReelTau0_Nm, gpt::core::kReelTau0Bound.hi + 1e-6},
      {CommandKind::kSetParam, ParamId::kReelTau0_Nm, -eps},
      {CommandKind::kSetParam, ParamId::kFrictionComp_Nm, 0.06},  // §3.3.3
      {CommandKind::kSetParam, ParamId::kFrictionComp_Nm, gpt::core::kFrictionCompBound.hi},
      {CommandKind::kSetParam, ParamId::kFrictionComp_Nm, gpt::core::kFrictionCompBound.hi + 1e-6},
      {CommandKind::kSetParam, ParamId::kFrictionComp_Nm, -eps},
      {CommandKind::kSetParam, ParamId::kForce_N, 0.0},
      {CommandKind::kSetParam, ParamId::kForce_N, -eps},
      {CommandKind::kSetParam, ParamId::kForce_N, max_N},
      {CommandKind::kSetParam, ParamId::kForce_N, max_N + 1e-6},
      {CommandKind::kSetParam, ParamId::kWalkingAngle_rad, gpt::core::kWalkingAngleBound.hi - 1e-6},
      {CommandKind::kSetParam, ParamId::kWalkingAngle_rad, gpt::core::kWalkingAngleBound.hi},
      {CommandKind::kSetParam, ParamId::kWalkingAngle_rad, -gpt::core::kWalkingAngleBound.hi},
      {CommandKind::kSetParam, ParamId::kWalkingAngle_rad, std::nan("")},
      {CommandKind::kSetParam, static_cast<ParamId>(7), 1.0},
  };
  for (const auto& p : probes) {
    Rig rig;
    ASSERT_TRUE(rig.drive_to(State::kIdle));
    gpt::core::OperatorCommand c = Rig::command(p.kind);
    if (p.kind == CommandKind::kStart) c.force_N = p.v;
    else {
      c.param = p.param;
      c.value = p.v;
    }
    std::uint8_t why = 0;
    const int v = rig.verdict(c, &why);
    ASSERT_NE(v, -1);
    gpt::dds::CommandValidator val(rig.params);
    const auto r = val.check_fields(wire(c), State::kIdle);
    const std::string what = std::string(gpt::core::to_string(p.kind)) + " param " +
                             std::to_string(static_cast<int>(p.param)) + " value " + std::to_string(p.v);
    EXPECT_EQ(static_cast<int>(r), v == 1 ? 0 : static_cast<int>(why)) << what;
  }
}
