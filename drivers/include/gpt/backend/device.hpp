// gpt/backend/device.hpp — the device seam: per-device components and the
// set the control loop drives.
//
// A Device is one component (ros2_control's Sensor/Actuator/System): the
// wearable's radio, the stationary microcontroller, the brake and motor
// amplifiers, a CAN drive, or the virtual plant providing all of them. Each
// has its own lifecycle, configuration section and failure:
//
//   Unconfigured --configure()--> Inactive --activate()--> Active
//                                    ^                       |
//                                    |      a read/write error on the control thread
//                                    +---- recover() ---- Error <---------+
//
// configure(), activate(), deactivate() and recover() run on a non-real-time
// thread and may allocate, open devices and take time. read() and write()
// run on the control thread: no allocation, locks, blocking or logging; they
// report through BackendStatus. The state is atomic and handed over: the
// control thread touches a device only while it is Active and moves it to
// Error on a failed read or write; the service thread touches it only
// outside Active (recover, then activate — and activate only with the
// core's consent: the outputs are off). A device's read() fills only the
// SensorFrame fields it provides; its write() is called only if it drives
// an actuator. deactivate() and recover() leave the outputs at zero.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "gpt/backend/frame.hpp"

namespace gpt {

/// Stable status numbers (they also go out in telemetry).
enum class BackendStatus : std::uint8_t {
  kOk = 0,
  kNotActive = 1,     ///< a device was not Active (failed or recovering)
  kError = 2,         ///< the device reported an error
  kTimeout = 3,       ///< the device did not answer in time
  kDisconnected = 4,  ///< the link to the device is gone
  kInvalidArgument = 5,
};

enum class LifecycleState : std::uint8_t { kUnconfigured = 0, kInactive = 1, kActive = 2, kError = 3 };

/// Link counters every driver keeps (frames, bad frames, sequence gaps,
/// reconnects); they go to telemetry, `gptctl status` and the recording.
/// Counts since the daemon started; a driver that has no such notion leaves
/// a field at 0.
struct DeviceCounters {
  std::uint32_t frames = 0;      ///< good frames (or samples) received
  std::uint32_t bad_frames = 0;  ///< frames rejected: checksum/CRC, length, malformed, unknown
  std::uint32_t gaps = 0;        ///< frames missing by the sender's sequence numbers
  std::uint32_t reconnects = 0;  ///< times the device came back after a failure (kept by Device)
};

const char* to_string(BackendStatus s) noexcept;
const char* to_string(LifecycleState s) noexcept;

/// What a device contributes (Device::provides()).
enum Provides : std::uint32_t {
  kProvidesSwitches = 1u << 0,  ///< foot switches (SensorFrame::switches, stamp, frame counter)
  kProvidesEncoder = 1u << 1,
  kProvidesSonar = 1u << 2,
  kProvidesLoadCell = 1u << 3,
  kProvidesBrake = 1u << 4,     ///< drives the brake coil current
  kProvidesMotor = 1u << 5,     ///< drives the motor current
};

class Device {
 public:
  virtual ~Device() = default;
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  /// Short name for logs and status ("sim", "xbee", ...).
  virtual const char* name() const noexcept = 0;
  /// Provides bits.
  virtual std::uint32_t provides() const noexcept = 0;

  LifecycleState state() const noexcept { return state_.load(std::memory_order_acquire); }
  /// Status of the failure that put the device in Error.
  BackendStatus last_error() const noexcept { return last_error_.load(std::memory_order_acquire); }
  /// Failures since start (monotonic).
  std::uint32_t failures() const noexcept { return failures_.load(std::memory_order_acquire); }
  /// Any thread: the driver's counters, with `reconnects` = activations
  /// after a failure.
  DeviceCounters counters() const noexcept;

  BackendStatus configure();
  BackendStatus activate();
  BackendStatus deactivate();
  /// Error → Inactive: close and configure again (outputs zero).
  BackendStatus recover();

  /// [control thread] Sample the provided sensors at time now_s (only while Active).
  BackendStatus read(double now_s, SensorFrame& out) noexcept;
  /// [control thread] Apply a command (only while Active).
  BackendStatus write(const ActuatorCommand& cmd) noexcept;

 protected:
  Device() = default;
  virtual BackendStatus do_configure() = 0;
  virtual BackendStatus do_activate() = 0;
  /// Outputs off and release what activate() took.
  virtual BackendStatus do_deactivate() = 0;
  /// Default for recover(): do_deactivate() then do_configure().
  virtual BackendStatus do_recover();
  virtual BackendStatus do_read(double now_s, SensorFrame& out) noexcept = 0;
  virtual BackendStatus do_write(const ActuatorCommand& cmd) noexcept = 0;
  /// Any thread: frames, bad_frames, gaps (reconnects is filled by Device).
  /// Default: none kept.
  virtual DeviceCounters do_counters() const noexcept { return {}; }

 private:
  void fail(BackendStatus why) noexcept;  // [control thread] Active → Error
  std::atomic<LifecycleState> state_{LifecycleState::kUnconfigured};
  std::atomic<BackendStatus> last_error_{BackendStatus::kOk};
  std::atomic<std::uint32_t> failures_{0};
  std::atomic<std::uint32_t> reconnects_{0};
  std::atomic<bool> recovered_{false};
};

/// The devices of one rig, driven as one by the control loop.
class DeviceSet {
 public:
  /// Setup time. Throws std::invalid_argument when two devices provide the
  /// same sensor or actuator, or when nothing drives the brake.
  explicit DeviceSet(std::vector<std::unique_ptr<Device>> devices);
  DeviceSet(const DeviceSet&) = delete;
  DeviceSet& operator=(const DeviceSet&) = delete;

  std::size_t size() const noexcept { return devices_.size(); }
  Device& device(std::size_t i) noexcept { return *devices_[i]; }
  /// "sim", or the names joined with '+' ("xbee+micro+daq").
  const char* name() const noexcept { return name_.c_str(); }

  /// Setup time: configure and activate every device; the first failure is
  /// returned with the index of the device in *which.
  BackendStatus start(std::size_t* which = nullptr);
  /// Shutdown: deactivate every Active device (outputs zero).
  void stop();

  /// [control thread] Read every Active device; a device that is not Active,
  /// or fails now, sets kBackendDeviceFault in out.backend_flags.
  BackendStatus read(double now_s, SensorFrame& out) noexcept;
  /// [control thread] Write to every Active actuator.
  BackendStatus write(const ActuatorCommand& cmd) noexcept;
  /// [control thread] The core's consent to (re)activate devices: its outputs
  /// are off. Published every tick.
  void set_consent(bool outputs_off) noexcept { consent_.store(outputs_off, std::memory_order_release); }
  /// Any thread: every device's counters summed.
  DeviceCounters counters() const noexcept;

  /// Service thread, called periodically (e.g. 10 Hz): recover failed devices
  /// with exponential back-off (min_backoff_s doubling up to max_backoff_s)
  /// and reactivate recovered ones once the core consents. Returns the number
  /// of devices that are not Active.
  std::size_t service(double now_s);
  double min_backoff_s = 0.1;
  double max_backoff_s = 5.0;

 private:
  struct Slot {
    double next_try_s = 0.0;
    double backoff_s = 0.0;
  };
  std::vector<std::unique_ptr<Device>> devices_;
  std::vector<Slot> slots_;
  std::string name_;
  std::atomic<bool> consent_{false};
};

}  // namespace gpt
