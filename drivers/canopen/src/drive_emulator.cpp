// CiA 402 drive emulator; see gpt/canopen/drive_emulator.hpp.
#include "gpt/canopen/drive_emulator.hpp"

#include <algorithm>
#include <cmath>

namespace gpt::canopen {

using namespace cia402;

namespace {
constexpr std::uint8_t kMapNone = 0, kMapRx = 1, kMapTx = 2;
constexpr std::uint8_t kErrGeneric = 0x01, kErrCurrent = 0x02, kErrComm = 0x10;

bool pdo_valid(std::uint32_t cob) noexcept { return (cob & kPdoInvalid) == 0; }

std::int32_t sign_extend(std::uint32_t v, std::uint8_t bytes) noexcept {
  if (bytes >= 4) return static_cast<std::int32_t>(v);
  const std::uint32_t bits = 8u * bytes;
  const std::uint32_t m = 1u << (bits - 1);
  v &= (1u << bits) - 1u;
  return static_cast<std::int32_t>((v ^ m) - m);
}
}  // namespace

DriveEmulator::DriveEmulator(DriveEmulatorConfig c) : c_(c) {
  const std::uint32_t n = c_.node;
  auto add = [this](std::uint16_t index, std::uint8_t sub, std::uint8_t bytes, bool w, std::uint8_t map, bool sgn,
                    std::uint32_t v) { od_[n_entries_++] = Entry{index, sub, bytes, w, true, map, sgn, v, v}; };
  add(kDeviceType, 0, 4, false, kMapNone, false, c_.device_type);
  add(kErrorRegister, 0, 1, false, kMapTx, false, 0);
  add(kHeartbeatProducer, 0, 2, true, kMapNone, false, c_.heartbeat_ms);
  add(kRpdo1Comm, 0, 1, false, kMapNone, false, 5);
  add(kRpdo1Comm, 1, 4, true, kMapNone, false, kCobRpdo1 + n);
  add(kRpdo1Comm, 2, 1, true, kMapNone, false, 255);
  add(kRpdo1Comm, 5, 2, true, kMapNone, false, c_.rpdo_deadline_ms);
  add(kRpdo1Map, 0, 1, true, kMapNone, false, 2);
  add(kRpdo1Map, 1, 4, true, kMapNone, false, pdo_map(kControlword, 0, 16));
  add(kRpdo1Map, 2, 4, true, kMapNone, false, pdo_map(kTargetTorque, 0, 16));
  add(kRpdo1Map, 3, 4, true, kMapNone, false, 0);
  add(kRpdo1Map, 4, 4, true, kMapNone, false, 0);
  for (int t = 0; t < 2; ++t) {
    const auto comm = static_cast<std::uint16_t>(kTpdo1Comm + t);
    const auto map = static_cast<std::uint16_t>(kTpdo1Map + t);
    add(comm, 0, 1, false, kMapNone, false, 5);
    add(comm, 1, 4, true, kMapNone, false, (t == 0 ? kCobTpdo1 + n : kPdoInvalid | (kCobTpdo2 + n)));
    add(comm, 2, 1, true, kMapNone, false, 255);
    add(comm, 5, 2, true, kMapNone, false, 0);
    add(map, 0, 1, true, kMapNone, false, t == 0 ? 1 : 0);
    add(map, 1, 4, true, kMapNone, false, t == 0 ? pdo_map(kStatusword, 0, 16) : 0);
    add(map, 2, 4, true, kMapNone, false, 0);
    add(map, 3, 4, true, kMapNone, false, 0);
    add(map, 4, 4, true, kMapNone, false, 0);
  }
  add(kControlword, 0, 2, true, kMapRx, false, 0);
  add(kStatusword, 0, 2, false, kMapTx, false, 0);
  add(kModesOfOperation, 0, 1, true, kMapRx, true, 0);
  add(kModesDisplay, 0, 1, false, kMapTx, true, 0);
  add(kPositionActual, 0, 4, false, kMapTx, true, 0);
  add(kVelocityActual, 0, 4, false, kMapTx, true, 0);
  add(kTargetTorque, 0, 2, true, kMapRx, true, 0);
  add(kMaxTorque, 0, 2, true, kMapNone, false, 1000);
  add(kRatedCurrent, 0, 4, true, kMapNone, false, c_.rated_current_mA);
  // Rated torque = K_t · rated current: 0.076 N·m/A × 3.94 A ≈ 299 mN·m (§2.2.1, Table 2.1).
  add(kRatedTorque, 0, 4, true, kMapNone, false, 299);
  add(kTorqueActual, 0, 2, false, kMapTx, true, 0);
}

DriveEmulator::Entry* DriveEmulator::find(std::uint16_t index, std::uint8_t sub) noexcept {
  for (std::size_t i = 0; i < n_entries_; ++i)
    if (od_[i].index == index && od_[i].sub == sub) return &od_[i];
  return nullptr;
}
const DriveEmulator::Entry* DriveEmulator::find(std::uint16_t index, std::uint8_t sub) const noexcept {
  return const_cast<DriveEmulator*>(this)->find(index, sub);
}
std::uint32_t DriveEmulator::get(std::uint16_t index, std::uint8_t sub) const noexcept {
  const Entry* e = find(index, sub);
  return e != nullptr ? e->value : 0;
}
void DriveEmulator::set(std::uint16_t index, std::uint8_t sub, std::uint32_t v) noexcept {
  if (Entry* e = find(index, sub)) e->value = v;
}

std::optional<std::uint32_t> DriveEmulator::object(std::uint16_t index, std::uint8_t sub) const noexcept {
  const_cast<DriveEmulator*>(this)->refresh();
  const Entry* e = find(index, sub);
  if (e == nullptr) return std::nullopt;
  return e->value;
}

std::uint16_t DriveEmulator::statusword() const noexcept {
  std::uint16_t sw = statusword_bits(state_) | kSwRemote;
  if (state_ == State::kReadyToSwitchOn || state_ == State::kSwitchedOn || state_ == State::kOperationEnabled ||
      state_ == State::kQuickStopActive)
    sw |= kSwVoltageEnabled;
  return sw;
}

std::int16_t DriveEmulator::torque_permille() const noexcept {
  if (nmt_ != NmtState::kOperational || state_ != State::kOperationEnabled) return 0;
  if (static_cast<std::int8_t>(get(kModesOfOperation, 0)) != kModeCyclicSyncTorque) return 0;
  const int max = static_cast<int>(get(kMaxTorque, 0));
  const int t = sign_extend(get(kTargetTorque, 0), 2);
  return static_cast<std::int16_t>(std::clamp(t, -max, max));
}

double DriveEmulator::current_A() const noexcept {
  return torque_permille() / 1000.0 * static_cast<double>(get(kRatedCurrent, 0)) / 1000.0;
}

void DriveEmulator::refresh() noexcept {
  set(kStatusword, 0, statusword());
  set(kModesDisplay, 0, get(kModesOfOperation, 0));
  set(kTorqueActual, 0, static_cast<std::uint16_t>(torque_permille()));
}

void DriveEmulator::set_feedback(std::int32_t position, std::int32_t velocity) noexcept {
  set(kPositionActual, 0, static_cast<std::uint32_t>(position));
  set(kVelocityActual, 0, static_cast<std::uint32_t>(velocity));
}

void DriveEmulator::reset_communication() noexcept {
  for (std::size_t i = 0; i < n_entries_; ++i)
    if (od_[i].index < 0x2000) od_[i].value = od_[i].reset_value;
  rpdo_pending_ = rpdo_seen_ = rpdo_timed_out_ = false;
  sync_count_ = 0;
}

void DriveEmulator::reset_application() noexcept {
  for (std::size_t i = 0; i < n_entries_; ++i)
    if (od_[i].index >= 0x6000) od_[i].value = od_[i].reset_value;
  state_ = State::kNotReadyToSwitchOn;
  prev_cw_ = 0;
}

void DriveEmulator::power_cycle() noexcept {
  reset_application();
  reset_communication();
  set(kErrorRegister, 0, 0);
  nmt_ = NmtState::kBootUp;
  booted_ = false;
}

void DriveEmulator::send_emcy(std::uint16_t code, Outbox& out) noexcept {
  Emcy e;
  e.node = c_.node;
  e.code = code;
  e.error_register = static_cast<std::uint8_t>(get(kErrorRegister, 0));
  if (nmt_ != NmtState::kStopped) out.push(emcy(e));
}

void DriveEmulator::fault(std::uint16_t code, std::uint8_t reg_bits, Outbox& out) noexcept {
  // Transition 13 then 14: Fault reaction active (torque off) → Fault.
  state_ = State::kFault;
  set(kErrorRegister, 0, get(kErrorRegister, 0) | kErrGeneric | reg_bits);
  send_emcy(code, out);
}

void DriveEmulator::inject_fault(std::uint16_t code, Outbox& out) noexcept {
  fault(code, (code & 0xF000) == 0x2000 ? kErrCurrent : 0, out);
}

void DriveEmulator::apply_controlword(std::uint16_t cw, Outbox& out) noexcept {
  const State next = next_state(state_, cw, prev_cw_);
  if (state_ == State::kFault && next != State::kFault) {
    set(kErrorRegister, 0, 0);
    send_emcy(0x0000, out);  // error reset
  }
  state_ = next;
  prev_cw_ = cw;
  set(kControlword, 0, cw);
}

void DriveEmulator::poll(double now_s, Outbox& out) noexcept {
  now_s_ = now_s;
  if (!booted_) {
    // Initialisation finished: boot-up message, pre-operational (CiA 301
    // §7.3.2.1); the power drive system goes to Switch on disabled (0, 1).
    booted_ = true;
    nmt_ = NmtState::kPreOperational;
    out.push(heartbeat(c_.node, NmtState::kBootUp));
    last_hb_s_ = now_s;
    if (state_ == State::kNotReadyToSwitchOn) state_ = State::kSwitchOnDisabled;
    return;
  }
  const std::uint32_t hb_ms = get(kHeartbeatProducer, 0);
  if (hb_ms != 0 && now_s - last_hb_s_ >= hb_ms / 1000.0) {
    out.push(heartbeat(c_.node, nmt_));
    last_hb_s_ = now_s;
  }
  const std::uint32_t deadline_ms = get(kRpdo1Comm, 5);
  if (nmt_ == NmtState::kOperational && pdo_valid(get(kRpdo1Comm, 1)) && deadline_ms != 0 && rpdo_seen_ &&
      !rpdo_timed_out_ && now_s - last_rpdo_s_ > deadline_ms / 1000.0) {
    rpdo_timed_out_ = true;
    ++rpdo_timeouts_;
    if (state_ == State::kOperationEnabled || state_ == State::kQuickStopActive) {
      fault(0x8250, kErrComm, out);
    } else {
      send_emcy(0x8250, out);
    }
  }
}

std::size_t DriveEmulator::mapped_bytes(std::uint16_t map) const noexcept {
  std::size_t bits = 0;
  const std::uint32_t n = get(map, 0);
  for (std::uint32_t i = 1; i <= n && i <= 4; ++i) bits += get(map, static_cast<std::uint8_t>(i)) & 0xFF;
  return (bits + 7) / 8;
}

void DriveEmulator::apply_rpdo(const CanFrame& f, Outbox& out) noexcept {
  const std::uint32_t n = get(kRpdo1Map, 0);
  std::size_t at = 0;
  for (std::uint32_t i = 1; i <= n && i <= 4; ++i) {
    const std::uint32_t m = get(kRpdo1Map, static_cast<std::uint8_t>(i));
    const auto index = static_cast<std::uint16_t>(m >> 16);
    const auto sub = static_cast<std::uint8_t>(m >> 8);
    const std::size_t bytes = (m & 0xFF) / 8;
    const std::uint32_t v = get_le(f, at, bytes);
    at += bytes;
    if (index == kControlword && sub == 0) {
      apply_controlword(static_cast<std::uint16_t>(v), out);
    } else {
      set(index, sub, v);
    }
  }
}

void DriveEmulator::send_tpdo(std::uint16_t comm, std::uint16_t map, Outbox& out) noexcept {
  refresh();
  CanFrame f;
  f.id = get(comm, 1) & kMaxStdId;
  const std::uint32_t n = get(map, 0);
  std::size_t at = 0;
  for (std::uint32_t i = 1; i <= n && i <= 4; ++i) {
    const std::uint32_t m = get(map, static_cast<std::uint8_t>(i));
    const std::size_t bytes = (m & 0xFF) / 8;
    put_le(f, at, bytes, get(static_cast<std::uint16_t>(m >> 16), static_cast<std::uint8_t>(m >> 8)));
    at += bytes;
  }
  f.dlc = static_cast<std::uint8_t>(at);
  out.push(f);
}

std::uint32_t DriveEmulator::check_write(const Entry& e, std::uint32_t v, std::uint8_t size) const noexcept {
  if (!e.writable) return kAbortReadOnly;
  if (size != 0 && size > e.bytes) return kAbortLengthHigh;
  if (size != 0 && size < e.bytes) return kAbortLengthLow;
  const bool is_map = (e.index >= 0x1600 && e.index <= 0x17FF) || (e.index >= 0x1A00 && e.index <= 0x1BFF);
  const bool is_comm = (e.index >= 0x1400 && e.index <= 0x15FF) || (e.index >= 0x1800 && e.index <= 0x19FF);
  if (is_map) {
    const auto comm = static_cast<std::uint16_t>(e.index - 0x200);
    if (pdo_valid(get(comm, 1))) return kAbortDeviceState;  // change the mapping only while the PDO is off
    if (e.sub == 0) {
      if (v > 4) return kAbortRangeHigh;
      std::uint32_t bits = 0;
      for (std::uint32_t i = 1; i <= v; ++i) {
        const std::uint32_t m = get(e.index, static_cast<std::uint8_t>(i));
        const Entry* o = find(static_cast<std::uint16_t>(m >> 16), static_cast<std::uint8_t>(m >> 8));
        if (o == nullptr) return kAbortNoObject;
        const std::uint8_t want = e.index < 0x1800 ? kMapRx : kMapTx;
        if (o->map != want || (m & 0xFF) != 8u * o->bytes) return kAbortNotMappable;
        bits += m & 0xFF;
      }
      if (bits > 64) return kAbortPdoLength;
    } else if (get(e.index, 0) != 0) {
      return kAbortDeviceState;  // sub-index 0 must be 0 while entries change (CiA 301 §7.5.2.36)
    }
  }
  if (is_comm && e.sub == 1) {
    if ((v & 0x20000000u) != 0) return kAbortRange;  // 29-bit identifiers not supported
    if (pdo_valid(v) && pdo_valid(e.value) && (v & kMaxStdId) != (e.value & kMaxStdId)) return kAbortRange;
    if ((v & ~(kPdoInvalid | 0x40000000u)) > kMaxStdId) return kAbortRange;
  }
  if (is_comm && e.sub == 2 && v > 240 && v < 254) return kAbortRange;
  if (e.index == kModesOfOperation) {
    const auto mode = static_cast<std::int8_t>(v);
    if (mode != 0 && mode != kModeCyclicSyncTorque) return kAbortRange;
  }
  return 0;
}

void DriveEmulator::on_sdo(const SdoMessage& m, Outbox& out) noexcept {
  const std::uint8_t n = c_.node;
  if (m.kind != SdoKind::kDownloadRequest && m.kind != SdoKind::kUploadRequest) {
    if (m.kind == SdoKind::kUnsupported) out.push(sdo_abort(n, m.index, m.sub, kAbortCommand, false));
    return;  // a client's abort needs no answer
  }
  Entry* e = find(m.index, m.sub);
  if (e == nullptr) {
    bool index_exists = false;
    for (std::size_t i = 0; i < n_entries_; ++i) index_exists = index_exists || od_[i].index == m.index;
    out.push(sdo_abort(n, m.index, m.sub, index_exists ? kAbortNoSubindex : kAbortNoObject, false));
    return;
  }
  if (m.kind == SdoKind::kUploadRequest) {
    refresh();
    out.push(sdo_upload_ok(n, m.index, m.sub, e->value, e->bytes));
    return;
  }
  // An expedited download that does not indicate its size carries four
  // bytes of which only the object's own are data (CiA 301 §7.2.4.3.3).
  const std::uint32_t value = e->bytes >= 4 ? m.value : m.value & ((std::uint32_t{1} << (8u * e->bytes)) - 1u);
  const std::uint32_t abort = check_write(*e, value, m.size);
  if (abort != 0) {
    out.push(sdo_abort(n, m.index, m.sub, abort, false));
    return;
  }
  if (m.index == kControlword && m.sub == 0) {
    apply_controlword(static_cast<std::uint16_t>(value), out);
  } else {
    e->value = value;
  }
  out.push(sdo_download_ok(n, m.index, m.sub));
}

void DriveEmulator::on_frame(const CanFrame& f, double now_s, Outbox& out) noexcept {
  now_s_ = now_s;
  if (f.extended || f.remote || !valid(f) || !booted_) return;
  const std::uint32_t n = c_.node;
  if (f.id == kCobNmt) {
    const auto m = decode_nmt(f);
    if (!m || (m->node != 0 && m->node != n)) return;
    const bool was_enabled = nmt_ == NmtState::kOperational && state_ == State::kOperationEnabled;
    switch (m->command) {
      case NmtCommand::kStart:
        if (nmt_ != NmtState::kOperational) {
          nmt_ = NmtState::kOperational;
          rpdo_seen_ = rpdo_timed_out_ = false;
        }
        break;
      case NmtCommand::kStop:
        nmt_ = NmtState::kStopped;
        if (was_enabled) fault(0x8100, kErrComm, out);
        break;
      case NmtCommand::kEnterPreOperational:
        nmt_ = NmtState::kPreOperational;
        if (was_enabled) fault(0x8100, kErrComm, out);
        break;
      case NmtCommand::kResetNode:
        reset_application();
        reset_communication();
        set(kErrorRegister, 0, 0);
        booted_ = false;
        nmt_ = NmtState::kBootUp;
        break;
      case NmtCommand::kResetCommunication:
        if (was_enabled) fault(0x8100, kErrComm, out);
        reset_communication();
        booted_ = false;
        nmt_ = NmtState::kBootUp;
        break;
    }
    return;
  }
  if (nmt_ == NmtState::kStopped) return;  // only NMT in Stopped
  if (f.id == kCobSdoRx + n) {
    const auto m = decode_sdo(f);
    if (m) on_sdo(*m, out);
    return;
  }
  if (is_sync(f)) {
    if (nmt_ != NmtState::kOperational) return;
    ++syncs_;
    ++sync_count_;
    if (rpdo_pending_) {
      rpdo_pending_ = false;
      apply_rpdo(rpdo_buf_, out);
    }
    for (int t = 0; t < 2; ++t) {
      const auto comm = static_cast<std::uint16_t>(kTpdo1Comm + t);
      const std::uint32_t type = get(comm, 2);
      if (!pdo_valid(get(comm, 1)) || type > 240) continue;
      if (type == 0 || sync_count_ % type == 0) send_tpdo(comm, static_cast<std::uint16_t>(kTpdo1Map + t), out);
    }
    return;
  }
  const std::uint32_t rcob = get(kRpdo1Comm, 1);
  if (nmt_ == NmtState::kOperational && pdo_valid(rcob) && f.id == (rcob & kMaxStdId)) {
    if (f.dlc < mapped_bytes(kRpdo1Map)) {
      send_emcy(0x8210, out);  // PDO not processed due to length error
      return;
    }
    ++rpdos_;
    rpdo_seen_ = true;
    rpdo_timed_out_ = false;
    last_rpdo_s_ = now_s;
    if (get(kRpdo1Comm, 2) <= 240) {
      rpdo_buf_ = f;
      rpdo_pending_ = true;
    } else {
      apply_rpdo(f, out);
    }
  }
}

namespace {
std::int32_t wrap32(double v) noexcept {
  // Increments wrap like a 32-bit counter (the drive's 0x6064 is i32).
  if (!std::isfinite(v)) return 0;
  const double m = std::fmod(std::nearbyint(v), 4294967296.0);
  const double w = m < -2147483648.0 ? m + 4294967296.0 : (m >= 2147483648.0 ? m - 4294967296.0 : m);
  return static_cast<std::int32_t>(w);
}
constexpr double kTwoPi = 6.283185307179586;
}  // namespace

std::int32_t DriveMount::position(double angle_rad) const noexcept {
  return wrap32(direction * angle_rad / kTwoPi * counts_per_rev);
}

std::int32_t DriveMount::velocity(double speed_rad_s) const noexcept {
  return wrap32(direction * speed_rad_s / kTwoPi * counts_per_rev);
}

}  // namespace gpt::canopen
