#include "gpt/dds/json.hpp"

#include <cmath>
#include <string>

#include "gpt/core/types.hpp"
#include "gpt/dds/names.hpp"

namespace gpt::dds {
namespace {


/// A bounded IDL string (char[N+1]) up to its terminator.
template <std::size_t N>
std::string str(const char (&s)[N]) {
  std::size_t n = 0;
  while (n < N && s[n] != '\0') ++n;
  return std::string(s, n);
}

template <class Json>
Json num(double v) {
  return std::isfinite(v) ? Json(v) : Json(nullptr);
}

std::uint8_t ev(EventKind k) { return static_cast<std::uint8_t>(k); }

}  // namespace

template <class Json>
Json fault_words_json(std::uint32_t bits) {
  Json a = Json::array();
  for (unsigned b = 0; b < 32; ++b) {
    if ((bits & (1u << b)) == 0) continue;
    const char* words = nullptr;
    for (const core::FaultInfo& f : core::kFaults)
      if (f.bit == (1u << b)) words = f.words;
    a.push_back(words != nullptr ? std::string(words) : "fault bit " + std::to_string(b));
  }
  return a;
}

template <class Json>
Json status_json(const gpt_dds_Status& s) {
  return Json{
      {"daemon_id", str(s.daemon_id)},
      {"software_version", str(s.software_version)},
      {"dds_version", str(s.dds_version)},
      {"device_profile", str(s.device_profile)},
      {"backend", str(s.backend)},
      {"config_digest", str(s.config_digest)},
      {"rt_status", str(s.rt_status)},
      {"degraded", s.degraded},
      {"state", state_name(s.state)},
      {"state_id", s.state},
      {"faults", s.faults},
      {"fault_words", fault_words_json<Json>(s.faults)},
      {"trial", s.trial},
      {"in_trial", s.in_trial},
      {"running", s.running},
      {"control_rate_Hz", num<Json>(s.control_rate_Hz)},
      {"telemetry_rate_Hz", num<Json>(s.telemetry_rate_Hz)},
      {"max_force_N", num<Json>(s.max_force_N)},
      {"last_trial_file", str(s.last_trial_file)},
      {"commands_accepted", s.commands_accepted},
      {"commands_rejected", s.commands_rejected},
      {"recording_error", str(s.recording_error)},
  };
}

template <class Json>
Json event_json(const gpt_dds_Event& e) {
  Json j = {
      {"daemon_id", str(e.daemon_id)}, {"id", e.id},     {"t_s", num<Json>(e.t_s)},
      {"kind", event_kind_name(e.kind)}, {"kind_id", e.kind}, {"side", e.side},
      {"a", e.a},                      {"b", e.b},       {"bits", e.bits},
      {"trial", e.trial},              {"sender", str(e.sender)}, {"seq", e.seq},
      {"text", str(e.text)},
  };
  if (e.kind == ev(EventKind::kCommandAccepted) || e.kind == ev(EventKind::kCommandRejected))
    j["command"] = command_name(e.a);
  if (e.kind == ev(EventKind::kCommandRejected)) j["reason"] = reason_name(e.b);
  if (e.kind == ev(EventKind::kStateChanged)) {
    j["from"] = state_name(e.a);
    j["to"] = state_name(e.b);
  }
  if (e.kind == ev(EventKind::kFaultRaised) || e.kind == ev(EventKind::kFaultCleared))
    j["fault_words"] = fault_words_json<Json>(e.bits);
  return j;
}

template nlohmann::json status_json<nlohmann::json>(const gpt_dds_Status&);
template nlohmann::ordered_json status_json<nlohmann::ordered_json>(const gpt_dds_Status&);
template nlohmann::json event_json<nlohmann::json>(const gpt_dds_Event&);
template nlohmann::ordered_json event_json<nlohmann::ordered_json>(const gpt_dds_Event&);
template nlohmann::json fault_words_json<nlohmann::json>(std::uint32_t);
template nlohmann::ordered_json fault_words_json<nlohmann::ordered_json>(std::uint32_t);

}  // namespace gpt::dds
