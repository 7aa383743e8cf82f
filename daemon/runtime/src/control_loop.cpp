#include "gpt/runtime/control_loop.hpp"

#include <sched.h>

#include <cmath>
#include <stdexcept>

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

ControlLoop::ControlLoop(Session& session, const LoopOptions& opt, TelemetryRing& recorder_ring,
                         TelemetryRing* status_ring)
    : session_(session), opt_(opt), rec_ring_(recorder_ring), status_ring_(status_ring), stats_(1) {
  if (!(opt_.period_s > 0.0) || !std::isfinite(opt_.period_s)) throw std::invalid_argument("period_s must be > 0");
  if (!(opt_.stats_window_s > 0.0)) throw std::invalid_argument("stats_window_s must be > 0");
  if (opt_.status_decimation == 0) opt_.status_decimation = 1;
  stats_ = LoopStats(window_ticks(opt_));
  if (opt_.fast) opt_.rt.enable = false;  // a never-sleeping FIFO thread would starve the machine
}

void ControlLoop::add_telemetry_ring(TelemetryRing& ring) {
  if (n_extra_ >= kMaxExtraRings) throw std::length_error("ControlLoop: too many telemetry rings");
  extra_[n_extra_++] = &ring;
}

// [control thread]
void ControlLoop::publish(TelemetrySample& s) noexcept {
  s.loop = stats_.snapshot();
  s.recorder_drops = rec_ring_.dropped();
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
void ControlLoop::run() noexcept {
  rt_ = rt::setup_control_thread_rt(opt_.rt);
  std::uint32_t flags = 0;
  if (rt_.degraded()) flags |= kSampleDegraded;
  if (opt_.fast) flags |= kSampleFastMode;
  session_.set_sample_flags(flags);
  const double dt = opt_.period_s;
  const auto period_ns = static_cast<std::int64_t>(std::llround(dt * 1e9));
  t0_ns_ = rt::monotonic_ns();
  started_.store(true, std::memory_order_release);

  LoopEnd why = LoopEnd::kStopRequested;
  double t_s = 0.0;
  std::uint64_t prev_tick = 0;  // the first tick is handed the nominal period
  bool paused = false;
  std::int64_t last_end_ns = -1;
  for (;;) {
    t_s = static_cast<double>(tick_) * dt;
    if (stop_.load(std::memory_order_acquire)) { why = LoopEnd::kStopRequested; break; }
    if (opt_.end_time_s >= 0.0 && t_s > opt_.end_time_s + 1e-9) { why = LoopEnd::kEndTime; break; }
    if (opt_.stall_after_s >= 0.0 && t_s >= opt_.stall_after_s) {
      // Test hook: stop ticking as a hung thread would; the tick counter
      // freezes, so the watchdog pings stop.
      stalled_.store(true, std::memory_order_release);
      while (!stop_.load(std::memory_order_acquire)) rt::sleep_until_ns(rt::monotonic_ns() + 10'000'000);
      why = LoopEnd::kStopRequested;
      break;
    }

    double latency_s = 0.0;
    std::int64_t wake_ns = 0;
    const std::int64_t deadline_ns = t0_ns_ + static_cast<std::int64_t>(tick_) * period_ns;
    if (!opt_.fast) {
      rt::sleep_until_ns(deadline_ns);
      wake_ns = rt::monotonic_ns();
      latency_s = static_cast<double>(wake_ns - deadline_ns) * 1e-9;
    } else {
      // Virtual time: ticks follow each other without a wait, so the end of
      // the previous tick is this one's start (one clock read per tick; the
      // loop's own bookkeeping between them counts to this tick).
      wake_ns = last_end_ns >= 0 ? last_end_ns : rt::monotonic_ns();
    }

    // The measured period: whole control periods since the previous tick
    // (t_s is tick·period, so this is t_s − previous t_s without rounding).
    const double period_s = tick_ == 0 ? dt : static_cast<double>(tick_ - prev_tick) * dt;
    publish(session_.tick(tick_, t_s, period_s));
    prev_tick = tick_;
    last_t_s_ = t_s;

    if (!paused && opt_.pause_at_s >= 0.0 && t_s >= opt_.pause_at_s && !opt_.fast) {
      // Test hook: the control thread is held up once, as by a higher-priority task.
      paused = true;
      rt::sleep_until_ns(rt::monotonic_ns() + static_cast<std::int64_t>(opt_.pause_s * 1e9));
    }
    const std::int64_t end_ns = rt::monotonic_ns();
    last_end_ns = end_ns;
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
    } else if (opt_.skip_every != 0 && opt_.skip_cycles != 0 && tick_ % opt_.skip_every == 0) {
      stats_.overrun(opt_.skip_cycles);  // test hook: injected overruns in virtual time
      tick_ += opt_.skip_cycles;
    }
    ticks_done_.store(tick_, std::memory_order_release);
  }
  publish(session_.finish(tick_, t_s, why == LoopEnd::kStopRequested));
  end_.store(why, std::memory_order_release);
  finished_.store(true, std::memory_order_release);
}

}  // namespace gpt::runtime
