// gpt-record — a DDS subscriber that writes gptd's telemetry and events to
// CSV on any machine (docs/dds.md). The telemetry file starts with exactly
// the daemon's own trial-CSV columns, written by the same code
// (gpt/recording/schema.hpp; docs/recording.md), followed by columns only
// DDS has (tick, trial, loop statistics, ...). The truth columns are written
// when the first sample carries ground truth. Telemetry is best-effort and
// decimated (the daemon's telemetry_rate_Hz): gaps show as tick jumps; the
// daemon's own recording has every tick.
#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <string>

#include "gpt/dds/client.hpp"
#include "gpt/dds/names.hpp"
#include "gpt/recording/schema.hpp"

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

constexpr const char* kExtra =
    ",tick,trial,link_ok,limits,flags,subject,trial_force_N,latency_p99_s,exec_p99_s,overruns,missed_cycles,"
    "degraded,telemetry_drops";

/// A telemetry sample as a row of the trial CSV.
gpt::recording::Row to_row(const gpt_dds_Telemetry& t) {
  gpt::recording::Row r;
  r.t_s = t.t_s;
  r.state = t.state;
  r.r_stance = t.r_stance ? 1 : 0;
  r.ur_stance = t.ur_stance ? 1 : 0;
  r.switches = t.switches;
  r.link_age_s = t.link_age_s;
  r.theta_rad = t.theta_rad;
  r.omega_rad_s = t.omega_rad_s;
  r.force_des_N = t.force_des_N;
  r.brake_cmd_A = t.brake_cmd_A;
  r.motor_cmd_A = t.motor_cmd_A;
  r.faults = t.faults;
  r.load_cell_N = (t.sensors & 1) != 0 ? t.load_cell_N : gpt::recording::kNoValue;
  r.sonar_m = (t.sensors & 2) != 0 ? t.sonar_m : gpt::recording::kNoValue;
  r.encoder_counts = (t.sensors & 4) != 0 ? t.encoder_counts : gpt::recording::kAbsent;
  r.walking_angle_rad = t.walking_angle_rad;
  r.haptic = t.haptic >= 0 ? t.haptic : gpt::recording::kAbsent;
  r.dev_frames = t.dev_frames;
  r.dev_bad_frames = t.dev_bad_frames;
  r.dev_gaps = t.dev_gaps;
  r.dev_reconnects = t.dev_reconnects;
  r.true_r_contact = t.true_r_contact ? 1 : 0;
  r.true_ur_contact = t.true_ur_contact ? 1 : 0;
  r.true_tension_N = t.true_tension_N;
  r.true_pelvis_x_m = t.true_pelvis_x_m;
  r.true_pelvis_v_m_s = t.true_pelvis_v_m_s;
  r.true_grf_r_N = t.true_grf_r_N;
  r.true_grf_ur_N = t.true_grf_ur_N;
  r.true_brake_torque_Nm = t.true_brake_torque_Nm;
  r.true_motor_torque_Nm = t.true_motor_torque_Nm;
  return r;
}

void write_row(std::FILE* f, const gpt_dds_Telemetry& t, bool sim) {
  char buf[gpt::recording::kMaxRowBytes];
  std::size_t n = gpt::recording::format_row(to_row(t), sim, buf, sizeof buf);
  if (n > 0 && buf[n - 1] == '\n') --n;  // the DDS-only columns follow on the same line
  std::fwrite(buf, 1, n, f);
  std::fprintf(f, ",%llu,%u,%d,%u,%u,%d,%.6f,%.6e,%.6e,%llu,%llu,%d,%llu\n", static_cast<unsigned long long>(t.tick),
               t.trial, t.link_ok ? 1 : 0, t.limits, t.flags, t.subject, t.trial_force_N, t.latency_p99_s,
               t.exec_p99_s, static_cast<unsigned long long>(t.overruns),
               static_cast<unsigned long long>(t.missed_cycles), t.degraded ? 1 : 0,
               static_cast<unsigned long long>(t.telemetry_drops));
}

/// CSV field: quoted, inner quotes doubled.
std::string csv_text(const char* s) {
  std::string o = "\"";
  for (const char* p = s; *p; ++p) {
    if (*p == '"') o += '"';
    o += *p;
  }
  return o + "\"";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gpt-record — write gptd telemetry and events (DDS) to CSV"};
  unsigned domain = 0;
  if (const char* e = std::getenv("GPT_DDS_DOMAIN")) domain = static_cast<unsigned>(std::strtoul(e, nullptr, 10));
  std::string tel_path = "telemetry.csv", ev_path = "events.csv";
  double duration_s = 0, timeout_s = 0;
  long count = 0;
  app.add_option("--domain", domain, "DDS domain id (default $GPT_DDS_DOMAIN or 0)")->check(CLI::Range(0u, 230u));
  app.add_option("--telemetry", tel_path, "telemetry CSV file ('' = none)");
  app.add_option("--events", ev_path, "events CSV file ('' = none)");
  app.add_option("--duration", duration_s, "stop after S seconds (default: until SIGINT/SIGTERM)");
  app.add_option("--count", count, "stop after N telemetry rows");
  app.add_option("--timeout", timeout_s, "exit 3 if no telemetry/events arrive within S seconds (0 = wait forever)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    (void)app.exit(e);
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  std::FILE* tf = nullptr;
  std::FILE* ef = nullptr;
  if (!tel_path.empty() && (tf = std::fopen(tel_path.c_str(), "w")) == nullptr) {
    std::perror(tel_path.c_str());
    return 2;
  }
  if (!ev_path.empty() && (ef = std::fopen(ev_path.c_str(), "w")) == nullptr) {
    std::perror(ev_path.c_str());
    return 2;
  }
  if (ef) std::fprintf(ef, "t_s,daemon_id,id,kind,side,a,b,bits,trial,sender,seq,text\n");

  int rc = 0;
  try {
    gpt::dds::Client cl(domain, (tf ? gpt::dds::kClientTelemetry : 0u) | (ef ? gpt::dds::kClientEvents : 0u));
    const auto t0 = std::chrono::steady_clock::now();
    auto last_rx = t0;
    bool header = false, sim = false;
    long rows = 0;
    while (!g_stop.load()) {
      bool any = false;
      if (tf) {
        for (const auto& t : cl.take_telemetry(4096, ef ? 0.02 : 0.1)) {
          if (!header) {
            sim = t.truth_valid;
            std::fprintf(tf, "%s%s\n", gpt::recording::header(sim).c_str(), kExtra);
            header = true;
          }
          write_row(tf, t, sim);
          any = true;
          ++rows;
          if (count > 0 && rows >= count) break;
        }
      }
      if (ef) {
        for (const auto& e : cl.take_events(tf ? 0.0 : 0.1)) {
          std::fprintf(ef, "%.6f,%s,%llu,%s,%u,%u,%u,%u,%u,%s,%u,%s\n", e.t_s, e.daemon_id,
                       static_cast<unsigned long long>(e.id), gpt::dds::event_kind_name(e.kind), e.side, e.a, e.b,
                       e.bits, e.trial, csv_text(e.sender).c_str(), e.seq, csv_text(e.text).c_str());
          any = true;
        }
      }
      const auto now = std::chrono::steady_clock::now();
      if (any) {
        last_rx = now;
        if (tf) std::fflush(tf);
        if (ef) std::fflush(ef);
      }
      if (count > 0 && rows >= count) break;
      if (duration_s > 0 && std::chrono::duration<double>(now - t0).count() >= duration_s) break;
      if (timeout_s > 0 && std::chrono::duration<double>(now - last_rx).count() > timeout_s) {
        std::fprintf(stderr, "gpt-record: nothing received for %g s on domain %u\n", timeout_s, domain);
        rc = 3;
        break;
      }
    }
    if (tf && !header) std::fprintf(tf, "%s%s\n", gpt::recording::header(false).c_str(), kExtra);
    std::fprintf(stderr, "gpt-record: %ld telemetry rows\n", rows);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gpt-record: %s\n", e.what());
    rc = 3;
  }
  if (tf) std::fclose(tf);
  if (ef) std::fclose(ef);
  return rc;
}
