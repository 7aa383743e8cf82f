// slcan (LAWICEL) codec; see gpt/canopen/slcan.hpp.
#include "gpt/canopen/slcan.hpp"

namespace gpt::canopen::slcan {

namespace {
constexpr std::uint32_t kBitrates[] = {10000, 20000, 50000, 100000, 125000, 250000, 500000, 800000, 1000000};
constexpr char kHex[] = "0123456789ABCDEF";

int hexval(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}
bool hex(std::string_view s, std::size_t at, std::size_t n, std::uint32_t& out) noexcept {
  out = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const int v = hexval(s[at + i]);
    if (v < 0) return false;
    out = (out << 4) | static_cast<std::uint32_t>(v);
  }
  return true;
}
}  // namespace

std::uint32_t bitrate_of(int n) noexcept { return n >= 0 && n <= 8 ? kBitrates[n] : 0; }

int bitrate_code(std::uint32_t bit_s) noexcept {
  for (int i = 0; i <= 8; ++i)
    if (kBitrates[i] == bit_s) return i;
  return -1;
}

const char* to_string(Error e) noexcept {
  switch (e) {
    case Error::kNone: return "ok";
    case Error::kEmpty: return "empty line";
    case Error::kUnknownCommand: return "unknown command";
    case Error::kBadHex: return "not a hex digit";
    case Error::kBadLength: return "line length does not match the DLC";
    case Error::kBadDlc: return "DLC not 0..8";
    case Error::kBadId: return "identifier out of range";
    case Error::kBadArgument: return "bad argument";
    case Error::kTooLong: return "line too long";
  }
  return "unknown";
}

std::size_t encode_frame(const CanFrame& f, char* buf, std::size_t cap) noexcept {
  if (!valid(f) || cap < kMaxLine + 1) return 0;
  std::size_t n = 0;
  buf[n++] = f.remote ? (f.extended ? 'R' : 'r') : (f.extended ? 'T' : 't');
  const int id_digits = f.extended ? 8 : 3;
  for (int i = id_digits - 1; i >= 0; --i) buf[n++] = kHex[(f.id >> (4 * i)) & 0xF];
  buf[n++] = static_cast<char>('0' + f.dlc);
  if (!f.remote) {
    for (std::size_t i = 0; i < f.dlc; ++i) {
      buf[n++] = kHex[f.data[i] >> 4];
      buf[n++] = kHex[f.data[i] & 0xF];
    }
  }
  buf[n++] = kCr;
  return n;
}

Error parse_line(std::string_view s, Line& out) noexcept {
  out = Line{};
  if (s.size() > kMaxLine) return Error::kTooLong;
  if (s.empty()) {
    out.kind = Kind::kOk;
    return Error::kNone;
  }
  const char c = s[0];
  switch (c) {
    case 't': case 'T': case 'r': case 'R': {
      const bool ext = c == 'T' || c == 'R';
      const bool rtr = c == 'r' || c == 'R';
      const std::size_t id_digits = ext ? 8 : 3;
      if (s.size() < 1 + id_digits + 1) return Error::kBadLength;
      std::uint32_t id = 0;
      if (!hex(s, 1, id_digits, id)) return Error::kBadHex;
      if (id > (ext ? kMaxExtId : kMaxStdId)) return Error::kBadId;
      const int dlc = hexval(s[1 + id_digits]);
      if (dlc < 0) return Error::kBadHex;
      if (dlc > 8) return Error::kBadDlc;
      const std::size_t body = 1 + id_digits + 1 + (rtr ? 0 : 2 * static_cast<std::size_t>(dlc));
      if (s.size() != body && s.size() != body + 4) return Error::kBadLength;
      CanFrame f;
      f.id = id;
      f.extended = ext;
      f.remote = rtr;
      f.dlc = static_cast<std::uint8_t>(dlc);
      if (!rtr) {
        for (int i = 0; i < dlc; ++i) {
          std::uint32_t b = 0;
          if (!hex(s, 2 + id_digits + 2 * static_cast<std::size_t>(i), 2, b)) return Error::kBadHex;
          f.data[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(b);
        }
      }
      if (s.size() == body + 4) {
        std::uint32_t ts = 0;
        if (!hex(s, body, 4, ts)) return Error::kBadHex;
        if (ts > 0xEA5F) return Error::kBadArgument;  // the stamp wraps at 60 000 ms
        out.has_timestamp = true;
        out.timestamp_ms = static_cast<std::uint16_t>(ts);
      }
      out.kind = Kind::kFrame;
      out.frame = f;
      return Error::kNone;
    }
    case 'z': case 'Z':
      if (s.size() == 1) {
        out.kind = Kind::kTxAck;
        return Error::kNone;
      }
      if (c == 'Z' && s.size() == 2) {
        const int v = hexval(s[1]);
        if (v != 0 && v != 1) return Error::kBadArgument;
        out.kind = Kind::kTimestamps;
        out.arg = v;
        return Error::kNone;
      }
      return Error::kBadLength;
    case 'O': case 'C':
      if (s.size() != 1) return Error::kBadLength;
      out.kind = c == 'O' ? Kind::kOpen : Kind::kClose;
      return Error::kNone;
    case 'S': {
      if (s.size() != 2) return Error::kBadLength;
      const int v = hexval(s[1]);
      if (v < 0 || v > 8 || s[1] > '9') return Error::kBadArgument;
      out.kind = Kind::kBitrate;
      out.arg = v;
      return Error::kNone;
    }
    case 'V': case 'N':
      if (s.size() != 1 && s.size() != 5) return Error::kBadLength;
      out.kind = c == 'V' ? Kind::kVersion : Kind::kSerial;
      return Error::kNone;
    case 'F': {
      out.kind = Kind::kStatus;
      if (s.size() == 1) return Error::kNone;
      std::uint32_t v = 0;
      if (s.size() != 3) return Error::kBadLength;
      if (!hex(s, 1, 2, v)) return Error::kBadHex;
      out.arg = static_cast<int>(v);
      return Error::kNone;
    }
    default: return Error::kUnknownCommand;
  }
}

LineSplitter::Event LineSplitter::feed(char c) noexcept {
  if (c == kBell) {
    len_ = 0;
    overflow_ = false;
    return Event::kErrorAnswer;
  }
  if (c == kCr) {
    if (overflow_) {
      overflow_ = false;
      len_ = 0;
      return Event::kNone;
    }
    done_len_ = len_;
    len_ = 0;
    return Event::kLine;
  }
  if (c == '\n') return Event::kNone;  // some adapters and terminals add LF
  if (overflow_) return Event::kNone;
  if (len_ == kMaxLine) {
    overflow_ = true;
    len_ = 0;
    return Event::kOverflow;
  }
  buf_[len_++] = c;
  return Event::kNone;
}

}  // namespace gpt::canopen::slcan
