// The "canopen" device component; see gpt/canopen/canopen_device.hpp.
#include "gpt/canopen/canopen_device.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "gpt/canopen/slcan.hpp"
#include "gpt/canopen/slcan_transport.hpp"
#include "gpt/canopen/socketcan.hpp"
#include "gpt/rt/rt.hpp"
#include "gpt/serial/port.hpp"

namespace gpt::canopen {

namespace {
double mono_s() noexcept { return static_cast<double>(rt::monotonic_ns()) * 1e-9; }
std::uint16_t to_ms(double s) noexcept {
  return static_cast<std::uint16_t>(std::clamp(std::lround(s * 1000.0), 0L, 65535L));
}
}  // namespace

MasterConfig CanopenConfig::master() const noexcept {
  MasterConfig m;
  m.node = static_cast<std::uint8_t>(node);
  m.sdo_timeout_s = sdo_timeout_s;
  m.heartbeat_ms = to_ms(heartbeat_period_s);
  m.heartbeat_timeout_s = heartbeat_timeout_s;
  m.rpdo_deadline_ms = to_ms(rpdo_deadline_s);
  m.bringup_timeout_s = bringup_timeout_s;
  m.max_torque_permille =
      static_cast<std::uint16_t>(std::clamp(std::lround(max_current_A / rated_current_A * 1000.0), 1L, 32767L));
  m.rated_current_mA = static_cast<std::uint32_t>(std::lround(rated_current_A * 1000.0));
  m.reset_faults = true;
  return m;
}

CanopenConfig read_canopen(yamlcheck::Reader& r) {
  CanopenConfig c;
  r.opt("name", c.name);
  if (c.name.empty() || c.name.size() > 32) r.error("must be 1..32 characters", "name");
  int link = 0;
  if (!r.has("transport")) r.error("transport: slcan or socketcan is required");
  r.opt_enum("transport", link, {"slcan", "socketcan"});
  c.link = static_cast<CanopenConfig::Link>(link);
  if (c.link == CanopenConfig::Link::kSlcan) {
    if (!r.has("port")) r.error("port: the slcan adapter's serial line is required (transport slcan)");
    r.opt("port", c.port);
    if (r.has("port") && c.port.empty()) r.error("must not be empty", "port");
    if (r.opt("baud", c.baud) && !serial::baud_supported(c.baud))
      r.error("must be 0 (leave the line speed) or 9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600",
              "baud");
    int bitrate = 500000;
    if (r.opt("bitrate", bitrate) && slcan::bitrate_code(static_cast<std::uint32_t>(bitrate)) < 0)
      r.error("slcan bit rates: 10000, 20000, 50000, 100000, 125000, 250000, 500000, 800000, 1000000", "bitrate");
    c.bitrate = static_cast<std::uint32_t>(bitrate);
    if (r.has("interface")) r.error("only with transport socketcan", "interface");
  } else {
    if (!r.has("interface")) r.error("interface: the SocketCAN interface (can0) is required (transport socketcan)");
    r.opt("interface", c.interface);
    if (r.has("interface") && (c.interface.empty() || c.interface.size() > 15))
      r.error("must be 1..15 characters", "interface");
    for (const char* k : {"port", "baud", "bitrate"})
      if (r.has(k)) r.error(std::string("only with transport slcan (a SocketCAN interface has its own bit rate)"), k);
  }
  r.opt("node", c.node, yamlcheck::between(1, 127));
  r.opt("sync_period_s", c.sync_period_s, yamlcheck::between(0.0005, 0.1));
  r.opt("heartbeat_period_s", c.heartbeat_period_s, yamlcheck::between(0.01, 1.0));
  r.opt("heartbeat_timeout_s", c.heartbeat_timeout_s, yamlcheck::between(0.02, 5.0));
  r.opt("rpdo_deadline_s", c.rpdo_deadline_s, yamlcheck::between(0.001, 1.0));
  r.opt("sdo_timeout_s", c.sdo_timeout_s, yamlcheck::between(0.005, 5.0));
  r.opt("bringup_timeout_s", c.bringup_timeout_s, yamlcheck::between(0.05, 30.0));
  r.opt("rated_current_A", c.rated_current_A, yamlcheck::Range{0.0, 100.0, true, false});
  r.opt("max_current_A", c.max_current_A, yamlcheck::Range{0.0, 100.0, true, false});
  r.opt("direction", c.direction);
  if (c.direction != 1 && c.direction != -1) r.error("must be 1 or -1", "direction");
  r.opt("encoder", c.encoder);
  r.opt("drive_counts_per_rev", c.drive_counts_per_rev, yamlcheck::between(4, 1 << 24));
  r.opt("encoder_counts_per_rev", c.encoder_counts_per_rev, yamlcheck::between(4, 1 << 24));
  if (c.heartbeat_timeout_s < 2.0 * c.heartbeat_period_s)
    r.error("must be at least twice heartbeat_period_s (one lost heartbeat is no lost node)", "heartbeat_timeout_s");
  if (c.rpdo_deadline_s < 2.0 * c.sync_period_s)
    r.error("must be at least twice sync_period_s", "rpdo_deadline_s");
  if (c.max_current_A > 32.0 * c.rated_current_A)
    r.error("must be at most 32 × rated_current_A (0x6072 is per mille of rated torque)", "max_current_A");
  return c;
}

CanopenDevice::CanopenDevice(CanopenConfig c, std::unique_ptr<CanTransport> transport)
    : c_(std::move(c)), transport_(std::move(transport)) {}

CanopenDevice::~CanopenDevice() {
  stop_thread();
  if (transport_) transport_->close();
}

std::string CanopenDevice::detail() const {
  if (!error_text_.empty()) return error_text_;
  const CanopenStats s = stats();
  if (s.link_lost) return std::string("canopen ") + c_.name + ": link lost";
  if (s.fault == MasterFault::kNone) return {};
  return std::string("canopen ") + c_.name + ": " + to_string(s.fault);
}

CanopenStats CanopenDevice::stats() const noexcept {
  CanopenStats s{};
  (void)latest_.read(s, 64);
  return s;
}

std::int16_t CanopenDevice::torque_permille(double motor_current_A) const noexcept {
  if (!std::isfinite(motor_current_A)) return 0;
  const double max = std::min(c_.max_current_A, 32.0 * c_.rated_current_A);
  const double i = std::clamp(motor_current_A * c_.direction, -max, max);
  return static_cast<std::int16_t>(std::lround(i / c_.rated_current_A * 1000.0));
}

std::int32_t CanopenDevice::encoder_counts(std::int32_t position) const noexcept {
  std::int64_t v = position;
  if (c_.drive_counts_per_rev != c_.encoder_counts_per_rev)
    v = v * c_.encoder_counts_per_rev / c_.drive_counts_per_rev;
  return static_cast<std::int32_t>(v * c_.direction);
}

void CanopenDevice::stop_thread() noexcept {
  stop_.store(true, std::memory_order_release);
  if (io_.joinable()) io_.join();
}

template <typename P>
bool CanopenDevice::wait_for(P pred, double timeout_s) {
  const double until = mono_s() + timeout_s;
  for (;;) {
    const CanopenStats s = stats();
    if (pred(s)) return true;
    if (s.link_lost || s.phase == Phase::kFault || mono_s() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

// The drive's own I/O thread: the master, the bus, the SYNC clock.
void CanopenDevice::io_loop(CanopenStats base) {
  CanTransport& tr = *transport_;
  Master m(c_.master());
  Outbox out;
  CanopenStats st = base;
  const std::uint32_t tr_bad0 = tr.bad_frames(), tr_adapter0 = tr.adapter_errors();
  bool lost = false;
  auto flush = [&] {
    CanFrame f;
    while (out.pop(f)) {
      if (lost) continue;
      const LinkStatus s = tr.send(f, c_.sync_period_s);
      if (s == LinkStatus::kDisconnected || s == LinkStatus::kError) lost = true;
    }
  };
  auto publish = [&] {
    st.phase = m.phase();
    st.fault = m.fault();
    st.fault_code = m.fault_code();
    st.fault_index = m.fault_index();
    st.link_lost = lost;
    st.statusword = m.feedback().statusword;
    st.position = m.feedback().position;
    st.velocity = m.feedback().velocity;
    st.updates = m.feedback().updates;
    st.bad_frames = base.bad_frames + m.bad_frames() + (tr.bad_frames() - tr_bad0);
    st.emcy = base.emcy + m.emcy_count();
    if (m.emcy_count() != 0) st.last_emcy_code = m.last_emcy().code;
    st.adapter_errors = base.adapter_errors + (tr.adapter_errors() - tr_adapter0);
    st.torque_sent = m.torque_sent();
    latest_.write(st);
  };
  const double period = c_.sync_period_s;
  double t = mono_s();
  m.start(t, out);
  flush();
  double next_sync = t + period;
  std::uint32_t updates_at_sync = 0;
  while (!stop_.load(std::memory_order_acquire) && !lost) {
    t = mono_s();
    if (t >= next_sync) {
      if (m.phase() == Phase::kEnabled && m.feedback().updates == updates_at_sync) ++st.gaps;
      updates_at_sync = m.feedback().updates;
      m.set_enable(want_enable_.load(std::memory_order_acquire));
      m.set_target_torque(torque_.load(std::memory_order_acquire));
      m.cycle(t, out);
      flush();
      next_sync += period;
      if (next_sync < t) next_sync = t + period;  // overrun: skip, never burst
      publish();
    }
    CanFrame f;
    const double wait = std::max(0.0, next_sync - mono_s());
    const LinkStatus s = tr.receive(f, wait);
    if (s == LinkStatus::kOk) {
      ++st.frames;
      m.on_frame(f, mono_s(), out);
      flush();
    } else if (s == LinkStatus::kDisconnected || s == LinkStatus::kError) {
      lost = true;
    }
  }
  if (!lost) {
    m.stop(out);  // torque off, drive idle, then pre-operational
    flush();
  }
  publish();
}

BackendStatus CanopenDevice::do_configure() {
  stop_thread();
  // A fresh snapshot (phase idle) that keeps the counters of the earlier
  // connections; the new I/O thread counts on from it, so they never go back.
  const CanopenStats prev = stats();
  CanopenStats base{};
  base.frames = prev.frames;
  base.bad_frames = prev.bad_frames;
  base.gaps = prev.gaps;
  base.emcy = prev.emcy;
  base.last_emcy_code = prev.last_emcy_code;
  base.adapter_errors = prev.adapter_errors;
  latest_.write(base);  // no I/O thread runs now: this thread is the one writer
  if (!transport_ || own_transport_) {
    if (c_.link == CanopenConfig::Link::kSlcan) {
      SlcanConfig sc;
      sc.path = c_.port;
      sc.baud = c_.baud;
      sc.bitrate = c_.bitrate;
      transport_ = std::make_unique<SlcanTransport>(sc);
    } else {
      transport_ = std::make_unique<SocketCanTransport>(c_.interface);
    }
    own_transport_ = true;
  }
  const LinkStatus ls = transport_->open();
  if (ls != LinkStatus::kOk) {
    error_text_ = transport_->error();
    return ls == LinkStatus::kError ? BackendStatus::kError : BackendStatus::kDisconnected;
  }
  want_enable_.store(false);
  torque_.store(0);
  read_updates_ = 0;
  stop_.store(false);
  io_ = std::thread([this, base] {
    (void)rt::enter_io_thread();  // below the control thread (gpt/rt/rt.hpp)
    io_loop(base);
  });
  // Bring-up: every SDO may take its timeout, then NMT start and the 402 steps.
  const double budget = 30 * c_.sdo_timeout_s + c_.bringup_timeout_s + 0.5;
  if (wait_for([](const CanopenStats& s) { return s.phase == Phase::kReady; }, budget)) {
    error_text_.clear();
    return BackendStatus::kOk;
  }
  const CanopenStats s = stats();
  stop_thread();
  transport_->close();
  if (s.link_lost) {
    error_text_ = std::string("canopen ") + c_.name + ": link lost during bring-up" +
                  (transport_->error().empty() ? "" : ": " + transport_->error());
    return BackendStatus::kDisconnected;
  }
  error_text_ = std::string("canopen ") + c_.name + ": " + to_string(s.fault);
  if (s.fault == MasterFault::kSdoAbort || s.fault == MasterFault::kSdoTimeout) {
    char buf[96];
    std::snprintf(buf, sizeof buf, " at 0x%04X: 0x%08X ", static_cast<unsigned>(s.fault_index),
                  static_cast<unsigned>(s.fault_code));
    error_text_ += buf;
    error_text_ += sdo_abort_text(s.fault_code);
  } else if (s.fault == MasterFault::kEmcy) {
    error_text_ += std::string(": ") + emcy_text(static_cast<std::uint16_t>(s.fault_code));
  } else if (s.fault == MasterFault::kNone) {
    error_text_ += ": bring-up did not finish in time";
  }
  return s.fault == MasterFault::kSdoTimeout || s.fault == MasterFault::kNone ? BackendStatus::kTimeout
                                                                              : BackendStatus::kError;
}

BackendStatus CanopenDevice::do_activate() {
  if (!io_.joinable()) return BackendStatus::kNotActive;
  torque_.store(0);
  want_enable_.store(true, std::memory_order_release);
  if (wait_for([](const CanopenStats& s) { return s.phase == Phase::kEnabled; }, c_.bringup_timeout_s + 0.1))
    return BackendStatus::kOk;
  const CanopenStats s = stats();
  error_text_ = std::string("canopen ") + c_.name + ": enabling failed: " +
                (s.link_lost ? "link lost" : to_string(s.fault));
  return s.link_lost ? BackendStatus::kDisconnected : BackendStatus::kError;
}

BackendStatus CanopenDevice::do_deactivate() {
  torque_.store(0, std::memory_order_release);
  want_enable_.store(false, std::memory_order_release);
  stop_thread();
  if (transport_) transport_->close();
  return BackendStatus::kOk;
}

// [control thread]
BackendStatus CanopenDevice::do_read(double now_s, SensorFrame& out) noexcept {
  CanopenStats s{};
  if (!latest_.read(s)) return BackendStatus::kOk;  // the writer is busy this instant: keep the last sample
  if (s.link_lost) return BackendStatus::kDisconnected;
  if (s.phase == Phase::kFault)
    return s.fault == MasterFault::kHeartbeatLost || s.fault == MasterFault::kPdoLost ? BackendStatus::kTimeout
                                                                                      : BackendStatus::kError;
  if (s.phase != Phase::kEnabled) return BackendStatus::kError;
  if (c_.encoder) {
    if (s.updates != read_updates_) {
      read_updates_ = s.updates;
      read_counts_ = encoder_counts(s.position);
      read_stamp_s_ = now_s;
    }
    out.encoder_counts = read_counts_;
    out.encoder_stamp_s = read_stamp_s_;
  }
  return BackendStatus::kOk;
}

// [control thread]
BackendStatus CanopenDevice::do_write(const ActuatorCommand& cmd) noexcept {
  torque_.store(torque_permille(cmd.motor_current_A), std::memory_order_release);
  return BackendStatus::kOk;
}

DeviceCounters CanopenDevice::do_counters() const noexcept {
  const CanopenStats s = stats();
  DeviceCounters c;
  c.frames = s.frames;  // summed over connections by the I/O thread
  c.bad_frames = s.bad_frames;
  c.gaps = s.gaps;
  return c;
}

}  // namespace gpt::canopen
