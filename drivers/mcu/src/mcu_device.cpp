// The "mcu" device component; see gpt/mcu/mcu_device.hpp.
#include "gpt/mcu/mcu_device.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "gpt/rt/rt.hpp"

namespace gpt::mcu {

namespace {
struct ProvideName {
  const char* name;
  std::uint32_t bit;
};
constexpr ProvideName kProvideNames[] = {
    {"encoder", kProvidesEncoder}, {"sonar", kProvidesSonar}, {"load_cell", kProvidesLoadCell},
    {"brake", kProvidesBrake},     {"motor", kProvidesMotor},
};
std::uint8_t cap_of(std::uint32_t bit) {
  switch (bit) {
    case kProvidesEncoder: return kCapEncoder;
    case kProvidesSonar: return kCapSonar;
    case kProvidesLoadCell: return kCapLoadCell;
    case kProvidesBrake: return kCapBrake;
    case kProvidesMotor: return kCapMotor;
    default: return 0;
  }
}
double mono_s() noexcept { return 1e-9 * static_cast<double>(rt::monotonic_ns()); }
}  // namespace

McuConfig read_mcu(yamlcheck::Reader& r, double link_timeout_s) {
  McuConfig c;
  c.link_timeout_s = link_timeout_s;
  r.opt("name", c.name);
  if (c.name.empty() || c.name.size() > 32) r.error("must be 1..32 characters", "name");
  if (r.get("path", c.port.path) && c.port.path.empty()) r.error("must not be empty", "path");
  int baud = 115200;
  if (r.opt("baud", baud) && !serial::baud_supported(baud))
    r.error("must be 0 (leave as is) or one of 9600 19200 38400 57600 115200 230400 460800 921600", "baud");
  c.port.baud = baud;
  std::vector<std::string> allowed;
  for (const auto& p : kProvideNames) allowed.emplace_back(p.name);
  std::vector<std::string> names;
  if (r.opt_names("provides", names, allowed)) {
    if (names.empty()) r.error("must not be empty", "provides");
    c.provides = 0;
    for (const auto& n : names)
      for (const auto& p : kProvideNames)
        if (n == p.name) c.provides |= p.bit;
  }
  r.opt("handshake_timeout_s", c.handshake_timeout_s, yamlcheck::between(0.05, 30.0));
  // Well inside the microcontroller's command timeout (kCommandTimeoutMs).
  r.opt("command_period_s", c.command_period_s, yamlcheck::between(0.001, 0.05));
  return c;
}

Setpoint to_setpoint(const ActuatorCommand& cmd, std::uint16_t seq) noexcept {
  Setpoint s;
  s.seq = seq;
  s.flags = 1;
  double b = std::isfinite(cmd.brake_current_A) ? cmd.brake_current_A : 0.0;
  double m = std::isfinite(cmd.motor_current_A) ? cmd.motor_current_A : 0.0;
  b = b < 0.0 ? 0.0 : (b > 65.535 ? 65.535 : b);
  m = m < -32.767 ? -32.767 : (m > 32.767 ? 32.767 : m);
  s.brake_mA = static_cast<std::uint16_t>(std::lround(b * 1000.0));
  s.motor_mA = static_cast<std::int16_t>(std::lround(m * 1000.0));
  return s;
}

double McuDevice::Stamp::update(std::uint32_t count, std::int64_t arrival_ns, std::int64_t now_ns,
                                double now_s) noexcept {
  if (count != 0 && count != seen) {
    double age = 1e-9 * static_cast<double>(now_ns - arrival_ns);
    if (age < 0.0) age = 0.0;
    double t = now_s - age;
    if (t < t_s) t = t_s;
    t_s = t;
    seen = count;
  }
  return t_s;
}

McuDevice::McuDevice(McuConfig c) : c_(std::move(c)) {}

McuDevice::~McuDevice() { (void)do_deactivate(); }

BackendStatus McuDevice::handshake() {
  rx_ = Stream{};
  greeted_ = false;
  const double end = mono_s() + c_.handshake_timeout_s;
  double next_hello = 0.0;
  std::uint8_t w[kMaxWire];
  std::uint8_t buf[256];
  bool wrong_version = false;
  while (mono_s() < end) {
    if (mono_s() >= next_hello) {
      const std::size_t n = encode(Hello{}, w);
      const serial::IoResult r = port_.write_all(w, n, 0.05);
      if (r.status == serial::IoStatus::kDisconnected) {
        open_error_ = "handshake with " + c_.port.path + ": line hung up";
        return BackendStatus::kDisconnected;
      }
      next_hello = mono_s() + 0.1;
    }
    const serial::IoStatus ws = port_.wait_readable(0.02);
    if (ws == serial::IoStatus::kDisconnected) {
      open_error_ = "handshake with " + c_.port.path + ": line hung up";
      return BackendStatus::kDisconnected;
    }
    if (ws != serial::IoStatus::kOk) continue;
    const serial::IoResult r = port_.read(buf, sizeof buf);
    rx_.feed(buf, r.bytes, [&](const Message& m) {
      if (m.type != kHelloReply || greeted_) return;
      if (m.reply.major != kVersionMajor) {
        wrong_version = true;
        open_error_ = c_.port.path + ": microcontroller speaks protocol " + std::to_string(m.reply.major) + "." +
                      std::to_string(m.reply.minor) + ", gptd speaks " + std::to_string(kVersionMajor) + "." +
                      std::to_string(kVersionMinor);
        return;
      }
      hello_ = m.reply;
      greeted_ = true;
    });
    if (wrong_version) return BackendStatus::kError;
    if (greeted_) {
      for (const auto& p : kProvideNames) {
        if ((c_.provides & p.bit) != 0 && (hello_.caps & cap_of(p.bit)) == 0) {
          open_error_ = c_.port.path + ": the microcontroller does not offer " + p.name;
          return BackendStatus::kError;
        }
      }
      return BackendStatus::kOk;
    }
  }
  open_error_ = "handshake with " + c_.port.path + ": no answer within " + std::to_string(c_.handshake_timeout_s) + " s";
  return BackendStatus::kTimeout;
}

BackendStatus McuDevice::do_configure() {
  if (port_.is_open() && greeted_) return BackendStatus::kOk;
  const serial::IoStatus s = port_.open(c_.port);
  open_error_ = port_.error();
  if (s != serial::IoStatus::kOk)
    return s == serial::IoStatus::kDisconnected ? BackendStatus::kDisconnected : BackendStatus::kError;
  const BackendStatus h = handshake();
  if (h != BackendStatus::kOk) port_.close();
  return h;
}

BackendStatus McuDevice::do_activate() {
  if (!port_.is_open() || !greeted_) {
    const BackendStatus s = do_configure();
    if (s != BackendStatus::kOk) return s;
  }
  // Counters of the handshake's stream and earlier connections are kept.
  const StreamCounters& rc = rx_.counters();
  base_.frames += rc.frames;
  base_.bad_cobs += rc.bad_cobs;
  base_.bad_crc += rc.bad_crc;
  base_.bad_type += rc.bad_type;
  base_.overruns += rc.overruns;
  rx_ = Stream{};
  enc_.rebase();
  have_seq_ = false;
  command_.write(ActuatorCommand{});
  disconnected_.store(false, std::memory_order_release);
  stop_.store(false, std::memory_order_release);
  thread_ = std::thread([this] {
    (void)rt::enter_io_thread();  // below the control thread (gpt/rt/rt.hpp)
    run();
  });
  return BackendStatus::kOk;
}

BackendStatus McuDevice::do_deactivate() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  if (port_.is_open() && (c_.provides & (kProvidesBrake | kProvidesMotor)) != 0) {
    Setpoint off = to_setpoint(ActuatorCommand{}, ++sp_seq_);
    off.flags = 0;
    std::uint8_t w[kMaxWire];
    const std::size_t n = encode(off, w);
    (void)port_.write_all(w, n, 0.02);
  }
  port_.close();
  greeted_ = false;
  return BackendStatus::kOk;
}

void McuDevice::on_message(const Message& m) noexcept {
  if (m.type != kSensor) return;
  const Sensor& s = m.sensor;
  const std::int64_t now = rt::monotonic_ns();
  if (have_seq_) {
    const std::uint16_t d = static_cast<std::uint16_t>(s.seq - last_seq_);
    if (d == 0) return;  // a repeat
    if (d > 1 && d <= 1000) link_.gaps.fetch_add(static_cast<std::uint32_t>(d - 1), std::memory_order_relaxed);
  }
  have_seq_ = true;
  last_seq_ = s.seq;
  if ((s.status & kStatusTimedOut) != 0) timeouts_.fetch_add(1, std::memory_order_relaxed);
  cur_.encoder = static_cast<std::int32_t>(enc_.update(s.encoder));
  cur_.enc_ns = now;
  ++cur_.count;
  if ((s.status & kStatusSonarNew) != 0 && s.sonar_mm != 0xFFFF) {
    cur_.sonar_m = 1e-3 * s.sonar_mm;
    cur_.sonar_ns = now;
    ++cur_.sonar_count;
  }
  if ((s.status & kStatusLoadNew) != 0) {
    cur_.load_N = 0.01 * s.load_cN;
    cur_.load_ns = now;
    ++cur_.load_count;
  }
  latest_.write(cur_);
}

bool McuDevice::send_setpoint(const ActuatorCommand& cmd) noexcept {
  std::uint8_t w[kMaxWire];
  const std::size_t n = encode(to_setpoint(cmd, ++sp_seq_), w);
  const serial::IoResult r = port_.write(w, n);
  if (r.status == serial::IoStatus::kOk && r.bytes == n) {
    sent_.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  if (r.status == serial::IoStatus::kOk && r.bytes < n) {
    // A partial frame: finish it (short wait), or the receiver drops it at its next delimiter.
    (void)port_.write_all(w + r.bytes, n - r.bytes, 0.002);
    return true;
  }
  return r.status == serial::IoStatus::kWouldBlock;  // line full: this period's set-point is skipped
}

void McuDevice::run() noexcept {
  const bool drives = (c_.provides & (kProvidesBrake | kProvidesMotor)) != 0;
  std::uint8_t buf[256];
  double next_send = mono_s();
  while (!stop_.load(std::memory_order_acquire)) {
    if (drives) {
      const double now = mono_s();
      if (now >= next_send) {
        ActuatorCommand cmd{};
        (void)command_.read(cmd);
        if (!send_setpoint(cmd)) {
          disconnected_.store(true, std::memory_order_release);
          return;
        }
        next_send += c_.command_period_s;
        if (next_send < now) next_send = now + c_.command_period_s;
      }
    }
    const double wait = drives ? std::max(0.0, next_send - mono_s()) : 0.02;
    const serial::IoStatus w = port_.wait_readable(wait < 0.0005 ? 0.0005 : wait);
    if (w == serial::IoStatus::kTimeout) continue;
    if (w != serial::IoStatus::kOk) {
      disconnected_.store(true, std::memory_order_release);
      return;
    }
    const serial::IoResult r = port_.read(buf, sizeof buf);
    if (r.status == serial::IoStatus::kDisconnected || r.status == serial::IoStatus::kError ||
        r.status == serial::IoStatus::kClosed) {
      disconnected_.store(true, std::memory_order_release);
      return;
    }
    rx_.feed(buf, r.bytes, [this](const Message& m) { on_message(m); });
    const StreamCounters& rc = rx_.counters();
    link_.frames.store(base_.frames + rc.frames, std::memory_order_relaxed);
    link_.bad_frames.store(base_.bad_cobs + base_.bad_crc + base_.bad_type + base_.overruns + rx_.bad(), std::memory_order_relaxed);
  }
}

// [control thread]
BackendStatus McuDevice::do_read(double now_s, SensorFrame& out) noexcept {
  if (disconnected_.load(std::memory_order_acquire)) return BackendStatus::kDisconnected;
  Sample s;
  const std::int64_t now_ns = rt::monotonic_ns();
  if (latest_.read(s)) {
    if ((c_.provides & kProvidesEncoder) != 0) {
      out.encoder_counts = s.encoder;
      out.encoder_stamp_s = enc_stamp_.update(s.count, s.enc_ns, now_ns, now_s);
    }
    if ((c_.provides & kProvidesSonar) != 0 && s.sonar_count != 0) {
      out.sonar_m = s.sonar_m;
      out.sonar_stamp_s = sonar_stamp_.update(s.sonar_count, s.sonar_ns, now_ns, now_s);
    }
    if ((c_.provides & kProvidesLoadCell) != 0 && s.load_count != 0) {
      out.load_cell_N = s.load_N;
      out.load_cell_stamp_s = load_stamp_.update(s.load_count, s.load_ns, now_ns, now_s);
    }
  }
  const bool lost = enc_stamp_.t_s < 0.0 || now_s - enc_stamp_.t_s > c_.link_timeout_s;
  if (lost) {
    out.backend_flags |= kBackendSerialLost;
  } else {
    out.backend_flags &= ~static_cast<std::uint32_t>(kBackendSerialLost);
  }
  return BackendStatus::kOk;
}

// [control thread]
BackendStatus McuDevice::do_write(const ActuatorCommand& cmd) noexcept {
  if (disconnected_.load(std::memory_order_acquire)) return BackendStatus::kDisconnected;
  command_.write(cmd);
  return BackendStatus::kOk;
}

DeviceCounters McuDevice::do_counters() const noexcept { return link_.snapshot(); }

}  // namespace gpt::mcu
