// names.cpp — names of the stable numbers of idl/gpt.idl.
#include "gpt/dds/names.hpp"

#include "gpt/core/types.hpp"

namespace gpt::dds {

const char* reason_name(std::uint8_t r) noexcept {
  switch (static_cast<Reason>(r)) {
    case Reason::kNone: return "none";
    case Reason::kNotAllowedInState: return "not allowed in the current state";
    case Reason::kOutOfRange: return "out of range";
    case Reason::kNotFinite: return "not finite";
    case Reason::kUnknownCommand: return "unknown command or parameter";
    case Reason::kMotorErrorLatched: return "Motor Error latched (restart the daemon)";
    case Reason::kDuplicateSeq: return "duplicate sequence number";
    case Reason::kStaleSeq: return "stale sequence number";
    case Reason::kMalformed: return "malformed command (sender or seq)";
    case Reason::kBusy: return "busy (command ring full)";
  }
  return "unknown reason";
}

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

namespace {
struct KeyName {
  std::uint8_t id;
  const char* key;
};
constexpr KeyName kKeys[] = {
    {static_cast<std::uint8_t>(core::ParamId::kRampTime_s), "ramp_time_s"},
    {static_cast<std::uint8_t>(core::ParamId::kReelSpeed_rad_s), "reel_speed_rad_s"},
    {static_cast<std::uint8_t>(core::ParamId::kReelTau0_Nm), "reel_tau0_Nm"},
    {static_cast<std::uint8_t>(core::ParamId::kFrictionComp_Nm), "friction_comp_Nm"},
    {static_cast<std::uint8_t>(core::ParamId::kForce_N), "force_N"},
    {static_cast<std::uint8_t>(core::ParamId::kWalkingAngle_rad), "walking_angle_rad"},
    {kParamTelemetryRate_Hz, "telemetry_rate_Hz"},
};
}  // namespace

const char* param_name(std::uint8_t p) noexcept {
  for (const auto& k : kKeys)
    if (k.id == p) return k.key;
  return "?";
}

std::optional<std::uint8_t> param_from_key(std::string_view key) noexcept {
  for (const auto& k : kKeys)
    if (key == k.key) return k.id;
  return std::nullopt;
}

}  // namespace gpt::dds
