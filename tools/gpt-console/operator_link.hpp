// operator_link.hpp — one logged-in operator's own DDS participant.
//
// With an operator login (docs/console.md, "Remote use") every command of
// that operator is written by a participant holding that operator's DDS
// Security identity (certificate and key from a tools/dds-security
// directory, role `console`), so the daemon names the operator as sender by
// the certificate (gpt/dds/security.hpp: the participant GUID's first 48
// bits come from the certificate's subject). The identity is given to
// Cyclone DDS as participant QoS properties (dds.sec.auth.*,
// dds.sec.access.*, dds.sec.crypto.*), so one process holds one such
// participant per operator beside its shared reading participant.
//
// The link only writes gpt_commands and gpt_stop; acknowledgements come
// back on gpt_events, read by the console's shared participant (Hub),
// matched by this link's sender label and sequence number.
#pragma once

#include <cstdint>
#include <mutex>
#include <string>

#include "gpt/dds/qos.hpp"

namespace gpt::console {

/// Participant QoS with the DDS Security properties of identity `identity`
/// of a tools/dds-security directory (checks that its files exist; throws
/// std::runtime_error naming a missing one). Caller dds_delete_qos()es it.
///
/// Cyclone DDS 0.10.2, as seen here: several participants with different
/// identities given this way live side by side in one process, and the
/// daemon names each by its own certificate. Mixing them with a participant
/// without security in the same process and domain crashes Cyclone (in
/// ddsi_new_proxy_writer, on discovery of the daemon's writers), and a
/// <Security> section in the domain's configuration (CYCLONEDDS_URI) makes
/// such a participant fail (dds_create_topic: Not Allowed By Security). So
/// with operator logins every participant of gpt-console, the shared
/// reading one too, gets its identity from these properties, and
/// CYCLONEDDS_URI holds the network configuration only. Cyclone's
/// access-control plugin keeps one set of local access rights per domain
/// (ACCESS_CONTROL_USE_ONE_PERMISSION): the first participant's, against
/// which every later participant's local checks are made; the first (the
/// shared reading one) must therefore hold a console grant. The daemon
/// judges each participant by its own certificate and grant.
dds_qos_t* identity_qos(const std::string& security_dir, const std::string& identity);

class OperatorLink {
 public:
  /// Joins `domain` as identity `identity` of `security_dir` (its NAME.pem,
  /// NAME.key, ca.pem, governance.p7s, permissions.p7s, crl.pem). Throws
  /// std::runtime_error naming a missing file or the DDS error.
  OperatorLink(std::uint32_t domain, const std::string& security_dir, const std::string& identity,
               std::string sender);
  OperatorLink(const OperatorLink&) = delete;
  OperatorLink& operator=(const OperatorLink&) = delete;

  const std::string& identity() const noexcept { return identity_; }
  const std::string& sender() const noexcept { return sender_; }
  /// True once the daemon's command readers match both writers (waits up to timeout_s).
  bool wait_command_reader(double timeout_s);
  /// Fill sender and the next sequence number, write on the kind's topic.
  /// Returns the sequence number used, 0 on a write error.
  std::uint32_t send(gpt_dds_Command c);

 private:
  std::string identity_;
  std::string sender_;
  std::mutex mu_;
  std::uint32_t next_seq_ = 1;
  gpt::dds::Entity participant_;
  dds_entity_t cmd_writer_ = 0, stop_writer_ = 0;
};

}  // namespace gpt::console
