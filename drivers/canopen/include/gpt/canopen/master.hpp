// gpt/canopen/master.hpp — a CANopen master for one CiA 402 torque drive:
// pure (frames in, frames out, the caller supplies the time), so it runs
// the same in the drive's I/O thread, against the emulator in a unit test,
// and under a fuzzer.
//
// Bring-up, in order:
//   1. NMT enter pre-operational (PDO mapping may only change there);
//   2. SDO expedited transfers, each answered before the next (timeout
//      `sdo_timeout_s`, an abort is a fault naming the object):
//      read 0x1000 (device type must be a CiA 402 drive, 0x....0192),
//      0x1017 heartbeat producer time, 0x6060 = 10 (cyclic synchronous
//      torque), optional 0x6072 max torque and 0x6075 rated current, RPDO1 = {0x6040 controlword,
//      0x6071 target torque} synchronous with deadline 0x1400:05,
//      TPDO1 = {0x6041 statusword, 0x6064 position actual} and
//      TPDO2 = {0x606C velocity actual}, both on every SYNC (type 1);
//      each PDO disabled (COB-ID bit 31) while its mapping is written
//      (CiA 301 §7.5.2.35/36);
//   3. NMT start; the heartbeat must then say operational;
//   4. CiA 402: controlwords shutdown → switch on (fault reset first if the
//      drive is in Fault) until Switched on: phase kReady, no torque;
//   5. set_enable(true): enable operation; phase kEnabled while the drive
//      reports Operation enabled; torque flows only then.
// Every `cycle()` (the SYNC period) sends RPDO1 then SYNC; the drive applies
// RPDO1 at the SYNC and answers with TPDO1/TPDO2.
//
// Faults (latched until a new Master is made): an SDO abort or timeout, a
// device that is no CiA 402 drive, heartbeat lost for `heartbeat_timeout_s`
// (the node vanished), the heartbeat reporting any state but operational
// after start, the drive leaving Operation enabled by itself (fault bit or
// otherwise), an EMCY with a non-zero code once the drive is up, bring-up
// longer than `bringup_timeout_s`, no TPDO1 for `heartbeat_timeout_s` once
// switched on (the drive stopped answering SYNC). In kFault cycle() keeps sending
// controlword "disable voltage" and zero torque.
#pragma once

#include <cstdint>
#include <vector>

#include "gpt/canopen/cia301.hpp"
#include "gpt/canopen/cia402.hpp"
#include "gpt/canopen/frame.hpp"

namespace gpt::canopen {

struct MasterConfig {
  std::uint8_t node = 1;                 ///< 1..127
  double sdo_timeout_s = 0.1;            ///< one SDO answer
  std::uint16_t heartbeat_ms = 50;       ///< written to the drive's 0x1017
  double heartbeat_timeout_s = 0.2;      ///< no heartbeat for this long = node lost
  std::uint16_t rpdo_deadline_ms = 50;   ///< written to 0x1400:05: the drive drops torque itself after this
  double bringup_timeout_s = 1.0;        ///< NMT start + 402 sequence to Switched on, and again to enabled
  std::uint16_t max_torque_permille = 0; ///< written to 0x6072 when non-zero
  std::uint32_t rated_current_mA = 0;    ///< written to 0x6075 when non-zero (the scale of 0x6071)
  bool reset_faults = true;              ///< clear a drive fault during bring-up
};

enum class Phase : std::uint8_t {
  kIdle = 0,
  kConfiguring = 1,  ///< SDO transfers
  kStarting = 2,     ///< NMT start sent, waiting for an operational heartbeat
  kSwitchingOn = 3,  ///< 402 sequence toward Switched on
  kReady = 4,        ///< Switched on, no torque
  kEnabling = 5,
  kEnabled = 6,      ///< Operation enabled: target torque is applied
  kFault = 7,
};
const char* to_string(Phase p) noexcept;

/// Stable fault numbers (status, logs).
enum class MasterFault : std::uint8_t {
  kNone = 0,
  kSdoAbort = 1,
  kSdoTimeout = 2,
  kNotADrive = 3,
  kHeartbeatLost = 4,
  kNmtState = 5,
  kDriveFault = 6,
  kEmcy = 7,
  kBringUpTimeout = 8,
  kPdoLost = 9,  ///< no TPDO1 for heartbeat_timeout_s once switched on
};
const char* to_string(MasterFault f) noexcept;

/// The newest process data from the drive.
struct DriveFeedback {
  std::uint16_t statusword = 0;
  std::int32_t position = 0;     ///< 0x6064, increments
  std::int32_t velocity = 0;     ///< 0x606C, increments/s
  std::uint32_t updates = 0;     ///< TPDO1 frames received
  double stamp_s = -1.0;         ///< time of the newest TPDO1; <0: never
};

class Master {
 public:
  explicit Master(MasterConfig c);

  /// Begin bring-up at now_s (step 1 and the first SDO).
  void start(double now_s, Outbox& out) noexcept;
  /// A frame received from the bus.
  void on_frame(const CanFrame& f, double now_s, Outbox& out) noexcept;
  /// Timeouts (SDO, heartbeat, bring-up); call at least every cycle.
  void poll(double now_s, Outbox& out) noexcept;
  /// One SYNC period: RPDO1 (controlword, target torque) then SYNC, once the
  /// SDO phase is over.
  void cycle(double now_s, Outbox& out) noexcept;

  /// Leave the drive idle: RPDO1 with "shutdown" and zero torque, SYNC (it
  /// applies them), then NMT enter pre-operational (no more PDOs). Phase
  /// kIdle unless faulted.
  void stop(Outbox& out) noexcept;

  /// Ask for Operation enabled (true) or Switched on (false).
  void set_enable(bool on) noexcept { enable_ = on; }
  /// Target torque, per mille of the drive's rated torque (0x6071); sent
  /// only while kEnabled.
  void set_target_torque(std::int16_t permille) noexcept { torque_ = permille; }

  Phase phase() const noexcept { return phase_; }
  MasterFault fault() const noexcept { return fault_; }
  bool faulted() const noexcept { return phase_ == Phase::kFault; }
  /// For kSdoAbort / kSdoTimeout / kNotADrive: the object and the abort code
  /// (or the device type read).
  std::uint16_t fault_index() const noexcept { return fault_index_; }
  std::uint8_t fault_sub() const noexcept { return fault_sub_; }
  std::uint32_t fault_code() const noexcept { return fault_code_; }

  const DriveFeedback& feedback() const noexcept { return fb_; }
  cia402::State drive_state() const noexcept { return cia402::decode_statusword(fb_.statusword); }
  std::uint16_t controlword() const noexcept { return cw_; }
  std::int16_t torque_sent() const noexcept { return torque_sent_; }

  std::uint32_t emcy_count() const noexcept { return emcy_count_; }
  const Emcy& last_emcy() const noexcept { return last_emcy_; }
  /// Frames for this node that could not be decoded (wrong DLC, bad SDO).
  std::uint32_t bad_frames() const noexcept { return bad_frames_; }
  std::uint32_t heartbeats() const noexcept { return heartbeats_; }

 private:
  struct SdoStep {
    bool upload;
    std::uint16_t index;
    std::uint8_t sub;
    std::uint32_t value;
    std::uint8_t size;
  };
  void send_step(double now_s, Outbox& out) noexcept;
  void step_done(double now_s, Outbox& out) noexcept;
  void set_fault(MasterFault f) noexcept;
  void on_statusword(double now_s) noexcept;

  MasterConfig c_;
  std::vector<SdoStep> steps_;
  std::size_t step_ = 0;
  double step_sent_s_ = 0.0;
  Phase phase_ = Phase::kIdle;
  MasterFault fault_ = MasterFault::kNone;
  std::uint16_t fault_index_ = 0;
  std::uint8_t fault_sub_ = 0;
  std::uint32_t fault_code_ = 0;
  bool enable_ = false;
  std::int16_t torque_ = 0;
  std::int16_t torque_sent_ = 0;
  std::uint16_t cw_ = cia402::kCwDisableVoltage;
  double phase_start_s_ = 0.0;
  bool hb_armed_ = false;
  double last_hb_s_ = 0.0;
  DriveFeedback fb_{};
  bool have_sw_ = false;
  Emcy last_emcy_{};
  std::uint32_t emcy_count_ = 0;
  std::uint32_t bad_frames_ = 0;
  std::uint32_t heartbeats_ = 0;
};

}  // namespace gpt::canopen
