// gpt/xbee/codec.hpp — XBee API frames and the wearable's payload, pure code
// (no I/O, no allocation after construction): the driver, gpt-plant, the
// tests and the fuzz target share it.
//
// API frame (Digi, API mode 1):  7E | length (2 bytes, big-endian; counts
// the frame data only) | frame data (API id, then fields) | checksum,
// checksum = 0xFF − (sum of frame data & 0xFF); a receiver checks
// sum(frame data) + checksum == 0xFF. API mode 2 (AP=2) additionally escapes
// 7E 7D 11 13 anywhere after the delimiter as 7D, byte ^ 0x20; the length
// and the checksum are those of the unescaped bytes.
//
// Receive frames carrying the wearable's payload (RF data):
//   0x80  RX, 64-bit source: id | src64 (8) | RSSI | options | RF data
//   0x81  RX, 16-bit source: id | src16 (2) | RSSI | options | RF data
//   0x90  Zigbee RX:         id | src64 (8) | src16 (2) | options | RF data
// I/O-sample frames of a wearable that sends its raw digital lines:
//   0x82  RX I/O, 64-bit: id | src64 (8) | RSSI | options | samples n |
//         channel mask (2: bits 0-8 DIO0-8, bits 9-14 ADC0-5) |
//         n × (digital word (2) if any DIO bit, then 2 bytes per ADC bit)
//   0x83  the same with a 16-bit source (2)
//   0x92  Zigbee I/O sample: id | src64 (8) | src16 (2) | options | samples (1) |
//         digital mask (2) | analog mask (1) | digital word (2) if the
//         digital mask is not 0 | 2 bytes per analog bit
// The wearable payload (docs/protocols.md): version 0x01 | sequence (2,
// big-endian) | switch mask (2, big-endian, 12 bits: bits 0-5 left shoe,
// 6-11 right shoe, each M1..M4 then H1..H2; 1 = contact) | battery (1,
// optional: percent 0..100, 0xFF unknown).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace gpt::xbee {

inline constexpr std::uint8_t kDelimiter = 0x7E;
inline constexpr std::uint8_t kEscape = 0x7D;
inline constexpr std::uint8_t kXon = 0x11;
inline constexpr std::uint8_t kXoff = 0x13;
/// Longest frame data we accept (an 802.15.4 payload is at most 100 bytes,
/// a Zigbee one 255 with fragmentation off; our wearable sends 6).
inline constexpr std::size_t kMaxFrameData = 256;

enum class ApiMode : std::uint8_t { kUnescaped = 1, kEscaped = 2 };

enum ApiId : std::uint8_t {
  kRx64 = 0x80,
  kRx16 = 0x81,
  kRxIo64 = 0x82,
  kRxIo16 = 0x83,
  kZigbeeRx = 0x90,
  kZigbeeIo = 0x92,
};

/// 0xFF − (sum & 0xFF) over the frame data.
std::uint8_t checksum(const std::uint8_t* data, std::size_t n) noexcept;
/// True for the bytes API mode 2 escapes.
constexpr bool needs_escape(std::uint8_t b) noexcept {
  return b == kDelimiter || b == kEscape || b == kXon || b == kXoff;
}

/// Encode frame data (API id first) into out, escaping in mode 2. Returns
/// the bytes written, 0 if n is 0 or above kMaxFrameData or out is too
/// small (cap >= 4 + 2·(n + 3) always suffices).
std::size_t encode_frame(const std::uint8_t* data, std::size_t n, ApiMode mode, std::uint8_t* out,
                         std::size_t cap) noexcept;

/// Counters of one parser (monotonic).
struct ParserCounters {
  std::uint32_t frames = 0;        ///< frames with a good checksum
  std::uint32_t bad_checksum = 0;
  std::uint32_t bad_length = 0;    ///< length 0 or above kMaxFrameData
  std::uint32_t resyncs = 0;       ///< a delimiter arrived inside a frame, or bytes were skipped to find one
  std::uint32_t bad_escape = 0;    ///< mode 2: 7D followed by 7E, or an escaped byte that needs no escape
};

/// Streaming parser. feed() bytes as they come; every complete frame with a
/// good checksum is handed to the sink (frame data: API id first). A stray
/// 7E ends the frame in progress and starts a new one (mode 2: an unescaped
/// 7E is always a delimiter); in mode 1, where 7E may be data, a frame
/// that fails its checksum or length is rescanned from the byte after its
/// delimiter, so a frame hidden behind a stray 7E is still found.
class Parser {
 public:
  /// max_len: the longest frame data taken (1..kMaxFrameData); a longer
  /// length field is a bad length. A tight bound limits how many bytes a
  /// corrupted length field can swallow in mode 1 before the rescan.
  explicit Parser(ApiMode mode = ApiMode::kEscaped, std::size_t max_len = kMaxFrameData) noexcept
      : mode_(mode), max_len_(max_len == 0 || max_len > kMaxFrameData ? kMaxFrameData : max_len) {}

  template <typename Sink>
  void feed(const std::uint8_t* p, std::size_t n, Sink&& sink) noexcept {
    for (std::size_t i = 0; i < n; ++i) push(p[i], sink);
  }
  const ParserCounters& counters() const noexcept { return c_; }
  ApiMode mode() const noexcept { return mode_; }
  /// Forget a frame in progress (e.g. after a reconnect).
  void reset() noexcept { st_ = State::kIdle; raw_n_ = 0; }

 private:
  enum class State : std::uint8_t { kIdle, kLenHi, kLenLo, kData, kChecksum };

  template <typename Sink>
  void push(std::uint8_t b, Sink& sink) noexcept;
  template <typename Sink>
  void step(std::uint8_t b, Sink& sink) noexcept;
  template <typename Sink>
  void rescan(Sink& sink) noexcept;

  ApiMode mode_;
  std::size_t max_len_;
  State st_ = State::kIdle;
  bool esc_ = false;
  std::size_t len_ = 0;
  std::size_t got_ = 0;
  std::uint32_t sum_ = 0;
  bool skipping_ = false;  ///< bytes outside any frame being skipped (counted once per run)
  std::array<std::uint8_t, kMaxFrameData> data_{};
  // Mode 1: the unescaped bytes of the frame in progress after its 7E, for a rescan.
  std::array<std::uint8_t, kMaxFrameData + 4> raw_{};
  std::size_t raw_n_ = 0;
  int depth_ = 0;
  ParserCounters c_;
};

/// A receive frame's RF data, or an I/O sample's digital word.
struct RxFrame {
  std::uint8_t api_id = 0;
  std::uint64_t src64 = 0;        ///< 0 when the frame has no 64-bit source
  std::uint16_t src16 = 0xFFFE;   ///< 0xFFFE when it has none
  std::uint8_t rssi_dBm_neg = 0;  ///< 802.15.4 frames: −dBm; 0 otherwise
  std::uint8_t options = 0;
  const std::uint8_t* rf = nullptr;  ///< RF data (0x80/0x81/0x90), into the parser's buffer
  std::size_t rf_len = 0;
  bool has_digital = false;          ///< I/O frames: a digital sample is present
  std::uint16_t dio_mask = 0;        ///< I/O frames: which DIO lines are sampled
  std::uint16_t dio = 0;             ///< I/O frames: their levels (newest sample)
};

enum class RxKind : std::uint8_t { kData, kIoSample, kOther, kMalformed };
/// Sort frame data into RxFrame. kOther: an API id we do not use (TX
/// status, AT response, ...), kMalformed: a known id with too few bytes or
/// an inconsistent sample.
RxKind decode_rx(const std::uint8_t* data, std::size_t n, RxFrame& out) noexcept;

/// The wearable's payload.
inline constexpr std::uint8_t kPayloadVersion = 0x01;
inline constexpr std::uint8_t kBatteryUnknown = 0xFF;
struct Payload {
  std::uint16_t seq = 0;
  std::uint16_t mask = 0;   ///< 12 bits, left shoe bits 0-5, right shoe 6-11
  std::uint8_t battery_pct = kBatteryUnknown;
};
/// False for a wrong version, length (5 or 6), mask bits above 11 or a
/// battery above 100 other than 0xFF.
bool decode_payload(const std::uint8_t* rf, std::size_t n, Payload& out) noexcept;
/// Writes 6 bytes (5 when battery is unknown and short is asked); returns the count.
std::size_t encode_payload(const Payload& p, std::uint8_t* out, bool with_battery = true) noexcept;

/// Sequence bookkeeping: sequence numbers go up by one per frame, modulo
/// 2^16. A jump of 1..kMaxGap counts the frames in between as gaps; a
/// repeat (0) is a duplicate and is dropped; anything else (a jump back or
/// beyond kMaxGap) is taken as the sender restarting, without gaps.
struct SeqTracker {
  static constexpr std::uint16_t kMaxGap = 1000;
  bool have = false;
  std::uint16_t last = 0;
  std::uint32_t gaps = 0;
  std::uint32_t duplicates = 0;
  std::uint32_t restarts = 0;
  /// Returns false for a duplicate (drop the frame).
  bool accept(std::uint16_t seq) noexcept;
};

// ------------------------------------------------------------- Parser body

template <typename Sink>
void Parser::push(std::uint8_t b, Sink& sink) noexcept {
  if (mode_ == ApiMode::kEscaped) {
    if (b == kDelimiter) {
      if (st_ != State::kIdle) ++c_.resyncs;  // a frame cut short by a new one
      skipping_ = false;
      esc_ = false;
      st_ = State::kLenHi;
      return;
    }
    if (st_ == State::kIdle) {
      if (!skipping_) ++c_.resyncs, skipping_ = true;
      return;
    }
    if (b == kEscape) {
      if (esc_) {  // 7D 7D: not a valid escape
        ++c_.bad_escape;
        st_ = State::kIdle;
        esc_ = false;
        return;
      }
      esc_ = true;
      return;
    }
    if (esc_) {
      esc_ = false;
      b = static_cast<std::uint8_t>(b ^ 0x20);
      if (!needs_escape(b)) {
        ++c_.bad_escape;
        st_ = State::kIdle;
        return;
      }
    }
    step(b, sink);
    return;
  }
  // Mode 1: no escaping; keep the bytes after the delimiter for a rescan.
  if (st_ == State::kIdle) {
    if (b == kDelimiter) {
      skipping_ = false;
      st_ = State::kLenHi;
      raw_n_ = 0;
    } else if (!skipping_) {
      ++c_.resyncs;
      skipping_ = true;
    }
    return;
  }
  if (raw_n_ < raw_.size()) raw_[raw_n_++] = b;
  step(b, sink);
  if (st_ == State::kIdle && raw_n_ == 0) return;  // finished (good frame) or nothing to rescan
  if (st_ == State::kIdle) rescan(sink);
}

template <typename Sink>
void Parser::step(std::uint8_t b, Sink& sink) noexcept {
  switch (st_) {
    case State::kIdle: return;
    case State::kLenHi:
      len_ = static_cast<std::size_t>(b) << 8;
      st_ = State::kLenLo;
      return;
    case State::kLenLo:
      len_ |= b;
      if (len_ == 0 || len_ > max_len_) {
        ++c_.bad_length;
        st_ = State::kIdle;
        return;
      }
      got_ = 0;
      sum_ = 0;
      st_ = State::kData;
      return;
    case State::kData:
      data_[got_++] = b;
      sum_ += b;
      if (got_ == len_) st_ = State::kChecksum;
      return;
    case State::kChecksum:
      st_ = State::kIdle;
      if (((sum_ + b) & 0xFFu) != 0xFFu) {
        ++c_.bad_checksum;
        return;
      }
      ++c_.frames;
      raw_n_ = 0;
      sink(static_cast<const std::uint8_t*>(data_.data()), len_);
      return;
  }
}

template <typename Sink>
void Parser::rescan(Sink& sink) noexcept {
  // Mode 1 after a failed frame: look for the next 7E among the bytes taken
  // after the failed delimiter and parse again from there. Bounded: each
  // rescan starts strictly later, and nesting is capped.
  if (depth_ > 2) {
    raw_n_ = 0;
    return;
  }
  ++depth_;
  std::array<std::uint8_t, kMaxFrameData + 4> copy = raw_;
  const std::size_t n = raw_n_;
  raw_n_ = 0;
  std::size_t k = 0;
  while (k < n && copy[k] != kDelimiter) ++k;
  if (k < n) {
    ++c_.resyncs;
    skipping_ = false;
    st_ = State::kLenHi;
    for (std::size_t j = k + 1; j < n; ++j) {
      const std::uint8_t b = copy[j];
      if (st_ == State::kIdle) {
        if (b == kDelimiter) {
          st_ = State::kLenHi;
          raw_n_ = 0;
        }
        continue;
      }
      if (raw_n_ < raw_.size()) raw_[raw_n_++] = b;
      step(b, sink);
      if (st_ == State::kIdle && raw_n_ != 0) {
        rescan(sink);
      }
    }
  } else {
    skipping_ = true;
  }
  --depth_;
}

}  // namespace gpt::xbee
