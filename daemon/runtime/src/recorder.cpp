#include "gpt/runtime/recorder.hpp"

#include "gpt/recording/schema.hpp"
#include "gpt/runtime/durable_file.hpp"
#include "gpt/yamlcheck/emit.hpp"

#include <fcntl.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cerrno>
#include <cinttypes>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <ctime>
#include <filesystem>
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
  for (const core::FaultInfo& f : core::kFaults) {
    if ((m & f.bit) != 0) {
      if (!s.empty()) s += ",";
      s += f.name;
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
// The canonical YAML (config::to_yaml, plant::to_yaml) embedded as a mapping,
// its quoted text kept quoted (yamlcheck::emit_node).
void emit_embedded(YAML::Emitter& y, const char* key, const std::string& text) {
  y << YAML::Key << key << YAML::Value;
  try {
    yamlcheck::emit_node(y, YAML::Load(text));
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
  r.dev_frames = s.devices.frames;
  r.dev_bad_frames = s.devices.bad_frames;
  r.dev_gaps = s.devices.gaps;
  r.dev_reconnects = s.devices.reconnects;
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
  LineFile csv;                       ///< open while the trial records
  std::unique_ptr<ReplaceFile> yaml;  ///< holds the reservation for the final yaml
  bool failed = false;
  std::string fail_reason;
  double fail_t_s = 0.0;
  std::uint64_t rows_on_file() const noexcept { return csv.lines_written() > 0 ? csv.lines_written() - 1 : 0; }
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

std::size_t row_bytes_estimate(bool sim) noexcept {
  // A t_s of up to 99999 s and reals of a few digits before the point take
  // 9..12 characters with the comma ("%.6f"); 16 per column leaves room.
  std::size_t n = 0;
  for (const recording::Column& c : recording::columns())
    if (!c.sim_only || sim) ++n;
  return 16 * n;
}

namespace {

/// Start-up check: the directory takes a file that is written, synced and
/// removed. Root bypasses permission bits, so access(2) would not tell.
void probe_writable(const std::string& dir) {
  const std::string probe = (fs::path(dir) / (".gptd-write-probe-" + std::to_string(::getpid()))).string();
  const int fd = ::open(probe.c_str(), O_CREAT | O_EXCL | O_WRONLY | O_CLOEXEC, 0600);
  if (fd < 0) {
    throw std::runtime_error("recording directory '" + dir + "' is not writable: " + std::strerror(errno));
  }
  const char byte = '\n';
  int err = 0;
  if (::write(fd, &byte, 1) != 1) err = errno != 0 ? errno : ENOSPC;
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  ::unlink(probe.c_str());
  if (err != 0) {
    throw std::runtime_error("recording directory '" + dir + "' is not writable: " + std::strerror(err));
  }
}

void check_free_space(const std::string& dir, double min_free_s, double period_s, bool sim) {
  if (!(min_free_s > 0.0)) return;
  struct statvfs v {};
  if (::statvfs(dir.c_str(), &v) != 0) {
    throw std::runtime_error("recording directory '" + dir + "': cannot read its free space: " +
                             std::strerror(errno));
  }
  const double free_B = static_cast<double>(v.f_bavail) * static_cast<double>(v.f_frsize);
  const double need_B = min_free_s / period_s * static_cast<double>(row_bytes_estimate(sim));
  if (free_B < need_B) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "recording directory '%s' has %.1f MiB free, less than the %.1f MiB that %.0f s of recording "
                  "need (%.0f Hz, about %zu bytes a row; daemon.record_min_free_min)",
                  dir.c_str(), free_B / 1048576.0, need_B / 1048576.0, min_free_s, 1.0 / period_s,
                  row_bytes_estimate(sim));
    throw std::runtime_error(buf);
  }
}

/// trial-NNNN.yaml.tmp: a final yaml's reservation, left only by a process
/// that was killed during a trial (never data: the trial's yaml says
/// `status: recording`).
void remove_stale_temporaries(const std::string& dir) {
  std::error_code ec;
  for (const auto& ent : fs::directory_iterator(dir, ec)) {
    const std::string name = ent.path().filename().string();
    if (name.rfind("trial-", 0) == 0 && name.size() > 9 && name.ends_with(".yaml.tmp") && ent.is_regular_file(ec)) {
      std::error_code rm;
      fs::remove(ent.path(), rm);
      if (!rm) spdlog::warn("recorder: removed {} left by an earlier run", ent.path().string());
    }
  }
}

}  // namespace

Recorder::Recorder(TelemetryRing& ring, RecorderMeta meta) : ring_(ring), meta_(std::move(meta)) {
  if (!meta_.dir.empty()) {
    std::error_code ec;
    fs::create_directories(meta_.dir, ec);
    if (!fs::is_directory(meta_.dir)) {
      throw std::runtime_error("cannot create recording directory '" + meta_.dir + "': " + ec.message());
    }
    probe_writable(meta_.dir);
    check_free_space(meta_.dir, meta_.min_free_s, meta_.period_s, meta_.sim);
    remove_stale_temporaries(meta_.dir);
    next_number_ = highest_trial_number(meta_.dir) + 1;
  }
}

Recorder::~Recorder() { delete trial_; }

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
        if (!trial_->failed && !trial_->csv.flush()) fail_trial(trial_->csv.error(), last_.t_s);
        trial_->last_flush = now;
        trial_->dirty = false;
      }
    }
    if (!any) {
      if (producer_done.load(std::memory_order_acquire) && ring_.empty()) break;
      // Virtual time: the loop waits for this thread when the ring is full,
      // so a short nap keeps it from idling (a small ring suffices).
      std::this_thread::sleep_for(meta_.fast ? std::chrono::microseconds(500) : std::chrono::microseconds(2000));
    }
  }
  if (trial_ != nullptr) end_trial(last_);  // producer ended without closing: finalise anyway
}

void Recorder::consume(const TelemetrySample& s) {
  ++samples_;
  if (meta_.on_sample) meta_.on_sample(s);
  log_events(s);
  if ((s.flags & kSampleTrialBegin) != 0 && trial_ == nullptr) begin_trial(s);
  if (trial_ != nullptr && s.in_trial()) {
    Trial& t = *trial_;
    if (t.csv.is_open() && !t.failed) {
      char row[recording::kMaxRowBytes];
      const int n = format_csv_row(s, meta_.sim, row, sizeof row);
      if (!t.csv.append(row, static_cast<std::size_t>(n))) fail_trial(t.csv.error(), s.t_s);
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
        if (e.seq != 0) {
          char names[64];
          core::switch_names(static_cast<std::uint16_t>(e.seq), names, sizeof names);
          spdlog::warn("t={:.3f} s fault raised: {} (switches {})", s.t_s, fault_names(e.bits), names);
        } else {
          spdlog::warn("t={:.3f} s fault raised: {}", s.t_s, fault_names(e.bits));
        }
        break;
      case core::EventKind::kFaultCleared:
        spdlog::info("t={:.3f} s fault cleared: {}", s.t_s, fault_names(e.bits));
        break;
      case core::EventKind::kWarning:
        spdlog::warn("t={:.3f} s warning: {} ({:.2f} N)", s.t_s, core::warning_words(e.a),
                     static_cast<double>(e.bits) / 1000.0);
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
    t.yaml = std::make_unique<ReplaceFile>(t.yaml_path);
    const std::string h = csv_header(meta_.sim) + "\n";
    if (!t.csv.create(t.csv_path) || !t.csv.append(h.data(), h.size()) || !t.csv.flush()) {
      fail_trial(t.csv.error(), s.t_s);
    } else {
      const std::string y = trial_yaml("recording", "");
      // The final yaml is written into space taken now, so that a disk that
      // fills up during the trial cannot keep it from saying what happened.
      if (!t.yaml->commit(y) || !t.yaml->reserve(std::max<std::size_t>(std::size_t{64} << 10, 4 * y.size()))) {
        fail_trial(t.yaml->error(), s.t_s);
      } else if (meta_.on_trial) {
        meta_.on_trial(false, t.number, t.csv_path, s.t_s);
      }
    }
  }
  spdlog::info("t={:.3f} s trial {} started (subject {}, force {:.1f} N){}{}", s.t_s, t.number, s.op.subject,
               s.op.force_N, t.csv.is_open() && !t.failed ? ": recording to " : "",
               t.csv.is_open() && !t.failed ? t.csv_path : "");
}

void Recorder::fail_trial(const std::string& reason, double t_s) {
  Trial& t = *trial_;
  if (t.failed) return;
  t.failed = true;
  t.fail_reason = reason;
  t.fail_t_s = t_s;
  if (error_.empty()) error_ = reason;
  spdlog::error("t={:.3f} s trial {}: RECORDING FAILED: {} ({} rows on file; the rest of this trial is not recorded)",
                t_s, t.number, reason, t.rows_on_file());
  if (meta_.on_trial_failed) meta_.on_trial_failed(t.number, t.csv_path, reason, t_s);
}

void Recorder::end_trial(const TelemetrySample& s) {
  Trial& t = *trial_;
  t.last = s;
  if (!meta_.fast) t.end_utc = utc_now();
  const char* reason = trial_end_reason(s);
  bool saved = false;
  if (!meta_.dir.empty()) {
    if (!t.failed && !t.csv.close()) fail_trial(t.csv.error(), s.t_s);
    if (t.failed) (void)t.csv.close();
    // An unreserved yaml (creation failed at Start) is still attempted: the
    // disk may have room again.
    if (t.yaml->commit(trial_yaml(t.failed ? "failed" : "complete", reason))) {
      saved = !t.failed;
    } else {
      const std::string why = "cannot write the final trial metadata: " + t.yaml->error();
      if (!t.failed) fail_trial(why, s.t_s);
      else spdlog::error("t={:.3f} s trial {}: {}", s.t_s, t.number, why);
    }
    if (saved && meta_.on_trial) meta_.on_trial(true, t.number, t.csv_path, s.t_s);
  }
  if (t.failed) {
    ++trials_failed_;
    spdlog::error("t={:.3f} s trial {} ended ({}) but its recording FAILED: {} of {} rows on file ({})", s.t_s,
                  t.number, reason, t.rows_on_file(), t.rows, t.fail_reason);
  } else {
    ++trials_completed_;
    spdlog::info("t={:.3f} s trial {} ended ({}): {} rows, {:.3f} s, max force_des {:.1f} N{}", s.t_s, t.number,
                 reason, t.rows, s.t_s - t.first.t_s, t.force_max_N, saved ? ", saved" : "");
  }
  delete trial_;
  trial_ = nullptr;
}

std::string Recorder::trial_yaml(const char* status, const char* end_reason) const {
  const Trial& t = *trial_;
  const bool complete = std::strcmp(status, "recording") != 0;  // complete or failed: the trial has ended
  YAML::Emitter y;
  y << YAML::BeginMap;
  y << YAML::Key << "format" << YAML::Value << "gptd-trial/1";
  y << YAML::Key << "status" << YAML::Value << status;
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
    if (t.failed) {
      y << YAML::Key << "failure" << YAML::Value << YAML::BeginMap;
      y << YAML::Key << "reason" << YAML::Value << YAML::DoubleQuoted << t.fail_reason;
      y << YAML::Key << "t_s" << YAML::Value << num(t.fail_t_s);
      y << YAML::Key << "rows_on_file" << YAML::Value << t.rows_on_file();
      y << YAML::EndMap;
    }

    y << YAML::Key << "summary" << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "duration_s" << YAML::Value << num(t.last.t_s - t.first.t_s);
    y << YAML::Key << "rows" << YAML::Value << t.rows_on_file();
    y << YAML::Key << "rows_lost" << YAML::Value << (t.rows - std::min(t.rows, t.rows_on_file()));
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
  // Quoted: a name like "123" or "true", or an all-digit digest, stays text for every reader.
  y << YAML::Key << "config_source" << YAML::Value;
  yamlcheck::emit_text(y, meta_.config_source);
  y << YAML::Key << "config_digest" << YAML::Value;
  yamlcheck::emit_text(y, meta_.config_digest);
  y << YAML::Key << "scenario_source" << YAML::Value;
  yamlcheck::emit_text(y, meta_.scenario_source);
  y << YAML::Key << "scenario_name" << YAML::Value;
  yamlcheck::emit_text(y, meta_.scenario_name);
  emit_embedded(y, "config", meta_.config_yaml);
  if (!meta_.scenario_yaml.empty()) emit_embedded(y, "scenario", meta_.scenario_yaml);
  y << YAML::EndMap;

  return std::string(y.c_str()) + "\n";
}

}  // namespace gpt::runtime
