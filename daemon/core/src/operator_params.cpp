// The operator table's lookups; see gpt/core/operator_params.hpp.
#include "gpt/core/operator_params.hpp"

#include "gpt/core/params.hpp"

namespace gpt::core {

const OperatorParamInfo* find_operator_param(ParamId id) noexcept {
  for (const auto& i : kOperatorParams)
    if (i.id == id) return &i;
  return nullptr;
}

const OperatorParamInfo* find_operator_param(std::string_view name) noexcept {
  for (const auto& i : kOperatorParams)
    if (name == i.name) return &i;
  return nullptr;
}

Bound operator_bound(const OperatorParamInfo& info, const Params& p) noexcept {
  Bound b = info.bound;
  if (info.hi_is_force_limit) b.hi = p.supervisor.max_force_N;
  return b;
}

OperatorSettings initial_settings(const Params& p) noexcept {
  OperatorSettings s;
  s.ramp_time_s = p.brake.ramp_time_s;
  s.reel_speed_rad_s = p.motor.reel_speed_rad_s;
  s.reel_tau0_Nm = p.motor.reel_tau0_Nm;
  s.friction_comp_Nm = p.motor.friction_comp_Nm;
  s.force_N = 0.0;
  s.walking_angle_rad = 0.0;
  s.walking_angle_comp = p.brake.compensate_walking_angle ? 1.0 : 0.0;
  return s;
}

}  // namespace gpt::core
