// gptctl — operator console for gptd over DDS (docs/dds.md).
//
//   gptctl [--domain N] [--json] [--timeout S] COMMAND ...
//     status | start --subject N (--force-N F | --percent-bl P --baseline-N B)
//                    [--haptic free-space|constant-force|spring|damper
//                     --stiffness-N-m K --damping-Ns-m C]   (force display, §2.5)
//     stop | reel | manual-reel start|stop | set KEY VALUE | monitor | events [--follow]
//
// Exit codes: 0 accepted (or the query succeeded), 1 rejected (reason
// printed), 2 usage error, 3 no daemon / no acknowledgement in time.
#include <CLI/CLI.hpp>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cctype>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <thread>

#include "gpt/core/command_check.hpp"
#include "gpt/core/operator_params.hpp"
#include "gpt/dds/bridge.hpp"
#include "gpt/dds/client.hpp"
#include "gpt/core/types.hpp"
#include "gpt/dds/json.hpp"
#include "gpt/dds/names.hpp"
#include "monitor_panel.hpp"

namespace {

enum Exit : int { kAccepted = 0, kRejected = 1, kUsage = 2, kNoDaemon = 3 };

std::atomic<bool> g_interrupted{false};
extern "C" void on_signal(int) { g_interrupted.store(true); }

/// One JSON object per line; bytes that are not UTF-8 are replaced.
void print_json(const nlohmann::ordered_json& j) {
  std::printf("%s\n", j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace).c_str());
}

/// JSON numbers cannot be NaN/inf.
nlohmann::ordered_json num(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

/// "radio_stale,switch_pattern" for a core::FaultBit mask; "none" for 0.
std::string fault_list(std::uint32_t m) {
  std::string s;
  for (int b = 0; b < 32; ++b) {
    if ((m & (1u << b)) == 0) continue;
    if (!s.empty()) s += ",";
    s += gpt::core::fault_name(1u << b);
  }
  return s.empty() ? "none" : s;
}

void print_event(const gpt_dds_Event& e, bool json) {
  if (json) {
    print_json(gpt::dds::event_json<nlohmann::ordered_json>(e));
  } else {
    std::printf("%6llu %10.3f %-15s %s", static_cast<unsigned long long>(e.id), e.t_s,
                gpt::dds::event_kind_name(e.kind), e.text);
    if (e.sender[0] != '\0') std::printf("  [%s #%u]", e.sender, e.seq);
    std::printf("\n");
  }
  std::fflush(stdout);
}

void print_status(const gpt_dds_Status& s, bool json, const gpt_dds_Telemetry* t) {
  if (json) {
    auto j = gpt::dds::status_json<nlohmann::ordered_json>(s);
    if (t != nullptr) {
      j["dev_frames"] = t->dev_frames;
      j["dev_bad_frames"] = t->dev_bad_frames;
      j["dev_gaps"] = t->dev_gaps;
      j["dev_reconnects"] = t->dev_reconnects;
    }
    print_json(j);
  } else {
    std::printf("daemon          %s (%s)\n", s.daemon_id, s.running ? "running" : "stopping");
    std::printf("state           %s\n", gpt::dds::state_name(s.state));
    std::printf("faults          0x%x (%s)\n", s.faults, fault_list(s.faults).c_str());
    std::printf("trial           %u%s\n", s.trial,
                s.recording_error[0] ? (s.in_trial ? " (in trial, RECORDING FAILED)" : " (RECORDING FAILED)")
                : s.in_trial         ? " (in trial)"
                                     : "");
    std::printf("last trial file %s\n", s.last_trial_file[0] ? s.last_trial_file : "-");
    if (s.recording_error[0]) std::printf("RECORDING FAILED %s\n", s.recording_error);
    std::printf("device profile  %s\n", s.device_profile);
    std::printf("backend         %s\n", s.backend);
    std::printf("config digest   %s\n", s.config_digest);
    std::printf("real time       %s%s\n", s.rt_status, s.degraded ? " [DEGRADED]" : "");
    std::printf("control rate    %g Hz, telemetry %g Hz, max force %g N\n", s.control_rate_Hz, s.telemetry_rate_Hz,
                s.max_force_N);
    std::printf("min force       %.2f N (brake dead zone: a Start below it is warned)\n", s.min_force_N);
    std::printf("software        %s, %s\n", s.software_version, s.dds_version);
    std::printf("commands        %llu accepted, %llu rejected\n", static_cast<unsigned long long>(s.commands_accepted),
                static_cast<unsigned long long>(s.commands_rejected));
    if (t != nullptr)
      std::printf("device links    %u frames, %u bad, %u missing (sequence gaps), %u reconnects\n", t->dev_frames,
                  t->dev_bad_frames, t->dev_gaps, t->dev_reconnects);
    else
      std::printf("device links    (no telemetry)\n");
  }
  std::fflush(stdout);
}

void print_telemetry(const gpt_dds_Telemetry& t, bool json, bool tty) {
  if (json) {
    print_json({{"tick", t.tick},
                {"t_s", num(t.t_s)},
                {"state", gpt::dds::state_name(t.state)},
                {"r_stance", t.r_stance ? 1 : 0},
                {"ur_stance", t.ur_stance ? 1 : 0},
                {"switches", t.switches},
                {"link_age_s", num(t.link_age_s)},
                {"theta_rad", num(t.theta_rad)},
                {"omega_rad_s", num(t.omega_rad_s)},
                {"force_des_N", num(t.force_des_N)},
                {"brake_cmd_A", num(t.brake_cmd_A)},
                {"motor_cmd_A", num(t.motor_cmd_A)},
                {"faults", t.faults},
                {"trial", t.trial},
                {"latency_p99_s", num(t.latency_p99_s)},
                {"overruns", t.overruns},
                {"degraded", t.degraded ? 1 : 0},
                {"truth_valid", t.truth_valid ? 1 : 0},
                {"true_tension_N", num(t.true_tension_N)},
                {"true_pelvis_v_m_s", num(t.true_pelvis_v_m_s)}});
  } else {
    std::printf("%st=%9.3f s %-14s R%d UR%d th=%8.2f rad w=%7.2f rad/s F=%6.1f N brake=%.3f A motor=%+.3f A "
                "faults=0x%x p99=%.3f ms ovr=%llu",
                tty ? "\r" : "", t.t_s, gpt::dds::state_name(t.state), t.r_stance ? 1 : 0, t.ur_stance ? 1 : 0,
                t.theta_rad, t.omega_rad_s, t.force_des_N, t.brake_cmd_A, t.motor_cmd_A, t.faults,
                t.latency_p99_s * 1e3, static_cast<unsigned long long>(t.overruns));
    if (t.truth_valid) std::printf(" | T=%6.1f N v=%+.2f m/s", t.true_tension_N, t.true_pelvis_v_m_s);
    if (t.degraded) std::printf(" DEGRADED");
    std::printf(tty ? "   " : "\n");
  }
  std::fflush(stdout);
}

struct Options {
  unsigned domain = 0;
  bool json = false;
  double timeout_s = 3.0;
};

unsigned default_domain() {
  const char* e = std::getenv("GPT_DDS_DOMAIN");
  if (e == nullptr) return 0;
  return static_cast<unsigned>(std::strtoul(e, nullptr, 10));
}

/// The one "no daemon" report of every subcommand (exit code kNoDaemon).
int no_daemon(const Options& o) {
  std::fprintf(stderr, "gptctl: no daemon on DDS domain %u (waited %g s)\n", o.domain, o.timeout_s);
  return kNoDaemon;
}

/// A command the pre-check refused, reported as the daemon reports a rejection.
int rejected_locally(const Options& o, gpt::dds::Reason why) {
  const auto r = static_cast<std::uint8_t>(why);
  if (o.json) {
    print_json({{"result", "rejected"}, {"reason", gpt::dds::reason_name(r)}, {"checked_by", "gptctl"}});
  } else {
    std::printf("rejected: %s (checked before sending)\n", gpt::dds::reason_name(r));
  }
  return kRejected;
}

int run_command(const Options& o, const gpt_dds_Command& cmd) {
  gpt::dds::Client cl(o.domain, gpt::dds::kClientEvents | gpt::dds::kClientCommands | gpt::dds::kClientStatus,
                      gpt::dds::make_sender_id("gptctl"));
  const auto t0 = std::chrono::steady_clock::now();
  auto left = [&] {
    return o.timeout_s - std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  gpt_dds_Status st;
  if (!cl.wait_status(o.timeout_s, st) || !cl.wait_command_reader(left())) {
    return no_daemon(o);
  }
  // The core's rules for the daemon's profile and limits, before anything is sent.
  if (const auto why = gpt::dds::precheck_command(cmd, &st); why != gpt::dds::Reason::kNone)
    return rejected_locally(o, why);
  const std::uint32_t seq = cl.send(cmd);
  if (seq == 0) {
    std::fprintf(stderr, "gptctl: could not write the command\n");
    return kNoDaemon;
  }
  gpt_dds_Event ack;
  if (!cl.wait_ack(seq, std::max(left(), 0.5), ack)) {
    const bool stop = cmd.kind == static_cast<std::uint8_t>(gpt::core::CommandKind::kStop) ||
                      cmd.kind == static_cast<std::uint8_t>(gpt::core::CommandKind::kManualReelStop);
    if (stop) {
      // Nobody may assume that an unanswered Stop stopped anything.
      std::fprintf(stderr,
                   "gptctl: *** %s NOT ACKNOWLEDGED by daemon %s within %g s: the device may still be running. "
                   "Stop it at the rig. ***\n",
                   gpt::dds::command_name(cmd.kind), st.daemon_id, o.timeout_s);
    } else {
      std::fprintf(stderr, "gptctl: no acknowledgement from daemon %s within %g s\n", st.daemon_id, o.timeout_s);
    }
    return kNoDaemon;
  }
  const bool accepted = ack.kind == static_cast<std::uint8_t>(gpt::dds::EventKind::kCommandAccepted);
  if (o.json) {
    print_json({{"result", accepted ? "accepted" : "rejected"}, {"event", gpt::dds::event_json<nlohmann::ordered_json>(ack)}});
  } else if (accepted) {
    std::printf("%s\n", ack.text);
  } else {
    std::fprintf(stderr, "%s\n", ack.text);
    std::printf("rejected: %s\n", gpt::dds::reason_name(ack.b));
  }
  return accepted ? kAccepted : kRejected;
}

int run_status(const Options& o) {
  gpt::dds::Client cl(o.domain, gpt::dds::kClientStatus | gpt::dds::kClientTelemetry);
  gpt_dds_Status st;
  if (!cl.wait_status(o.timeout_s, st)) {
    return no_daemon(o);
  }
  // The device links' counters travel in telemetry: the newest sample, if one comes soon.
  const auto tel = cl.take_telemetry(64, o.timeout_s < 0.5 ? o.timeout_s : 0.5);
  print_status(st, o.json, tel.empty() ? nullptr : &tel.back());
  return 0;
}

int run_monitor(const Options& o, long count, double duration_s) {
  gpt::dds::Client cl(o.domain, gpt::dds::kClientTelemetry | gpt::dds::kClientStatus |
                                    (o.json ? 0u : unsigned{gpt::dds::kClientEvents}));
  gpt_dds_Status st;
  if (!cl.wait_status(o.timeout_s, st)) {
    return no_daemon(o);
  }
  if (!o.json) {  // the live panel of gptd --status (gpt/panel)
    if (gptctl::monitor_panel(cl, o.timeout_s, count, duration_s, g_interrupted)) return 0;
    std::fprintf(stderr, "gptctl: no telemetry for %g s\n", o.timeout_s);
    return kNoDaemon;
  }
  const bool tty = !o.json && isatty(STDOUT_FILENO) != 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto last_rx = t0;
  long seen = 0;
  while (!g_interrupted.load()) {
    const auto v = cl.take_telemetry(4096, 0.1);
    const auto now = std::chrono::steady_clock::now();
    if (!v.empty()) {
      last_rx = now;
      if (o.json) {
        for (const auto& t : v) {
          if (count > 0 && seen >= count) break;
          print_telemetry(t, true, false);
          ++seen;
        }
      } else {
        seen += static_cast<long>(v.size());
        print_telemetry(v.back(), false, tty);  // refresh with the newest
      }
    } else if (std::chrono::duration<double>(now - last_rx).count() > o.timeout_s) {
      if (tty) std::printf("\n");
      std::fprintf(stderr, "gptctl: no telemetry for %g s\n", o.timeout_s);
      return kNoDaemon;
    }
    if (count > 0 && seen >= count) break;
    if (duration_s > 0 && std::chrono::duration<double>(now - t0).count() >= duration_s) break;
  }
  if (tty) std::printf("\n");
  return 0;
}

int run_events(const Options& o, bool follow, double duration_s) {
  gpt::dds::Client cl(o.domain, gpt::dds::kClientEvents | gpt::dds::kClientStatus);
  gpt_dds_Status st;
  if (!cl.wait_status(o.timeout_s, st)) {
    return no_daemon(o);
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto last_rx = t0;
  while (!g_interrupted.load()) {
    const auto v = cl.take_events(0.1);
    const auto now = std::chrono::steady_clock::now();
    for (const auto& e : v) print_event(e, o.json);
    if (!v.empty()) last_rx = now;
    if (duration_s > 0 && std::chrono::duration<double>(now - t0).count() >= duration_s) break;
    // Without --follow: the history (transient-local) arrives in a burst; stop once quiet.
    if (!follow && std::chrono::duration<double>(now - last_rx).count() > 0.3) break;
  }
  return 0;
}

/// CLI11's range checks compare, and every comparison with NaN is false:
/// a number from the command line must be finite first.
const CLI::Validator kFinite(
    [](std::string& s) {
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      if (end == s.c_str() || *end != '\0' || !std::isfinite(v)) return "must be a finite number, not '" + s + "'";
      return std::string();
    },
    "FINITE");

/// "-inf", "-nan", "+infinity" ...: CLI11 would read the leading '-' as an
/// option and answer something unrelated; such a value is never valid here.
bool non_finite_word(const char* a) {
  std::string s(a);
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) s.erase(0, 1);
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s == "inf" || s == "infinity" || s == "nan";
}

/// The first word that is neither an option nor the value of a global
/// option: the subcommand the user meant (CLI11 would only say that one is
/// required).
const char* subcommand_word(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--domain" || a == "--timeout") {
      ++i;
      continue;
    }
    if (!a.empty() && a[0] == '-') continue;
    return argv[i];
  }
  return nullptr;
}

}  // namespace

std::string fmt_bound(const char* what, double hi) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%s (0..%g)", what, hi);
  return buf;
}

/// The keys of `gptctl set`: the core's operator table and the bridge's own.
std::string set_keys_help() {
  std::string h;
  for (const auto& p : gpt::core::kOperatorParams) {
    const gpt::core::Bound& b = p.bound;
    char buf[160];
    if (p.hi_is_force_limit) {
      std::snprintf(buf, sizeof buf, "%s (%s, 0..the daemon's max_force_N)", p.name, p.unit);
    } else {
      std::snprintf(buf, sizeof buf, "%s (%s, %s%g..%g%s)", p.name, p.unit, b.lo_open ? "(" : "", b.lo, b.hi,
                    b.hi_open ? ")" : "");
    }
    h += (h.empty() ? "" : " | ") + std::string(buf);
  }
  return h + " | telemetry_rate_Hz (Hz, 1..the control rate)";
}


int main(int argc, char** argv) {
  CLI::App app{"gptctl — operator console for gptd (DDS). Exit: 0 accepted, 1 rejected, 2 usage, 3 no daemon/timeout"};
  app.require_subcommand(1);
  Options o;
  o.domain = default_domain();
  app.add_option("--domain", o.domain, "DDS domain id (default $GPT_DDS_DOMAIN or 0)")->check(CLI::Range(0u, 230u));
  app.add_flag("--json", o.json, "machine-readable output (one JSON object per line)");
  app.add_option("--timeout", o.timeout_s, "seconds to wait for the daemon and its acknowledgement")
      ->check(kFinite)
      ->check(CLI::PositiveNumber);

  auto* status = app.add_subcommand("status", "print the daemon's status");

  auto* start = app.add_subcommand("start", "start a trial (Idle -> Non-Resisting)");
  int subject = 0;
  double force_N = NAN, percent = NAN, baseline_N = NAN;
  start->add_option("--subject", subject, "subject number")->required()->check(CLI::NonNegativeNumber);
  auto* f_opt = start->add_option("--force-N", force_N, "resistance force, N")->check(kFinite);
  auto* p_opt = start->add_option("--percent-bl", percent, "resistance in % of the baseline force")->check(kFinite);
  auto* b_opt = start->add_option("--baseline-N", baseline_N, "baseline force for --percent-bl, N")->check(kFinite);
  f_opt->excludes(p_opt)->excludes(b_opt);
  p_opt->needs(b_opt);
  b_opt->needs(p_opt);
  // Force-display profile (§2.5): the haptic element of this Start; numbering of
  // core::HapticKind / gpt.idl Command.haptic. Bounds: the core's command check
  // (gpt/core/command_check.hpp); a GPT daemon ignores them.
  std::string haptic = "free-space";
  double stiffness_N_m = 0.0, damping_Ns_m = 0.0;
  start->add_option("--haptic", haptic, "force display: haptic element (default free-space)")
      ->check(CLI::IsMember({"free-space", "constant-force", "spring", "damper"}));
  start->add_option("--stiffness-N-m", stiffness_N_m,
                    fmt_bound("force display: spring stiffness k, N/m", gpt::core::kStiffnessMax_N_m))
      ->check(kFinite);
  start->add_option("--damping-Ns-m", damping_Ns_m,
                    fmt_bound("force display: damper coefficient c, N*s/m", gpt::core::kDampingMax_Ns_m))
      ->check(kFinite);

  auto* stop = app.add_subcommand("stop", "stop the trial / reel (-> Idle; the trial is saved)");
  auto* reel = app.add_subcommand("reel", "reel the cable in (Idle -> Reeling)");
  auto* manual = app.add_subcommand("manual-reel", "manual reel: start | stop");
  std::string manual_what;
  manual->add_option("what", manual_what, "start or stop")->required()->check(CLI::IsMember({"start", "stop"}));

  auto* set = app.add_subcommand("set", "set a parameter");
  std::string key;
  double value = NAN;
  set->add_option("key", key, set_keys_help())->required();
  set->add_option("value", value, "new value (SI units of the key)")->required()->check(kFinite);

  auto* monitor = app.add_subcommand("monitor", "live panel of the daemon's telemetry (--json: one object per sample)");
  long count = 0;
  double duration_s = 0;
  monitor->add_option("--count", count, "stop after N samples");
  monitor->add_option("--duration", duration_s, "stop after S seconds")->check(kFinite);

  auto* events = app.add_subcommand("events", "print recent events (transient-local history)");
  bool follow = false;
  double ev_duration_s = 0;
  events->add_flag("--follow,-f", follow, "keep printing new events");
  events->add_option("--duration", ev_duration_s, "stop after S seconds")->check(kFinite);

  for (int i = 1; i < argc; ++i) {
    if (non_finite_word(argv[i])) {
      std::fprintf(stderr, "gptctl: '%s': not a finite number\n", argv[i]);
      return kUsage;
    }
  }
  if (const char* word = subcommand_word(argc, argv)) {
    bool known = false;
    std::string names;
    for (const CLI::App* s : app.get_subcommands({})) {
      known = known || s->get_name() == word;
      names += (names.empty() ? "" : ", ") + s->get_name();
    }
    if (!known) {
      std::fprintf(stderr, "gptctl: unknown subcommand '%s' (one of: %s; --help)\n", word, names.c_str());
      return kUsage;
    }
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    (void)app.exit(e);
    return kUsage;
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  try {
    if (*status) return run_status(o);
    if (*monitor) return run_monitor(o, count, duration_s);
    if (*events) return run_events(o, follow, ev_duration_s);

    gpt_dds_Command c{};
    if (*start) {
      c.kind = 1;
      c.subject = subject;
      if (!std::isnan(percent)) {
        c.force_N = percent / 100.0 * baseline_N;  // Table 3.1: force = % BL × baseline
      } else if (!std::isnan(force_N)) {
        c.force_N = force_N;
      } else {
        std::fprintf(stderr, "gptctl start: give --force-N or --percent-bl with --baseline-N\n");
        return kUsage;
      }
      c.haptic = haptic == "constant-force" ? 1 : haptic == "spring" ? 2 : haptic == "damper" ? 3 : 0;
      c.stiffness_N_m = stiffness_N_m;
      c.damping_Ns_m = damping_Ns_m;
    } else if (*stop) {
      c.kind = 2;
    } else if (*reel) {
      c.kind = 3;
    } else if (*manual) {
      c.kind = manual_what == "start" ? 4 : 5;
    } else if (*set) {
      const auto id = gpt::dds::param_from_key(key);
      if (!id) {
        std::fprintf(stderr, "gptctl set: unknown key '%s'\n", key.c_str());
        return kUsage;
      }
      c.kind = 6;
      c.param = *id;
      c.value = value;
    }
    return run_command(o, c);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gptctl: %s\n", e.what());
    return kNoDaemon;
  }
}
