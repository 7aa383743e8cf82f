// The "xbee" device component; see gpt/xbee/xbee_device.hpp.
#include "gpt/xbee/xbee_device.hpp"

#include <cstdlib>
#include <string>
#include <vector>

#include "gpt/rt/rt.hpp"

namespace gpt::xbee {

XbeeConfig read_xbee(yamlcheck::Reader& r, double link_timeout_s) {
  XbeeConfig c;
  c.link_timeout_s = link_timeout_s;
  c.name = "xbee";
  r.opt("name", c.name);
  if (c.name.empty() || c.name.size() > 32) r.error("must be 1..32 characters", "name");
  if (r.get("path", c.port.path) && c.port.path.empty()) r.error("must not be empty", "path");
  int baud = 115200;
  if (r.opt("baud", baud) && !serial::baud_supported(baud))
    r.error("must be 0 (leave as is) or one of 9600 19200 38400 57600 115200 230400 460800 921600", "baud");
  c.port.baud = baud;
  int mode = 2;
  if (r.opt("api_mode", mode, yamlcheck::between(1, 2))) c.mode = mode == 1 ? ApiMode::kUnescaped : ApiMode::kEscaped;
  int side = 0;
  if (r.opt_enum("resisted_side", side, {"left", "right"})) c.resisted_left = side == 0;
  std::string src;
  if (r.opt("source", src)) {
    char* end = nullptr;
    const unsigned long long v = std::strtoull(src.c_str(), &end, 16);
    if (src.empty() || src.size() > 16 || end == nullptr || *end != '\0') {
      r.error("must be the radio's 64-bit address in hex (up to 16 digits, e.g. \"0013A20040522BAA\")", "source");
    } else {
      c.filter_source = true;
      c.source = v;
    }
  }
  std::vector<double> lines;
  if (r.opt_numbers("io_lines", lines, yamlcheck::between(-1, 15))) {
    if (lines.size() != 12) {
      r.error("must list 12 DIO line numbers (-1 = not wired), one per switch", "io_lines");
    } else {
      for (std::size_t i = 0; i < 12; ++i) {
        if (lines[i] != static_cast<int>(lines[i])) r.error("must be whole numbers", "io_lines");
        c.io_lines[i] = static_cast<int>(lines[i]);
        for (std::size_t j = 0; j < i; ++j)
          if (c.io_lines[i] >= 0 && c.io_lines[j] == c.io_lines[i])
            r.error("DIO line " + std::to_string(c.io_lines[i]) + " is given twice", "io_lines");
      }
    }
  }
  r.opt("io_active_low", c.io_active_low);
  return c;
}

std::uint16_t to_frame_mask(std::uint16_t m, bool resisted_left) noexcept {
  m &= 0x0FFF;
  if (resisted_left) return m;
  return static_cast<std::uint16_t>(((m & 0x003F) << 6) | ((m >> 6) & 0x003F));
}

std::uint16_t io_to_payload_mask(std::uint16_t dio, std::uint16_t dio_mask, const std::array<int, 12>& lines,
                                 bool active_low) noexcept {
  std::uint16_t m = 0;
  for (int i = 0; i < 12; ++i) {
    const int l = lines[static_cast<std::size_t>(i)];
    if (l < 0 || ((dio_mask >> l) & 1u) == 0) continue;
    const bool high = ((dio >> l) & 1u) != 0;
    if (high != active_low) m = static_cast<std::uint16_t>(m | (1u << i));
  }
  return m;
}

XbeeDevice::XbeeDevice(XbeeConfig c) : c_(std::move(c)), parser_(c_.mode, 64) {}

XbeeDevice::~XbeeDevice() { (void)do_deactivate(); }

BackendStatus XbeeDevice::do_configure() {
  if (port_.is_open()) return BackendStatus::kOk;
  const serial::IoStatus s = port_.open(c_.port);
  open_error_ = port_.error();
  if (s == serial::IoStatus::kOk) return BackendStatus::kOk;
  return s == serial::IoStatus::kDisconnected ? BackendStatus::kDisconnected : BackendStatus::kError;
}

BackendStatus XbeeDevice::do_activate() {
  if (!port_.is_open()) {
    const BackendStatus s = do_configure();
    if (s != BackendStatus::kOk) return s;
  }
  // Counters of the previous connection's parser stay in base_.
  const ParserCounters& pc = parser_.counters();
  base_.frames += pc.frames;
  base_.bad_checksum += pc.bad_checksum;
  base_.bad_length += pc.bad_length;
  base_.resyncs += pc.resyncs;
  base_.bad_escape += pc.bad_escape;
  parser_ = Parser(c_.mode, 64);
  disconnected_.store(false, std::memory_order_release);
  stop_.store(false, std::memory_order_release);
  thread_ = std::thread([this] {
    (void)rt::enter_io_thread();  // below the control thread (gpt/rt/rt.hpp)
    run();
  });
  return BackendStatus::kOk;
}

BackendStatus XbeeDevice::do_deactivate() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  port_.close();
  return BackendStatus::kOk;
}

void XbeeDevice::accept(const std::uint8_t* data, std::size_t n) noexcept {
  RxFrame rx;
  std::uint16_t payload_mask = 0;
  switch (decode_rx(data, n, rx)) {
    case RxKind::kData: {
      if (c_.filter_source && rx.src64 != c_.source) return;  // another radio: not ours, not bad
      Payload p;
      if (!decode_payload(rx.rf, rx.rf_len, p)) {
        ++bad_payload_;
        return;
      }
      if (!seq_.accept(p.seq)) return;  // a duplicate (a retried transmission)
      link_.gaps.store(seq_.gaps, std::memory_order_relaxed);
      if (p.battery_pct != kBatteryUnknown) battery_.store(p.battery_pct, std::memory_order_relaxed);
      payload_mask = p.mask;
      break;
    }
    case RxKind::kIoSample:
      if (c_.filter_source && rx.src64 != 0 && rx.src64 != c_.source) return;
      if (!rx.has_digital) {
        ++bad_payload_;
        return;
      }
      payload_mask = io_to_payload_mask(rx.dio, rx.dio_mask, c_.io_lines, c_.io_active_low);
      break;
    case RxKind::kOther: return;  // modem status, TX status, AT responses: not switch data
    case RxKind::kMalformed: ++bad_payload_; return;
  }
  Sample s;
  s.arrival_ns = rt::monotonic_ns();
  s.count = ++accepted_;
  s.mask = to_frame_mask(payload_mask, c_.resisted_left);
  latest_.write(s);
  link_.frames.store(accepted_, std::memory_order_relaxed);
}

void XbeeDevice::run() noexcept {
  std::uint8_t buf[256];
  while (!stop_.load(std::memory_order_acquire)) {
    const serial::IoStatus w = port_.wait_readable(0.02);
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
    parser_.feed(buf, r.bytes, [this](const std::uint8_t* d, std::size_t n) { accept(d, n); });
    const ParserCounters& pc = parser_.counters();
    link_.bad_frames.store(base_.bad_checksum + base_.bad_length + base_.bad_escape + pc.bad_checksum + pc.bad_length +
                   pc.bad_escape + bad_payload_,
               std::memory_order_relaxed);
    bad_checksum_.store(base_.bad_checksum + pc.bad_checksum, std::memory_order_relaxed);
    resyncs_.store(base_.resyncs + pc.resyncs, std::memory_order_relaxed);
  }
}

// [control thread]
BackendStatus XbeeDevice::do_read(double now_s, SensorFrame& out) noexcept {
  if (disconnected_.load(std::memory_order_acquire)) return BackendStatus::kDisconnected;
  Sample s;
  if (latest_.read(s)) {
    if (s.count != seen_count_) {
      // A new frame: its arrival in daemon time, taken once.
      double age_s = 1e-9 * static_cast<double>(rt::monotonic_ns() - s.arrival_ns);
      if (age_s < 0.0) age_s = 0.0;
      double stamp = now_s - age_s;
      if (stamp < stamp_s_) stamp = stamp_s_;  // never backwards
      if (stamp > now_s) stamp = now_s;
      stamp_s_ = stamp;
      seen_count_ = s.count;
    }
    out.switches = s.mask;
    out.switches_stamp_s = stamp_s_;
    out.radio_frames = s.count;
  }
  const bool lost = stamp_s_ < 0.0 || now_s - stamp_s_ > c_.link_timeout_s;
  if (lost) {
    out.backend_flags |= kBackendRadioLost;
  } else {
    out.backend_flags &= ~static_cast<std::uint32_t>(kBackendRadioLost);
  }
  return BackendStatus::kOk;
}

DeviceCounters XbeeDevice::do_counters() const noexcept { return link_.snapshot(); }

}  // namespace gpt::xbee
