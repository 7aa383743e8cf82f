// gpt/dds/daemon_module.hpp — the daemon's DDS side as a loadable module.
//
// gptd loads the module (gptd_dds.so, built from daemon/dds) with dlopen only
// when DDS is on. Cyclone DDS, its shared-memory transport (iceoryx) and
// OpenSSL are then mapped into the process; a `--no-dds` run (batch
// simulation, `--check-config`) never maps them, which saves them their
// start-up: symbol binding and page faults of eight libraries, about 10 ms
// of a 55 s `--sim --fast` run's 85 ms here (docs/performance.md, figure 2).
//
// The contract is this header: one C entry point (kDaemonModuleEntry) of
// type DaemonModuleOpen, called once, returning a DaemonDds (the Bridge of
// gpt/dds/bridge.hpp with the security set-up in front of it). The module
// and gptd come from the same build (same types, same compiler); the entry
// point's name carries kDaemonModuleAbi so that a module of another layout
// is refused by name instead of being called.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "gpt/core/params.hpp"
#include "gpt/dds/bridge.hpp"  // Bridge::Counters (a plain struct; no DDS symbol is used)
#include "gpt/runtime/mailbox.hpp"
#include "gpt/runtime/telemetry.hpp"

namespace gpt::dds {

/// Bumped whenever anything in this header changes layout or meaning.
inline constexpr int kDaemonModuleAbi = 1;
inline constexpr const char* kDaemonModuleEntry = "gpt_dds_daemon_open_v1";

/// What gptd knows when it opens DDS (its command line and configuration).
struct DaemonDdsOptions {
  std::uint32_t domain_id = 0;
  /// DDS Security directory (tools/dds-security); "" = no security.
  std::string security_dir;
  /// Network interface for the daemon's own domain; "" = loopback.
  std::string interface;
  /// With --sim and neither security nor an interface, the process's
  /// CYCLONEDDS_URI applies (a laptop); otherwise the daemon's own domain
  /// configuration (domain_config_xml) is used.
  bool use_sim = false;
  double telemetry_rate_Hz = 100.0;
  core::Params params;
  std::string software_version;
  std::string backend;
  std::string config_digest;
};

/// The daemon's DDS side once open (gpt::dds::Bridge behind it).
class DaemonDds {
 public:
  virtual ~DaemonDds() = default;
  virtual void start() = 0;
  virtual void stop() = 0;
  virtual void trial_started(std::uint32_t trial, const std::string& file, double t_s) = 0;
  virtual void trial_saved(std::uint32_t trial, const std::string& file, double t_s) = 0;
  virtual void trial_failed(std::uint32_t trial, const std::string& reason, double t_s) = 0;
  virtual void set_rt_status(const std::string& text, bool degraded) = 0;
  virtual Bridge::Counters counters() const = 0;
  /// Identities known from the security directory (0 without security).
  virtual std::size_t identities() const = 0;
};

/// Outcome of opening: a DaemonDds, or the reason it could not be made.
struct DaemonDdsOpened {
  enum class Error { kNone, kBadInput, kBackend };
  std::unique_ptr<DaemonDds> dds;
  Error error = Error::kNone;  ///< kBadInput: the security directory or the options; kBackend: DDS itself
  std::string message;
};

/// The entry point. Never throws: every failure is in the result.
/// The rings must outlive the returned object.
using DaemonModuleOpen = void (*)(const DaemonDdsOptions& opt, runtime::TelemetryRing& telemetry_in,
                                  runtime::CommandRing& commands_out, runtime::CommandRing& stops_out,
                                  DaemonDdsOpened& out);

}  // namespace gpt::dds
