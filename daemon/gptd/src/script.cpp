#include "gpt/gptd/script.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "gpt/core/command_check.hpp"
#include "gpt/core/operator_params.hpp"

namespace gpt::gptd {

std::vector<runtime::ScriptEntry> translate_script(const std::vector<plant::ScriptCommand>& script,
                                                   const core::Params& params) {
  std::vector<runtime::ScriptEntry> out;
  out.reserve(script.size());
  std::uint32_t seq = 0;
  for (std::size_t i = 0; i < script.size(); ++i) {
    const plant::ScriptCommand& c = script[i];
    const std::string where = "script[" + std::to_string(i) + "] (t_s " + std::to_string(c.t_s) + ")";
    runtime::ScriptEntry e;
    e.t_s = c.t_s;
    e.expect_rejected = c.expect_rejected;
    e.cmd.seq = ++seq;
    switch (c.kind) {
      case plant::ScriptKind::kStart:
        e.cmd.kind = core::CommandKind::kStart;
        e.cmd.subject = c.subject;
        e.cmd.force_N = c.force_N;
        // Same numbering as core::HapticKind; only the force-display profile uses it.
        if (c.haptic > static_cast<std::uint8_t>(core::HapticKind::kDamper))
          throw std::invalid_argument(where + ": unknown haptic element " + std::to_string(c.haptic));
        e.cmd.haptic = static_cast<core::HapticKind>(c.haptic);
        e.cmd.stiffness_N_m = c.stiffness_N_m;
        e.cmd.damping_Ns_m = c.damping_Ns_m;
        break;
      case plant::ScriptKind::kStop: e.cmd.kind = core::CommandKind::kStop; break;
      case plant::ScriptKind::kReel: e.cmd.kind = core::CommandKind::kReel; break;
      case plant::ScriptKind::kManualReelStart: e.cmd.kind = core::CommandKind::kManualReelStart; break;
      case plant::ScriptKind::kManualReelStop: e.cmd.kind = core::CommandKind::kManualReelStop; break;
      case plant::ScriptKind::kSet: {
        const core::OperatorParamInfo* info = core::find_operator_param(c.param);
        if (info == nullptr) throw std::invalid_argument(where + ": unknown parameter '" + c.param + "'");
        e.cmd.kind = core::CommandKind::kSetParam;
        e.cmd.param = info->id;
        e.cmd.value = c.value;
        break;
      }
    }
    const core::RejectReason why = core::check_command_fields(e.cmd, params);
    if (why == core::RejectReason::kOutOfRange && e.cmd.kind == core::CommandKind::kSetParam) {
      const core::OperatorParamInfo& info = *core::find_operator_param(e.cmd.param);
      const core::Bound b = core::operator_bound(info, params);
      char msg[256];
      std::snprintf(msg, sizeof msg, "%s: value %g is outside %s's bound %s%g, %g%s %s", where.c_str(), c.value,
                    info.name, b.lo_open ? "(" : "[", b.lo, b.hi, b.hi_open ? ")" : "]", info.unit);
      throw std::invalid_argument(msg);
    }
    if (why != core::RejectReason::kNone)
      throw std::invalid_argument(where + ": the daemon would reject this " + core::to_string(e.cmd.kind) +
                                  ": " + core::reject_words(static_cast<std::uint8_t>(why)) + " (" +
                                  core::to_string(why) + ")");
    out.push_back(e);
  }
  // A loaded scenario's script is sorted already (plant::Scenario::script);
  // std::stable_sort would still take a buffer of half the script.
  const auto by_time = [](const runtime::ScriptEntry& a, const runtime::ScriptEntry& b) { return a.t_s < b.t_s; };
  if (!std::is_sorted(out.begin(), out.end(), by_time)) std::stable_sort(out.begin(), out.end(), by_time);
  return out;
}

plant::ScriptCheck script_check(const core::Params& params) {
  return [params](const plant::ScriptCommand& c) -> std::string {
    try {
      (void)translate_script({c}, params);
    } catch (const std::exception& e) {
      const std::string m = e.what();
      const auto colon = m.find("): ");
      return colon == std::string::npos ? m : m.substr(colon + 3);
    }
    return "";
  };
}

}  // namespace gpt::gptd
