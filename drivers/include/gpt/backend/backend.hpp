// gpt/backend/backend.hpp — the interface every backend implements.
//
// Lifecycle (after ros2_control's hardware_interface):
//
//   Unconfigured --configure()--> Inactive --activate()--> Active
//        ^                          ^  |                     |
//        |                          |  +<--deactivate()------+
//        +------- any failure -----> Error (terminal until reconstructed)
//
// configure()/activate()/deactivate() run on a non-real-time thread and may
// allocate, open devices and take time. read() and write() run on the
// control thread: they must not allocate, lock, block or log, and they
// report problems only through BackendStatus.
//
// Outputs are enabled only while Active: write() in any other state sends
// zero brake and motor current to the device (do_write with a zero command)
// and returns kNotActive. deactivate() always leaves the outputs at zero.
#pragma once

#include <cstdint>

#include "gpt/backend/frame.hpp"

namespace gpt {

/// Stable status numbers (they also go out in telemetry).
enum class BackendStatus : std::uint8_t {
  kOk = 0,
  kNotActive = 1,     ///< write()/read() outside the Active state
  kError = 2,         ///< the device reported an error
  kTimeout = 3,       ///< the device did not answer in time
  kDisconnected = 4,  ///< the link to the device is gone
  kInvalidArgument = 5,
};

enum class LifecycleState : std::uint8_t { kUnconfigured = 0, kInactive = 1, kActive = 2, kError = 3 };

const char* to_string(BackendStatus s) noexcept;
const char* to_string(LifecycleState s) noexcept;

/// Operator-level happenings a backend may want to know about. The virtual
/// plant uses them to make the simulated person walk away when the operator
/// presses Start and walk back after Stop; hardware backends ignore them.
enum class TrialEvent : std::uint8_t { kStarted = 0, kStopped = 1, kReelStarted = 2, kReelStopped = 3 };

class Backend {
 public:
  virtual ~Backend() = default;
  Backend(const Backend&) = delete;
  Backend& operator=(const Backend&) = delete;

  /// Short name for logs and status ("sim", "serial", ...).
  virtual const char* name() const noexcept = 0;

  LifecycleState state() const noexcept { return state_; }

  BackendStatus configure();
  BackendStatus activate();
  BackendStatus deactivate();

  /// [control thread] Sample every sensor at backend time now_s.
  BackendStatus read(double now_s, SensorFrame& out) noexcept;
  /// [control thread] Apply a command; zero outputs unless Active.
  BackendStatus write(const ActuatorCommand& cmd) noexcept;

  /// [control thread] Ground truth, if this backend has any (simulation).
  virtual bool ground_truth(GroundTruth& out) const noexcept {
    out = GroundTruth{};
    return false;
  }
  /// [control thread] Operator-level event (see TrialEvent). Must be cheap.
  virtual void on_trial_event(TrialEvent /*e*/, double /*now_s*/) noexcept {}

 protected:
  Backend() = default;
  virtual BackendStatus do_configure() = 0;
  virtual BackendStatus do_activate() = 0;
  virtual BackendStatus do_deactivate() = 0;
  virtual BackendStatus do_read(double now_s, SensorFrame& out) noexcept = 0;
  virtual BackendStatus do_write(const ActuatorCommand& cmd) noexcept = 0;

 private:
  LifecycleState state_ = LifecycleState::kUnconfigured;
};

}  // namespace gpt
