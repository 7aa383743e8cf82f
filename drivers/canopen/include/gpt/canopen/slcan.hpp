// gpt/canopen/slcan.hpp — the LAWICEL / slcan ASCII protocol that serial-line
// USB–CAN adapters speak (CAN232/CANUSB command set; Linux slcan). Pure
// codec, both sides: what the host sends and the adapter answers.
//
// Lines end with CR (0x0D). The host sends
//   Sn      bit rate n = 0..8: 10, 20, 50, 100, 125, 250, 500, 800 kbit/s, 1 Mbit/s
//   O       open the channel          C   close the channel
//   V       hardware/software version N   serial number   F   status flags
//   Zn      time stamps off (0) / on (1)
//   tiiildd…   standard frame: 3 hex id (≤ 0x7FF), 1 DLC digit 0..8, 2·DLC hex data
//   Tiiiiiiiildd…  extended frame: 8 hex id (≤ 0x1FFFFFFF)
//   riiil / Riiiiiiiil   remote frames (standard / extended)
// The adapter answers CR for success and BEL (0x07) for an error; "z" CR /
// "Z" CR after a transmitted t/T frame; received frames come as t/T/r/R
// lines, optionally followed by a 4-hex-digit time stamp (ms, 0..0xEA5F).
// Hex digits may be upper or lower case on input; output is upper case.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "gpt/canopen/frame.hpp"

namespace gpt::canopen::slcan {

inline constexpr char kCr = '\r';
inline constexpr char kBell = '\a';
/// Longest line: "T" + 8 id + 1 DLC + 16 data + 4 time stamp.
inline constexpr std::size_t kMaxLine = 30;

/// Bit rate of "Sn" in bit/s (n = 0..8), 0 for other n.
std::uint32_t bitrate_of(int n) noexcept;
/// n for a bit rate, -1 if slcan has no code for it.
int bitrate_code(std::uint32_t bit_s) noexcept;

/// Writes the line for `f` (terminator included) into buf; returns its
/// length, 0 when the frame is invalid or cap < kMaxLine + 1.
std::size_t encode_frame(const CanFrame& f, char* buf, std::size_t cap) noexcept;

enum class Kind : std::uint8_t {
  kFrame,      ///< t T r R
  kOk,         ///< an empty line: CR alone (the adapter's success answer)
  kTxAck,      ///< z or Z (the adapter transmitted a frame)
  kOpen,       ///< O
  kClose,      ///< C
  kBitrate,    ///< Sn; arg = n
  kTimestamps, ///< Zn; arg = n (0/1)
  kVersion,    ///< V (host) or Vhhhh (adapter; text in arg-less form)
  kSerial,     ///< N or Nxxxx
  kStatus,     ///< F or Fhh; arg = flags when given
};

enum class Error : std::uint8_t {
  kNone = 0,
  kEmpty,           ///< nothing to parse (use Kind::kOk for a CR line)
  kUnknownCommand,
  kBadHex,
  kBadLength,       ///< line length does not match the DLC
  kBadDlc,          ///< DLC digit not 0..8
  kBadId,           ///< identifier out of range
  kBadArgument,     ///< Sn with n > 8, Zn with n > 1, ...
  kTooLong,
};
const char* to_string(Error e) noexcept;

struct Line {
  Kind kind = Kind::kOk;
  CanFrame frame{};
  int arg = -1;                  ///< Sn / Zn / Fhh; -1 when absent
  bool has_timestamp = false;
  std::uint16_t timestamp_ms = 0;
};

/// Parses one line without its CR. An empty view is Kind::kOk.
Error parse_line(std::string_view line, Line& out) noexcept;

/// Splits a byte stream into lines: CR ends a line, BEL is a line of its own
/// (kErrorAnswer: an adapter error), other bytes accumulate; a line longer than kMaxLine
/// is discarded up to the next CR and reported once as kOverflow.
class LineSplitter {
 public:
  enum class Event : std::uint8_t { kNone, kLine, kErrorAnswer, kOverflow };
  /// Feed one byte; on kLine, line() is the completed line (valid until
  /// the next feed).
  Event feed(char c) noexcept;
  std::string_view line() const noexcept { return {buf_, done_len_}; }
  void reset() noexcept { len_ = done_len_ = 0; overflow_ = false; }

 private:
  char buf_[kMaxLine + 1]{};
  std::size_t len_ = 0;
  std::size_t done_len_ = 0;
  bool overflow_ = false;
};

}  // namespace gpt::canopen::slcan
