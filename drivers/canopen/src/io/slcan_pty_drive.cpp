// The emulated drive on a pty; see gpt/canopen/slcan_pty_drive.hpp.
#include "gpt/canopen/slcan_pty_drive.hpp"

#include <cstdint>

namespace gpt::canopen {

bool SlcanPtyDrive::open(const std::string& link) {
  server_.adapter().reset();
  reply_.clear();
  return pty_.open(link);
}

void SlcanPtyDrive::serve(double now_s) {
  if (!pty_.is_open()) {
    // Unplugged: the drive still keeps time (its RPDO deadline runs out).
    std::string drop;
    server_.poll(now_s, drop);
    return;
  }
  std::uint8_t buf[512];
  for (int rounds = 0; rounds < 16; ++rounds) {
    const serial::IoResult r = pty_.read(buf, sizeof buf);
    if (r.status != serial::IoStatus::kOk || r.bytes == 0) break;
    server_.feed(reinterpret_cast<const char*>(buf), r.bytes, now_s, reply_);
  }
  server_.poll(now_s, reply_);
  if (!reply_.empty()) {
    const serial::IoResult w = pty_.write(reinterpret_cast<const std::uint8_t*>(reply_.data()), reply_.size());
    if (w.status == serial::IoStatus::kOk) {
      reply_.erase(0, w.bytes);
    } else if (w.status != serial::IoStatus::kWouldBlock) {
      reply_.clear();  // nobody listens: the bytes are lost, as on a cable
    }
    if (reply_.size() > 65536) reply_.clear();  // a host that stopped reading
  }
}

}  // namespace gpt::canopen
