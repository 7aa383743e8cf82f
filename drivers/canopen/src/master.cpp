// CANopen master for one CiA 402 drive; see gpt/canopen/master.hpp.
#include "gpt/canopen/master.hpp"

namespace gpt::canopen {

using namespace cia402;

const char* to_string(Phase p) noexcept {
  switch (p) {
    case Phase::kIdle: return "idle";
    case Phase::kConfiguring: return "configuring";
    case Phase::kStarting: return "starting";
    case Phase::kSwitchingOn: return "switching on";
    case Phase::kReady: return "ready";
    case Phase::kEnabling: return "enabling";
    case Phase::kEnabled: return "enabled";
    case Phase::kFault: return "fault";
  }
  return "unknown";
}

const char* to_string(MasterFault f) noexcept {
  switch (f) {
    case MasterFault::kNone: return "none";
    case MasterFault::kSdoAbort: return "SDO abort";
    case MasterFault::kSdoTimeout: return "SDO timeout";
    case MasterFault::kNotADrive: return "device type is not a CiA 402 drive";
    case MasterFault::kHeartbeatLost: return "heartbeat lost";
    case MasterFault::kNmtState: return "node left NMT operational";
    case MasterFault::kDriveFault: return "drive left operation enabled";
    case MasterFault::kEmcy: return "emergency message";
    case MasterFault::kBringUpTimeout: return "bring-up timed out";
    case MasterFault::kPdoLost: return "process data (TPDO) lost";
  }
  return "unknown";
}

Master::Master(MasterConfig c) : c_(c) {
  const std::uint8_t n = c_.node;
  auto dl = [this](std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size) {
    steps_.push_back(SdoStep{false, index, sub, value, size});
  };
  steps_.push_back(SdoStep{true, kDeviceType, 0, 0, 4});
  dl(kHeartbeatProducer, 0, c_.heartbeat_ms, 2);
  dl(kModesOfOperation, 0, static_cast<std::uint8_t>(kModeCyclicSyncTorque), 1);
  if (c_.max_torque_permille != 0) dl(kMaxTorque, 0, c_.max_torque_permille, 2);
  if (c_.rated_current_mA != 0) dl(kRatedCurrent, 0, c_.rated_current_mA, 4);
  // RPDO1: controlword + target torque, synchronous (type 1), deadline monitored.
  dl(kRpdo1Comm, 1, kPdoInvalid | (kCobRpdo1 + n), 4);
  dl(kRpdo1Map, 0, 0, 1);
  dl(kRpdo1Map, 1, pdo_map(kControlword, 0, 16), 4);
  dl(kRpdo1Map, 2, pdo_map(kTargetTorque, 0, 16), 4);
  dl(kRpdo1Map, 0, 2, 1);
  dl(kRpdo1Comm, 2, 1, 1);
  dl(kRpdo1Comm, 5, c_.rpdo_deadline_ms, 2);
  dl(kRpdo1Comm, 1, kCobRpdo1 + n, 4);
  // TPDO1: statusword + position actual; TPDO2: velocity actual; every SYNC.
  dl(kTpdo1Comm, 1, kPdoInvalid | (kCobTpdo1 + n), 4);
  dl(kTpdo1Map, 0, 0, 1);
  dl(kTpdo1Map, 1, pdo_map(kStatusword, 0, 16), 4);
  dl(kTpdo1Map, 2, pdo_map(kPositionActual, 0, 32), 4);
  dl(kTpdo1Map, 0, 2, 1);
  dl(kTpdo1Comm, 2, 1, 1);
  dl(kTpdo1Comm, 1, kCobTpdo1 + n, 4);
  dl(kTpdo2Comm, 1, kPdoInvalid | (kCobTpdo2 + n), 4);
  dl(kTpdo2Map, 0, 0, 1);
  dl(kTpdo2Map, 1, pdo_map(kVelocityActual, 0, 32), 4);
  dl(kTpdo2Map, 0, 1, 1);
  dl(kTpdo2Comm, 2, 1, 1);
  dl(kTpdo2Comm, 1, kCobTpdo2 + n, 4);
}

void Master::set_fault(MasterFault f) noexcept {
  if (phase_ == Phase::kFault) return;
  phase_ = Phase::kFault;
  fault_ = f;
}

void Master::start(double now_s, Outbox& out) noexcept {
  if (phase_ != Phase::kIdle) return;
  out.push(nmt(NmtCommand::kEnterPreOperational, c_.node));
  phase_ = Phase::kConfiguring;
  phase_start_s_ = now_s;
  step_ = 0;
  send_step(now_s, out);
}

void Master::send_step(double now_s, Outbox& out) noexcept {
  const SdoStep& s = steps_[step_];
  out.push(s.upload ? sdo_upload(c_.node, s.index, s.sub) : sdo_download(c_.node, s.index, s.sub, s.value, s.size));
  step_sent_s_ = now_s;
}

void Master::step_done(double now_s, Outbox& out) noexcept {
  if (steps_[step_].index == kHeartbeatProducer && c_.heartbeat_ms != 0) {
    hb_armed_ = true;  // the drive produces heartbeats from now on
    last_hb_s_ = now_s;
  }
  if (++step_ < steps_.size()) {
    send_step(now_s, out);
    return;
  }
  out.push(nmt(NmtCommand::kStart, c_.node));
  phase_ = Phase::kStarting;
  phase_start_s_ = now_s;
}

void Master::on_statusword(double now_s) noexcept {
  const State s = drive_state();
  switch (phase_) {
    case Phase::kSwitchingOn:
      if (s == State::kSwitchedOn) {
        phase_ = Phase::kReady;
        phase_start_s_ = now_s;
      }
      break;
    case Phase::kEnabling:
      if (s == State::kOperationEnabled) phase_ = Phase::kEnabled;
      break;
    case Phase::kEnabled:
      if (s != State::kOperationEnabled) set_fault(MasterFault::kDriveFault);
      break;
    case Phase::kReady:
      if (s != State::kSwitchedOn && s != State::kOperationEnabled) set_fault(MasterFault::kDriveFault);
      break;
    default: break;
  }
}

void Master::on_frame(const CanFrame& f, double now_s, Outbox& out) noexcept {
  if (f.extended || f.remote || !valid(f)) return;  // not CANopen traffic
  const std::uint32_t n = c_.node;
  if (f.id == kCobHeartbeat + n) {
    const auto hb = decode_heartbeat(f);
    if (!hb) {
      ++bad_frames_;
      return;
    }
    ++heartbeats_;
    last_hb_s_ = now_s;
    if (phase_ == Phase::kStarting && hb->state == NmtState::kOperational) {
      phase_ = Phase::kSwitchingOn;
      phase_start_s_ = now_s;
    } else if (phase_ >= Phase::kSwitchingOn && phase_ != Phase::kFault && hb->state != NmtState::kOperational) {
      set_fault(MasterFault::kNmtState);
    }
    return;
  }
  if (f.id == kCobEmcy + n) {
    const auto e = decode_emcy(f);
    if (!e) {
      ++bad_frames_;
      return;
    }
    ++emcy_count_;
    last_emcy_ = *e;
    // A drive being reset during bring-up reports its old fault and the
    // reset (code 0); once it is up, any error is a fault of the device.
    if (e->code != 0 && phase_ >= Phase::kReady && phase_ != Phase::kFault) {
      fault_code_ = e->code;
      set_fault(MasterFault::kEmcy);
    }
    return;
  }
  if (f.id == kCobTpdo1 + n) {
    if (f.dlc != 6) {
      ++bad_frames_;
      return;
    }
    fb_.statusword = static_cast<std::uint16_t>(get_le(f, 0, 2));
    fb_.position = static_cast<std::int32_t>(get_le(f, 2, 4));
    ++fb_.updates;
    fb_.stamp_s = now_s;
    have_sw_ = true;
    if (phase_ == Phase::kStarting) {  // PDOs flow only in NMT operational
      phase_ = Phase::kSwitchingOn;
      phase_start_s_ = now_s;
    }
    on_statusword(now_s);
    return;
  }
  if (f.id == kCobTpdo2 + n) {
    if (f.dlc != 4) {
      ++bad_frames_;
      return;
    }
    fb_.velocity = static_cast<std::int32_t>(get_le(f, 0, 4));
    return;
  }
  if (f.id == kCobSdoTx + n) {
    const auto m = decode_sdo(f);
    if (!m) {
      ++bad_frames_;
      return;
    }
    if (phase_ != Phase::kConfiguring) return;  // a late answer
    const SdoStep& s = steps_[step_];
    if (m->index != s.index || m->sub != s.sub) {
      ++bad_frames_;
      return;
    }
    if (m->kind == SdoKind::kAbort) {
      fault_index_ = s.index;
      fault_sub_ = s.sub;
      fault_code_ = m->value;
      set_fault(MasterFault::kSdoAbort);
      return;
    }
    if (s.upload && m->kind == SdoKind::kUploadResponse) {
      if (s.index == kDeviceType && (m->value & 0xFFFF) != kDeviceProfile402) {
        fault_index_ = s.index;
        fault_code_ = m->value;
        set_fault(MasterFault::kNotADrive);
        return;
      }
      step_done(now_s, out);
    } else if (!s.upload && m->kind == SdoKind::kDownloadResponse) {
      step_done(now_s, out);
    } else {
      // Wrong kind of answer (e.g. a segmented upload): abort it and fail.
      out.push(sdo_abort(c_.node, s.index, s.sub, kAbortCommand, true));
      fault_index_ = s.index;
      fault_sub_ = s.sub;
      fault_code_ = kAbortCommand;
      set_fault(MasterFault::kSdoAbort);
    }
  }
}

void Master::poll(double now_s, Outbox& out) noexcept {
  if (phase_ == Phase::kIdle || phase_ == Phase::kFault) return;
  if (phase_ == Phase::kConfiguring && now_s - step_sent_s_ > c_.sdo_timeout_s) {
    const SdoStep& s = steps_[step_];
    out.push(sdo_abort(c_.node, s.index, s.sub, kAbortTimeout, true));
    fault_index_ = s.index;
    fault_sub_ = s.sub;
    fault_code_ = kAbortTimeout;
    set_fault(MasterFault::kSdoTimeout);
    return;
  }
  if (hb_armed_ && now_s - last_hb_s_ > c_.heartbeat_timeout_s) {
    set_fault(MasterFault::kHeartbeatLost);
    return;
  }
  const bool up = phase_ == Phase::kReady || phase_ == Phase::kEnabling || phase_ == Phase::kEnabled;
  if (up && now_s - fb_.stamp_s > c_.heartbeat_timeout_s) {
    set_fault(MasterFault::kPdoLost);
    return;
  }
  const bool bringing_up = phase_ == Phase::kStarting || phase_ == Phase::kSwitchingOn || phase_ == Phase::kEnabling;
  if (bringing_up && now_s - phase_start_s_ > c_.bringup_timeout_s) {
    set_fault(MasterFault::kBringUpTimeout);
    return;
  }
  if (phase_ == Phase::kReady && enable_) {
    phase_ = Phase::kEnabling;
    phase_start_s_ = now_s;
  } else if ((phase_ == Phase::kEnabling || phase_ == Phase::kEnabled) && !enable_) {
    phase_ = Phase::kSwitchingOn;  // back to Switched on, torque off
    phase_start_s_ = now_s;
  }
}

void Master::cycle(double now_s, Outbox& out) noexcept {
  poll(now_s, out);
  if (phase_ == Phase::kIdle || phase_ == Phase::kConfiguring) return;
  const State s = drive_state();
  std::uint16_t cw = kCwDisableVoltage;
  if (phase_ != Phase::kFault && have_sw_) {
    const bool want = phase_ == Phase::kEnabling || phase_ == Phase::kEnabled;
    cw = controlword_toward(s, want, c_.reset_faults, cw_);
  } else if (phase_ != Phase::kFault) {
    cw = kCwShutdown;  // first step from Switch on disabled, before any statusword
  }
  cw_ = cw;
  torque_sent_ = (phase_ == Phase::kEnabled && s == State::kOperationEnabled) ? torque_ : 0;
  CanFrame r;
  r.id = kCobRpdo1 + c_.node;
  r.dlc = 4;
  put_le(r, 0, 2, cw);
  put_le(r, 2, 2, static_cast<std::uint16_t>(torque_sent_));
  out.push(r);
  out.push(sync_frame());
}

void Master::stop(Outbox& out) noexcept {
  if (phase_ != Phase::kIdle && phase_ != Phase::kConfiguring) {
    CanFrame r;
    r.id = kCobRpdo1 + c_.node;
    r.dlc = 4;
    put_le(r, 0, 2, cia402::kCwShutdown);
    put_le(r, 2, 2, 0);
    out.push(r);
    out.push(sync_frame());
  }
  out.push(nmt(NmtCommand::kEnterPreOperational, c_.node));
  cw_ = cia402::kCwShutdown;
  torque_ = torque_sent_ = 0;
  enable_ = false;
  if (phase_ != Phase::kFault) phase_ = Phase::kIdle;
}

}  // namespace gpt::canopen
