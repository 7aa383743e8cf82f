// gpt/canopen/canopen_device.hpp — the Device component "canopen": a CiA 402
// drive in cyclic synchronous torque mode driving the GPT's motor, over
// slcan or SocketCAN; optionally the encoder too, from the drive's
// position actual value (0x6064).
//
// `devices:` entry (every key but `type` and `transport`'s own is optional):
//   - type: canopen
//     name: drive                 # 1..32 characters, default "canopen"
//     transport: slcan            # slcan | socketcan
//     port: /dev/ttyACM0          # slcan: the adapter's serial line (required)
//     baud: 0                     # slcan: serial speed, 0 = leave (USB CDC, pty)
//     bitrate: 500000             # slcan: CAN bit rate, one of S0..S8's
//     interface: can0             # socketcan: the interface (required)
//     node: 1                     # CANopen node id 1..127
//     sync_period_s: 0.002        # SYNC / RPDO period
//     heartbeat_period_s: 0.05    # the drive's heartbeat (0x1017)
//     heartbeat_timeout_s: 0.2    # no heartbeat this long = node lost (≥ 2 periods)
//     rpdo_deadline_s: 0.05       # the drive's own timeout (0x1400:05, ≥ 2 SYNC periods)
//     sdo_timeout_s: 0.1
//     bringup_timeout_s: 1.0
//     rated_current_A: 3.94       # 0x6075; 1000 ‰ of 0x6071 = this current (DCM50207, §2.2.1)
//     max_current_A: 3.94         # 0x6072, as a current
//     direction: 1                # 1: the drive's positive torque unwinds the cable; -1: it reels in
//     encoder: false              # also provide the encoder from 0x6064
//     drive_counts_per_rev: 4000  # 0x6064 increments per shaft revolution
//     encoder_counts_per_rev: 4000  # what gptd's encoder counts are (spool.encoder_counts_per_rev)
//
// Threads: configure() opens the transport, starts the drive's own I/O
// thread (the CANopen master, gpt/canopen/master.hpp) and waits until the
// drive is Switched on; activate() asks for Operation enabled and waits for
// it. The control thread's read() and write() only exchange plain values
// with that thread (a seqlock snapshot one way, atomics the other): they
// never touch the bus. Every sync_period_s the I/O thread sends RPDO1 with
// the newest torque and a SYNC. A lost link (adapter unplugged, pty
// closed), a lost heartbeat or TPDO, an EMCY or a drive fault makes read()
// fail, so the DeviceSet takes the device to Error (outputs safe: the
// master stops asking for torque, the drive's RPDO deadline removes it even
// if the bus is gone) and recovers it with its back-off: deactivate (thread
// stopped, transport closed) and configure again from the start, which
// resets a drive fault.
// Counters: frames = frames received; bad_frames = malformed slcan lines,
// CAN error frames and undecodable CANopen frames; gaps = SYNC periods
// without a TPDO1 while enabled. stats() adds EMCY and adapter errors.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "gpt/backend/device.hpp"
#include "gpt/canopen/master.hpp"
#include "gpt/canopen/transport.hpp"
#include "gpt/serial/latest.hpp"
#include "gpt/yamlcheck/reader.hpp"

namespace gpt::canopen {

struct CanopenConfig {
  std::string name = "canopen";
  enum class Link : std::uint8_t { kSlcan = 0, kSocketCan = 1 } link = Link::kSlcan;
  std::string port;
  int baud = 0;
  std::uint32_t bitrate = 500000;
  std::string interface;
  int node = 1;
  double sync_period_s = 0.002;
  double heartbeat_period_s = 0.05;
  double heartbeat_timeout_s = 0.2;
  double rpdo_deadline_s = 0.05;
  double sdo_timeout_s = 0.1;
  double bringup_timeout_s = 1.0;
  double rated_current_A = 3.94;
  double max_current_A = 3.94;
  int direction = 1;
  bool encoder = false;
  int drive_counts_per_rev = 4000;
  int encoder_counts_per_rev = 4000;

  /// The master's settings these imply.
  MasterConfig master() const noexcept;
};

/// Reads one `devices:` entry of type canopen (the `type` key already
/// taken); problems go to r's ErrorList with file:line:column.
CanopenConfig read_canopen(yamlcheck::Reader& r);

/// What the I/O thread publishes (also for status and tests).
struct CanopenStats {  // no member initialisers: a plain record for the seqlock (value-initialise it)
  Phase phase;
  MasterFault fault;
  std::uint32_t fault_code;  ///< SDO abort code or EMCY code of the fault
  std::uint16_t fault_index;
  bool link_lost;
  std::uint16_t statusword;
  std::int32_t position;
  std::int32_t velocity;
  std::uint32_t updates;     ///< TPDO1 received
  std::uint32_t frames;
  std::uint32_t bad_frames;
  std::uint32_t gaps;
  std::uint32_t emcy;
  std::uint16_t last_emcy_code;
  std::uint32_t adapter_errors;
  std::int16_t torque_sent;  ///< ‰ in the last RPDO1
};

class CanopenDevice : public Device {
 public:
  /// `transport` null: made from the config at configure().
  explicit CanopenDevice(CanopenConfig c, std::unique_ptr<CanTransport> transport = nullptr);
  ~CanopenDevice() override;

  const char* name() const noexcept override { return c_.name.c_str(); }
  std::uint32_t provides() const noexcept override {
    return kProvidesMotor | (c_.encoder ? kProvidesEncoder : 0u);
  }
  /// Any thread: the newest snapshot of the I/O thread (zeros before
  /// configure), its counters summed over every connection so far.
  CanopenStats stats() const noexcept;
  /// Service thread: why the last configure/activate failed ("" if none).
  const std::string& last_error_text() const noexcept { return error_text_; }
  /// Device::detail: the last bring-up failure, else the master's fault of a
  /// running link (heartbeat lost, EMCY, ...), else "".
  std::string detail() const override;
  /// Motor current → 0x6071 per mille (direction, rated current, max), NaN → 0.
  std::int16_t torque_permille(double motor_current_A) const noexcept;
  /// 0x6064 increments → gptd encoder counts (direction, counts per rev).
  std::int32_t encoder_counts(std::int32_t position) const noexcept;

 protected:
  BackendStatus do_configure() override;
  BackendStatus do_activate() override;
  BackendStatus do_deactivate() override;
  BackendStatus do_read(double now_s, SensorFrame& out) noexcept override;
  BackendStatus do_write(const ActuatorCommand& cmd) noexcept override;
  DeviceCounters do_counters() const noexcept override;

 private:
  /// The I/O thread; its counters continue from `base` (earlier connections).
  void io_loop(CanopenStats base);
  void stop_thread() noexcept;
  /// Service thread: wait until pred(stats) or the I/O thread gives up.
  template <typename P>
  bool wait_for(P pred, double timeout_s);

  CanopenConfig c_;
  std::unique_ptr<CanTransport> transport_;
  bool own_transport_ = false;
  std::thread io_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> want_enable_{false};
  std::atomic<std::int16_t> torque_{0};
  serial::Latest<CanopenStats> latest_;
  std::uint32_t read_updates_ = 0;     // [control thread]
  std::int32_t read_counts_ = 0;       // [control thread]
  double read_stamp_s_ = -1.0;         // [control thread]
  std::string error_text_;
};

}  // namespace gpt::canopen
