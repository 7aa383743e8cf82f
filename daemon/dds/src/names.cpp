// names.cpp — names of the stable numbers of idl/gpt.idl.
#include "gpt/dds/names.hpp"

#include "gpt/core/operator_params.hpp"

#include "gpt/core/types.hpp"

namespace gpt::dds {

const char* reason_name(std::uint8_t r) noexcept { return core::reject_words(r); }

const char* event_kind_name(std::uint8_t k) noexcept {
  switch (static_cast<EventKind>(k)) {
    case EventKind::kStateChanged: return "StateChanged";
    case EventKind::kHeelStrike: return "HeelStrike";
    case EventKind::kToeOff: return "ToeOff";
    case EventKind::kFaultRaised: return "FaultRaised";
    case EventKind::kFaultCleared: return "FaultCleared";
    case EventKind::kCommandAccepted: return "CommandAccepted";
    case EventKind::kCommandRejected: return "CommandRejected";
    case EventKind::kTrialStarted: return "TrialStarted";
    case EventKind::kTrialSaved: return "TrialSaved";
    case EventKind::kEventsDropped: return "EventsDropped";
    case EventKind::kRecordingFailed: return "RecordingFailed";
    case EventKind::kWarning: return "Warning";
  }
  return "?";
}

const char* state_name(std::uint8_t s) noexcept {
  if (s >= core::kStateCount) return "?";
  return core::to_string(static_cast<core::State>(s));
}

const char* command_name(std::uint8_t k) noexcept {
  switch (static_cast<core::CommandKind>(k)) {
    case core::CommandKind::kNone: return "None";
    case core::CommandKind::kStart: return "Start";
    case core::CommandKind::kStop: return "Stop";
    case core::CommandKind::kReel: return "Reel";
    case core::CommandKind::kManualReelStart: return "ManualReelStart";
    case core::CommandKind::kManualReelStop: return "ManualReelStop";
    case core::CommandKind::kSetParam: return "SetParam";
  }
  return "?";
}

const char* param_name(std::uint8_t p) noexcept {
  if (p == kParamTelemetryRate_Hz) return "telemetry_rate_Hz";
  const core::OperatorParamInfo* i = core::find_operator_param(static_cast<core::ParamId>(p));
  return i != nullptr ? i->name : "?";
}

std::optional<std::uint8_t> param_from_key(std::string_view key) noexcept {
  if (key == "telemetry_rate_Hz") return kParamTelemetryRate_Hz;
  const core::OperatorParamInfo* i = core::find_operator_param(key);
  if (i == nullptr) return std::nullopt;
  return static_cast<std::uint8_t>(i->id);
}

}  // namespace gpt::dds
