// gpt/dds/client.hpp — the subscriber/commander side of the gptd DDS
// interface, used by gptctl, gpt-record and the tests (not by the daemon).
//
// A Client owns one participant on `domain` and the readers/writers asked
// for in `topics`. It names itself `sender` on commands (default
// "<program>:<host>:<pid>:<nonce>") and numbers them 1, 2, 3, ... across
// both command topics: Stop and ManualReelStop go out on gpt_stop, every
// other command on gpt_commands (kClientCommands creates both writers).
// Construction throws std::runtime_error; waits are bounded by timeouts.
#pragma once

#include <cstdint>
#include <list>
#include <unordered_map>
#include <string>
#include <vector>

#include "gpt/dds/qos.hpp"

namespace gpt::dds {

enum ClientTopics : unsigned {
  kClientTelemetry = 1u << 0,
  kClientEvents = 1u << 1,
  kClientCommands = 1u << 2,
  kClientStatus = 1u << 3,
  kClientAll = 0xFu,
};

/// A unique sender name: "<program>:<host>:<pid>:<8 hex digits>" (≤ 48 chars).
std::string make_sender_id(const std::string& program);

class Client {
 public:
  /// `participant_qos` (may be null): e.g. DDS Security properties giving
  /// this participant its own identity (gpt-console's operator logins).
  Client(std::uint32_t domain, unsigned topics, std::string sender = "client",
         const dds_qos_t* participant_qos = nullptr);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  const std::string& sender() const noexcept { return sender_; }
  dds_entity_t participant() const noexcept { return participant_; }
  dds_entity_t command_writer() const noexcept { return cmd_writer_; }
  dds_entity_t stop_writer() const noexcept { return stop_writer_; }

  /// Latest alive Status of a daemon; false if none arrives within timeout_s.
  bool wait_status(double timeout_s, gpt_dds_Status& out);
  /// True once a command reader (the daemon's) matches both our command writers.
  bool wait_command_reader(double timeout_s);
  /// Fill sender and the next seq, write. Returns the seq used (0 on a write error).
  std::uint32_t send(gpt_dds_Command c);
  /// Write `c` exactly as given (tests: hostile senders, duplicate seqs), on
  /// the topic its kind belongs to.
  bool send_raw(const gpt_dds_Command& c);
  /// Write `c` as given on gpt_commands (true) or gpt_stop (false), whatever its kind.
  bool send_on(const gpt_dds_Command& c, bool commands_topic);
  /// Wait for the CommandAccepted/Rejected event naming (sender(), seq).
  bool wait_ack(std::uint32_t seq, double timeout_s, gpt_dds_Event& out);
  /// Events received so far (and within timeout_s if none yet), oldest first.
  std::vector<gpt_dds_Event> take_events(double timeout_s);
  /// Up to `max` telemetry samples; waits up to timeout_s for the first.
  std::vector<gpt_dds_Telemetry> take_telemetry(std::size_t max, double timeout_s);

 private:
  void pull_events();
  bool wait_any(double timeout_s);

  std::string sender_;
  std::uint32_t next_seq_ = 1;
  Entity participant_;
  dds_entity_t tel_reader_ = 0, ev_reader_ = 0, st_reader_ = 0, cmd_writer_ = 0, stop_writer_ = 0;
  dds_entity_t waitset_ = 0;
  static constexpr std::size_t kMaxBacklog = 1u << 16;  ///< events kept for take_events()
  std::list<gpt_dds_Event> backlog_;
  /// seq → our own acknowledgements in backlog_ (wait_ack()).
  std::unordered_multimap<std::uint32_t, std::list<gpt_dds_Event>::iterator> own_acks_;
};

}  // namespace gpt::dds
