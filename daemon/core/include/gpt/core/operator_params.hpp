// gpt/core/operator_params.hpp — the operator's run-time settings (the GUI
// fields of Fig. 3.5) and the one table that names and bounds them.
//
// Every front end reads this table: the supervisor applies SetParam through
// it, the config loader and the core's Params check use the same bounds for
// the configured defaults, scenario scripts and `gptctl set` look names up
// in it, the DDS bridge checks SetParam against it, and `gptd --print-params`
// prints it for docs/parameters.md.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "gpt/core/types.hpp"

namespace gpt::core {

struct Params;

/// An interval; open ends exclude the bound.
struct Bound {
  double lo = 0.0;
  double hi = 0.0;
  bool lo_open = false;
  bool hi_open = false;
  /// False for NaN and ±inf.
  constexpr bool contains(double v) const noexcept {
    if (!(v == v) || v > 1.7976931348623157e308 || v < -1.7976931348623157e308) return false;
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
};

/// Bounds shared by an operator setting and the configured default it starts from.
inline constexpr Bound kRampTimeBound{0.0, 0.5};          ///< t_r (§3.3.3: seed 60 ms)
inline constexpr Bound kReelSpeedBound{1.0, 60.0};        ///< v_des (eq. 3.3.1: seed 25.13 s⁻¹)
inline constexpr Bound kReelTau0Bound{0.0, 0.3};          ///< τ_m0 (eq. 3.3.1: seed 0.12 N·m)
inline constexpr Bound kFrictionCompBound{0.0, 0.15};     ///< §3.3.3: seed 0.06 N·m
inline constexpr Bound kWalkingAngleBound{-1.2, 1.2, true, true};  ///< α (§3.7), cos α > 0.36
inline constexpr Bound kWalkingAngleCompBound{0.0, 1.0};  ///< share of the §3.7 compensation

/// The operator-tunable values in force: the configured defaults as changed
/// by accepted SetParam commands (the GUI fields of Fig. 3.5).
struct OperatorSettings {
  double ramp_time_s = 0.0;        ///< t_r (§3.3.3)
  double reel_speed_rad_s = 0.0;   ///< v_des (eq. 3.3.1)
  double reel_tau0_Nm = 0.0;       ///< τ_m0 (eq. 3.3.1)
  double friction_comp_Nm = 0.0;   ///< forward friction compensation (§3.3.3)
  double force_N = 0.0;            ///< resistance force target of the trial
  double walking_angle_rad = 0.0;  ///< α (§3.7)
  /// Share c of the §3.7 compensation: the brake torque is F·r·(1 − c + c·cos α),
  /// so 0 is the seed's F·r and 1 delivers the set tension at angle α.
  double walking_angle_comp = 0.0;
};

struct OperatorParamInfo {
  ParamId id;
  const char* name;         ///< script `param:`, `gptctl set` key, recording and DDS name
  const char* unit;
  Bound bound;              ///< hi is replaced by supervisor.max_force_N when hi_is_force_limit
  bool hi_is_force_limit;
  const char* config_key;   ///< the configured default it starts from ("" = starts at 0)
  const char* source;       ///< where the seed defines it
  const char* description;
  double OperatorSettings::*field;
};

inline constexpr std::array<OperatorParamInfo, 7> kOperatorParams{{
    {ParamId::kRampTime_s, "ramp_time_s", "s", kRampTimeBound, false, "brake.ramp_time_s", "§3.3.3, Fig. 3.4",
     "brake ramp-up time t_r (linear from 0 A)", &OperatorSettings::ramp_time_s},
    {ParamId::kReelSpeed_rad_s, "reel_speed_rad_s", "rad/s", kReelSpeedBound, false, "motor.reel_speed_rad_s",
     "eq. 3.3.1", "reel speed v_des", &OperatorSettings::reel_speed_rad_s},
    {ParamId::kReelTau0_Nm, "reel_tau0_Nm", "N·m", kReelTau0Bound, false, "motor.reel_tau0_Nm", "eq. 3.3.1",
     "reel feed-forward torque τ_m0", &OperatorSettings::reel_tau0_Nm},
    {ParamId::kFrictionComp_Nm, "friction_comp_Nm", "N·m", kFrictionCompBound, false, "motor.friction_comp_Nm",
     "§3.3.3", "forward friction compensation torque", &OperatorSettings::friction_comp_Nm},
    {ParamId::kForce_N, "force_N", "N", Bound{0.0, 0.0}, true, "", "§3.3.3, Table 3.1",
     "resistance force of the running trial (0 .. supervisor.max_force_N)", &OperatorSettings::force_N},
    {ParamId::kWalkingAngle_rad, "walking_angle_rad", "rad", kWalkingAngleBound, false, "", "§3.7",
     "walking angle α from the device axis (T_actual = T_des / cos α)", &OperatorSettings::walking_angle_rad},
    {ParamId::kWalkingAngleComp, "walking_angle_comp", "—", kWalkingAngleCompBound, false,
     "brake.compensate_walking_angle", "§3.7",
     "share of the walking-angle compensation: brake torque F·r·(1 − c + c·cos α); 0 off, 1 full",
     &OperatorSettings::walking_angle_comp},
}};

/// nullptr for kNone or an id not in the table.
const OperatorParamInfo* find_operator_param(ParamId id) noexcept;
/// nullptr for an unknown name.
const OperatorParamInfo* find_operator_param(std::string_view name) noexcept;
/// The bound in force for `info` under `p` (force_N: [0, supervisor.max_force_N]).
Bound operator_bound(const OperatorParamInfo& info, const Params& p) noexcept;
/// The settings a trial starts from: the configured defaults, force 0, α 0.
OperatorSettings initial_settings(const Params& p) noexcept;

}  // namespace gpt::core
