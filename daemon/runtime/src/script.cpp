#include "gpt/runtime/script.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace gpt::runtime {

namespace {
core::ParamId param_of(const std::string& name) {
  // Names as plant::ScriptCommand::param documents them (Fig. 3.5 GUI fields).
  if (name == "ramp_time_s") return core::ParamId::kRampTime_s;
  if (name == "reel_speed_rad_s") return core::ParamId::kReelSpeed_rad_s;
  if (name == "reel_tau0_Nm") return core::ParamId::kReelTau0_Nm;
  if (name == "friction_comp_Nm") return core::ParamId::kFrictionComp_Nm;
  if (name == "force_N") return core::ParamId::kForce_N;
  throw std::invalid_argument("script: unknown parameter '" + name + "'");
}
}  // namespace

std::vector<ScriptEntry> translate_script(const std::vector<plant::ScriptCommand>& script) {
  std::vector<ScriptEntry> out;
  out.reserve(script.size());
  std::uint32_t seq = 0;
  for (const plant::ScriptCommand& c : script) {
    ScriptEntry e;
    e.t_s = c.t_s;
    e.cmd.seq = ++seq;
    switch (c.kind) {
      case plant::ScriptKind::kStart:
        e.cmd.kind = core::CommandKind::kStart;
        e.cmd.subject = c.subject;
        e.cmd.force_N = c.force_N;
        // Same numbering (plant/scenario.hpp); the loader bounds it to 0..3. Only the
        // force-display profile uses these; the core ignores them for the GPT.
        if (c.haptic > static_cast<std::uint8_t>(core::HapticKind::kDamper))
          throw std::invalid_argument("script: unknown haptic element " + std::to_string(c.haptic));
        e.cmd.haptic = static_cast<core::HapticKind>(c.haptic);
        e.cmd.stiffness_N_m = c.stiffness_N_m;
        e.cmd.damping_Ns_m = c.damping_Ns_m;
        break;
      case plant::ScriptKind::kStop: e.cmd.kind = core::CommandKind::kStop; break;
      case plant::ScriptKind::kReel: e.cmd.kind = core::CommandKind::kReel; break;
      case plant::ScriptKind::kManualReelStart: e.cmd.kind = core::CommandKind::kManualReelStart; break;
      case plant::ScriptKind::kManualReelStop: e.cmd.kind = core::CommandKind::kManualReelStop; break;
      case plant::ScriptKind::kSet:
        e.cmd.kind = core::CommandKind::kSetParam;
        e.cmd.param = param_of(c.param);
        e.cmd.value = c.value;
        break;
    }
    out.push_back(e);
  }
  std::stable_sort(out.begin(), out.end(), [](const ScriptEntry& a, const ScriptEntry& b) { return a.t_s < b.t_s; });
  return out;
}

}  // namespace gpt::runtime
