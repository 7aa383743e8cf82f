// Closed loop for the plant's validation: SimBackend + gpt::core::Controller
// (configured as the seed's rig, default Params = the seed's settings),
// driven by a scenario's operator script in virtual time. Records one Sample
// per tick for the analyses of Tables 3.2/3.3 (test code, may allocate).
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "gpt/core/controller.hpp"
#include "gpt/plant/sim_backend.hpp"

namespace gpt::plant::test {

struct Sample {
  double t_s;
  bool r_contact, ur_contact;
  std::uint16_t wearable;
  double tension_N, path_force_N, v_m_s, x_m, brake_cmd_A, motor_cmd_A, omega_rad_s, theta_rad;
  double grf_r_N, grf_ur_N;  ///< true AP-GRF per leg (+ propulsion)
  core::State state;
  WalkerMode mode;
  bool attached;
};

inline core::OperatorCommand to_core(const ScriptCommand& c) {
  core::OperatorCommand o;
  switch (c.kind) {
    case ScriptKind::kStart: o.kind = core::CommandKind::kStart; break;
    case ScriptKind::kStop: o.kind = core::CommandKind::kStop; break;
    case ScriptKind::kReel: o.kind = core::CommandKind::kReel; break;
    case ScriptKind::kManualReelStart: o.kind = core::CommandKind::kManualReelStart; break;
    case ScriptKind::kManualReelStop: o.kind = core::CommandKind::kManualReelStop; break;
    case ScriptKind::kSet: o.kind = core::CommandKind::kSetParam; break;
  }
  o.subject = c.subject;
  o.force_N = c.force_N;
  o.value = c.value;
  if (c.param == "ramp_time_s") o.param = core::ParamId::kRampTime_s;
  else if (c.param == "reel_speed_rad_s") o.param = core::ParamId::kReelSpeed_rad_s;
  else if (c.param == "reel_tau0_Nm") o.param = core::ParamId::kReelTau0_Nm;
  else if (c.param == "friction_comp_Nm") o.param = core::ParamId::kFrictionComp_Nm;
  else if (c.param == "force_N") o.param = core::ParamId::kForce_N;
  return o;
}

struct RunResult {
  std::vector<Sample> samples;
  StepperStats stats;
  int trials_started = 0;
};

/// The seed's controller settings: the core's defaults, unchanged. (The
/// post-reel coast-down that once tripped Motor Error here is handled by
/// supervisor.reel_coast_s in the core.)
inline core::Params seed_params() { return core::Params{}; }

/// Run the scenario to its end (or `end_s` if > 0). `record` every tick.
inline RunResult run_closed_loop(const Scenario& s, const core::Params& params, double end_s = -1.0,
                                 bool record = true, double rtol = 1e-4) {
  const double dt = 1.0 / params.control_rate_Hz;
  SimBackend be(s, dt, rtol);
  be.configure();
  be.activate();
  core::Controller ctrl(params);
  RunResult rr;
  const double t_end = end_s > 0 ? end_s : s.end_time_s;
  const long n = static_cast<long>(std::llround(t_end / dt));
  if (record) rr.samples.reserve(static_cast<std::size_t>(n));
  std::size_t next = 0;
  std::uint32_t seq = 0;
  SensorFrame f;
  GroundTruth g;
  for (long k = 1; k <= n; ++k) {
    const double t = static_cast<double>(k) * dt;
    be.read(t, f);
    core::OperatorCommand cmd;
    if (next < s.script.size() && s.script[next].t_s <= t + 1e-9) {
      cmd = to_core(s.script[next]);
      cmd.seq = ++seq;
      ++next;
    }
    const core::State before = ctrl.state();
    const core::ControlOutput& out = ctrl.step(f, cmd, dt);
    if (before == core::State::kIdle && out.state == core::State::kNonResisting) {
      be.on_trial_event(TrialEvent::kStarted, t);
      ++rr.trials_started;
    }
    if (before != core::State::kIdle && out.state == core::State::kIdle) be.on_trial_event(TrialEvent::kStopped, t);
    be.write(ctrl.actuator_command());
    if (record) {
      be.ground_truth(g);
      const auto& o = be.outputs();
      rr.samples.push_back(Sample{t, g.r_contact, g.ur_contact, be.wearable_switches(), o.tension_N, o.path_force_N,
                                  g.pelvis_v_m_s, g.pelvis_x_m, be.applied_command().brake_current_A,
                                  be.applied_command().motor_current_A, g.shaft_speed_rad_s, g.shaft_angle_rad,
                                  g.grf_r_N, g.grf_ur_N, out.state, be.walker().mode(), g.attached});
    }
  }
  rr.stats = be.stats();
  return rr;
}

}  // namespace gpt::plant::test
