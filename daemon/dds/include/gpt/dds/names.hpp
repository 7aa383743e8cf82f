// gpt/dds/names.hpp — stable numbers of the DDS interface (idl/gpt.idl) and
// their names. Numbers 0..9 of Reason, 0..6 and 11 of EventKind are the core's
// (gpt/core/types.hpp); the bridge adds the ones below. Never renumber.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace gpt::dds {

/// Why a command was rejected (Event::b of a CommandRejected event).
enum class Reason : std::uint8_t {
  kNone = 0,
  kNotAllowedInState = 1,
  kOutOfRange = 2,
  kNotFinite = 3,
  kUnknownCommand = 4,
  kMotorErrorLatched = 5,
  kDeviceFault = 6,    ///< a device is down (core::RejectReason::kDeviceFault)
  kBeyondMotorAlone = 7,      ///< core::RejectReason::kBeyondMotorAlone
  kActuatorDisconnected = 8,  ///< core::RejectReason::kActuatorDisconnected
  kTethered = 9,       ///< the person is still attached (core::RejectReason::kTethered)
  kDuplicateSeq = 16,  ///< this sender already used this sequence number
  kStaleSeq = 17,      ///< lower than the sender's last sequence number
  kMalformed = 18,     ///< empty/unterminated/non-printable sender, or seq 0
  kBusy = 19,          ///< the control thread's command ring is full
  kRateLimited = 20,   ///< this participant sent more than its share (CommandValidator::kBurst, kRate_Hz)
  kNotAuthorized = 21, ///< DDS Security on: the sending participant is not an operator console identity
  kTooMany = 22,       ///< the daemon already keeps state for as many consoles / sender names as it will
};

/// Event::kind. 0..6 are gpt::core::EventKind.
enum class EventKind : std::uint8_t {
  kStateChanged = 0,
  kHeelStrike = 1,
  kToeOff = 2,
  kFaultRaised = 3,
  kFaultCleared = 4,
  kCommandAccepted = 5,
  kCommandRejected = 6,
  kTrialStarted = 7,   ///< text = file being written
  kTrialSaved = 8,     ///< text = file written
  kEventsDropped = 9,  ///< bits = events the daemon lost (per-tick overflow)
  kRecordingFailed = 10,  ///< text = what failed (file, operation, errno text)
  kWarning = 11,       ///< core::EventKind::kWarning: a = core::WarningCode, bits = its figure, text = in words
};

/// Bridge-local SetParam parameter (Command::param), beside gpt::core::ParamId 1..6.
inline constexpr std::uint8_t kParamTelemetryRate_Hz = 100;

const char* reason_name(std::uint8_t r) noexcept;      ///< "not allowed in the current state", ...
const char* event_kind_name(std::uint8_t k) noexcept;  ///< "StateChanged", ...
const char* state_name(std::uint8_t s) noexcept;       ///< "Idle", ... ("?" when out of range)
const char* command_name(std::uint8_t k) noexcept;     ///< "Start", ...
const char* param_name(std::uint8_t p) noexcept;       ///< "ramp_time_s", ... (gptctl set keys)
/// gptctl `set` key → Command::param; nullopt for an unknown key.
std::optional<std::uint8_t> param_from_key(std::string_view key) noexcept;

}  // namespace gpt::dds
