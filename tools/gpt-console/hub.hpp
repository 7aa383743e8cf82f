// hub.hpp — the console's side of the gptd DDS interface.
//
// One Hub owns one gpt::dds::Client (telemetry, events, status, commands)
// on the daemon's domain and one thread that polls it every 10 ms. It keeps
// what the HTTP API serves:
//   - the daemon's latest Status (or none: "no daemon"),
//   - the newest telemetry sample and a screen series (≤ 100 Hz),
//   - the last kEventHistory events, and the acknowledgements of this
//     console's own commands,
//   - the trials the daemon announced (TrialStarted / TrialSaved events).
// Every 50 ms it hands one "telemetry" message, and at once each event,
// status change or trial-list change, to the broadcast callback (the
// WebSocket clients). Public methods are thread-safe (HTTP worker threads).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <array>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "gpt/dds/client.hpp"

namespace gpt::console {

class OperatorLink;

using nlohmann::json;

inline constexpr std::size_t kEventHistory = 2000;

/// JSON text; bytes that are not UTF-8 (a string from DDS or a request) are
/// replaced, never thrown.
inline std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

/// The commands (page names: start, stop, reel, manual_reel_start,
/// manual_reel_stop, set) the daemon accepts in state `state`
/// (gpt::dds::command_allowed, Fig. 3.6).
std::vector<std::string> allowed_commands(std::uint8_t state);

struct CommandOutcome {
  enum Result { kAccepted, kRejected, kNoDaemon } result = kNoDaemon;
  std::string reason;  ///< rejected: the daemon's reason; no daemon: why
  json event;          ///< the acknowledgement event (null when none)
};

struct TrialFile {
  std::string path;  ///< as announced (the CSV) or its metadata sibling
  std::string name;  ///< file name for the download
};

class Hub {
 public:
  using Broadcast = std::function<void(const std::string& message)>;

  /// Joins `domain` (throws std::runtime_error if DDS cannot be set up).
  /// `own_commands`: the hub's participant also writes commands (the
  /// console without logins); with logins each operator's OperatorLink
  /// writes them and the hub's participant only reads.
  /// `participant_qos` (may be null): the DDS Security identity of the
  /// hub's participant (identity_qos, operator_link.hpp).
  Hub(std::uint32_t domain, std::string sender, Broadcast broadcast, bool own_commands = true,
      const dds_qos_t* participant_qos = nullptr);
  ~Hub();
  Hub(const Hub&) = delete;
  Hub& operator=(const Hub&) = delete;

  void start();
  void stop();

  std::uint32_t domain() const noexcept { return domain_; }
  const std::string& sender() const noexcept { return client_.sender(); }

  /// {"daemon": Status or null, "allowed": [...], "telemetry": latest or null}
  json status_json();
  /// Most recent `limit` events (oldest first) with console id > since;
  /// gait events (heel strike, toe off) only when `gait`.
  json events_json(std::size_t limit, std::uint64_t since, bool gait);
  /// {"trials": [...]} (see docs/console.md)
  json trials_json();
  /// The first message of a new WebSocket: status, recent events, trials.
  std::string hello_message();
  /// The file of trial `id` (`yaml`: its metadata) if announced and saved;
  /// otherwise an HTTP status and the reason.
  struct FileLookup {
    int http_status = 404;
    std::string reason;
    TrialFile file;
  };
  FileLookup trial_file(std::uint64_t id, bool yaml);

  /// Send one validated command (through `via`, an operator's own
  /// participant, or the hub's when null) and wait up to timeout_s for the
  /// daemon's acknowledgement.
  CommandOutcome command(const gpt_dds_Command& c, double timeout_s, OperatorLink* via = nullptr);
  /// Acknowledgements naming `sender` are this console's own (an
  /// OperatorLink's label); forget_sender when the link goes.
  void add_sender(const std::string& sender);
  void forget_sender(const std::string& sender);

 private:
  struct StoredEvent {
    std::uint64_t console_id;
    gpt_dds_Event e;
    double received_wall_s;
  };
  struct Trial {
    std::uint64_t id;
    std::string daemon_id;
    std::uint32_t trial;
    std::string file;
    bool saved = false;
    double started_t_s = 0, saved_t_s = 0;
  };

  void run();
  void on_event(const gpt_dds_Event& e);   // hub thread, mu_ held
  json event_json(const StoredEvent& s) const;  // mu_ held
  json telemetry_json(const gpt_dds_Telemetry& t) const;  // mu_ held
  json status_json_locked() const;
  json trials_json_locked() const;
  double wall_of(const gpt_dds_Event& e, double received_wall_s) const;

  std::uint32_t domain_;
  gpt::dds::Client client_;
  Broadcast broadcast_;
  std::thread thread_;
  std::atomic<bool> running_{false};

  std::mutex send_mu_;  // serialises Client::send (sequence numbers)

  mutable std::mutex mu_;
  std::condition_variable ack_cv_;
  std::map<std::pair<std::string, std::uint32_t>, json> acks_;  // (sender, seq) -> ack event (own commands)
  std::vector<std::string> own_senders_;  // the hub's and every operator link's sender label
  bool own_commands_ = true;
  bool daemon_alive_ = false;
  gpt_dds_Status status_{};
  std::optional<gpt_dds_Telemetry> latest_;
  double latest_wall_s_ = 0;     // wall clock when latest_ arrived
  double offset_wall_s_ = 0;     // wall − daemon t_s of the current daemon run
  bool offset_known_ = false;
  double trial_t0_s_ = -1;       // daemon t_s of the running trial's Start
  double trial_elapsed_s_ = 0;
  std::uint32_t tel_trial_ = ~0u;  // trial number of the newest telemetry
  std::map<std::pair<std::string, std::uint32_t>, double> start_t_by_trial_;  // Idle -> NonResisting t_s
  bool trials_changed_ = false;
  std::deque<StoredEvent> events_;
  std::uint64_t next_event_id_ = 1;
  std::vector<Trial> trials_;
  std::vector<std::array<double, 5>> series_;  // t_s, force_des_N, measured (NaN none), r, ur
  double series_last_t_ = -1e300;
};

}  // namespace gpt::console
