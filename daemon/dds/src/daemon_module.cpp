// The DDS module's entry point (gpt/dds/daemon_module.hpp): the security
// set-up and the Bridge behind the DaemonDds interface. Built into
// gptd_dds.so, which gptd loads only when DDS is on.
#include "gpt/dds/daemon_module.hpp"

#include <exception>
#include <memory>
#include <string>

#include "gpt/dds/bridge.hpp"
#include "gpt/dds/security.hpp"

namespace gpt::dds {
namespace {

class BridgeDds final : public DaemonDds {
 public:
  BridgeDds(const BridgeOptions& bo, runtime::TelemetryRing& in, runtime::CommandRing& commands,
            runtime::CommandRing& stops)
      : identities_(bo.identities ? bo.identities->identities().size() : 0), bridge_(bo, in, commands, &stops) {}
  void start() override { bridge_.start(); }
  void stop() override { bridge_.stop(); }
  void trial_started(std::uint32_t trial, const std::string& file, double t_s) override {
    bridge_.trial_started(trial, file, t_s);
  }
  void trial_saved(std::uint32_t trial, const std::string& file, double t_s) override {
    bridge_.trial_saved(trial, file, t_s);
  }
  void trial_failed(std::uint32_t trial, const std::string& reason, double t_s) override {
    bridge_.trial_failed(trial, reason, t_s);
  }
  void set_rt_status(const std::string& text, bool degraded) override { bridge_.set_rt_status(text, degraded); }
  Bridge::Counters counters() const override { return bridge_.counters(); }
  std::size_t identities() const override { return identities_; }

 private:
  std::size_t identities_;
  Bridge bridge_;
};

void open(const DaemonDdsOptions& opt, runtime::TelemetryRing& in, runtime::CommandRing& commands,
          runtime::CommandRing& stops, DaemonDdsOpened& out) {
  BridgeOptions bo;
  bo.domain_id = opt.domain_id;
  try {
    if (!opt.security_dir.empty()) bo.identities = std::make_shared<const IdentityTable>(opt.security_dir);
    // The daemon's own domain configuration (loopback unless an interface is
    // named; security when a directory is given) except for a plain --sim,
    // which keeps the process's CYCLONEDDS_URI (docs/security.md).
    if (!opt.security_dir.empty() || !opt.interface.empty() || !opt.use_sim) {
      NetworkOptions no;
      no.interface = opt.interface;
      no.security_dir = opt.security_dir;
      bo.dds_config = domain_config_xml(no);
    }
  } catch (const std::exception& e) {
    out.error = DaemonDdsOpened::Error::kBadInput;
    out.message = e.what();
    return;
  }
  bo.telemetry_rate_Hz = opt.telemetry_rate_Hz;
  bo.params = opt.params;
  bo.software_version = opt.software_version;
  bo.backend = opt.backend;
  bo.config_digest = opt.config_digest;
  bo.rt_status = "starting";
  try {
    out.dds = std::make_unique<BridgeDds>(bo, in, commands, stops);
  } catch (const std::exception& e) {
    out.error = DaemonDdsOpened::Error::kBackend;
    out.message = e.what();
  }
}

}  // namespace
}  // namespace gpt::dds

// The one exported symbol (the module is linked with its static libraries'
// symbols hidden). Its type is checked against DaemonModuleOpen here.
extern "C" __attribute__((visibility("default"))) void gpt_dds_daemon_open_v1(
    const gpt::dds::DaemonDdsOptions& opt, gpt::runtime::TelemetryRing& in, gpt::runtime::CommandRing& commands,
    gpt::runtime::CommandRing& stops, gpt::dds::DaemonDdsOpened& out) {
  static_assert(gpt::dds::kDaemonModuleAbi == 1, "rename the entry point with the ABI number");
  [[maybe_unused]] constexpr gpt::dds::DaemonModuleOpen typed = &gpt_dds_daemon_open_v1;
  try {
    gpt::dds::open(opt, in, commands, stops, out);
  } catch (const std::exception& e) {  // e.g. std::bad_alloc
    out.dds.reset();
    out.error = gpt::dds::DaemonDdsOpened::Error::kBackend;
    out.message = e.what();
  }
}
