// SocketCAN raw transport; see gpt/canopen/socketcan.hpp.
#include "gpt/canopen/socketcan.hpp"

#include <errno.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <cstring>

namespace gpt::canopen {

const char* to_string(LinkStatus s) noexcept {
  switch (s) {
    case LinkStatus::kOk: return "ok";
    case LinkStatus::kTimeout: return "timeout";
    case LinkStatus::kDisconnected: return "disconnected";
    case LinkStatus::kError: return "error";
  }
  return "unknown";
}

namespace {
int poll_ms(double timeout_s) noexcept {
  if (!(timeout_s > 0.0)) return 0;
  return static_cast<int>(std::ceil(timeout_s * 1000.0));
}
bool gone(int err) noexcept { return err == ENETDOWN || err == ENODEV || err == ENXIO || err == EBADF; }
}  // namespace

bool SocketCanTransport::kernel_supported() noexcept {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

LinkStatus SocketCanTransport::open() {
  close();
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int e = errno;
    error_ = "socket(PF_CAN, SOCK_RAW, CAN_RAW) for " + ifname_ + ": " + strerror(e);
    if (e == EAFNOSUPPORT) error_ += " (this kernel has no SocketCAN)";
    return LinkStatus::kError;
  }
  if (ifname_.empty() || ifname_.size() >= IFNAMSIZ) {
    ::close(fd);
    error_ = "socketcan interface name '" + ifname_ + "' is empty or too long";
    return LinkStatus::kError;
  }
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, ifname_.c_str(), ifname_.size());
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    const int e = errno;
    ::close(fd);
    error_ = "socketcan interface " + ifname_ + ": " + strerror(e);
    return LinkStatus::kDisconnected;  // it may appear later (USB adapter plugged in)
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    const int e = errno;
    ::close(fd);
    error_ = "bind to " + ifname_ + ": " + strerror(e);
    return LinkStatus::kError;
  }
  // Error frames too, so bus-off and controller problems are counted.
  can_err_mask_t mask = CAN_ERR_MASK;
  ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask);
  fd_ = fd;
  error_.clear();
  return LinkStatus::kOk;
}

void SocketCanTransport::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

LinkStatus SocketCanTransport::io_fail(int err) noexcept {
  if (err == EAGAIN || err == EWOULDBLOCK || err == EINTR || err == ENOBUFS) return LinkStatus::kTimeout;
  return gone(err) ? LinkStatus::kDisconnected : LinkStatus::kError;
}

LinkStatus SocketCanTransport::send(const CanFrame& f, double timeout_s) noexcept {
  if (fd_ < 0) return LinkStatus::kDisconnected;
  if (!valid(f)) return LinkStatus::kError;
  can_frame cf{};
  cf.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0u) | (f.remote ? CAN_RTR_FLAG : 0u);
  cf.can_dlc = f.dlc;
  if (!f.remote) std::memcpy(cf.data, f.data.data(), f.dlc);
  for (int attempt = 0; attempt < 2; ++attempt) {
    const ssize_t n = ::write(fd_, &cf, sizeof cf);
    if (n == static_cast<ssize_t>(sizeof cf)) return LinkStatus::kOk;
    const LinkStatus s = n < 0 ? io_fail(errno) : LinkStatus::kError;
    if (s != LinkStatus::kTimeout || attempt == 1) return s;
    pollfd p{fd_, POLLOUT, 0};
    if (::poll(&p, 1, poll_ms(timeout_s)) <= 0) return LinkStatus::kTimeout;
    if ((p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0) return LinkStatus::kDisconnected;
  }
  return LinkStatus::kTimeout;
}

LinkStatus SocketCanTransport::receive(CanFrame& out, double timeout_s) noexcept {
  if (fd_ < 0) return LinkStatus::kDisconnected;
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, poll_ms(timeout_s));
  if (r == 0) return LinkStatus::kTimeout;
  if (r < 0) return io_fail(errno);
  if ((p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0 && (p.revents & POLLIN) == 0) return LinkStatus::kDisconnected;
  can_frame cf{};
  const ssize_t n = ::read(fd_, &cf, sizeof cf);
  if (n < 0) return io_fail(errno);
  if (n != static_cast<ssize_t>(sizeof cf) || (cf.can_id & CAN_ERR_FLAG) != 0 || cf.can_dlc > 8) {
    ++bad_frames_;
    return LinkStatus::kTimeout;  // nothing usable this time
  }
  out = CanFrame{};
  out.extended = (cf.can_id & CAN_EFF_FLAG) != 0;
  out.remote = (cf.can_id & CAN_RTR_FLAG) != 0;
  out.id = cf.can_id & (out.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  out.dlc = cf.can_dlc;
  if (!out.remote) std::memcpy(out.data.data(), cf.data, cf.can_dlc);
  return LinkStatus::kOk;
}

}  // namespace gpt::canopen
