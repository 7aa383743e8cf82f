// gpt/mcu/mcu_device.hpp — the "mcu" device component: the stationary
// microcontroller on a serial line (gpt/mcu/protocol.hpp): encoder, sonar,
// load cell, and — on rigs where it drives the amplifiers — the brake and
// motor current set-points.
//
// `devices:` entry (docs/devices.md, docs/protocols.md):
//   - type: mcu
//     name: micro               # optional, default "mcu"
//     path: /dev/ttyACM0
//     baud: 115200              # 0: leave the line speed alone (pseudo-terminals)
//     provides: [encoder, load_cell, brake, motor]   # any of encoder, sonar, load_cell, brake, motor
//     handshake_timeout_s: 1.0  # Hello … HelloReply at connect
//     command_period_s: 0.005   # set-points sent every period (well inside the
//                               # microcontroller's 100 ms command timeout)
// Staleness: sensors older than gait.link_timeout_s set kBackendSerialLost;
// the core judges the stamps.
//
// Threads: configure() opens the line and runs the handshake (service
// thread; a missing path is kDisconnected, no answer kTimeout, another
// major version kError — all retried by the DeviceSet with back-off). The
// I/O thread reads sensor reports and publishes the newest through a
// seqlock; it sends the newest set-point (a seqlock written by write() on
// the control thread) every command_period_s. The control thread never
// touches the line. Unplug: the I/O thread ends; the next read() returns
// kDisconnected. deactivate() sends one last zero set-point (outputs off)
// before closing; if the host dies the microcontroller's command timeout
// zeroes the outputs by itself (DESIGN §9.6).
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "gpt/backend/device.hpp"
#include "gpt/mcu/protocol.hpp"
#include "gpt/serial/latest.hpp"
#include "gpt/serial/link_counters.hpp"
#include "gpt/serial/port.hpp"
#include "gpt/yamlcheck/reader.hpp"

namespace gpt::mcu {

struct McuConfig {
  std::string name = "mcu";
  serial::PortConfig port;
  std::uint32_t provides = kProvidesEncoder | kProvidesLoadCell;
  double handshake_timeout_s = 1.0;
  double command_period_s = 0.005;
  double link_timeout_s = 0.1;  ///< gait.link_timeout_s
};

/// Reads one `devices:` entry of type mcu (the `type` key already taken).
McuConfig read_mcu(yamlcheck::Reader& r, double link_timeout_s);

/// A command as set-point counts: NaN/inf → 0, brake clamped to
/// [0, 65.535] A, motor to ±32.767 A, 1 mA steps (rounded).
Setpoint to_setpoint(const ActuatorCommand& cmd, std::uint16_t seq) noexcept;

class McuDevice : public Device {
 public:
  explicit McuDevice(McuConfig c);
  ~McuDevice() override;
  const char* name() const noexcept override { return c_.name.c_str(); }
  std::uint32_t provides() const noexcept override { return c_.provides; }
  const std::string& open_error() const noexcept { return open_error_; }
  std::string detail() const override { return open_error_; }
  /// The microcontroller's answer to the last handshake.
  const HelloReply& hello() const noexcept { return hello_; }
  /// Setpoints sent so far (any thread).
  std::uint32_t setpoints_sent() const noexcept { return sent_.load(std::memory_order_relaxed); }
  /// Reports with the command-timeout bit seen (any thread).
  std::uint32_t timeouts_seen() const noexcept { return timeouts_.load(std::memory_order_relaxed); }

 protected:
  BackendStatus do_configure() override;
  BackendStatus do_activate() override;
  BackendStatus do_deactivate() override;
  BackendStatus do_read(double now_s, SensorFrame& out) noexcept override;
  BackendStatus do_write(const ActuatorCommand& cmd) noexcept override;
  DeviceCounters do_counters() const noexcept override;

 private:
  struct Sample {
    std::int64_t enc_ns = 0, sonar_ns = 0, load_ns = 0;
    std::uint32_t count = 0, sonar_count = 0, load_count = 0;
    std::int32_t encoder = 0;
    double sonar_m = 0.0;
    double load_N = 0.0;
  };
  struct Stamp {
    std::uint32_t seen = 0;
    double t_s = -1.0;
    double update(std::uint32_t count, std::int64_t arrival_ns, std::int64_t now_ns, double now_s) noexcept;
  };
  void run() noexcept;
  BackendStatus handshake();
  void on_message(const Message& m) noexcept;
  bool send_setpoint(const ActuatorCommand& cmd) noexcept;

  McuConfig c_;
  serial::Port port_;
  std::string open_error_;
  HelloReply hello_{};
  bool greeted_ = false;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> disconnected_{false};
  serial::Latest<Sample> latest_;
  serial::Latest<ActuatorCommand> command_;
  Stream rx_;
  StreamCounters base_{};
  EncoderUnwrap enc_;
  bool have_seq_ = false;
  std::uint16_t last_seq_ = 0;
  Sample cur_{};          // I/O thread
  std::uint16_t sp_seq_ = 0;
  serial::LinkCounters link_;  // I/O thread writes, anyone reads
  std::atomic<std::uint32_t> sent_{0}, timeouts_{0};
  // Control thread.
  Stamp enc_stamp_, sonar_stamp_, load_stamp_;
};

}  // namespace gpt::mcu
