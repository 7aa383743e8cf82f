// Closed loop for the plant's validation: the loop gptd ships (the runtime's
// Session tick, gpt/runtime/session.hpp) around the virtual plant
// (gptd's device factory) and gpt::core::Controller configured as the
// seed's rig (default Params = the seed's settings), driven by a scenario's
// operator script in virtual time exactly as `gptd --sim --fast`: tick k at
// t = k·dt from t = 0. Records one Sample per tick for the analyses of
// Tables 3.2/3.3 (test code, may allocate).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "gpt/core/controller.hpp"
#include "gpt/gptd/devices.hpp"
#include "gpt/gptd/script.hpp"
#include "gpt/plant/virtual_plant.hpp"
#include "gpt/rt/rt.hpp"
#include "gpt/runtime/session.hpp"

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
  std::uint32_t faults;   ///< core::FaultBit mask of the tick (the recording's `faults` column)
  double force_des_N;     ///< the core's desired cable force
  double brake_torque_Nm; ///< torque the brake applies to the shaft (truth; includes its friction τ_0)
};

struct RunResult {
  std::vector<Sample> samples;
  StepperStats stats;
  int trials_started = 0;
};

/// The seed's controller settings (§3.3, the rig of the §3.4.1 verification):
/// the core's defaults with the safety additions of DESIGN §9.7–§9.9 set to
/// the seed's behaviour — full force from the first resisted step, Stop
/// drops the brake at once, no stance bounds, Ron = any switch on.
inline core::Params seed_params() { return core::seed_behaviour_params(); }
/// The shipped defaults (config/gpt.yaml).
inline core::Params shipped_params() { return core::Params{}; }

/// Run the scenario to its end (or `end_s` if > 0). `record` every tick.
inline RunResult run_closed_loop(const Scenario& s, const core::Params& params, double end_s = -1.0,
                                 bool record = true, double rtol = 1e-4) {
  const double dt = 1.0 / params.control_rate_Hz;
  (void)rt::flush_denormals();  // as gptd's control thread does (gpt/rt/rt.hpp)
  gptd::Rig rig = gptd::make_sim_rig(s, dt, rtol);
  rig.devices->start();
  core::Controller ctrl(params);
  runtime::Session session(*rig.devices, ctrl, gptd::translate_script(s.script, params), rig.sim, nullptr);
  RunResult rr;
  const double t_end = end_s > 0 ? end_s : s.end_time_s;
  const long n = static_cast<long>(std::llround(t_end / dt));
  if (record) rr.samples.reserve(static_cast<std::size_t>(n + 1));
  for (long k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) * dt;
    const runtime::TelemetrySample& x = session.tick(static_cast<std::uint64_t>(k), t, dt);
    if ((x.flags & runtime::kSampleTrialBegin) != 0) ++rr.trials_started;
    if (record) {
      const GroundTruth& g = x.truth;
      rr.samples.push_back(Sample{t, g.r_contact, g.ur_contact, g.wearable_switches, g.tension_N, g.path_force_N,
                                  g.pelvis_v_m_s, g.pelvis_x_m, g.brake_applied_A, g.motor_applied_A,
                                  g.shaft_speed_rad_s, g.shaft_angle_rad, g.grf_r_N, g.grf_ur_N, x.state,
                                  static_cast<WalkerMode>(g.walker_mode), g.attached, x.faults, x.force_des_N,
                                  g.brake_torque_Nm});
    }
  }
  rr.stats = rig.plant->stats();
  return rr;
}

}  // namespace gpt::plant::test
