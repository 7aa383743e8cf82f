// gpt/runtime/control_loop.hpp — gptd's fixed-rate clock around the one tick
// (gpt/runtime/session.hpp; DESIGN §3).
//
// Time:    real time: absolute deadlines t0 + k·period (clock_nanosleep
//          TIMER_ABSTIME); a cycle that ends after the next deadline is an
//          overrun and the missed deadlines are skipped forward (tick and t_s
//          jump, never compressed), so the core is handed the measured period
//          (t_s − previous t_s) and its timers stay true to time; a period
//          above supervisor.max_tick_gap_s is the core's kFaultLoopStall.
//          Fast mode: t_s = tick·period, never sleeps; a full recorder ring
//          makes it yield and retry so recordings are complete and
//          deterministic. Real time: a full ring drops and counts.
// Outputs: the sample of every tick into the recorder ring (and, decimated,
//          the status ring, and every extra ring); ticks() as the watchdog's
//          progress counter; stats() after the thread has finished.
// Stop:    request_stop() (signal), end_time_s reached, or the test-only
//          stall: the loop writes safe off (brake 0, motor 0) first,
//          publishes a final sample and returns.
#pragma once

#include <atomic>
#include <cstdint>

#include "gpt/rt/rt.hpp"
#include "gpt/runtime/loop_stats.hpp"
#include "gpt/runtime/session.hpp"
#include "gpt/runtime/telemetry.hpp"

namespace gpt::runtime {

struct LoopOptions {
  double period_s = 1e-3;          ///< 1 / control_rate_Hz (DESIGN §3: 1 kHz)
  bool fast = false;               ///< virtual time, never sleep
  double end_time_s = -1.0;        ///< stop when t_s reaches it; < 0: run until request_stop()
  double stats_window_s = 1.0;     ///< DaemonConfig::stats_window_s
  std::uint32_t status_decimation = 10;  ///< every n-th sample to the status ring
  rt::RtRequest rt;                ///< ignored (not requested) in fast mode
  // Test hooks (gptd's hidden --test-* options).
  double stall_after_s = -1.0;     ///< stop ticking for good at this t_s (watchdog test); < 0: off
  double pause_at_s = -1.0;        ///< real time: sleep once for pause_s at this t_s (a stalled loop); < 0: off
  double pause_s = 0.0;
  std::uint32_t skip_every = 0;    ///< fast mode: after every n-th tick ...
  std::uint32_t skip_cycles = 0;   ///< ... skip this many cycles (injected overruns); 0: off
};

enum class LoopEnd : std::uint8_t { kRunning = 0, kEndTime = 1, kStopRequested = 2, kBackendFailure = 3 };
const char* to_string(LoopEnd e) noexcept;

class ControlLoop {
 public:
  /// Throws std::invalid_argument on bad options (setup time). The rings
  /// must outlive the loop; status_ring may be null.
  ControlLoop(Session& session, const LoopOptions& opt, TelemetryRing& recorder_ring, TelemetryRing* status_ring);
  ControlLoop(const ControlLoop&) = delete;
  ControlLoop& operator=(const ControlLoop&) = delete;

  /// Setup time only (before run()): one more consumer that gets every
  /// sample, dropped and counted when full, also in fast mode (e.g. the DDS
  /// bridge). At most kMaxExtraRings. Throws std::length_error beyond.
  static constexpr int kMaxExtraRings = 4;
  void add_telemetry_ring(TelemetryRing& ring);

  /// [control thread] Runs the loop until it ends; the thread body.
  void run() noexcept;

  /// Any thread (signal path): ask the loop to go safe and return.
  void request_stop() noexcept { stop_.store(true, std::memory_order_release); }

  // Progress and results, readable from any thread.
  std::uint64_t ticks() const noexcept { return ticks_done_.load(std::memory_order_acquire); }
  bool started() const noexcept { return started_.load(std::memory_order_acquire); }
  bool finished() const noexcept { return finished_.load(std::memory_order_acquire); }
  bool stalled() const noexcept { return stalled_.load(std::memory_order_acquire); }
  LoopEnd end_reason() const noexcept { return end_.load(std::memory_order_acquire); }
  /// Valid once started().
  const rt::RtResult& rt_result() const noexcept { return rt_; }
  /// Read after finished().
  const LoopStats& stats() const noexcept { return stats_; }
  double last_t_s() const noexcept { return last_t_s_; }
  /// CLOCK_MONOTONIC ns of tick 0 (t_s = 0); valid once started().
  std::int64_t t0_ns() const noexcept { return t0_ns_; }

 private:
  void publish(TelemetrySample& s) noexcept;  // [control thread]

  Session& session_;
  LoopOptions opt_;
  TelemetryRing& rec_ring_;
  TelemetryRing* status_ring_;
  TelemetryRing* extra_[kMaxExtraRings] = {};
  int n_extra_ = 0;

  LoopStats stats_;
  rt::RtResult rt_;
  std::uint64_t tick_ = 0;
  double last_t_s_ = 0.0;
  std::int64_t t0_ns_ = 0;

  std::atomic<bool> stop_{false};
  std::atomic<bool> started_{false};
  std::atomic<bool> finished_{false};
  std::atomic<bool> stalled_{false};
  std::atomic<std::uint64_t> ticks_done_{0};
  std::atomic<LoopEnd> end_{LoopEnd::kRunning};
};

}  // namespace gpt::runtime
