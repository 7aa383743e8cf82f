// gpt/mcu/protocol.hpp — the stationary microcontroller's serial protocol
// (docs/protocols.md), pure code shared by the "mcu" driver, the emulator
// in gpt-plant, the tests and the fuzz target.
//
// Frame:   COBS( body | CRC-16 ) 0x00. COBS (Cheshire & Baker 1999) removes
//          every 0x00 from the encoded bytes, so 0x00 delimits frames and a
//          receiver resynchronises at the next 0x00 after any damage. The CRC
//          is CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no
//          final xor; "123456789" → 0x29B1) over the body, sent big-endian.
// Body:    type (1) then the fields, little-endian, fixed length per type:
//   0x01 Hello      host → mcu  'G' 'P' major minor
//   0x81 HelloReply mcu → host  'G' 'P' major minor caps report_Hz(2) command_timeout_ms(2)
//   0x02 Setpoint   host → mcu  seq(2) brake_mA(u16) motor_mA(i16) flags (bit0 enable)
//   0x10 Sensor     mcu → host  seq(2) mcu_time_ms(u32) encoder(u32, wrapping)
//                               sonar_mm(u16, 0xFFFF none) load_cN(i32, 0.01 N) status
//          status bits: 0 outputs zeroed by the command timeout, 1 amplifier
//          fault, 2 sonar sample new since the last report, 3 load-cell sample new.
// Handshake: after opening the line the host sends Hello (every 100 ms) until
// a HelloReply with the same major version arrives; a different major is
// refused. Command timeout: the microcontroller zeroes both outputs when no
// Setpoint arrives for command_timeout_ms (100 ms in version 1.0), and sets
// status bit 0 until the next Setpoint.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace gpt::mcu {

inline constexpr std::uint8_t kVersionMajor = 1;
inline constexpr std::uint8_t kVersionMinor = 0;
inline constexpr std::uint16_t kCommandTimeoutMs = 100;
inline constexpr std::size_t kMaxBody = 32;
/// Longest encoded frame: body + CRC, COBS overhead, delimiter.
inline constexpr std::size_t kMaxWire = kMaxBody + 2 + 1 + (kMaxBody + 2) / 254 + 1;

// ------------------------------------------------------------- CRC, COBS

std::uint16_t crc16_ccitt_false(const std::uint8_t* p, std::size_t n, std::uint16_t crc = 0xFFFF) noexcept;

/// COBS-encode n bytes into out (no delimiter); returns the length, 0 if
/// cap is too small (n + n/254 + 1 always suffices).
std::size_t cobs_encode(const std::uint8_t* in, std::size_t n, std::uint8_t* out, std::size_t cap) noexcept;
/// COBS-decode n bytes (no delimiter) into out; returns the length, or -1
/// for a malformed input (a 0x00 inside, a code running past the end) or
/// out too small.
long cobs_decode(const std::uint8_t* in, std::size_t n, std::uint8_t* out, std::size_t cap) noexcept;

// --------------------------------------------------------------- messages

enum MsgType : std::uint8_t { kHello = 0x01, kSetpoint = 0x02, kSensor = 0x10, kHelloReply = 0x81 };

enum Caps : std::uint8_t { kCapBrake = 1, kCapMotor = 2, kCapSonar = 4, kCapLoadCell = 8, kCapEncoder = 16 };
enum SensorStatus : std::uint8_t {
  kStatusTimedOut = 1,
  kStatusAmpFault = 2,
  kStatusSonarNew = 4,
  kStatusLoadNew = 8,
};

struct Hello {
  std::uint8_t major = kVersionMajor;
  std::uint8_t minor = kVersionMinor;
};
struct HelloReply {
  std::uint8_t major = kVersionMajor;
  std::uint8_t minor = kVersionMinor;
  std::uint8_t caps = 0;
  std::uint16_t report_Hz = 0;
  std::uint16_t command_timeout_ms = kCommandTimeoutMs;
};
struct Setpoint {
  std::uint16_t seq = 0;
  std::uint16_t brake_mA = 0;
  std::int16_t motor_mA = 0;
  std::uint8_t flags = 0;  ///< bit0: outputs enabled
};
struct Sensor {
  std::uint16_t seq = 0;
  std::uint32_t mcu_time_ms = 0;
  std::uint32_t encoder = 0;
  std::uint16_t sonar_mm = 0xFFFF;
  std::int32_t load_cN = 0;
  std::uint8_t status = 0;
};

struct Message {
  MsgType type = kHello;
  Hello hello;
  HelloReply reply;
  Setpoint setpoint;
  Sensor sensor;
};

/// Body length of each type (type byte included); 0 for an unknown type.
std::size_t body_length(std::uint8_t type) noexcept;

/// Encode a message as a whole wire frame (COBS, CRC, trailing 0x00) into
/// out (kMaxWire bytes); returns its length.
std::size_t encode(const Message& m, std::uint8_t* out) noexcept;
std::size_t encode(const Hello& h, std::uint8_t* out) noexcept;
std::size_t encode(const HelloReply& h, std::uint8_t* out) noexcept;
std::size_t encode(const Setpoint& s, std::uint8_t* out) noexcept;
std::size_t encode(const Sensor& s, std::uint8_t* out) noexcept;

enum class DecodeError : std::uint8_t { kOk, kCobs, kShort, kCrc, kUnknownType, kLength, kMagic };
/// Decode one COBS frame (without its delimiter).
DecodeError decode(const std::uint8_t* frame, std::size_t n, Message& out) noexcept;

struct StreamCounters {
  std::uint32_t frames = 0;
  std::uint32_t bad_cobs = 0;
  std::uint32_t bad_crc = 0;
  std::uint32_t bad_type = 0;     ///< unknown type, wrong length or magic
  std::uint32_t overruns = 0;     ///< more than kMaxWire bytes without a delimiter
};

/// Streaming receiver: splits at 0x00, decodes, hands good messages to the
/// sink; an over-long run is dropped up to the next 0x00.
class Stream {
 public:
  template <typename Sink>
  void feed(const std::uint8_t* p, std::size_t n, Sink&& sink) noexcept {
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint8_t b = p[i];
      if (b != 0) {
        if (n_ < buf_.size()) {
          buf_[n_++] = b;
        } else if (!over_) {
          over_ = true;
          ++c_.overruns;
        }
        continue;
      }
      if (over_) {
        over_ = false;
        n_ = 0;
        continue;
      }
      if (n_ == 0) continue;  // empty frame: idle delimiters
      Message m;
      const DecodeError e = decode(buf_.data(), n_, m);
      n_ = 0;
      switch (e) {
        case DecodeError::kOk:
          ++c_.frames;
          sink(m);
          break;
        case DecodeError::kCobs:
        case DecodeError::kShort: ++c_.bad_cobs; break;
        case DecodeError::kCrc: ++c_.bad_crc; break;
        default: ++c_.bad_type; break;
      }
    }
  }
  const StreamCounters& counters() const noexcept { return c_; }
  void reset() noexcept { n_ = 0; over_ = false; }
  std::uint32_t bad() const noexcept { return c_.bad_cobs + c_.bad_crc + c_.bad_type + c_.overruns; }

 private:
  std::array<std::uint8_t, kMaxWire> buf_{};
  std::size_t n_ = 0;
  bool over_ = false;
  StreamCounters c_;
};

/// Wrap-safe encoder: the microcontroller's 32-bit counter wraps; the host
/// adds the signed 32-bit difference of successive readings, so a wrap
/// between two reports is a step of a few counts, never 2^32.
struct EncoderUnwrap {
  bool have = false;
  std::uint32_t last = 0;
  std::int64_t total = 0;
  /// Returns the counts accumulated since the first reading.
  std::int64_t update(std::uint32_t raw) noexcept {
    if (have) total += static_cast<std::int32_t>(raw - last);
    have = true;
    last = raw;
    return total;
  }
  /// Reconnect: the next reading is the new origin (total kept).
  void rebase() noexcept { have = false; }
};

// -------------------------------------------------------- the device side

/// What the microcontroller does with the host's messages (the firmware's
/// logic; gpt-plant runs it): answers Hello, keeps the newest Setpoint and
/// zeroes its outputs when none came for command_timeout_ms.
class DeviceSide {
 public:
  explicit DeviceSide(std::uint8_t caps, std::uint16_t report_Hz,
                      std::uint16_t command_timeout_ms = kCommandTimeoutMs) noexcept;
  /// Feed received bytes at device time now_s; replies (HelloReply) go to
  /// out (up to cap bytes); returns the reply length.
  std::size_t feed(const std::uint8_t* p, std::size_t n, double now_s, std::uint8_t* out, std::size_t cap) noexcept;
  /// The outputs the amplifiers get at now_s (zero after the timeout, or
  /// while not enabled).
  void outputs(double now_s, double& brake_A, double& motor_A) noexcept;
  bool timed_out(double now_s) const noexcept;
  bool greeted() const noexcept { return greeted_; }
  const StreamCounters& counters() const noexcept { return rx_.counters(); }
  std::uint32_t setpoints() const noexcept { return setpoints_; }
  /// The line was closed and opened again (forget the host).
  void reset() noexcept;
  std::uint16_t command_timeout_ms() const noexcept { return timeout_ms_; }

 private:
  Stream rx_;
  std::uint8_t caps_;
  std::uint16_t report_Hz_;
  std::uint16_t timeout_ms_;
  bool greeted_ = false;
  bool have_sp_ = false;
  Setpoint sp_{};
  double sp_t_s_ = -1e9;
  std::uint32_t setpoints_ = 0;
};

}  // namespace gpt::mcu
