#include "gpt/runtime/status_line.hpp"

#include <pthread.h>
#include <signal.h>
#include <spdlog/sinks/base_sink.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <mutex>

#include "gpt/panel/live_panel.hpp"

namespace gpt::runtime {

namespace {

/// The log pattern gptd's main sets (the panel sink formats the same way).
constexpr const char* kLogPattern = "[%H:%M:%S.%e] [%^%l%$] %v";

double mono_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// spdlog sink that prints each line above the live panel.
class PanelSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  PanelSink(panel::LivePanel& p, bool color) : panel_(p), color_(color) {}

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    spdlog::memory_buf_t buf;
    formatter_->format(msg, buf);
    std::string line(buf.data(), buf.size());
    if (color_ && msg.color_range_end > msg.color_range_start && msg.color_range_end <= line.size()) {
      static const char* const sgr[] = {"\x1b[37m", "\x1b[36m", "\x1b[32m", "\x1b[33m\x1b[1m",
                                        "\x1b[31m\x1b[1m", "\x1b[1m\x1b[41m", ""};
      const auto lvl = static_cast<std::size_t>(msg.level);
      line.insert(msg.color_range_end, "\x1b[0m");
      line.insert(msg.color_range_start, sgr[lvl < 7 ? lvl : 6]);
    }
    panel_.log_line(line);
  }
  void flush_() override {}

 private:
  panel::LivePanel& panel_;
  bool color_;
};

}  // namespace

panel::PanelValues panel_values(const TelemetrySample& s, const RunSummary::Live* live, double spool_radius_m) {
  panel::PanelValues v;
  v.source = "gptd";
  v.have_sample = true;
  v.t_s = s.t_s;
  v.state = static_cast<int>(s.state);
  v.calibrating = (s.flags & kSampleCalibrating) != 0;
  v.r_stance = s.r_on;
  v.ur_stance = s.ur_on;
  v.link_ok = s.link_ok || s.state == core::State::kIdle;  // Idle: no trial, no radio needed
  v.sim = s.truth.valid;
  v.fast = (s.flags & kSampleFastMode) != 0;
  v.trial = s.trial;
  v.in_trial = s.in_trial();
  v.force_set_N = s.op.force_N;
  v.force_asked_N = s.force_des_N;
  v.force_made_valid = s.truth.valid;
  v.force_made_N = s.truth.tension_N;
  v.force_made_source = "true";
  if (s.truth.valid) {
    v.speed_valid = true;
    v.speed_m_s = s.truth.pelvis_v_m_s;
  } else if (spool_radius_m > 0.0) {
    v.speed_valid = true;
    v.speed_m_s = s.omega_rad_s * spool_radius_m;  // cable pay-out speed
  }
  v.brake_A = s.brake_cmd_A;
  v.motor_A = s.motor_cmd_A;
  v.latency_p99_s = s.loop.latency.p99_s;
  v.overruns = s.loop.overruns;
  v.degraded = s.degraded();
  v.faults = s.faults;
  if (live != nullptr) {
    if (live->in_trial && live->daemon_trial == s.trial) v.trial_elapsed_s = s.t_s - live->trial_start_t_s;
    v.steps_resisted = live->steps_resisted;
    v.last_notice = live->notice;
    v.last_notice_t_s = live->notice_t_s;
    v.last_notice_is_fault = live->notice_is_fault;
    v.recording_error = live->recording_error;
  }
  return v;
}

std::string format_status_line(const TelemetrySample& s) { return panel::render_plain(panel_values(s, nullptr, 0.0)); }

StatusLine::StatusLine(TelemetryRing& ring, bool enabled) : StatusLine(ring, enabled, Options{}) {}

StatusLine::StatusLine(TelemetryRing& ring, bool enabled, Options o) : ring_(ring), enabled_(enabled), opt_(o) {
  panel::LivePanel::Options po;
  po.fd = 2;
  po.plain_interval_s = 1.0;
  panel_ = std::make_unique<panel::LivePanel>(po);
  if (enabled_ && opt_.route_logs && panel_->interactive()) {
    auto logger = spdlog::default_logger();
    for (const auto& k : logger->sinks()) saved_sinks_.push_back(k);
    auto sink = std::make_shared<PanelSink>(*panel_, panel_->color());
    sink->set_pattern(kLogPattern);
    logger->sinks().clear();
    logger->sinks().push_back(sink);
    sinks_swapped_ = true;
  }
  // SIGWINCH (terminal resized) goes to the status thread only: the calling
  // thread blocks it before it starts the others (the control thread among
  // them), and the status thread unblocks it.
  sigset_t winch;
  sigemptyset(&winch);
  sigaddset(&winch, SIGWINCH);
  if (enabled_ && panel_->interactive()) pthread_sigmask(SIG_BLOCK, &winch, nullptr);
  th_ = std::thread([this, winch] {
    pthread_sigmask(SIG_UNBLOCK, &winch, nullptr);
    run();
  });
}

StatusLine::~StatusLine() {
  stop();
  if (sinks_swapped_) {
    auto logger = spdlog::default_logger();
    logger->sinks().clear();
    for (const auto& k : saved_sinks_) logger->sinks().push_back(std::static_pointer_cast<spdlog::sinks::sink>(k));
    sinks_swapped_ = false;
  }
}

void StatusLine::stop() {
  stop_.store(true);
  if (th_.joinable()) th_.join();
}

panel::PanelValues StatusLine::values(const TelemetrySample& s) {
  RunSummary::Live live;
  if (opt_.summary != nullptr) live = opt_.summary->live();
  panel::PanelValues v = panel_values(s, opt_.summary != nullptr ? &live : nullptr, opt_.spool_radius_m);
  if (s.truth.valid) panel::push_trace(trace_, s.truth.tension_N);
  v.trace_N = trace_;
  return v;
}

void StatusLine::run() {
  TelemetrySample s;
  TelemetrySample latest;
  bool have = false;
  while (!stop_.load()) {
    if (enabled_ && have) panel_->show(values(latest), mono_s());
    // About 10 frames a second; a resize redraws at once. The ring is drained
    // every 5 ms so that in virtual time (--fast, far faster than real time)
    // it does not fill up and the frames show the newest samples.
    for (int i = 0; i < 20 && !stop_.load() && !panel::LivePanel::take_resize(); ++i) {
      while (ring_.try_pop(s)) {
        latest = s;
        have = true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  while (ring_.try_pop(s)) {
    latest = s;
    have = true;
  }
  if (enabled_ && have) panel_->finish(values(latest));
}

}  // namespace gpt::runtime
