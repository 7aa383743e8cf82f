#include "gpt/runtime/control_loop.hpp"

#include <sched.h>

#include <cmath>
#include <stdexcept>
#include <utility>

namespace gpt::runtime {

const char* to_string(LoopEnd e) noexcept {
  switch (e) {
    case LoopEnd::kRunning: return "running";
    case LoopEnd::kEndTime: return "end-time";
    case LoopEnd::kStopRequested: return "stop-requested";
    case LoopEnd::kBackendFailure: return "backend-failure";
  }
  return "unknown";
}

namespace {
std::uint64_t window_ticks(const LoopOptions& o) {
  const double n = std::round(o.stats_window_s / o.period_s);
  return n < 1.0 ? 1u : static_cast<std::uint64_t>(n);
}
}  // namespace

ControlLoop::ControlLoop(Backend& backend, core::Controller& controller, std::vector<ScriptEntry> script,
                         const LoopOptions& opt, TelemetryRing& recorder_ring, TelemetryRing* status_ring,
                         CommandMailbox* mailbox)
    : backend_(backend),
      ctl_(controller),
      script_(std::move(script)),
      opt_(opt),
      rec_ring_(recorder_ring),
      status_ring_(status_ring),
      mailbox_(mailbox),
      stats_(1) {
  if (!(opt_.period_s > 0.0) || !std::isfinite(opt_.period_s)) throw std::invalid_argument("period_s must be > 0");
  if (!(opt_.stats_window_s > 0.0)) throw std::invalid_argument("stats_window_s must be > 0");
  if (opt_.status_decimation == 0) opt_.status_decimation = 1;
  for (std::size_t i = 1; i < script_.size(); ++i) {
    if (script_[i].t_s < script_[i - 1].t_s) throw std::invalid_argument("script must be sorted by t_s");
  }
  stats_ = LoopStats(window_ticks(opt_));
  if (opt_.fast) opt_.rt.enable = false;  // a never-sleeping FIFO thread would starve the machine
}

void ControlLoop::add_telemetry_ring(TelemetryRing& ring) {
  if (n_extra_ >= kMaxExtraRings) throw std::length_error("ControlLoop: too many telemetry rings");
  extra_[n_extra_++] = &ring;
}

// [control thread]
void ControlLoop::publish(const TelemetrySample& s) noexcept {
  if (opt_.fast) {
    // Virtual time: the recording must be complete, so wait for the recorder.
    while (!rec_ring_.try_push(s)) sched_yield();
  } else {
    (void)rec_ring_.push_or_drop(s);
  }
  for (int i = 0; i < n_extra_; ++i) (void)extra_[i]->push_or_drop(s);
  if (status_ring_ != nullptr && (s.tick % opt_.status_decimation == 0 || (s.flags & kSampleFinal) != 0)) {
    (void)status_ring_->push_or_drop(s);
  }
}

// [control thread]
void ControlLoop::tick_once(double t_s, double latency_s) noexcept {
  (void)latency_s;
  TelemetrySample& s = sample_;
  const BackendStatus rs = backend_.read(t_s, frame_);

  // One command per step: the scenario script first (deterministic in
  // virtual time), then the operator mailbox.
  core::OperatorCommand cmd{};
  if (script_next_ < script_.size() && script_[script_next_].t_s <= t_s + 1e-9) {
    cmd = script_[script_next_++].cmd;
  } else if (mailbox_ != nullptr) {
    if (!mailbox_->poll(cmd)) cmd = core::OperatorCommand{};
  }

  const core::ControlOutput& out = ctl_.step(frame_, cmd, opt_.period_s);
  const ActuatorCommand act = ctl_.actuator_command();
  const BackendStatus ws = backend_.write(act);
  if (rs != BackendStatus::kOk || ws != BackendStatus::kOk) ++backend_errors_;

  // Trial bookkeeping and backend trial events (the plant's walker uses them).
  std::uint32_t flags = 0;
  for (int i = 0; i < out.n_events; ++i) {
    const core::Event& e = out.events[i];
    if (e.kind != core::EventKind::kCommandAccepted) continue;
    switch (static_cast<core::CommandKind>(e.a)) {
      case core::CommandKind::kStart:
        ++trial_;
        in_trial_ = true;
        flags |= kSampleTrialBegin;
        backend_.on_trial_event(TrialEvent::kStarted, t_s);
        break;
      case core::CommandKind::kStop:
        backend_.on_trial_event(TrialEvent::kStopped, t_s);
        break;
      case core::CommandKind::kReel:
      case core::CommandKind::kManualReelStart:
        reeling_ = true;
        backend_.on_trial_event(TrialEvent::kReelStarted, t_s);
        break;
      case core::CommandKind::kManualReelStop:
        break;  // the reel-stopped event follows from the state change below
      default:
        break;
    }
  }
  const bool reel_state = out.state == core::State::kReeling || out.state == core::State::kManualReel;
  if (reeling_ && !reel_state) {
    reeling_ = false;
    backend_.on_trial_event(TrialEvent::kReelStopped, t_s);
  }
  if (in_trial_) flags |= kSampleInTrial;
  if (in_trial_ && out.state == core::State::kIdle) {
    flags |= kSampleTrialEnd;
    in_trial_ = false;  // this Idle row closes the trial
  }
  if (rt_.degraded()) flags |= kSampleDegraded;
  if (opt_.fast) flags |= kSampleFastMode;
  if (rs != BackendStatus::kOk || ws != BackendStatus::kOk) flags |= kSampleBackendError;

  s.tick = tick_;
  s.t_s = t_s;
  s.state = out.state;
  s.r_on = out.gait.r_on;
  s.ur_on = out.gait.ur_on;
  s.link_ok = out.gait.link_ok;
  s.switches = out.switches;
  s.link_age_s = out.gait.link_age_s;
  s.theta_rad = out.theta_rad;
  s.omega_rad_s = out.omega_rad_s;
  s.force_des_N = out.force_des_N;
  s.brake_cmd_A = act.brake_current_A;
  s.motor_cmd_A = act.motor_current_A;
  s.faults = out.faults;
  s.limits = out.limits;
  s.read_status = rs;
  s.write_status = ws;
  const int n = out.n_events < core::kMaxEventsPerStep ? out.n_events : core::kMaxEventsPerStep;
  s.n_events = static_cast<std::uint8_t>(n);
  for (int i = 0; i < n; ++i) s.events[i] = out.events[i];
  s.events_dropped = out.events_dropped;
  s.flags = flags;
  s.trial = trial_;
  // The values in force (SetParam changes them), not the configured defaults.
  static_cast<core::OperatorSettings&>(s.op) = ctl_.operator_settings();
  s.op.subject = ctl_.trial_subject();
  s.loop = stats_.snapshot();
  s.recorder_drops = rec_ring_.dropped();
  (void)backend_.ground_truth(s.truth);
  publish(s);
  last_t_s_ = t_s;
}

// [control thread]
void ControlLoop::go_safe_and_publish_final(double t_s, bool shutdown) noexcept {
  const BackendStatus ws = backend_.write(ActuatorCommand{});  // brake 0, motor 0 first
  TelemetrySample& s = sample_;
  s.tick = tick_;
  s.t_s = t_s;
  s.brake_cmd_A = 0.0;
  s.motor_cmd_A = 0.0;
  s.force_des_N = 0.0;
  s.n_events = 0;
  s.events_dropped = 0;
  s.write_status = ws;
  std::uint32_t flags = kSampleFinal;
  if (shutdown) flags |= kSampleShutdown;
  if (rt_.degraded()) flags |= kSampleDegraded;
  if (opt_.fast) flags |= kSampleFastMode;
  if (in_trial_) flags |= kSampleInTrial | kSampleTrialEnd;
  in_trial_ = false;
  s.flags = flags;
  s.loop = stats_.snapshot();
  s.recorder_drops = rec_ring_.dropped();
  (void)backend_.ground_truth(s.truth);
  publish(s);
}

// [control thread]
void ControlLoop::run() noexcept {
  rt_ = setup_control_thread_rt(opt_.rt);
  const double dt = opt_.period_s;
  const auto period_ns = static_cast<std::int64_t>(std::llround(dt * 1e9));
  t0_ns_ = monotonic_ns();
  started_.store(true, std::memory_order_release);

  LoopEnd why = LoopEnd::kStopRequested;
  double t_s = 0.0;
  for (;;) {
    t_s = static_cast<double>(tick_) * dt;
    if (stop_.load(std::memory_order_acquire)) { why = LoopEnd::kStopRequested; break; }
    if (opt_.end_time_s >= 0.0 && t_s > opt_.end_time_s + 1e-9) { why = LoopEnd::kEndTime; break; }
    if (opt_.stall_after_s >= 0.0 && t_s >= opt_.stall_after_s) {
      // TEST ONLY (--test-stall-after): stop ticking as a hung thread would;
      // the tick counter freezes, so the watchdog pings stop.
      stalled_.store(true, std::memory_order_release);
      while (!stop_.load(std::memory_order_acquire)) sleep_until_ns(monotonic_ns() + 10'000'000);
      why = LoopEnd::kStopRequested;
      break;
    }

    double latency_s = 0.0;
    std::int64_t wake_ns = 0;
    const std::int64_t deadline_ns = t0_ns_ + static_cast<std::int64_t>(tick_) * period_ns;
    if (!opt_.fast) {
      sleep_until_ns(deadline_ns);
      wake_ns = monotonic_ns();
      latency_s = static_cast<double>(wake_ns - deadline_ns) * 1e-9;
    } else {
      wake_ns = monotonic_ns();
    }

    tick_once(t_s, latency_s);

    const std::int64_t end_ns = monotonic_ns();
    stats_.record(latency_s, static_cast<double>(end_ns - wake_ns) * 1e-9);
    ++tick_;
    if (!opt_.fast) {
      // Skip forward over every deadline already in the past.
      const std::int64_t next_ns = t0_ns_ + static_cast<std::int64_t>(tick_) * period_ns;
      if (end_ns > next_ns) {
        const auto missed = static_cast<std::uint64_t>((end_ns - next_ns) / period_ns) + 1u;
        stats_.overrun(missed);
        tick_ += missed;
      }
    }
    ticks_done_.store(tick_, std::memory_order_release);
  }
  go_safe_and_publish_final(t_s, why == LoopEnd::kStopRequested);
  end_.store(why, std::memory_order_release);
  finished_.store(true, std::memory_order_release);
}

}  // namespace gpt::runtime
