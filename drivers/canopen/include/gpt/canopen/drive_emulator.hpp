// gpt/canopen/drive_emulator.hpp — a CiA 402 torque drive on a CAN bus,
// emulated: frames in → frames out, plus the torque to apply to a plant and
// the position / velocity fed back from it. Pure (the caller gives the
// time); the slcan server (gpt/canopen/slcan_server.hpp) puts it on a
// serial line, gpt-plant puts that on a pseudo-terminal.
//
// What it implements (enough for gptd's master and for a strict test):
//   * NMT slave (CiA 301 §7.3.2): boot-up message, pre-operational,
//     operational, stopped; reset node / communication restore defaults;
//   * heartbeat producer at 0x1017 (ms, 0 = off);
//   * SDO server, expedited only (segmented requests are aborted with
//     0x05040001), with the CiA 301 abort codes for unknown objects and
//     sub-indices, read-only/write-only access, wrong length, values out of
//     range, PDO mapping changes while the PDO is valid (0x08000022),
//     unmappable objects (0x06040041) and overlong mappings (0x06040042);
//   * RPDO1 and TPDO1..2 with configurable mapping and transmission type
//     (0..240 synchronous: RPDO applied at the next SYNC, TPDO sent every
//     n-th SYNC; 254/255 RPDO applied at once); a PDO shorter than its
//     mapping is not processed and raises EMCY 0x8210;
//   * RPDO deadline monitoring (0x1400:05, ms, CiA 301 v4.2 §7.5.2.35):
//     once the first RPDO arrived in operational, a gap longer than the
//     deadline raises EMCY 0x8250 (RPDO timeout) and, in Operation enabled,
//     a fault: the drive takes its torque away by itself. The reset value of
//     the deadline is `rpdo_deadline_ms` (default 100 ms), so a drive the
//     master never configured still stops;
//   * leaving NMT operational while Operation enabled is a fault (EMCY
//     0x8100): the drive never keeps a stale torque;
//   * the CiA 402 state machine (gpt/canopen/cia402.hpp) driven by
//     0x6040, statusword 0x6041, modes 0x6060/0x6061, and torque only in
//     Operation enabled with 0x6060 = 10 (cyclic synchronous torque),
//     clamped to 0x6072; faults injected by the caller (inject_fault) go
//     through Fault reaction active to Fault and send an EMCY; a fault reset
//     sends EMCY 0x0000.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "gpt/canopen/cia301.hpp"
#include "gpt/canopen/cia402.hpp"
#include "gpt/canopen/frame.hpp"

namespace gpt::canopen {

struct DriveEmulatorConfig {
  std::uint8_t node = 1;
  std::uint32_t device_type = 0x00020192;  ///< 0x1000: CiA 402, servo drive
  std::uint16_t heartbeat_ms = 0;          ///< reset value of 0x1017
  std::uint16_t rpdo_deadline_ms = 100;    ///< reset value of 0x1400:05
  std::uint32_t rated_current_mA = 3940;   ///< reset value of 0x6075 (DCM50207 continuous current, §2.2.1 Table 2.1)
};

class DriveEmulator {
 public:
  explicit DriveEmulator(DriveEmulatorConfig c = {});

  /// A frame from the bus (frames of other nodes are ignored).
  void on_frame(const CanFrame& f, double now_s, Outbox& out) noexcept;
  /// Boot-up, heartbeat production, RPDO deadline; call every millisecond or so.
  void poll(double now_s, Outbox& out) noexcept;
  /// Position (0x6064, increments) and velocity (0x606C, increments/s) from the plant.
  void set_feedback(std::int32_t position, std::int32_t velocity) noexcept;
  /// A drive fault (over-current, ...): EMCY `code`, state Fault, torque off.
  void inject_fault(std::uint16_t code, Outbox& out) noexcept;
  /// Power off and on: everything back to reset values, boot-up again.
  void power_cycle() noexcept;

  NmtState nmt_state() const noexcept { return nmt_; }
  cia402::State state() const noexcept { return state_; }
  std::uint16_t statusword() const noexcept;
  /// The torque the power stage applies now, per mille of rated torque
  /// (0 unless Operation enabled in cyclic synchronous torque mode).
  std::int16_t torque_permille() const noexcept;
  /// The same as a motor current through 0x6075 (A, signed).
  double current_A() const noexcept;
  /// An object's value (tests, the plant); nullopt if it does not exist.
  std::optional<std::uint32_t> object(std::uint16_t index, std::uint8_t sub) const noexcept;

  std::uint32_t rpdo_timeouts() const noexcept { return rpdo_timeouts_; }
  std::uint32_t rpdos() const noexcept { return rpdos_; }
  std::uint32_t syncs() const noexcept { return syncs_; }

 private:
  struct Entry {
    std::uint16_t index;
    std::uint8_t sub;
    std::uint8_t bytes;
    bool writable;
    bool readable;
    std::uint8_t map;  ///< 0 none, 1 RPDO, 2 TPDO
    bool is_signed;
    std::uint32_t value;
    std::uint32_t reset_value;
  };
  static constexpr std::size_t kEntries = 48;

  Entry* find(std::uint16_t index, std::uint8_t sub) noexcept;
  const Entry* find(std::uint16_t index, std::uint8_t sub) const noexcept;
  std::uint32_t get(std::uint16_t index, std::uint8_t sub) const noexcept;
  void set(std::uint16_t index, std::uint8_t sub, std::uint32_t v) noexcept;
  void reset_communication() noexcept;
  void reset_application() noexcept;
  void on_sdo(const SdoMessage& m, Outbox& out) noexcept;
  std::uint32_t check_write(const Entry& e, std::uint32_t v, std::uint8_t size) const noexcept;
  void after_write(std::uint16_t index, std::uint8_t sub, Outbox& out) noexcept;
  void apply_rpdo(const CanFrame& f, Outbox& out) noexcept;
  void send_tpdo(std::uint16_t comm, std::uint16_t map, Outbox& out) noexcept;
  void refresh() noexcept;
  std::size_t mapped_bytes(std::uint16_t map) const noexcept;
  void apply_controlword(std::uint16_t cw, Outbox& out) noexcept;
  void fault(std::uint16_t code, std::uint8_t reg_bits, Outbox& out) noexcept;
  void send_emcy(std::uint16_t code, Outbox& out) noexcept;

  DriveEmulatorConfig c_;
  std::array<Entry, kEntries> od_{};
  std::size_t n_entries_ = 0;
  NmtState nmt_ = NmtState::kBootUp;
  bool booted_ = false;
  cia402::State state_ = cia402::State::kNotReadyToSwitchOn;
  std::uint16_t prev_cw_ = 0;
  bool rpdo_pending_ = false;
  CanFrame rpdo_buf_{};
  bool rpdo_seen_ = false;
  double last_rpdo_s_ = 0.0;
  bool rpdo_timed_out_ = false;
  double last_hb_s_ = -1e9;
  double now_s_ = 0.0;
  std::uint32_t sync_count_ = 0;
  std::uint32_t rpdo_timeouts_ = 0;
  std::uint32_t rpdos_ = 0;
  std::uint32_t syncs_ = 0;
};

/// How an emulated drive sits on the plant's shaft: its encoder's
/// increments per revolution, and whether its positive direction is gptd's
/// (the cable unwinding, +1) or the opposite (-1). The same two numbers as
/// the canopen device's drive_counts_per_rev and direction.
struct DriveMount {
  int counts_per_rev = 4000;  ///< DCM50207's encoder, 4000 counts/rev (§2.2.1)
  int direction = 1;
  /// Plant shaft angle / speed (gptd's sign) → 0x6064 / 0x606C.
  std::int32_t position(double angle_rad) const noexcept;
  std::int32_t velocity(double speed_rad_s) const noexcept;
  /// The current the drive applies, in gptd's sign (+ unwinds the cable).
  double motor_current_A(const DriveEmulator& d) const noexcept { return direction * d.current_A(); }
  /// Both feedback values at once.
  void feed(DriveEmulator& d, double angle_rad, double speed_rad_s) const noexcept {
    d.set_feedback(position(angle_rad), velocity(speed_rad_s));
  }
};

}  // namespace gpt::canopen
