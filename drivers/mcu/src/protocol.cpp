// The microcontroller protocol; see gpt/mcu/protocol.hpp.
#include "gpt/mcu/protocol.hpp"

#include <cmath>

namespace gpt::mcu {

namespace {

void put16(std::uint8_t*& p, std::uint16_t v) noexcept {
  *p++ = static_cast<std::uint8_t>(v & 0xFF);
  *p++ = static_cast<std::uint8_t>(v >> 8);
}
void put32(std::uint8_t*& p, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) *p++ = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}
std::uint16_t get16(const std::uint8_t*& p) noexcept {
  const std::uint16_t v = static_cast<std::uint16_t>(p[0] | (static_cast<unsigned>(p[1]) << 8));
  p += 2;
  return v;
}
std::uint32_t get32(const std::uint8_t*& p) noexcept {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  p += 4;
  return v;
}

// body (type first) → wire frame
std::size_t finish(const std::uint8_t* body, std::size_t n, std::uint8_t* out) noexcept {
  std::uint8_t tmp[kMaxBody + 2];
  for (std::size_t i = 0; i < n; ++i) tmp[i] = body[i];
  const std::uint16_t crc = crc16_ccitt_false(body, n);
  tmp[n] = static_cast<std::uint8_t>(crc >> 8);
  tmp[n + 1] = static_cast<std::uint8_t>(crc & 0xFF);
  const std::size_t k = cobs_encode(tmp, n + 2, out, kMaxWire - 1);
  out[k] = 0x00;
  return k + 1;
}

}  // namespace

std::uint16_t crc16_ccitt_false(const std::uint8_t* p, std::size_t n, std::uint16_t crc) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    crc = static_cast<std::uint16_t>(crc ^ (static_cast<unsigned>(p[i]) << 8));
    for (int b = 0; b < 8; ++b)
      crc = static_cast<std::uint16_t>((crc & 0x8000u) != 0 ? (crc << 1) ^ 0x1021u : crc << 1);
  }
  return crc;
}

std::size_t cobs_encode(const std::uint8_t* in, std::size_t n, std::uint8_t* out, std::size_t cap) noexcept {
  if (cap < n + n / 254 + 1) return 0;
  std::size_t code_at = 0;
  std::size_t k = 1;
  std::uint8_t code = 1;
  for (std::size_t i = 0; i < n; ++i) {
    if (in[i] == 0) {
      out[code_at] = code;
      code_at = k++;
      code = 1;
      continue;
    }
    out[k++] = in[i];
    if (++code == 0xFF && i + 1 < n) {
      // A full block of 254 non-zero bytes ends without an implied zero;
      // at the very end of the input it needs no successor block.
      out[code_at] = code;
      code_at = k++;
      code = 1;
    }
  }
  out[code_at] = code;
  return k;
}

long cobs_decode(const std::uint8_t* in, std::size_t n, std::uint8_t* out, std::size_t cap) noexcept {
  std::size_t i = 0;
  std::size_t k = 0;
  while (i < n) {
    const std::uint8_t code = in[i++];
    if (code == 0) return -1;
    for (std::uint8_t j = 1; j < code; ++j) {
      if (i >= n || in[i] == 0 || k >= cap) return -1;
      out[k++] = in[i++];
    }
    // An implied zero follows every block except a full one and the last.
    if (code != 0xFF && i < n) {
      if (k >= cap) return -1;
      out[k++] = 0;
    }
  }
  return static_cast<long>(k);
}

std::size_t body_length(std::uint8_t type) noexcept {
  switch (type) {
    case kHello: return 5;
    case kHelloReply: return 10;
    case kSetpoint: return 8;
    case kSensor: return 18;
    default: return 0;
  }
}

std::size_t encode(const Hello& h, std::uint8_t* out) noexcept {
  const std::uint8_t b[] = {kHello, 'G', 'P', h.major, h.minor};
  return finish(b, sizeof b, out);
}

std::size_t encode(const HelloReply& h, std::uint8_t* out) noexcept {
  std::uint8_t b[10] = {kHelloReply, 'G', 'P', h.major, h.minor, h.caps};
  std::uint8_t* p = b + 6;
  put16(p, h.report_Hz);
  put16(p, h.command_timeout_ms);
  return finish(b, sizeof b, out);
}

std::size_t encode(const Setpoint& s, std::uint8_t* out) noexcept {
  std::uint8_t b[8] = {kSetpoint};
  std::uint8_t* p = b + 1;
  put16(p, s.seq);
  put16(p, s.brake_mA);
  put16(p, static_cast<std::uint16_t>(s.motor_mA));
  *p = s.flags;
  return finish(b, sizeof b, out);
}

std::size_t encode(const Sensor& s, std::uint8_t* out) noexcept {
  std::uint8_t b[18] = {kSensor};
  std::uint8_t* p = b + 1;
  put16(p, s.seq);
  put32(p, s.mcu_time_ms);
  put32(p, s.encoder);
  put16(p, s.sonar_mm);
  put32(p, static_cast<std::uint32_t>(s.load_cN));
  *p = s.status;
  return finish(b, sizeof b, out);
}

std::size_t encode(const Message& m, std::uint8_t* out) noexcept {
  switch (m.type) {
    case kHello: return encode(m.hello, out);
    case kHelloReply: return encode(m.reply, out);
    case kSetpoint: return encode(m.setpoint, out);
    case kSensor: return encode(m.sensor, out);
  }
  return 0;
}

DecodeError decode(const std::uint8_t* frame, std::size_t n, Message& out) noexcept {
  std::uint8_t b[kMaxBody + 2];
  const long k = cobs_decode(frame, n, b, sizeof b);
  if (k < 0) return DecodeError::kCobs;
  if (k < 3) return DecodeError::kShort;
  const std::size_t len = static_cast<std::size_t>(k) - 2;
  const std::uint16_t crc = static_cast<std::uint16_t>((static_cast<unsigned>(b[len]) << 8) | b[len + 1]);
  if (crc16_ccitt_false(b, len) != crc) return DecodeError::kCrc;
  const std::size_t want = body_length(b[0]);
  if (want == 0) return DecodeError::kUnknownType;
  if (want != len) return DecodeError::kLength;
  const std::uint8_t* p = b + 1;
  Message m;
  m.type = static_cast<MsgType>(b[0]);
  switch (m.type) {
    case kHello:
    case kHelloReply: {
      if (p[0] != 'G' || p[1] != 'P') return DecodeError::kMagic;
      p += 2;
      if (m.type == kHello) {
        m.hello.major = p[0];
        m.hello.minor = p[1];
      } else {
        m.reply.major = p[0];
        m.reply.minor = p[1];
        m.reply.caps = p[2];
        p += 3;
        m.reply.report_Hz = get16(p);
        m.reply.command_timeout_ms = get16(p);
      }
      break;
    }
    case kSetpoint:
      m.setpoint.seq = get16(p);
      m.setpoint.brake_mA = get16(p);
      m.setpoint.motor_mA = static_cast<std::int16_t>(get16(p));
      m.setpoint.flags = *p;
      break;
    case kSensor:
      m.sensor.seq = get16(p);
      m.sensor.mcu_time_ms = get32(p);
      m.sensor.encoder = get32(p);
      m.sensor.sonar_mm = get16(p);
      m.sensor.load_cN = static_cast<std::int32_t>(get32(p));
      m.sensor.status = *p;
      break;
  }
  out = m;
  return DecodeError::kOk;
}

// ---------------------------------------------------------------- DeviceSide

DeviceSide::DeviceSide(std::uint8_t caps, std::uint16_t report_Hz, std::uint16_t command_timeout_ms) noexcept
    : caps_(caps), report_Hz_(report_Hz), timeout_ms_(command_timeout_ms) {}

std::size_t DeviceSide::feed(const std::uint8_t* p, std::size_t n, double now_s, std::uint8_t* out,
                             std::size_t cap) noexcept {
  std::size_t k = 0;
  rx_.feed(p, n, [&](const Message& m) {
    if (m.type == kHello) {
      HelloReply r;
      r.caps = caps_;
      r.report_Hz = report_Hz_;
      r.command_timeout_ms = timeout_ms_;
      if (k + kMaxWire <= cap) k += encode(r, out + k);
      greeted_ = true;
    } else if (m.type == kSetpoint && greeted_) {
      sp_ = m.setpoint;
      have_sp_ = true;
      sp_t_s_ = now_s;
      ++setpoints_;
    }
  });
  return k;
}

bool DeviceSide::timed_out(double now_s) const noexcept {
  return !have_sp_ || now_s - sp_t_s_ > 1e-3 * timeout_ms_;
}

void DeviceSide::outputs(double now_s, double& brake_A, double& motor_A) noexcept {
  if (timed_out(now_s) || (sp_.flags & 1u) == 0) {
    brake_A = 0.0;
    motor_A = 0.0;
    return;
  }
  brake_A = 1e-3 * sp_.brake_mA;
  motor_A = 1e-3 * sp_.motor_mA;
}

void DeviceSide::reset() noexcept {
  rx_.reset();
  greeted_ = false;
  have_sp_ = false;
  sp_ = Setpoint{};
}

}  // namespace gpt::mcu
