// Device-profile defaults.
#include "gpt/core/params.hpp"

namespace gpt::core {

Params seed_behaviour_params() {
  Params p;
  p.supervisor.gentle_start_steps = 1;
  p.brake.release_time_s = 0.0;
  p.supervisor.single_stance_cap_s = 3600.0;
  p.supervisor.double_support_min_s = 3600.0;
  p.supervisor.double_support_cap_s = 3600.0;
  p.gait.check_plausibility = false;
  p.supervisor.tether_check = false;
  p.supervisor.free_pull_N = 0.0;
  p.supervisor.recoil_drop_N = 0.0;
  return p;
}

Params force_display_defaults() {
  Params p;
  p.profile = DeviceProfile::kForceDisplay;
  p.spool.radius_m = 0.0127;                          // §2.2.1: force-display spool r = 1.27 cm
  p.spool.encoder_counts_per_rev = 4000;              // §2.2.1
  p.brake.model = BrakeModel::kForceDisplayHysteresis;  // eqs. 2.3.1 / 2.3.2
  p.brake.max_torque_Nm = 1.69;                       // §2.2.1 B28D37H38 rated maximum
  p.brake.lock_torque_Nm = 1.69;                      // lock at the rated maximum
  p.brake.ramp_time_s = 0.0;                          // chapter 2 applies the brake directly
  p.brake.dead_zone_current_A = 0.0;                  // eq. 2.3.1 is 0 A up to ≈ 0.056 N·m: its zero is the minimum
  p.motor.friction_comp_Nm = 0.023;                   // §2.5.1: ≈45 % of 0.051 N·m
  p.supervisor.max_force_N = 130.0;                   // §2.4.1: "cable tensions up to about 130 N"
  return p;
}

}  // namespace gpt::core
