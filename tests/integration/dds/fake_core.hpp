// fake_core.hpp — a tiny stand-in for the control thread in the DDS tests:
// it ticks at 1 kHz (wall clock), takes at most one command per tick from
// the CommandRing, accepts/rejects it like gpt::core::Supervisor would
// (supervisor.cpp: states of Fig. 3.6, SetParam bounds), and pushes one
// TelemetrySample per tick carrying the resulting events.
#pragma once

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>
#include <vector>

#include "gpt/dds/bridge.hpp"
#include "gpt/runtime/mailbox.hpp"
#include "gpt/runtime/telemetry.hpp"

namespace gpt::test {

class FakeCore {
 public:
  runtime::TelemetryRing telemetry{4096};
  runtime::CommandRing commands{64};

  FakeCore() = default;
  ~FakeCore() { stop(); }

  void start() {
    th_ = std::thread([this] { run(); });
  }
  void stop() {
    stop_.store(true);
    if (th_.joinable()) th_.join();
  }
  /// Force the state (as if the person walked / the motor ran away).
  void force_state(core::State s) { forced_.store(static_cast<int>(s)); }
  /// The next command is rejected by the "core" with this reason.
  void reject_next(core::RejectReason r) { reject_next_.store(static_cast<int>(r)); }
  /// Queue gait events for the next tick.
  void heel_strike() { heel_.store(true); }

  std::vector<core::OperatorCommand> received() {
    std::lock_guard<std::mutex> lk(mu_);
    return received_;
  }
  std::uint64_t ticks() const { return tick_.load(); }
  core::State state() const { return static_cast<core::State>(state_.load()); }

 private:
  static bool allowed(core::CommandKind k, core::State s) { return dds::command_allowed(k, s); }

  void run() {
    using clock = std::chrono::steady_clock;
    auto next = clock::now();
    core::State st = core::State::kIdle;
    while (!stop_.load()) {
      runtime::TelemetrySample s{};
      const std::uint64_t k = tick_.load();
      s.tick = k;
      s.t_s = static_cast<double>(k) * 1e-3;
      auto push_event = [&](const core::Event& e) {
        if (s.n_events < core::kMaxEventsPerStep) s.events[s.n_events++] = e;
      };
      const int f = forced_.exchange(-1);
      if (f >= 0 && static_cast<core::State>(f) != st) {
        push_event({core::EventKind::kStateChanged, s.t_s, core::Side::kResisted, static_cast<std::uint8_t>(st),
                    static_cast<std::uint8_t>(f), 0, 0});
        st = static_cast<core::State>(f);
      }
      if (heel_.exchange(false)) push_event({core::EventKind::kHeelStrike, s.t_s, core::Side::kResisted, 0, 0, 0, 0});
      core::OperatorCommand c;
      if (commands.try_pop(c)) {
        {
          std::lock_guard<std::mutex> lk(mu_);
          received_.push_back(c);
        }
        core::Event e{};
        e.t_s = s.t_s;
        e.seq = c.seq;
        e.a = static_cast<std::uint8_t>(c.kind);
        const int rj = reject_next_.exchange(0);
        core::State to = st;
        if (rj != 0) {
          e.kind = core::EventKind::kCommandRejected;
          e.b = static_cast<std::uint8_t>(rj);
        } else if (!allowed(c.kind, st)) {
          e.kind = core::EventKind::kCommandRejected;
          e.b = static_cast<std::uint8_t>(st == core::State::kMotorError ? core::RejectReason::kMotorErrorLatched
                                                                          : core::RejectReason::kNotAllowedInState);
        } else {
          e.kind = core::EventKind::kCommandAccepted;
          switch (c.kind) {
            case core::CommandKind::kStart: to = core::State::kNonResisting; ++trial_; break;
            case core::CommandKind::kStop: to = core::State::kIdle; break;
            case core::CommandKind::kReel: to = core::State::kReeling; break;
            case core::CommandKind::kManualReelStart: to = core::State::kManualReel; break;
            case core::CommandKind::kManualReelStop: to = core::State::kIdle; break;
            default: break;
          }
        }
        push_event(e);
        if (to != st) {
          push_event({core::EventKind::kStateChanged, s.t_s, core::Side::kResisted, static_cast<std::uint8_t>(st),
                      static_cast<std::uint8_t>(to), 0, 0});
          st = to;
        }
      }
      s.state = st;
      state_.store(static_cast<int>(st));
      s.theta_rad = static_cast<double>(k) * 1e-3;  // a recognisable ramp
      s.omega_rad_s = 1.0;
      s.force_des_N = st == core::State::kResisting ? 56.0 : 0.0;
      s.switches = static_cast<std::uint16_t>(k & 0x0FFF);
      s.trial = trial_;
      if (st != core::State::kIdle) s.flags |= runtime::kSampleInTrial;
      s.truth.valid = true;
      s.truth.tension_N = 4.5;     // Table 3.3: 0 % BL residual
      s.truth.pelvis_v_m_s = 0.5;  // NOTES: treadmill studies 0.4–0.6 m/s
      s.loop.overruns = 0;
      telemetry.push_or_drop(s);
      tick_.store(k + 1);
      next += std::chrono::milliseconds(1);
      std::this_thread::sleep_until(next);
    }
  }

  std::thread th_;
  std::atomic<bool> stop_{false};
  std::atomic<int> forced_{-1};
  std::atomic<int> reject_next_{0};
  std::atomic<bool> heel_{false};
  std::atomic<std::uint64_t> tick_{0};
  std::atomic<int> state_{0};
  std::uint32_t trial_ = 0;
  std::mutex mu_;
  std::vector<core::OperatorCommand> received_;
};

}  // namespace gpt::test
