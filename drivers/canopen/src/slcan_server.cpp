// slcan adapter emulation; see gpt/canopen/slcan_server.hpp.
#include "gpt/canopen/slcan_server.hpp"

namespace gpt::canopen::slcan {

void SlcanAdapter::reset() noexcept {
  split_.reset();
  open_ = false;
  bitrate_ = -1;
  timestamps_ = false;
}

void SlcanAdapter::feed(const char* data, std::size_t n, Outbox& to_bus, std::string& reply) {
  for (std::size_t i = 0; i < n; ++i) {
    switch (split_.feed(data[i])) {
      case LineSplitter::Event::kLine: line(split_.line(), to_bus, reply); break;
      case LineSplitter::Event::kOverflow:
      case LineSplitter::Event::kErrorAnswer:  // a BEL from the host is no command
        ++errors_;
        reply += kBell;
        break;
      case LineSplitter::Event::kNone: break;
    }
  }
}

void SlcanAdapter::line(std::string_view s, Outbox& to_bus, std::string& reply) {
  Line l;
  const Error e = parse_line(s, l);
  auto bell = [&] {
    ++errors_;
    reply += kBell;
  };
  if (e != Error::kNone) return bell();
  switch (l.kind) {
    case Kind::kOk: reply += kCr; return;  // an empty line: a no-op, as on a CANUSB
    case Kind::kBitrate:
      if (open_) return bell();
      bitrate_ = l.arg;
      reply += kCr;
      return;
    case Kind::kOpen:
      if (open_ || bitrate_ < 0) return bell();
      open_ = true;
      reply += kCr;
      return;
    case Kind::kClose:
      if (!open_) return bell();
      open_ = false;
      reply += kCr;
      return;
    case Kind::kTimestamps:
      if (open_) return bell();
      timestamps_ = l.arg == 1;
      reply += kCr;
      return;
    case Kind::kVersion: reply += "V1013\r"; return;
    case Kind::kSerial: reply += "NGPT1\r"; return;
    case Kind::kStatus:
      if (!open_) return bell();
      reply += "F00\r";
      return;
    case Kind::kFrame:
      if (!open_ || l.has_timestamp) return bell();
      ++from_host_;
      to_bus.push(l.frame);
      reply += l.frame.extended ? "Z\r" : "z\r";
      return;
    case Kind::kTxAck: return bell();
  }
}

void SlcanAdapter::deliver(const CanFrame& f, double now_s, std::string& reply) {
  if (!open_) return;
  char buf[kMaxLine + 1];
  std::size_t n = encode_frame(f, buf, sizeof buf);
  if (n == 0) return;
  if (timestamps_) {  // 4 hex digits of milliseconds, wrapping at 60 000
    static constexpr char kHex[] = "0123456789ABCDEF";
    const auto ms = static_cast<std::uint32_t>(static_cast<std::int64_t>(now_s * 1000.0) % 60000);
    --n;  // before the CR
    for (int i = 3; i >= 0; --i) buf[n++] = kHex[(ms >> (4 * i)) & 0xF];
    buf[n++] = kCr;
  }
  reply.append(buf, n);
}

void SlcanDrive::flush(double now_s, std::string& reply) {
  CanFrame f;
  while (from_drive_.pop(f)) adapter_.deliver(f, now_s, reply);
}

void SlcanDrive::feed(const char* data, std::size_t n, double now_s, std::string& reply) {
  // In slices short enough that their frames fit the bus queue (a frame
  // line is at least 5 bytes; the queue holds 32).
  constexpr std::size_t kSlice = 64;
  for (std::size_t at = 0; at < n; at += kSlice) {
    adapter_.feed(data + at, n - at < kSlice ? n - at : kSlice, to_bus_, reply);
    CanFrame f;
    while (to_bus_.pop(f)) {
      drive_.on_frame(f, now_s, from_drive_);
      flush(now_s, reply);
    }
  }
}

void SlcanDrive::poll(double now_s, std::string& reply) {
  drive_.poll(now_s, from_drive_);
  flush(now_s, reply);
}

}  // namespace gpt::canopen::slcan
