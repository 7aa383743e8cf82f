// slcan transport over a serial line; see gpt/canopen/slcan_transport.hpp.
#include "gpt/canopen/slcan_transport.hpp"

#include <cstring>

#include "gpt/rt/rt.hpp"

namespace gpt::canopen {

using slcan::LineSplitter;

namespace {
double now_s() noexcept { return static_cast<double>(rt::monotonic_ns()) * 1e-9; }
}  // namespace

LinkStatus SlcanTransport::status_of(serial::IoStatus s) noexcept {
  switch (s) {
    case serial::IoStatus::kOk: return LinkStatus::kOk;
    case serial::IoStatus::kWouldBlock:
    case serial::IoStatus::kTimeout: return LinkStatus::kTimeout;
    case serial::IoStatus::kDisconnected:
    case serial::IoStatus::kClosed: return LinkStatus::kDisconnected;
    case serial::IoStatus::kError: return LinkStatus::kError;
  }
  return LinkStatus::kError;
}

LinkStatus SlcanTransport::fill(double timeout_s) noexcept {
  if (at_ < len_) return LinkStatus::kOk;
  at_ = len_ = 0;
  serial::IoResult r = port_.read(buf_, sizeof buf_);
  if (r.status == serial::IoStatus::kWouldBlock) {
    const serial::IoStatus w = port_.wait_readable(timeout_s);
    if (w != serial::IoStatus::kOk) return status_of(w);
    r = port_.read(buf_, sizeof buf_);
  }
  if (r.status != serial::IoStatus::kOk) return status_of(r.status);
  if (r.bytes == 0) return LinkStatus::kTimeout;
  len_ = r.bytes;
  return LinkStatus::kOk;
}

bool SlcanTransport::next_event(LineSplitter::Event& ev) noexcept {
  while (at_ < len_) {
    ev = split_.feed(static_cast<char>(buf_[at_++]));
    if (ev != LineSplitter::Event::kNone) return true;
  }
  return false;
}

LinkStatus SlcanTransport::command(const char* cmd, bool need_ok) {
  const std::size_t n = std::strlen(cmd);
  const serial::IoResult w = port_.write_all(reinterpret_cast<const std::uint8_t*>(cmd), n, c_.answer_timeout_s);
  if (w.status != serial::IoStatus::kOk) {
    error_ = "slcan " + c_.path + ": writing '" + std::string(cmd, n - 1) + "': " + port_.error();
    return status_of(w.status);
  }
  const double until = now_s() + c_.answer_timeout_s;
  for (;;) {
    LineSplitter::Event ev{};
    while (next_event(ev)) {
      if (ev == LineSplitter::Event::kErrorAnswer) {
        if (!need_ok) return LinkStatus::kOk;
        ++adapter_errors_;
        error_ = "slcan " + c_.path + ": the adapter refused '" + std::string(cmd, n - 1) + "' (BEL)";
        return LinkStatus::kError;
      }
      if (ev == LineSplitter::Event::kLine && split_.line().empty()) return LinkStatus::kOk;
      // Frames or other lines before the answer are dropped during open.
    }
    const double left = until - now_s();
    if (left <= 0.0) break;
    const LinkStatus s = fill(left);
    if (s == LinkStatus::kDisconnected || s == LinkStatus::kError) {
      error_ = "slcan " + c_.path + ": waiting for the answer to '" + std::string(cmd, n - 1) + "': " + port_.error();
      return s;
    }
  }
  if (!need_ok) return LinkStatus::kOk;
  error_ = "slcan " + c_.path + ": no answer to '" + std::string(cmd, n - 1) + "' within " +
           std::to_string(c_.answer_timeout_s) + " s (is it an slcan adapter?)";
  return LinkStatus::kTimeout;
}

LinkStatus SlcanTransport::open() {
  close();
  const int code = slcan::bitrate_code(c_.bitrate);
  if (code < 0) {
    error_ = "slcan: bit rate " + std::to_string(c_.bitrate) + " has no S code";
    return LinkStatus::kError;
  }
  serial::PortConfig pc;
  pc.path = c_.path;
  pc.baud = c_.baud;
  const serial::IoStatus s = port_.open(pc);
  if (s != serial::IoStatus::kOk) {
    error_ = "slcan: " + port_.error();
    return status_of(s) == LinkStatus::kTimeout ? LinkStatus::kError : status_of(s);
  }
  split_.reset();
  at_ = len_ = 0;
  // Close first (a channel left open refuses S), answer ignored: BEL when
  // closed. Then drop whatever the adapter still sends until it has been
  // quiet for a while: frames of the channel it had open, and answers meant
  // for a previous host (a stale answer read as the answer to S or O would
  // shift every answer by one).
  LinkStatus r = command("C\r", false);
  if (r == LinkStatus::kOk) {
    const double quiet_s = 0.02, until = now_s() + 10 * c_.answer_timeout_s;
    while (now_s() < until) {
      at_ = len_ = 0;
      const LinkStatus f = fill(quiet_s);
      if (f == LinkStatus::kTimeout) break;  // quiet
      if (f != LinkStatus::kOk) {
        r = f;
        error_ = "slcan " + c_.path + ": draining the adapter: " + port_.error();
        break;
      }
    }
    at_ = len_ = 0;
    split_.reset();
  }
  if (r == LinkStatus::kOk) {
    const char bitrate_cmd[] = {'S', static_cast<char>('0' + code), '\r', '\0'};
    r = command(bitrate_cmd, true);
  }
  if (r == LinkStatus::kOk) r = command("O\r", true);
  if (r != LinkStatus::kOk) {
    port_.close();
    return r;
  }
  error_.clear();
  return LinkStatus::kOk;
}

void SlcanTransport::close() noexcept {
  if (!port_.is_open()) return;
  static const std::uint8_t kClose[] = {'C', '\r'};
  (void)port_.write(kClose, sizeof kClose);
  port_.close();
}

LinkStatus SlcanTransport::send(const CanFrame& f, double timeout_s) noexcept {
  if (!port_.is_open()) return LinkStatus::kDisconnected;
  char line[slcan::kMaxLine + 1];
  const std::size_t n = slcan::encode_frame(f, line, sizeof line);
  if (n == 0) return LinkStatus::kError;
  const serial::IoResult w = port_.write_all(reinterpret_cast<const std::uint8_t*>(line), n, timeout_s);
  return status_of(w.status);
}

LinkStatus SlcanTransport::receive(CanFrame& out, double timeout_s) noexcept {
  if (!port_.is_open()) return LinkStatus::kDisconnected;
  const double until = now_s() + timeout_s;
  for (;;) {
    LineSplitter::Event ev{};
    while (next_event(ev)) {
      switch (ev) {
        case LineSplitter::Event::kErrorAnswer: ++adapter_errors_; break;
        case LineSplitter::Event::kOverflow: ++bad_frames_; break;
        case LineSplitter::Event::kLine: {
          slcan::Line l;
          if (slcan::parse_line(split_.line(), l) != slcan::Error::kNone) {
            ++bad_frames_;
          } else if (l.kind == slcan::Kind::kFrame) {
            out = l.frame;
            return LinkStatus::kOk;
          }
          break;  // CR, z/Z acknowledgements and answers: nothing to hand on
        }
        case LineSplitter::Event::kNone: break;
      }
    }
    const double left = until - now_s();
    const LinkStatus s = fill(left > 0.0 ? left : 0.0);
    if (s != LinkStatus::kOk) return s;
  }
}

}  // namespace gpt::canopen
