// gpt/dds/bridge.hpp — the daemon's DDS side (docs/dds.md, docs/security.md).
//
//   control thread ──TelemetryRing──► [publisher thread] ──► gpt_telemetry (decimated)
//                                            │              ──► gpt_events (state, gait,
//                                            │                  faults, command acks)
//                                            │              ──► gpt_status (on change)
//   control thread ◄──CommandRing──── [command thread]  ◄── gpt_stop     (read first, always)
//                  ◄──stop lane──────        │          ◄── gpt_commands (one queue per
//                                            │                            participant, round-robin)
//                                            └─ rejects ──► gpt_events (immediately)
//
// Inputs : the CONSUMER end of a TelemetryRing (every control tick; the
//          runtime's control loop is the producer) and gpt_stop /
//          gpt_commands samples.
// Outputs: the PRODUCER ends of the CommandRings (polled by the control
//          thread through runtime::CommandMailbox) and the topics.
// State  : per participant (the sender, authenticated under DDS Security):
//          a bounded queue of its commands, its sequence numbers per sender
//          name and its token bucket; the pending table internal seq →
//          (sender, seq); the latest telemetry state; the status sample.
//
// Fairness: Stop and ManualReelStop arrive on their own topic, which the
// command thread drains before every other command it handles, so they never
// wait behind another console's commands; other commands wait in one queue
// per participant, served one per participant in turn, so one participant's
// flood delays another's command by at most one command per participant.
//
// The control thread never calls into the Bridge. Every public method is
// for non-real-time threads; construction throws std::runtime_error when DDS
// cannot be set up (setup time only). Nothing received from the network can
// throw, crash the daemon or put a non-finite number into an
// OperatorCommand: every command is validated (CommandValidator) and answered
// by exactly one CommandAccepted / CommandRejected event naming its sender
// and sequence number.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "gpt/core/params.hpp"
#include "gpt/core/types.hpp"
#include "gpt/dds/names.hpp"
#include "gpt/dds/security.hpp"
#include "gpt/runtime/mailbox.hpp"
#include "gpt/runtime/telemetry.hpp"

struct gpt_dds_Command;  // generated from idl/gpt.idl
struct gpt_dds_Status;

namespace gpt::dds {

/// Commands the bridge posts carry internal sequence numbers with this tag
/// in the top bits, so their core acknowledgements can be told from those of
/// other producers (operator script, console): other producers keep seq < 2^31.
inline constexpr std::uint32_t kInternalSeqTag = 0xC0000000u;
inline constexpr std::uint32_t kInternalSeqMask = 0x3FFFFFFFu;

struct BridgeOptions {
  std::uint32_t domain_id = 0;
  core::Params params;                 ///< the daemon's parameters: command rules and bounds
  double telemetry_rate_Hz = 100.0;    ///< config::DaemonConfig::telemetry_rate_Hz (default 100 Hz)
  std::string software_version = "unknown";
  std::string backend = "sim";
  std::string config_digest;           ///< config::digest()
  std::string rt_status = "unknown";   ///< may be updated by set_rt_status()
  bool degraded = false;
  std::string daemon_id;               ///< "" = random 16 hex digits
  double poll_period_s = 0.0005;       ///< publisher thread sleep when the ring is empty
  /// Cyclone DDS XML for the daemon's own domain (domain_config_xml());
  /// "" = the process's CYCLONEDDS_URI.
  std::string dds_config;
  /// DDS Security on: the identities of the security directory. A command
  /// is then taken only from a participant whose authenticated certificate
  /// is an operator console's (Role::kConsole); the sender is named by that
  /// certificate. Null: no security; the sender is the participant GUID.
  std::shared_ptr<const IdentityTable> identities;
};

/// The core's command check (gpt/core/command_check.hpp) as a console can
/// make it before sending: the daemon's profile, force limit and control rate
/// from its Status (null: unknown — only the limits of the core's tables);
/// the state is left to the daemon, which may change it before the command
/// arrives. Reason::kNone: send it; the daemon's acknowledgement decides.
Reason precheck_command(const ::gpt_dds_Command& c, const ::gpt_dds_Status* status) noexcept;

/// Pure command validation (no DDS, no clocks): what the command thread
/// checks before a command may reach the control thread — the wire's own
/// rules (sender, sequence numbers) and the core's check_command() against
/// the latest known state, so a rejection is immediate; the core stays the
/// authority (it re-checks and its verdict is the final ack).
class CommandValidator {
 public:
  static constexpr std::size_t kMaxSources = 64;        ///< participants with state at once
  static constexpr std::size_t kMaxNamesPerSource = 8;  ///< sender names per participant
  static constexpr std::size_t kMaxSenders = 256;       ///< (participant, sender name) entries in all
  static constexpr double kBurst = 32.0;                ///< commands a participant may send at once
  static constexpr double kRate_Hz = 20.0;              ///< ... and then per second

  explicit CommandValidator(const core::Params& params) noexcept;

  /// Reason::kNone if `c` may be posted, given the latest known state.
  /// Records the sender's sequence number (also for rejected commands, so a
  /// resend of the same seq is a duplicate).
  Reason check(const gpt_dds_Command& c, core::State state) noexcept { return check(c, state, 0, -1.0); }
  /// The same for a sample from `source` (the bridge's number for one
  /// sending participant, never reused) received at `now_s` (a monotonic
  /// clock; < 0: no rate limit). Sequence numbers are kept per (source,
  /// sender name) and are never forgotten while the source lives (forget()),
  /// so another participant that forges a console's name with any sequence
  /// number cannot make that console's commands stale, and no old command
  /// of a live source can be replayed. Beyond kMaxNamesPerSource names of
  /// one source, or kMaxSenders / kMaxSources in all, a new one is kTooMany
  /// (nobody else is forgotten to make room). Each source has a token
  /// bucket (kBurst, kRate_Hz): beyond it a command is kRateLimited, except
  /// Stop and ManualReelStop, which are never held back.
  ///
  /// judge_state false: the state is about to change under this command (the
  /// source has commands the core has not answered yet, which reach it
  /// first), so only the state-independent rules are checked here and the
  /// core judges the rest when the command's turn comes.
  Reason check(const gpt_dds_Command& c, core::State state, std::uint64_t source, double now_s,
               bool judge_state = true) noexcept;
  /// Same checks without touching the sequence-number table.
  Reason check_fields(const gpt_dds_Command& c, core::State state) const noexcept { return check_fields(c, &state); }
  /// ... against `state`, or (null) the state-independent rules only.
  Reason check_fields(const gpt_dds_Command& c, const core::State* state) const noexcept;
  /// `source` is gone (its participant left): drop its state.
  void forget(std::uint64_t source) noexcept;
  /// Entries in use (tests).
  std::size_t senders_in_use() const noexcept;

 private:
  struct SenderSeq {
    char name[49] = {};
    std::uint64_t source = 0;
    std::uint32_t last_seq = 0;
    bool used = false;
  };
  struct Bucket {
    std::uint64_t source = 0;
    double tokens = 0.0, t_s = 0.0;
    bool used = false;
  };
  Reason check_seq(const gpt_dds_Command& c, std::uint64_t source) noexcept;
  Reason take_token(std::uint64_t source, double now_s) noexcept;
  core::Params params_;
  SenderSeq senders_[kMaxSenders];
  Bucket buckets_[kMaxSources];
};

/// Is command kind `k` allowed in state `s` (Fig. 3.6, supervisor.cpp)?
bool command_allowed(core::CommandKind k, core::State s) noexcept;

class Bridge {
 public:
  struct Counters {
    std::uint64_t telemetry_in = 0;        ///< samples taken from the ring
    std::uint64_t telemetry_published = 0;
    std::uint64_t events_published = 0;
    std::uint64_t commands_received = 0;
    std::uint64_t commands_posted = 0;     ///< to the CommandRing
    std::uint64_t rejected_by_bridge = 0;
    std::uint64_t acks_from_core = 0;      ///< core accept/reject events mapped back to a sender
    std::uint64_t write_errors = 0;        ///< dds_write failures
    std::uint64_t stops_received = 0;      ///< samples on gpt_stop
  };

  /// Creates the participant (on its own domain when opt.dds_config is
  /// set), topics, readers and writers and publishes the first status. Throws std::runtime_error (setup time). The rings must
  /// outlive the Bridge; the Bridge is their only consumer / producer.
  /// `stop_out` (optional, a second producer ring of the same mailbox) is
  /// the lane of Stop and ManualReelStop, so that they never wait behind
  /// other commands; without it they share `commands_out`, where the last
  /// kStopHeadroom slots are kept for them.
  Bridge(const BridgeOptions& opt, runtime::TelemetryRing& telemetry_in, runtime::CommandRing& commands_out,
         runtime::CommandRing* stop_out = nullptr);
  static constexpr std::size_t kStopHeadroom = 16;
  ~Bridge();  ///< stop()s
  Bridge(const Bridge&) = delete;
  Bridge& operator=(const Bridge&) = delete;

  /// Start the publisher and command threads (once).
  void start();
  /// Drain the telemetry ring, publish a last status (running = false), join
  /// both threads. Idempotent.
  void stop();

  /// Recorder callbacks (any non-real-time thread): publish TrialStarted /
  /// TrialSaved events naming the file, and update the status.
  void trial_started(std::uint32_t trial, const std::string& file, double t_s);
  void trial_saved(std::uint32_t trial, const std::string& file, double t_s);
  /// A RecordingFailed event (text = reason) and the status's recording_error;
  /// the next trial_started() clears that field.
  void trial_failed(std::uint32_t trial, const std::string& reason, double t_s);
  /// The real-time result is known only once the control thread runs.
  void set_rt_status(const std::string& text, bool degraded);

  const std::string& daemon_id() const noexcept;
  double telemetry_rate_Hz() const noexcept;
  Counters counters() const noexcept;

 private:
  void trial_event(std::uint8_t kind, std::uint32_t trial, const std::string& file, double t_s);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gpt::dds
