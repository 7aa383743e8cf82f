// gptd — the Gait Propulsion Trainer control daemon (DESIGN §3, §8).
//
//   gptd [--config FILE] [--sim] [--scenario FILE] [--fast] [--duration S]
//        [--record DIR] [--rate HZ] [--log-level L] [--check-config [FILE]]
//        [--print-params] [--status] [--version] [--help]
//
// Threads: main (signals, readiness, device service: recovery with back-off,
// shutdown), control (the only SCHED_FIFO thread), recorder/logger, status
// line (--status), watchdog supervisor (when $WATCHDOG_USEC is set). Exit
// codes: see kExit* below and docs/daemon.md.
#include <malloc.h>
#include <pthread.h>
#include <signal.h>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "gpt/config/config.hpp"
#include "gpt/core/controller.hpp"
#include "gpt/core/command_check.hpp"
#include "gpt/core/operator_params.hpp"
#include "gpt/core/params_fields.hpp"
#include "gpt/dds/daemon_module.hpp"
#include "gpt/rt/rt.hpp"
#include "gpt/gptd/devices.hpp"
#include "gpt/gptd/dds_module.hpp"
#include "gpt/gptd/script.hpp"
#include "gpt/plant/scenario.hpp"
#include "gpt/runtime/control_loop.hpp"
#include "gpt/runtime/notify.hpp"
#include "gpt/runtime/recorder.hpp"
#include "gpt/runtime/run_summary.hpp"
#include "gpt/runtime/session.hpp"
#include "gpt/runtime/status_line.hpp"
#include "gpt/yamlcheck/reader.hpp"
#include "gpt_version.hpp"  // GPT_VERSION_STRING, generated at build time (cmake/GptVersion.cmake)

namespace {

// Stable exit codes (docs/daemon.md, --help footer).
constexpr int kExitOk = 0;        // clean run or clean shutdown on SIGTERM/SIGINT
constexpr int kExitOther = 1;     // internal error, recording failure
constexpr int kExitUsage = 2;     // bad command line
constexpr int kExitBadInput = 3;  // bad configuration, scenario or recording directory
constexpr int kExitBackend = 4;   // no usable backend, or it failed to configure/activate/run
constexpr int kExitScriptRejected = 5;  // the core rejected a command of the scenario's script
// The drivers' I/O threads run this far below daemon.rt_priority (gpt/rt/rt.hpp).
constexpr int kIoPriorityBelowControl = 10;

constexpr const char* kFooter =
    "Exit codes: 0 ok (also after SIGTERM/SIGINT), 1 other/internal or recording error, 2 bad command line, "
    "3 bad configuration/scenario/recording directory (errors name file:line:column: key), "
    "4 no usable backend (daemon.backend sim without --sim, a device that fails to start) or backend failure, "
    "5 a command of the scenario's script was rejected at run time (or accepted, when marked expect: rejected).\n"
    "See docs/daemon.md and docs/recording.md.";

void print_load_error(const char* what_kind, const gpt::yamlcheck::LoadError& e) {
  std::fprintf(stderr, "gptd: invalid %s:\n", what_kind);
  for (const auto& i : e.errors().issues()) std::fprintf(stderr, "  %s\n", i.str().c_str());
  if (e.errors().empty()) std::fprintf(stderr, "  %s\n", e.what());
}

void print_stats(const gpt::runtime::ControlLoop& loop, const gpt::runtime::Session& session, bool fast,
                 double wall_s) {
  using gpt::runtime::StatsSummary;
  const auto& st = loop.stats();
  const StatsSummary lat = st.total_latency();
  const StatsSummary ex = st.total_exec();
  spdlog::info("loop: {} ticks, t = {:.3f} s ({} time), wall {:.3f} s{}", loop.ticks(), loop.last_t_s(),
               fast ? "virtual" : "real", wall_s,
               fast && wall_s > 0 ? fmt::format(", real-time factor {:.1f}x", loop.last_t_s() / wall_s) : "");
  if (!fast) {
    spdlog::info("loop: wake-up latency min {:.1f} mean {:.1f} p50 {:.1f} p99 {:.1f} p99.9 {:.1f} max {:.1f} us",
                 lat.min_s * 1e6, lat.mean_s * 1e6, lat.p50_s * 1e6, lat.p99_s * 1e6, lat.p999_s * 1e6,
                 lat.max_s * 1e6);
  }
  spdlog::info("loop: execution time min {:.1f} mean {:.1f} p50 {:.1f} p99 {:.1f} p99.9 {:.1f} max {:.1f} us",
               ex.min_s * 1e6, ex.mean_s * 1e6, ex.p50_s * 1e6, ex.p99_s * 1e6, ex.p999_s * 1e6, ex.max_s * 1e6);
  spdlog::info("loop: overruns {}, missed cycles {}, device errors {}", st.overruns(), st.missed_cycles(),
               session.device_errors());
}

struct ResidentMemory {
  double rss_MB = 0.0;   ///< VmRSS now
  double peak_MB = 0.0;  ///< VmHWM: the most ever resident
};

/// The process's resident memory from /proc/self/status (Linux), for the exit log.
ResidentMemory resident_memory() {
  ResidentMemory m;
  if (std::FILE* f = std::fopen("/proc/self/status", "r")) {
    char line[256];
    while (std::fgets(line, sizeof line, f)) {
      double kB = 0.0;
      if (std::sscanf(line, "VmRSS: %lf kB", &kB) == 1) m.rss_MB = kB / 1024.0;
      if (std::sscanf(line, "VmHWM: %lf kB", &kB) == 1) m.peak_MB = kB / 1024.0;
    }
    std::fclose(f);
  }
  return m;
}

struct ParamPrinter : gpt::core::KeyPath {
  static std::string bound(const gpt::core::Bound& b) {
    auto f = [](double v) { return std::isinf(v) ? std::string(v > 0 ? "inf" : "-inf") : fmt::format("{:g}", v); };
    return std::string(b.lo_open ? "(" : "[") + f(b.lo) + ", " + f(b.hi) + (b.hi_open ? ")" : "]");
  }
  void row(const char* k, const std::string& value, const char* unit, const std::string& range, const char* src) {
    std::printf("| `%s` | %s | %s | %s | %s |\n", key(k).c_str(), value.c_str(), unit, range.c_str(), src);
  }
  void real(const char* k, double v, const gpt::core::Bound& b, const char* unit, const char* src) {
    row(k, fmt::format("{:g}", v), unit, bound(b), src);
  }
  void integer(const char* k, int v, const gpt::core::Bound& b, const char* unit, const char* src) {
    row(k, std::to_string(v), unit, bound(b), src);
  }
  void flag(const char* k, bool v, const char* src) { row(k, v ? "true" : "false", "—", "true/false", src); }
  template <class E, std::size_t N>
  void choice(const char* k, E v, const std::array<const char*, N>& names, const char* src) {
    std::string all;
    for (const char* n : names) all += (all.empty() ? "" : ", ") + std::string(n);
    row(k, names[static_cast<std::size_t>(v)], "—", all, src);
  }
};

/// `gptd --print-params`: the operator table and the field list, as the
/// Markdown of docs/parameters.md.
void print_params(const gpt::core::Params& p) {
  std::printf("# Parameters\n\nGenerated by `gptd --print-params` from the core's tables "
              "(gpt/core/operator_params.hpp, gpt/core/params_fields.hpp); a test keeps this file equal to it.\n\n");
  std::printf("## Operator settings (scripts `set`, `gptctl set`, DDS SetParam; the GUI fields of Fig. 3.5)\n\n");
  std::printf("| name | unit | bound | starts from | source | meaning |\n|---|---|---|---|---|---|\n");
  for (const auto& i : gpt::core::kOperatorParams) {
    const gpt::core::Bound b = gpt::core::operator_bound(i, p);
    std::printf("| `%s` | %s | %s%g, %s%s | %s | %s | %s |\n", i.name, i.unit, b.lo_open ? "(" : "[", b.lo,
                i.hi_is_force_limit ? "supervisor.max_force_N" : fmt::format("{:g}", b.hi).c_str(),
                b.hi_open ? ")" : "]", *i.config_key ? fmt::format("`{}`", i.config_key).c_str() : "0", i.source,
                i.description);
  }
  std::printf("\n## Configuration keys (config/gpt.yaml; defaults of the GPT profile)\n\n");
  std::printf("| key | default | unit | bound | source |\n|---|---|---|---|---|\n");
  ParamPrinter printer;
  gpt::core::visit_params(p, printer);
}

/// CLI11's range checks compare, and every comparison with NaN is false:
/// numbers given on the command line must be finite first.
const CLI::Validator kFinite(
    [](std::string& s) {
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      if (end == s.c_str() || *end != '\0' || !std::isfinite(v)) return "must be a finite number, not '" + s + "'";
      return std::string();
    },
    "FINITE");

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gptd — control daemon of the Gait Propulsion Trainer"};
  app.footer(kFooter);
  app.set_version_flag("--version", std::string("gptd ") + GPT_VERSION_STRING);

  std::string config_file, scenario_file, record_dir, log_level = "info", check_file;
  bool sim = false, fast = false, status = false;
  double duration_s = -1.0, rate_Hz = 0.0, stall_after_s = -1.0;
  app.add_option("--config", config_file, "device/controller configuration (YAML); default: embedded seed values");
  app.add_flag("--sim", sim, "drive the in-process virtual plant (otherwise the devices of daemon.backend: rig)");
  app.add_option("--scenario", scenario_file,
                 "scenario (YAML): with --sim the virtual plant and its operator script (default: the embedded "
                 "default scenario); on a rig only its operator script (hardware-in-the-loop, tools/hil)");
  app.add_flag("--fast", fast, "virtual time: run as fast as possible, exit at the scenario's end_time_s");
  app.add_option("--duration", duration_s, "stop after S seconds of (virtual or real) time (at most 1e6 s)")
      ->check(kFinite)
      ->check(CLI::Range(1e-6, 1e6));  // the bound of a scenario's end_time_s
  app.add_option("--record", record_dir, "write DIR/trial-NNNN.csv and .yaml for every trial");
  app.add_option("--rate", rate_Hz, "control rate in Hz (default: config control_rate_Hz, 1000)")
      ->check(kFinite)
      ->check(CLI::Range(10.0, 10000.0));  // same bounds as control_rate_Hz in the config
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error|critical|off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  auto* check_opt = app.add_option("--check-config", check_file,
                                   "validate the configuration (FILE or --config) and --scenario, then exit")
                        ->expected(0, 1);
  unsigned dds_domain = 0;
  bool no_dds = false;
  app.add_option("--dds-domain", dds_domain, "DDS domain id (0..230, default 0)")->check(CLI::Range(0u, 230u));
  app.add_flag("--no-dds", no_dds, "run without DDS");
  std::string dds_security_dir, dds_interface;
  bool dds_insecure = false;
  auto* sec_opt = app.add_option("--dds-security", dds_security_dir,
                                 "DDS Security on: DIR made by tools/dds-security (identity gptd; commands only from "
                                 "operator console identities; docs/security.md)");
  auto* insec_opt = app.add_flag("--dds-insecure", dds_insecure,
                                 "DDS Security off, explicitly (warns at every start); the default with --sim");
  sec_opt->excludes(insec_opt);
  app.add_option("--dds-interface", dds_interface,
                 "network interface for DDS (default: loopback only, lo; the process's CYCLONEDDS_URI is used only "
                 "with --sim and no DDS option)");
  app.add_flag("--status", status,
               "live panel on stderr: redrawn in place on a terminal, one plain line per second otherwise");
  bool print_params_flag = false;
  app.add_flag("--print-params", print_params_flag,
               "print the operator settings and configuration keys with units and bounds (docs/parameters.md)");
  app.add_option("--test-stall-after", stall_after_s,
                 "TEST ONLY: the control thread stops ticking at this time (watchdog test)")
      ->check(kFinite)
      ->group("");  // hidden
  double pause_at_s = -1.0, pause_s = 0.0;
  unsigned skip_every = 0, skip_cycles = 0;
  app.add_option("--test-pause-at", pause_at_s, "TEST ONLY: hold the control thread once at this time")
      ->check(kFinite)
      ->group("");
  app.add_option("--test-pause-s", pause_s, "TEST ONLY: for this long")->check(kFinite)->group("");
  app.add_option("--test-skip-every", skip_every, "TEST ONLY: --fast: after every N ticks ...")->group("");
  app.add_option("--test-skip-cycles", skip_cycles, "TEST ONLY: ... skip this many cycles")->group("");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitUsage;
  }

  const char* no_color = std::getenv("NO_COLOR");  // no-color.org: set and not empty
  auto logger = spdlog::stderr_color_mt("gptd", no_color && *no_color ? spdlog::color_mode::never
                                                                     : spdlog::color_mode::automatic);
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  spdlog::set_level(spdlog::level::from_str(log_level));

  const bool checking = check_opt->count() > 0;
  if (checking && !check_file.empty()) {
    if (!config_file.empty() && config_file != check_file) {
      std::fprintf(stderr, "gptd: --check-config FILE and --config FILE disagree\n");
      return kExitUsage;
    }
    config_file = check_file;
  }

  // --- configuration and scenario: all errors at once, nothing half-applied
  gpt::config::Config cfg;
  try {
    cfg = config_file.empty() ? gpt::config::defaults() : gpt::config::load_file(config_file);
  } catch (const gpt::yamlcheck::LoadError& e) {
    print_load_error("configuration", e);
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gptd: %s: %s\n", config_file.c_str(), e.what());
    return kExitBadInput;
  }
  std::optional<gpt::plant::Scenario> scenario;
  try {
    if (!scenario_file.empty()) scenario = gpt::plant::load_scenario(scenario_file, gpt::gptd::script_check(cfg.params));
  } catch (const gpt::yamlcheck::LoadError& e) {
    print_load_error("scenario", e);
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gptd: %s: %s\n", scenario_file.c_str(), e.what());
    return kExitBadInput;
  }
  if (rate_Hz > 0.0) cfg.params.control_rate_Hz = rate_Hz;
  if (print_params_flag) {
    print_params(cfg.params);
    return kExitOk;
  }

  // The virtual rig must be the device the configuration drives (a GPT
  // configuration on the force-display rig, or the reverse, is a set-up error).
  auto rig_matches_profile = [&cfg](const gpt::plant::Scenario& s) {
    const bool fd_rig = s.rig.kind == gpt::plant::RigKind::kForceDisplay;
    const bool fd_cfg = cfg.params.profile == gpt::core::DeviceProfile::kForceDisplay;
    if (fd_rig == fd_cfg) return true;
    std::fprintf(stderr,
                 "gptd: scenario %s: rig.kind %s does not match configuration %s: profile %s (run a force_display "
                 "rig with a force_display configuration such as config/force-display.yaml, a gpt rig with a gpt "
                 "one such as config/gpt.yaml)\n",
                 s.source.c_str(), fd_rig ? "force_display" : "gpt", cfg.source.c_str(),
                 fd_cfg ? "force_display" : "gpt");
    return false;
  };
  if (scenario && !rig_matches_profile(*scenario)) return kExitBadInput;
  // Fig. 2.3c: the controller must know which actuators the shaft carries.
  if (scenario && cfg.params.profile == gpt::core::DeviceProfile::kForceDisplay) {
    const char* rig_shaft = gpt::plant::to_string(scenario->rig.shaft);
    const char* cfg_act =
        gpt::core::kActuatorsNames[static_cast<std::size_t>(cfg.params.force_display.actuators)];
    if (std::string_view(rig_shaft) != cfg_act) {
      std::fprintf(stderr,
                   "gptd: scenario %s: rig.shaft %s does not match configuration %s: force_display.actuators %s "
                   "(the controller must drive the actuators that are on the shaft, Fig. 2.3c)\n",
                   scenario->source.c_str(), rig_shaft, cfg.source.c_str(), cfg_act);
      return kExitBadInput;
    }
  }

  if (checking) {
    try {
      gpt::core::Controller probe(cfg.params);  // the core's own consistency checks
    } catch (const std::exception& e) {
      std::fprintf(stderr, "gptd: %s: invalid parameters: %s\n", cfg.source.c_str(), e.what());
      return kExitBadInput;
    }
    try {
      gpt::gptd::check_devices(cfg);
    } catch (const gpt::yamlcheck::LoadError& e) {
      print_load_error("devices section", e);
      return kExitBadInput;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "gptd: %s: devices: %s\n", cfg.source.c_str(), e.what());
      return kExitBadInput;
    }
    std::printf("configuration ok: %s (digest %s)\n", cfg.source.c_str(), gpt::config::digest(cfg).c_str());
    if (scenario) std::printf("scenario ok: %s (%s)\n", scenario->source.c_str(), scenario->name.c_str());
    return kExitOk;
  }

  if (!sim && cfg.daemon.backend == "sim") {
    std::fprintf(stderr,
                 "gptd: %s: daemon.backend is sim: the virtual plant runs only with --sim (so a rig never drives it "
                 "by mistake); for a rig set daemon.backend: rig and list its devices: (exit code %d)\n",
                 cfg.source.c_str(), kExitBackend);
    return kExitBackend;
  }
  const bool use_sim = sim;
  if (use_sim && !scenario) scenario = gpt::plant::default_scenario();
  if (use_sim && !rig_matches_profile(*scenario)) return kExitBadInput;  // the default scenario is the GPT rig
  if (record_dir.empty()) record_dir = cfg.daemon.record_dir;

  const double period_s = 1.0 / cfg.params.control_rate_Hz;
  // The configuration is final here: its digest (FNV-1a of the canonical
  // YAML, about 1 ms of yaml-cpp emitting) is worked out beside the set-up
  // of the devices and the loop.
  std::future<std::string> digest_job = std::async(std::launch::async, [&cfg] { return gpt::config::digest(cfg); });

  std::unique_ptr<gpt::core::Controller> controller;
  try {
    controller = std::make_unique<gpt::core::Controller>(cfg.params);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gptd: %s: invalid parameters: %s\n", cfg.source.c_str(), e.what());
    return kExitBadInput;
  }
  controller->reset();  // System Idle, outputs off (DESIGN §9.5)

  // The scenario's operator script drives the daemon with --sim and also on
  // a rig (hardware-in-the-loop: gpt-plant cues its simulated person from
  // the same script, tools/hil).
  std::vector<gpt::runtime::ScriptEntry> script;
  std::string scenario_yaml;  // the canonical copy for the trial files (--record only)
  if (scenario) {
    try {
      script = gpt::gptd::translate_script(scenario->script, cfg.params);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "gptd: %s: %s\n", scenario->source.c_str(), e.what());
      return kExitBadInput;
    }
    // The canonical YAML copies go only into trial files: without --record
    // they are not made (yaml-cpp's emitter is most of the start-up's own
    // work, and a long script's copy would stay resident for the whole run).
    if (!record_dir.empty()) scenario_yaml = gpt::plant::to_yaml(*scenario);
    // From here on the script lives only in the session, as translated
    // commands (the plant keeps none of it): one copy for the run, released
    // before the rings are made so that the two copies and the rings are
    // never resident together.
    std::vector<gpt::plant::ScriptCommand>().swap(scenario->script);
  }

  // Under a service manager the readiness notice and the watchdog pings
  // need libsystemd; without them systemd would kill the unit later, for a
  // reason it could not name.
  if (const std::string why = gpt::runtime::notify_unavailable(); !why.empty()) {
    std::fprintf(stderr, "gptd: systemd notification ($NOTIFY_SOCKET / $WATCHDOG_USEC set): %s\n", why.c_str());
    return kExitBackend;
  }

  // --- devices
  gpt::gptd::Rig rig;
  try {
    rig = use_sim ? gpt::gptd::make_sim_rig(*scenario, period_s) : gpt::gptd::make_hardware_rig(cfg);
  } catch (const gpt::yamlcheck::LoadError& e) {
    print_load_error("devices section", e);
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gptd: devices: %s\n", e.what());
    return kExitBackend;
  }
  gpt::DeviceSet& devices = *rig.devices;
  // The drivers' I/O threads run at SCHED_FIFO 10 below the control thread
  // (gpt/rt/rt.hpp) in real time; in virtual time nothing is raised.
  gpt::rt::set_io_thread_priority(fast ? 0 : std::max(1, cfg.daemon.rt_priority - kIoPriorityBelowControl));
  {
    std::size_t which = 0;
    if (const auto s = devices.start(&which); s != gpt::BackendStatus::kOk) {
      const std::string why = devices.device(which).detail();
      std::fprintf(stderr, "gptd: device %s: failed to start: %s%s%s\n", devices.device(which).name(),
                   gpt::to_string(s), why.empty() ? "" : ": ", why.c_str());
      return kExitBackend;
    }
  }
  {
    // The force loop learns the eq. 3.3.2 correction from the load cell
    // alone; without one it holds the inverse model as configured, and with
    // the brake uncalibrated its plateau aim and onset lead amplify the
    // model's error (docs/control-core.md, "Force on target").
    std::uint32_t provided = 0;
    for (std::size_t i = 0; i < devices.size(); ++i) provided |= devices.device(i).provides();
    const bool uncalibrated = cfg.params.brake.gpt == gpt::core::BrakeParams{}.gpt;
    if (cfg.params.profile == gpt::core::DeviceProfile::kGpt && cfg.params.force_loop.enabled &&
        (provided & gpt::kProvidesLoadCell) == 0 && uncalibrated)
      spdlog::warn("force_loop.enabled without a load cell and with eq. 3.3.2's shipped coefficients "
                   "(brake.gpt): the loop cannot learn the brake's error; calibrate the brake first "
                   "(gpt-recalibrate, docs/analysis.md) or turn force_loop off");
  }

  const std::string config_digest = digest_job.get();

  // --- rings, recorder
  // Real time: 16 s of samples ride out a disk stall without a drop. Virtual
  // time: the loop waits for the recorder, which naps only 0.5 ms there
  // (RecorderMeta::fast), so 1024 samples (0.8 MB) cover two of its naps at
  // the fastest production rate (about one sample per µs). Every slot is
  // constructed (touched) up front, and a page fault costs tens of µs on a
  // virtual machine: a 4096-sample ring was 60 % of a --fast run's page
  // faults (perf record -e page-faults); shorter naps cost more wake-ups.
  // In virtual time the ring sits on a huge page where the kernel has one
  // (one page fault instead of ~200 at start-up); a real-time run keeps to
  // small pages (rt::SpscRing::Pages).
  using RingPages = gpt::runtime::TelemetryRing::Pages;
  gpt::runtime::TelemetryRing rec_ring(fast ? 1u << 10 : 1u << 14, fast ? RingPages::kHugeWhenLarge : RingPages::kSmall);
  gpt::runtime::TelemetryRing status_ring(status ? 256 : 2);
  gpt::runtime::CommandMailbox mailbox;
  std::unique_ptr<gpt::runtime::TelemetryRing> dds_ring;  // only with DDS
  std::unique_ptr<gpt::dds::DaemonDds> bridge;
  if (!no_dds) {
    // Closed by default (docs/security.md): a rig joins DDS on loopback only
    // unless an interface is named, and with DDS Security unless it is turned
    // off explicitly; --sim alone keeps the process's CYCLONEDDS_URI and runs
    // without security, saying so.
    if (dds_security_dir.empty() && !dds_insecure && !use_sim) {
      std::fprintf(stderr,
                   "gptd: DDS Security: give --dds-security DIR (made by tools/dds-security) or, to run without it, "
                   "--dds-insecure (docs/security.md)\n");
      devices.stop();
      return kExitUsage;
    }
    std::string why;
    const gpt::dds::DaemonModuleOpen open_dds = gpt::gptd::load_dds_module(why);
    if (open_dds == nullptr) {
      std::fprintf(stderr, "gptd: DDS: cannot load the DDS module (%s); without DDS: --no-dds\n", why.c_str());
      devices.stop();
      return kExitBackend;
    }
    gpt::dds::DaemonDdsOptions dopt;
    dopt.domain_id = dds_domain;
    dopt.security_dir = dds_security_dir;
    dopt.interface = dds_interface;
    dopt.use_sim = use_sim;
    dopt.telemetry_rate_Hz = std::min(cfg.daemon.telemetry_rate_Hz, cfg.params.control_rate_Hz);
    dopt.params = cfg.params;
    dopt.software_version = GPT_VERSION_STRING;
    dopt.backend = devices.name();
    dopt.config_digest = config_digest;
    // Two producer rings: the second is the Stop / ManualReelStop lane, so a
    // flood of other commands never delays a Stop by more than one tick.
    gpt::runtime::CommandRing& commands = mailbox.add_producer();
    gpt::runtime::CommandRing& stops = mailbox.add_producer();
    dds_ring = std::make_unique<gpt::runtime::TelemetryRing>(1u << 12);
    gpt::dds::DaemonDdsOpened opened;
    open_dds(dopt, *dds_ring, commands, stops, opened);
    if (!opened.dds) {
      std::fprintf(stderr, "gptd: DDS: %s\n", opened.message.c_str());
      devices.stop();
      return opened.error == gpt::dds::DaemonDdsOpened::Error::kBadInput ? kExitBadInput : kExitBackend;
    }
    bridge = std::move(opened.dds);
    if (!dds_security_dir.empty())
      spdlog::info("DDS Security on: identities in {} ({} known), network interface {}", dds_security_dir,
                   bridge->identities(), dds_interface.empty() ? "lo" : dds_interface);
    else
      spdlog::warn("DDS Security is OFF: anyone who reaches DDS domain {} can command the device "
                   "(run with --dds-security DIR; docs/security.md)",
                   dds_domain);
  }

  gpt::runtime::RecorderMeta meta;
  meta.dir = record_dir;
  meta.fast = fast;
  meta.sim = use_sim;
  meta.period_s = period_s;
  meta.min_free_s = cfg.daemon.record_min_free_min * 60.0;
  meta.software_version = GPT_VERSION_STRING;
  meta.backend = devices.name();
  meta.config_source = cfg.source;
  meta.config_digest = config_digest;
  // The configuration's canonical YAML likewise only with --record.
  if (!record_dir.empty()) meta.config_yaml = gpt::config::to_yaml(cfg);
  if (scenario) {
    meta.scenario_source = scenario->source;
    meta.scenario_name = scenario->name;
    meta.scenario_yaml = std::move(scenario_yaml);
    meta.seed = scenario->seed;
  }
  if (bridge) {
    meta.on_trial = [b = bridge.get()](bool saved, std::uint32_t trial, const std::string& file, double t_s) {
      if (saved) b->trial_saved(trial, file, t_s);
      else b->trial_started(trial, file, t_s);
    };
    meta.on_trial_failed = [b = bridge.get()](std::uint32_t trial, const std::string&, const std::string& reason,
                                              double t_s) { b->trial_failed(trial, reason, t_s); };
  }
  gpt::runtime::RunSummary summary;
  summary.attach(meta);
  std::unique_ptr<gpt::runtime::Recorder> recorder;
  try {
    recorder = std::make_unique<gpt::runtime::Recorder>(rec_ring, meta);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gptd: --record: %s\n", e.what());
    devices.stop();
    return kExitBadInput;
  }

  // What loading needed (the files' text, yaml-cpp's nodes, the script as
  // loaded) is freed by now: hand the heap back to the system before the run
  // (and before mlockall pins it).
  malloc_trim(0);

  gpt::runtime::LoopOptions lo;
  lo.period_s = period_s;
  lo.fast = fast;
  lo.end_time_s = duration_s > 0 ? duration_s : (fast && scenario ? scenario->end_time_s : -1.0);
  lo.stall_after_s = stall_after_s;
  lo.pause_at_s = pause_at_s;
  lo.pause_s = pause_s;
  lo.skip_every = skip_every;
  lo.skip_cycles = skip_cycles;
  lo.stats_window_s = cfg.daemon.stats_window_s;
  lo.status_decimation =
      static_cast<std::uint32_t>(std::max(1.0, std::round(cfg.params.control_rate_Hz / cfg.daemon.telemetry_rate_Hz)));
  lo.rt.enable = !fast;
  lo.rt.priority = cfg.daemon.rt_priority;
  lo.rt.lock_memory = cfg.daemon.lock_memory;
  lo.rt.cpu = cfg.daemon.cpu;

  gpt::runtime::Session session(devices, *controller, std::move(script), rig.sim, &mailbox);
  gpt::runtime::ControlLoop loop(session, lo, rec_ring, status ? &status_ring : nullptr);
  if (bridge) loop.add_telemetry_ring(*dds_ring);

  // Signals are taken synchronously by the main thread only.
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  // The control thread's last act: wake the main thread, which would
  // otherwise notice the end of a --fast run only at its next 100 ms poll.
  const int loop_done_sig = SIGRTMIN;
  sigaddset(&sigs, loop_done_sig);
  pthread_sigmask(SIG_BLOCK, &sigs, nullptr);
  const pthread_t main_thread = pthread_self();

  std::unique_ptr<gpt::runtime::StatusLine> status_line;
  if (status) status_line = std::make_unique<gpt::runtime::StatusLine>(
                  status_ring, true, gpt::runtime::StatusLine::Options{&summary, cfg.params.spool.radius_m, true});
  spdlog::info("gptd {} starting: devices {}, {} Hz, {} time, scenario '{}' ({}), config {} (digest {}){}",
               GPT_VERSION_STRING, devices.name(), cfg.params.control_rate_Hz, fast ? "virtual" : "real",
               scenario ? scenario->name : "none", scenario ? scenario->source : "-", cfg.source, meta.config_digest,
               record_dir.empty() ? "" : ", recording to " + record_dir);

  const auto wall0 = std::chrono::steady_clock::now();
  std::atomic<bool> producer_done{false};
  std::thread rec_thread([&] { recorder->run(producer_done); });
  if (bridge) bridge->start();
  std::thread ctl_thread([&] {
    loop.run();
    // The last sample is in the ring: the recorder drains it and ends while
    // the main thread is still being woken.
    producer_done.store(true, std::memory_order_release);
    pthread_kill(main_thread, loop_done_sig);
  });

  // READY=1 only once the backend is active and the loop has ticked.
  while (!loop.finished() && loop.ticks() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  {
    char rtbuf[256];
    gpt::rt::describe(loop.rt_result(), lo.rt, rtbuf, sizeof rtbuf);
    if (bridge) bridge->set_rt_status(rtbuf, loop.rt_result().degraded());
    if (loop.rt_result().degraded()) spdlog::warn("control thread: {}", rtbuf);
    else spdlog::info("control thread: {}", rtbuf);
    // Devices start their I/O threads in start(); a reconnect starts them again.
    if (gpt::rt::io_threads_refused() > 0)
      spdlog::warn("driver I/O threads: SCHED_FIFO {} refused for {} of {} (they run at SCHED_OTHER)",
                   gpt::rt::io_thread_priority(), gpt::rt::io_threads_refused(),
                   gpt::rt::io_threads_refused() + gpt::rt::io_threads_raised());
    else if (gpt::rt::io_threads_raised() > 0)
      spdlog::info("driver I/O threads: {} at SCHED_FIFO {}", gpt::rt::io_threads_raised(), gpt::rt::io_thread_priority());
    spdlog::info("control loop t0: CLOCK_MONOTONIC {:.6f} s (t_s = 0)", static_cast<double>(loop.t0_ns()) * 1e-9);
  }
  gpt::runtime::notify_ready(fast ? "running (virtual time)" : "running");
  gpt::runtime::WatchdogSupervisor watchdog([&loop] { return loop.ticks(); }, gpt::runtime::watchdog_usec());

  bool stopping_sent = false;
  const timespec poll{0, 100'000'000};
  // Which device failed and which came back, one line each, named: the
  // control thread only moves a failed device to Error; this (main) thread
  // owns recovery and does the logging.
  struct DeviceSeen {
    std::uint32_t failures = 0;
    std::uint32_t reconnects = 0;
    bool active = true;
    std::string detail;
  };
  // Every device was started (Active, no failure) before the loop ran: a
  // failure in the loop's first ticks is named too.
  std::vector<DeviceSeen> seen(devices.size());
  // The daemon's time of a real-time run, from its loop origin on the same
  // clock (the control thread's own t_s is not shared with this thread).
  const auto when = [&loop, fast]() -> std::string {
    if (fast) return "";
    return fmt::format(" at t={:.3f} s", 1e-9 * static_cast<double>(gpt::rt::monotonic_ns() - loop.t0_ns()));
  };
  const auto watch_devices = [&devices, &seen, &when] {
    for (std::size_t i = 0; i < devices.size(); ++i) {
      gpt::Device& d = devices.device(i);
      DeviceSeen& s = seen[i];
      const std::uint32_t failures = d.failures();
      const std::uint32_t reconnects = d.counters().reconnects;
      const bool active = d.state() == gpt::LifecycleState::kActive;
      if (failures != s.failures)
        spdlog::warn("device {} failed{}: {} ({} failure{} since start); outputs off, recovering", d.name(), when(),
                     gpt::to_string(d.last_error()), failures, failures == 1 ? "" : "s");
      if (!active) {
        std::string why = d.detail();
        if (!why.empty() && why != s.detail) spdlog::warn("device {}: still down: {}", d.name(), why);
        s.detail = std::move(why);
      }
      if (active && (!s.active || reconnects != s.reconnects)) {
        spdlog::info("device {} recovered{}: active again (reconnect {})", d.name(), when(), reconnects);
        s.detail.clear();
      }
      s.failures = failures;
      s.reconnects = reconnects;
      s.active = active;
    }
  };
  while (!loop.finished()) {
    const int sig = sigtimedwait(&sigs, nullptr, &poll);
    // Device service: recover failed devices with back-off; they come back
    // only with the core's consent (outputs off in System Idle). A failure
    // is named before service() retries (a failed retry overwrites the
    // device's last error), a recovery after it.
    watch_devices();
    devices.service(std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
    watch_devices();
    if (sig == SIGINT || sig == SIGTERM) {
      spdlog::info("{} received: outputs to safe off, stopping", sig == SIGINT ? "SIGINT" : "SIGTERM");
      gpt::runtime::notify_stopping();
      stopping_sent = true;
      loop.request_stop();
      break;
    }
  }
  ctl_thread.join();
  if (!stopping_sent) gpt::runtime::notify_stopping();
  watchdog.stop();
  rec_thread.join();
  if (bridge) bridge->stop();
  if (status_line) status_line->stop();
  devices.stop();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  print_stats(loop, session, fast, wall_s);
  // Each device's link counters (the telemetry and the recording carry their
  // sums); the virtual plant has no link to count.
  for (std::size_t i = 0; i < devices.size() && !use_sim; ++i) {
    const gpt::Device& d = devices.device(i);
    const gpt::DeviceCounters c = d.counters();
    spdlog::info("device {}: {} frames, {} bad, {} missing (sequence gaps), {} reconnects, {} failures", d.name(),
                 c.frames, c.bad_frames, c.gaps, c.reconnects, d.failures());
  }
  if (bridge) {
    const auto c = bridge->counters();
    spdlog::log(c.write_errors == 0 ? spdlog::level::info : spdlog::level::warn,
                "dds: {} commands received, {} acknowledged by the core, {} refused by the bridge, {} events and {} "
                "telemetry samples published, {} write errors",
                c.commands_received, c.acks_from_core, c.rejected_by_bridge, c.events_published,
                c.telemetry_published, c.write_errors);
  }
  spdlog::info("recorder: {} samples, {} trials completed, {} failed, {} recorder drops{}", recorder->samples_seen(),
               recorder->trials_completed(), recorder->trials_failed(), rec_ring.dropped(),
               record_dir.empty() ? "" : ", files in " + record_dir);
  {
    const ResidentMemory m = resident_memory();
    spdlog::info("memory: resident {:.1f} MB, peak {:.1f} MB", m.rss_MB, m.peak_MB);
  }
  if (!recorder->error().empty()) spdlog::error("recording failed: {} (exit code {})", recorder->error(), kExitOther);
  if (loop.stalled()) spdlog::warn("control loop was stalled on purpose (--test-stall-after)");
  spdlog::info("gptd stopped ({})", gpt::runtime::to_string(loop.end_reason()));
  std::fputs(summary.text().c_str(), stdout);
  if (!recorder->error().empty()) return kExitOther;
  if (session.script_mismatches() > 0) {
    const auto& m = session.first_script_mismatch();
    const std::string what =
        m.expected_rejected ? std::string("accepted, but the script expects it rejected")
                            : std::string("rejected: ") + gpt::core::reject_words(static_cast<std::uint8_t>(m.reason));
    spdlog::error("{} command(s) of the scenario's script did not meet their expectation; the first: script entry {} "
                  "({}) at t = {:.3f} s was {} (exit code {})",
                  session.script_mismatches(), m.index + 1, gpt::core::to_string(m.kind), m.t_s, what,
                  kExitScriptRejected);
    return kExitScriptRejected;
  }
  return kExitOk;
}
