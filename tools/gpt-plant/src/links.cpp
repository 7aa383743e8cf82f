// gpt-plant's wire links; see gpt/emulator/links.hpp.
#include "gpt/emulator/links.hpp"

#include <cmath>

namespace gpt::emulator {

bool WireLink::open() {
  const bool ok = pty_.open(path_);
  if (ok) on_reopen();
  return ok;
}

void WireLink::unplug() {
  // The device keeps running; it learns of the host only on the next connection.
  pty_.close();
}

void WireLink::send(const std::uint8_t* p, std::size_t n) noexcept {
  if (!pty_.is_open() || n == 0) return;
  std::uint8_t buf[512] = {};
  if (n > sizeof buf) n = sizeof buf;
  for (std::size_t i = 0; i < n; ++i) {
    buf[i] = p[i];
    if (corrupt_p_ > 0.0 && std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < corrupt_p_) {
      // Any byte value but the original: a flipped bit, a stray delimiter, noise.
      const auto x = static_cast<std::uint8_t>(1 + rng_() % 255);
      buf[i] = static_cast<std::uint8_t>(buf[i] ^ x);
      ++corrupted_;
    }
  }
  const serial::IoResult r = pty_.write(buf, n);
  sent_ += r.bytes;
  if (r.bytes < n) dropped_ += n - r.bytes;
}

std::size_t WireLink::receive(std::uint8_t* buf, std::size_t cap) noexcept {
  if (!pty_.is_open()) return 0;
  return pty_.read(buf, cap).bytes;
}

void XbeeLink::send_switches(std::uint16_t frame_mask, std::uint16_t seq, std::uint8_t battery_pct) noexcept {
  // SensorFrame layout (resisted bits 0-5) back to the wearable's (left bits 0-5).
  std::uint16_t m = static_cast<std::uint16_t>(frame_mask & 0x0FFF);
  if (!resisted_left_) m = static_cast<std::uint16_t>(((m & 0x003F) << 6) | ((m >> 6) & 0x003F));
  std::uint8_t d[16] = {xbee::kRx16, 0x00, 0x01, 40, 0x00};  // from 16-bit address 0x0001, RSSI −40 dBm
  const std::size_t n = 5 + xbee::encode_payload({seq, m, battery_pct}, d + 5);
  std::uint8_t w[64];
  const std::size_t k = xbee::encode_frame(d, n, mode_, w, sizeof w);
  send(w, k);
  ++frames_;
}

McuLink::McuLink(std::string link_path, std::uint8_t caps, double report_Hz, std::int64_t encoder_offset,
                 std::uint64_t seed)
    : WireLink(std::move(link_path), seed),
      dev_(caps, static_cast<std::uint16_t>(std::lround(report_Hz))),
      period_s_(1.0 / report_Hz),
      encoder_offset_(encoder_offset) {}

void McuLink::poll(double now_s) noexcept {
  std::uint8_t buf[512];
  std::uint8_t out[4 * mcu::kMaxWire];
  for (int i = 0; i < 8; ++i) {
    const std::size_t n = receive(buf, sizeof buf);
    if (n == 0) break;
    const std::size_t k = dev_.feed(buf, n, now_s, out, sizeof out);
    if (k > 0) send(out, k);
  }
}

void McuLink::report(double now_s, const SensorFrame& f) noexcept {
  if (!dev_.greeted() || now_s < next_s_) return;
  next_s_ += period_s_;
  if (next_s_ < now_s) next_s_ = now_s + period_s_;
  if (f.encoder_stamp_s < 0.0) return;
  mcu::Sensor s;
  s.seq = seq_++;
  s.mcu_time_ms = static_cast<std::uint32_t>(static_cast<std::int64_t>(now_s * 1000.0));
  // The microcontroller's counter is 32-bit and wraps; the offset puts a wrap early in the run.
  s.encoder = static_cast<std::uint32_t>(static_cast<std::int64_t>(f.encoder_counts) + encoder_offset_);
  if (f.sonar_stamp_s >= 0.0 && f.sonar_stamp_s != sonar_stamp_s_) {
    sonar_stamp_s_ = f.sonar_stamp_s;
    const double mm = std::round(f.sonar_m * 1000.0);
    s.sonar_mm = mm < 0.0 ? 0 : (mm > 65534.0 ? 65534 : static_cast<std::uint16_t>(mm));
    s.status |= mcu::kStatusSonarNew;
  }
  if (f.load_cell_stamp_s >= 0.0 && f.load_cell_stamp_s != load_stamp_s_) {
    load_stamp_s_ = f.load_cell_stamp_s;
    s.load_cN = static_cast<std::int32_t>(std::lround(f.load_cell_N * 100.0));
    s.status |= mcu::kStatusLoadNew;
  }
  if (dev_.timed_out(now_s)) s.status |= mcu::kStatusTimedOut;
  std::uint8_t w[mcu::kMaxWire];
  send(w, mcu::encode(s, w));
  ++reports_;
}

ActuatorCommand McuLink::outputs(double now_s) noexcept {
  // Unplugged, the microcontroller hears no set-points: its command timeout zeroes the outputs.
  ActuatorCommand c;
  dev_.outputs(now_s, c.brake_current_A, c.motor_current_A);
  return c;
}

}  // namespace gpt::emulator
