// gpt/runtime/session.hpp — one closed-loop tick: the only closed loop.
//
//   devices.read(t) → command (script entry due, else the mailbox) →
//   Controller::step(frame, cmd, measured dt) → devices.write(cmd) →
//   operator cues to the simulation side channel → TelemetrySample
//
// gptd's ControlLoop calls tick() on its real-time or virtual clock; every
// closed-loop test, the Table 3.2/3.3 validation and the benchmarks call it
// directly, so what is validated is what runs.
// Trial bookkeeping: a trial begins on the tick a Start is accepted and ends
// on the first tick back in System Idle (kSampleTrialBegin/End).
// The core's consent to bring a failed device back (its outputs are off in
// System Idle) is published to the DeviceSet every tick.
// No allocation, locks or I/O in tick(); construct at setup time.
#pragma once

#include <cstdint>
#include <vector>

#include "gpt/backend/device.hpp"
#include "gpt/backend/sim_link.hpp"
#include "gpt/core/controller.hpp"
#include "gpt/runtime/mailbox.hpp"
#include "gpt/runtime/telemetry.hpp"

namespace gpt::runtime {

/// An operator command due at daemon time t_s (a scenario's script).
struct ScriptEntry {
  double t_s = 0.0;
  core::OperatorCommand cmd;
  bool expect_rejected = false;  ///< the script expects the core to refuse it
};

class Session {
 public:
  /// Throws std::invalid_argument when the script is not sorted by t_s.
  /// `sim` (nullable) is the simulation side channel; `mailbox` (nullable)
  /// is polled when no script entry is due. All must outlive the session.
  Session(DeviceSet& devices, core::Controller& controller, std::vector<ScriptEntry> script, SimLink* sim,
          CommandMailbox* mailbox);
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  /// [control thread] One tick at daemon time t_s; dt_s is the measured
  /// period since the previous tick. The returned sample (reused every tick)
  /// lacks only the loop statistics and ring counters the caller adds.
  TelemetrySample& tick(std::uint64_t tick, double t_s, double dt_s) noexcept;
  /// [control thread] Outputs off (brake 0, motor 0) and the run's last
  /// sample: kSampleFinal, and kSampleTrialEnd if a trial was running.
  TelemetrySample& finish(std::uint64_t tick, double t_s, bool shutdown) noexcept;

  /// Flags added to every sample (kSampleDegraded, kSampleFastMode).
  void set_sample_flags(std::uint32_t f) noexcept { extra_flags_ = f; }

  std::uint32_t trials() const noexcept { return trial_; }
  std::uint64_t device_errors() const noexcept { return device_errors_; }
  std::size_t script_index() const noexcept { return script_next_; }
  std::size_t script_size() const noexcept { return script_.size(); }
  const TelemetrySample& sample() const noexcept { return sample_; }

  /// Script commands whose outcome was not what the script expected: a
  /// rejection of a command not marked expect_rejected (the loader checked
  /// each command's fields; its state and timing only the run can judge), or
  /// an acceptance of one that was. Read after the control thread finished.
  struct ScriptMismatch {
    double t_s = 0.0;
    std::size_t index = 0;  ///< script entry (0-based, in time order)
    core::CommandKind kind = core::CommandKind::kNone;
    core::RejectReason reason = core::RejectReason::kNone;  ///< kNone: accepted
    bool expected_rejected = false;
  };
  std::uint32_t script_mismatches() const noexcept { return script_mismatches_; }
  const ScriptMismatch& first_script_mismatch() const noexcept { return first_script_mismatch_; }

 private:
  void fill_truth() noexcept;

  DeviceSet& devices_;
  core::Controller& ctl_;
  std::vector<ScriptEntry> script_;
  std::size_t script_next_ = 0;
  SimLink* sim_;
  CommandMailbox* mailbox_;
  std::uint32_t extra_flags_ = 0;
  std::uint32_t trial_ = 0;
  bool in_trial_ = false;
  TrialEnd trial_end_ = TrialEnd::kNone;  // the running trial's first end cause
  std::uint64_t device_errors_ = 0;
  std::uint32_t script_mismatches_ = 0;
  ScriptMismatch first_script_mismatch_{};
  SensorFrame frame_{};
  TelemetrySample sample_{};
};

}  // namespace gpt::runtime
