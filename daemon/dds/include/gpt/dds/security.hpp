// gpt/dds/security.hpp — the daemon's DDS network and DDS Security set-up
// (docs/security.md).
//
// The daemon's Cyclone DDS configuration is built here, not read from
// CYCLONEDDS_URI, whenever the daemon is told which interface to use or
// where its security material is: a DIR made by tools/dds-security holds the
// CA, the daemon's identity (gptd.pem, gptd.key), the signed governance and
// permissions and the revocation list, and a `roles` file naming every
// identity (daemon, console, viewer, revoked).
//
// Who sent a command. Cyclone 0.10.2's C API does not hand a reader the
// certificate or subject name of a remote participant (the built-in
// participant topic carries only the properties the peer chose to send). It
// does give, for every sample, the writer's publication handle, and through
// dds_get_matched_publication_data() that writer's participant GUID. Under
// DDS Security the first 48 bits of that GUID are not chosen by the peer:
// the authentication plugin derives them from the SHA-256 of the DER subject
// name of the peer's identity certificate (bit 47 set, then 47 hash bits;
// DDS Security 1.1 §9.3.3) and checks them during the handshake. The
// daemon computes the same 48 bits for every identity certificate in DIR and
// so names the sender of a command by its certificate (IdentityTable).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace gpt::dds {

/// What an identity may do (tools/dds-security roles).
enum class Role : std::uint8_t { kDaemon, kConsole, kViewer, kRevoked };

struct Identity {
  std::string name;                   ///< the certificate's CN (and the file stem in DIR)
  std::string subject;                ///< subject name as RFC 2253 text
  Role role = Role::kViewer;
  std::array<std::uint8_t, 6> prefix{};  ///< the GUID prefix bytes 0..5 this certificate yields
};

/// The identities of a tools/dds-security directory. Throws
/// std::runtime_error naming the file when DIR, its roles file or a
/// certificate cannot be read (set-up time only).
class IdentityTable {
 public:
  IdentityTable() = default;
  explicit IdentityTable(const std::string& dir);

  /// The identity whose certificate yields this participant GUID, or null.
  const Identity* lookup(const std::uint8_t (&guid)[16]) const noexcept;
  const std::vector<Identity>& identities() const noexcept { return ids_; }

  /// The GUID prefix bytes 0..5 of a certificate (PEM file); throws.
  static std::array<std::uint8_t, 6> guid_prefix_of(const std::string& pem_file);

 private:
  std::vector<Identity> ids_;
};

/// How the daemon joins DDS.
struct NetworkOptions {
  std::string interface;     ///< "" = loopback ("lo") when this config is built
  std::string security_dir;  ///< "" = no DDS Security
  std::string identity = "gptd";  ///< the daemon's identity in security_dir
};

/// The Cyclone DDS XML for dds_create_domain(): one interface (loopback
/// unless named), unicast discovery on loopback, and — with security_dir —
/// the three security plugins with the daemon's identity. Throws
/// std::runtime_error naming a missing file or a bad interface name.
std::string domain_config_xml(const NetworkOptions& o);

}  // namespace gpt::dds
