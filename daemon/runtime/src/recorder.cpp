#include "gpt/runtime/recorder.hpp"

#include "gpt/recording/schema.hpp"

#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

namespace gpt::runtime {

namespace fs = std::filesystem;

namespace {


std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

/// Fixed, locale-independent number text for the YAML (deterministic).
std::string num(double v, int decimals = 6) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}
std::string sci(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6e", v);
  return buf;
}

std::string fault_names(std::uint32_t m) {
  std::string s;
  for (int b = 0; b < 32; ++b) {
    if (m & (1u << b)) {
      if (!s.empty()) s += ",";
      s += core::fault_name(1u << b);
    }
  }
  return s.empty() ? "none" : s;
}

void emit_summary(YAML::Emitter& y, const char* key, const StatsSummary& s) {
  y << YAML::Key << key << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "count" << YAML::Value << s.count;
  y << YAML::Key << "min_s" << YAML::Value << sci(s.min_s);
  y << YAML::Key << "mean_s" << YAML::Value << sci(s.mean_s);
  y << YAML::Key << "p50_s" << YAML::Value << sci(s.p50_s);
  y << YAML::Key << "p99_s" << YAML::Value << sci(s.p99_s);
  y << YAML::Key << "p999_s" << YAML::Value << sci(s.p999_s);
  y << YAML::Key << "max_s" << YAML::Value << sci(s.max_s);
  y << YAML::EndMap;
}

/// Embed canonical YAML text as a nested node (falls back to a literal block).
void emit_embedded(YAML::Emitter& y, const char* key, const std::string& text) {
  y << YAML::Key << key << YAML::Value;
  try {
    YAML::Node n = YAML::Load(text);
    y << n;
  } catch (const YAML::Exception&) {
    y << YAML::Literal << text;
  }
}

}  // namespace

std::string csv_header(bool sim) { return recording::header(sim); }

// [any thread]
recording::Row to_row(const TelemetrySample& s) noexcept {
  recording::Row r;
  r.t_s = s.t_s;
  r.state = static_cast<std::int64_t>(s.state);
  r.r_stance = s.r_on ? 1 : 0;
  r.ur_stance = s.ur_on ? 1 : 0;
  r.switches = s.switches;
  r.link_age_s = s.link_age_s;
  r.theta_rad = s.theta_rad;
  r.omega_rad_s = s.omega_rad_s;
  r.force_des_N = s.force_des_N;
  r.brake_cmd_A = s.brake_cmd_A;
  r.motor_cmd_A = s.motor_cmd_A;
  r.faults = s.faults;
  // A sensor that never delivered (stamp < 0) is absent, not zero.
  r.load_cell_N = s.frame.load_cell_stamp_s >= 0.0 ? s.frame.load_cell_N : recording::kNoValue;
  r.sonar_m = s.frame.sonar_stamp_s >= 0.0 ? s.frame.sonar_m : recording::kNoValue;
  r.encoder_counts = s.frame.encoder_stamp_s >= 0.0 ? s.frame.encoder_counts : recording::kAbsent;
  r.walking_angle_rad = s.op.walking_angle_rad;
  r.haptic = (s.flags & kSampleHaptic) != 0 ? static_cast<std::int64_t>(s.haptic) : recording::kAbsent;
  r.true_r_contact = s.truth.r_contact ? 1 : 0;
  r.true_ur_contact = s.truth.ur_contact ? 1 : 0;
  r.true_tension_N = s.truth.tension_N;
  r.true_pelvis_x_m = s.truth.pelvis_x_m;
  r.true_pelvis_v_m_s = s.truth.pelvis_v_m_s;
  r.true_grf_r_N = s.truth.grf_r_N;
  r.true_grf_ur_N = s.truth.grf_ur_N;
  r.true_brake_torque_Nm = s.truth.brake_torque_Nm;
  r.true_motor_torque_Nm = s.truth.motor_torque_Nm;
  return r;
}

// [any thread] fixed formats: byte-identical output for identical samples.
int format_csv_row(const TelemetrySample& s, bool sim, char* buf, int len) noexcept {
  return static_cast<int>(recording::format_row(to_row(s), sim, buf, static_cast<std::size_t>(len)));
}

unsigned highest_trial_number(const std::string& dir) {
  unsigned best = 0;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  for (const auto& ent : fs::directory_iterator(dir, ec)) {
    const std::string name = ent.path().filename().string();
    // trial-NNNN.csv / trial-NNNN.yaml (NNNN: one or more digits)
    if (name.rfind("trial-", 0) != 0) continue;
    std::size_t i = 6;
    unsigned v = 0;
    bool digits = false;
    while (i < name.size() && name[i] >= '0' && name[i] <= '9') {
      v = v * 10u + static_cast<unsigned>(name[i] - '0');
      ++i;
      digits = true;
    }
    if (!digits) continue;
    const std::string rest = name.substr(i);
    if (rest == ".csv" || rest == ".yaml") best = std::max(best, v);
  }
  return best;
}

struct Recorder::Trial {
  unsigned number = 0;
  std::string csv_path, yaml_path;
  std::FILE* csv = nullptr;
  TelemetrySample first{};
  TelemetrySample last{};
  std::string start_utc, end_utc;
  std::uint64_t rows = 0;
  double force_sum_N = 0.0, force_max_N = 0.0;
  std::uint64_t resisting_ticks = 0, brake_on_ticks = 0;
  double brake_max_A = 0.0;
  std::uint32_t faults_seen = 0;
  std::uint64_t heel_strikes[2] = {0, 0}, toe_offs[2] = {0, 0};
  std::uint64_t accepted = 0, rejected = 0, state_changes = 0;
  std::chrono::steady_clock::time_point last_flush;
  bool dirty = false;
};

Recorder::Recorder(TelemetryRing& ring, RecorderMeta meta) : ring_(ring), meta_(std::move(meta)) {
  if (!meta_.dir.empty()) {
    std::error_code ec;
    fs::create_directories(meta_.dir, ec);
    if (!fs::is_directory(meta_.dir)) {
      throw std::runtime_error("cannot create recording directory '" + meta_.dir + "': " + ec.message());
    }
    next_number_ = highest_trial_number(meta_.dir) + 1;
  }
}

Recorder::~Recorder() {
  if (trial_ != nullptr) {
    if (trial_->csv != nullptr) std::fclose(trial_->csv);
    delete trial_;
  }
}

void Recorder::run(const std::atomic<bool>& producer_done) {
  TelemetrySample s;
  for (;;) {
    bool any = false;
    // Drain in bounded batches so flushing stays timely under load.
    for (int i = 0; i < 4096 && ring_.try_pop(s); ++i) {
      consume(s);
      any = true;
    }
    if (trial_ != nullptr && trial_->dirty) {
      const auto now = std::chrono::steady_clock::now();
      if (!any || now - trial_->last_flush >= std::chrono::duration<double>(meta_.flush_interval_s)) {
        std::fflush(trial_->csv);
        trial_->last_flush = now;
        trial_->dirty = false;
      }
    }
    if (!any) {
      if (producer_done.load(std::memory_order_acquire) && ring_.empty()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  if (trial_ != nullptr) end_trial(last_);  // producer ended without closing: finalise anyway
}

void Recorder::consume(const TelemetrySample& s) {
  ++samples_;
  log_events(s);
  if ((s.flags & kSampleTrialBegin) != 0 && trial_ == nullptr) begin_trial(s);
  if (trial_ != nullptr && s.in_trial()) {
    Trial& t = *trial_;
    if (t.csv != nullptr) {
      char row[recording::kMaxRowBytes];
      const int n = format_csv_row(s, meta_.sim, row, sizeof row);
      if (std::fwrite(row, 1, static_cast<std::size_t>(n), t.csv) != static_cast<std::size_t>(n) && error_.empty()) {
        error_ = "write failed: " + t.csv_path;
        spdlog::error("recorder: {}", error_);
      }
      t.dirty = true;
    }
    ++t.rows;
    t.force_sum_N += s.force_des_N;
    t.force_max_N = std::max(t.force_max_N, s.force_des_N);
    t.brake_max_A = std::max(t.brake_max_A, s.brake_cmd_A);
    if (s.state == core::State::kResisting || s.state == core::State::kResistingTimer) ++t.resisting_ticks;
    if (s.brake_cmd_A > 0.0) ++t.brake_on_ticks;
    t.faults_seen |= s.faults;
    for (int i = 0; i < s.n_events; ++i) {
      const core::Event& e = s.events[i];
      const int side = e.side == core::Side::kResisted ? 0 : 1;
      if (e.kind == core::EventKind::kHeelStrike) ++t.heel_strikes[side];
      if (e.kind == core::EventKind::kToeOff) ++t.toe_offs[side];
      if (e.kind == core::EventKind::kCommandAccepted) ++t.accepted;
      if (e.kind == core::EventKind::kCommandRejected) ++t.rejected;
      if (e.kind == core::EventKind::kStateChanged) ++t.state_changes;
    }
    t.last = s;
    if ((s.flags & kSampleTrialEnd) != 0) end_trial(s);
  }
  last_ = s;
}

void Recorder::log_events(const TelemetrySample& s) {
  for (int i = 0; i < s.n_events; ++i) {
    const core::Event& e = s.events[i];
    switch (e.kind) {
      case core::EventKind::kStateChanged:
        if (e.bits != core::kReasonNone) {
          spdlog::warn("t={:.3f} s state {} -> {} ({})", s.t_s, core::to_string(static_cast<core::State>(e.a)),
                       core::to_string(static_cast<core::State>(e.b)), core::transition_reason_name(e.bits));
        } else {
          spdlog::debug("t={:.3f} s state {} -> {}", s.t_s, core::to_string(static_cast<core::State>(e.a)),
                        core::to_string(static_cast<core::State>(e.b)));
        }
        break;
      case core::EventKind::kCommandAccepted:
        spdlog::info("t={:.3f} s command {} (seq {}) accepted", s.t_s,
                     core::to_string(static_cast<core::CommandKind>(e.a)), e.seq);
        break;
      case core::EventKind::kCommandRejected:
        spdlog::warn("t={:.3f} s command {} (seq {}) rejected: {}", s.t_s,
                     core::to_string(static_cast<core::CommandKind>(e.a)), e.seq,
                     core::to_string(static_cast<core::RejectReason>(e.b)));
        break;
      case core::EventKind::kFaultRaised:
        spdlog::warn("t={:.3f} s fault raised: {}", s.t_s, fault_names(e.bits));
        break;
      case core::EventKind::kFaultCleared:
        spdlog::info("t={:.3f} s fault cleared: {}", s.t_s, fault_names(e.bits));
        break;
      case core::EventKind::kHeelStrike:
      case core::EventKind::kToeOff:
        spdlog::trace("t={:.3f} s {} {}", e.t_s, e.side == core::Side::kResisted ? "R" : "UR",
                      e.kind == core::EventKind::kHeelStrike ? "heel strike" : "toe off");
        break;
    }
  }
  if (s.state != last_state_) {
    last_state_ = s.state;
  }
  if (s.events_dropped != 0) spdlog::warn("t={:.3f} s {} control events dropped", s.t_s, s.events_dropped);
}

void Recorder::begin_trial(const TelemetrySample& s) {
  trial_ = new Trial;
  Trial& t = *trial_;
  t.number = next_number_++;
  t.first = s;
  t.last = s;
  t.last_flush = std::chrono::steady_clock::now();
  if (!meta_.fast) t.start_utc = utc_now();
  if (!meta_.dir.empty()) {
    char name[32];
    std::snprintf(name, sizeof name, "trial-%04u", t.number);
    t.csv_path = (fs::path(meta_.dir) / (std::string(name) + ".csv")).string();
    t.yaml_path = (fs::path(meta_.dir) / (std::string(name) + ".yaml")).string();
    t.csv = std::fopen(t.csv_path.c_str(), "wx");  // never overwrite an existing trial
    if (t.csv == nullptr) {
      error_ = "cannot create " + t.csv_path;
      spdlog::error("recorder: {}", error_);
    } else {
      const std::string h = csv_header(meta_.sim) + "\n";
      std::fwrite(h.data(), 1, h.size(), t.csv);
      std::fflush(t.csv);
      files_.push_back(t.csv_path);
      files_.push_back(t.yaml_path);
      write_yaml(false, "");
      if (meta_.on_trial) meta_.on_trial(false, t.number, t.csv_path, s.t_s);
    }
  }
  spdlog::info("t={:.3f} s trial {} started (subject {}, force {:.1f} N){}{}", s.t_s, t.number, s.op.subject,
               s.op.force_N, t.csv ? ": recording to " : "", t.csv ? t.csv_path : "");
}

void Recorder::end_trial(const TelemetrySample& s) {
  Trial& t = *trial_;
  t.last = s;
  if (!meta_.fast) t.end_utc = utc_now();
  const char* reason = (s.flags & kSampleShutdown) ? "shutdown"
                       : (s.flags & kSampleFinal)  ? "end-of-run"
                       : (s.flags & kSampleTrialEnd) ? "stop"
                                                      : "recorder-end";
  if (t.csv != nullptr) {
    std::fflush(t.csv);
    std::fclose(t.csv);
    t.csv = nullptr;
    write_yaml(true, reason);
    if (meta_.on_trial) meta_.on_trial(true, t.number, t.csv_path, s.t_s);
  }
  ++trials_completed_;
  spdlog::info("t={:.3f} s trial {} ended ({}): {} rows, {:.3f} s, max force_des {:.1f} N", s.t_s, t.number, reason,
               t.rows, s.t_s - t.first.t_s, t.force_max_N);
  delete trial_;
  trial_ = nullptr;
}

void Recorder::write_yaml(bool complete, const char* end_reason) {
  const Trial& t = *trial_;
  YAML::Emitter y;
  y << YAML::BeginMap;
  y << YAML::Key << "format" << YAML::Value << "gptd-trial/1";
  y << YAML::Key << "status" << YAML::Value << (complete ? "complete" : "recording");
  y << YAML::Key << "trial" << YAML::Value << t.number;
  y << YAML::Key << "daemon_trial" << YAML::Value << t.first.trial;
  y << YAML::Key << "csv" << YAML::Value << fs::path(t.csv_path).filename().string();
  y << YAML::Key << "software_version" << YAML::Value << meta_.software_version;
  y << YAML::Key << "backend" << YAML::Value << meta_.backend;
  y << YAML::Key << "time_base" << YAML::Value << (meta_.fast ? "virtual" : "monotonic");
  y << YAML::Key << "control_period_s" << YAML::Value << num(meta_.period_s, 9);

  y << YAML::Key << "operator" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "subject" << YAML::Value << t.first.op.subject;
  for (const core::OperatorParamInfo& p : core::kOperatorParams) {
    y << YAML::Key << p.name << YAML::Value << num(t.first.op.*(p.field));
  }
  y << YAML::EndMap;

  y << YAML::Key << "start" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "t_s" << YAML::Value << num(t.first.t_s);
  y << YAML::Key << "tick" << YAML::Value << t.first.tick;
  if (!meta_.fast) y << YAML::Key << "utc" << YAML::Value << t.start_utc;
  y << YAML::EndMap;
  if (complete) {
    y << YAML::Key << "stop" << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "t_s" << YAML::Value << num(t.last.t_s);
    y << YAML::Key << "tick" << YAML::Value << t.last.tick;
    if (!meta_.fast) y << YAML::Key << "utc" << YAML::Value << t.end_utc;
    y << YAML::Key << "reason" << YAML::Value << end_reason;
    y << YAML::EndMap;

    y << YAML::Key << "summary" << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "duration_s" << YAML::Value << num(t.last.t_s - t.first.t_s);
    y << YAML::Key << "rows" << YAML::Value << t.rows;
    y << YAML::Key << "ticks" << YAML::Value << (t.last.tick - t.first.tick + 1);
    y << YAML::Key << "force_des_max_N" << YAML::Value << num(t.force_max_N);
    y << YAML::Key << "force_des_mean_N" << YAML::Value
      << num(t.rows ? t.force_sum_N / static_cast<double>(t.rows) : 0.0);
    y << YAML::Key << "resisting_time_s" << YAML::Value << num(static_cast<double>(t.resisting_ticks) * meta_.period_s);
    y << YAML::Key << "brake_on_time_s" << YAML::Value << num(static_cast<double>(t.brake_on_ticks) * meta_.period_s);
    y << YAML::Key << "brake_cmd_max_A" << YAML::Value << num(t.brake_max_A);
    y << YAML::Key << "heel_strikes_r" << YAML::Value << t.heel_strikes[0];
    y << YAML::Key << "heel_strikes_ur" << YAML::Value << t.heel_strikes[1];
    y << YAML::Key << "toe_offs_r" << YAML::Value << t.toe_offs[0];
    y << YAML::Key << "toe_offs_ur" << YAML::Value << t.toe_offs[1];
    y << YAML::Key << "state_changes" << YAML::Value << t.state_changes;
    y << YAML::Key << "commands_accepted" << YAML::Value << t.accepted;
    y << YAML::Key << "commands_rejected" << YAML::Value << t.rejected;
    y << YAML::Key << "faults_seen" << YAML::Value << t.faults_seen;
    y << YAML::Key << "faults_seen_names" << YAML::Value << fault_names(t.faults_seen);
    y << YAML::Key << "final_state" << YAML::Value << core::to_string(t.last.state);
    y << YAML::EndMap;

    y << YAML::Key << "loop" << YAML::Value << YAML::BeginMap;
    if (meta_.fast) {
      y << YAML::Key << "clock" << YAML::Value << "virtual";
      y << YAML::Key << "note" << YAML::Value
        << "virtual time (--fast): no wall-clock timing here so runs are byte-identical; see the log";
      y << YAML::Key << "overruns" << YAML::Value << 0;
      y << YAML::Key << "recorder_drops" << YAML::Value << 0;
    } else {
      y << YAML::Key << "clock" << YAML::Value << "CLOCK_MONOTONIC";
      y << YAML::Key << "degraded" << YAML::Value << t.last.degraded();
      y << YAML::Key << "overruns" << YAML::Value << (t.last.loop.overruns - t.first.loop.overruns);
      y << YAML::Key << "missed_cycles" << YAML::Value << (t.last.loop.missed_cycles - t.first.loop.missed_cycles);
      y << YAML::Key << "recorder_drops" << YAML::Value << (t.last.recorder_drops - t.first.recorder_drops);
      y << YAML::Key << "max_latency_run_s" << YAML::Value << sci(t.last.loop.max_latency_s);
      y << YAML::Key << "max_exec_run_s" << YAML::Value << sci(t.last.loop.max_exec_s);
      y << YAML::Key << "last_window" << YAML::Value << t.last.loop.window_index;
      emit_summary(y, "latency", t.last.loop.latency);
      emit_summary(y, "exec", t.last.loop.exec);
    }
    y << YAML::EndMap;
  }

  y << YAML::Key << "seed" << YAML::Value << meta_.seed;
  y << YAML::Key << "config_source" << YAML::Value << meta_.config_source;
  y << YAML::Key << "config_digest" << YAML::Value << meta_.config_digest;
  y << YAML::Key << "scenario_source" << YAML::Value << meta_.scenario_source;
  y << YAML::Key << "scenario_name" << YAML::Value << meta_.scenario_name;
  emit_embedded(y, "config", meta_.config_yaml);
  if (!meta_.scenario_yaml.empty()) emit_embedded(y, "scenario", meta_.scenario_yaml);
  y << YAML::EndMap;

  const std::string tmp = t.yaml_path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << y.c_str() << "\n";
    f.flush();
    if (!f) {
      error_ = "cannot write " + tmp;
      spdlog::error("recorder: {}", error_);
      return;
    }
  }
  std::error_code ec;
  fs::rename(tmp, t.yaml_path, ec);  // atomic replace (same directory)
  if (ec) {
    error_ = "cannot rename " + tmp + ": " + ec.message();
    spdlog::error("recorder: {}", error_);
  }
}

}  // namespace gpt::runtime
