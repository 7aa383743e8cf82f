// Raw, non-blocking serial port; see gpt/serial/port.hpp.
#include "gpt/serial/port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <utility>

namespace gpt::serial {

namespace {

struct BaudEntry {
  int baud;
  speed_t code;
};
constexpr BaudEntry kBauds[] = {
    {9600, B9600},     {19200, B19200},   {38400, B38400},   {57600, B57600},
    {115200, B115200}, {230400, B230400}, {460800, B460800}, {921600, B921600},
};

int timeout_ms(double timeout_s) noexcept {
  if (!(timeout_s > 0.0)) return 0;
  if (timeout_s > 3600.0) return 3600 * 1000;
  return static_cast<int>(std::ceil(timeout_s * 1000.0));
}

double now_s() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

IoStatus wait_for(int fd, short events, double timeout_s) noexcept {
  if (fd < 0) return IoStatus::kClosed;
  pollfd p{fd, events, 0};
  for (;;) {
    const int r = ::poll(&p, 1, timeout_ms(timeout_s));
    if (r < 0) {
      if (errno == EINTR) continue;
      return classify_errno(errno);
    }
    if (r == 0) return IoStatus::kTimeout;
    if ((p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) {
      // A hung-up tty polls readable and reads 0 (EOF); bytes still
      // buffered are delivered before the hang-up is reported.
      int queued = 0;
      if ((events & POLLIN) != 0 && ::ioctl(fd, FIONREAD, &queued) == 0 && queued > 0) return IoStatus::kOk;
      return IoStatus::kDisconnected;
    }
    if ((p.revents & events) != 0) return IoStatus::kOk;
    return IoStatus::kTimeout;
  }
}

}  // namespace

const char* to_string(IoStatus s) noexcept {
  switch (s) {
    case IoStatus::kOk: return "ok";
    case IoStatus::kWouldBlock: return "would-block";
    case IoStatus::kTimeout: return "timeout";
    case IoStatus::kDisconnected: return "disconnected";
    case IoStatus::kError: return "error";
    case IoStatus::kClosed: return "closed";
  }
  return "unknown";
}

IoStatus classify_errno(int err) noexcept {
  switch (err) {
    case 0: return IoStatus::kOk;
    case EAGAIN:
#if EWOULDBLOCK != EAGAIN
    case EWOULDBLOCK:
#endif
    case EINTR: return IoStatus::kWouldBlock;
    case EIO:
    case ENODEV:
    case ENXIO:
    case EBADF:
    case EPIPE:
    case ENOENT: return IoStatus::kDisconnected;
    default: return IoStatus::kError;
  }
}

bool baud_supported(int baud) noexcept {
  if (baud == 0) return true;
  for (const auto& b : kBauds)
    if (b.baud == baud) return true;
  return false;
}

Port::~Port() { close(); }

Port::Port(Port&& o) noexcept : fd_(std::exchange(o.fd_, -1)), cfg_(std::move(o.cfg_)), error_(std::move(o.error_)) {}

Port& Port::operator=(Port&& o) noexcept {
  if (this != &o) {
    close();
    fd_ = std::exchange(o.fd_, -1);
    cfg_ = std::move(o.cfg_);
    error_ = std::move(o.error_);
  }
  return *this;
}

IoStatus Port::fail(const char* what, int err) {
  error_ = std::string(what) + " " + cfg_.path + ": " + std::strerror(err);
  close();
  const IoStatus s = classify_errno(err);
  return s == IoStatus::kWouldBlock ? IoStatus::kError : s;
}

IoStatus Port::open(const PortConfig& cfg) {
  close();
  cfg_ = cfg;
  error_.clear();
  speed_t code = 0;
  bool set_speed = false;
  if (cfg.baud != 0) {
    for (const auto& b : kBauds)
      if (b.baud == cfg.baud) {
        code = b.code;
        set_speed = true;
      }
    if (!set_speed) {
      error_ = "baud " + std::to_string(cfg.baud) + " not supported for " + cfg.path;
      return IoStatus::kError;
    }
  }
  fd_ = ::open(cfg.path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) return fail("open", errno);
  if (::isatty(fd_) == 0) return fail("not a terminal:", errno == 0 ? ENOTTY : errno);
  termios t{};
  if (::tcgetattr(fd_, &t) != 0) return fail("tcgetattr", errno);
  ::cfmakeraw(&t);
  t.c_cflag |= (CLOCAL | CREAD);
  t.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB);
  t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  if (set_speed) {
    if (::cfsetispeed(&t, code) != 0 || ::cfsetospeed(&t, code) != 0) return fail("cfsetspeed", errno);
  }
  if (::tcsetattr(fd_, TCSANOW, &t) != 0) return fail("tcsetattr", errno);
  (void)::tcflush(fd_, TCIOFLUSH);
  return IoStatus::kOk;
}

void Port::close() noexcept {
  if (fd_ >= 0) {
    (void)::close(fd_);
    fd_ = -1;
  }
}

IoResult Port::read(std::uint8_t* buf, std::size_t n) noexcept {
  if (fd_ < 0) return {IoStatus::kClosed, 0, EBADF};
  if (n == 0) return {};
  for (;;) {
    const ssize_t r = ::read(fd_, buf, n);
    if (r > 0) return {IoStatus::kOk, static_cast<std::size_t>(r), 0};
    if (r == 0) {
      // A tty in non-canonical mode with VMIN = 0 returns 0 both when
      // nothing is there and after a hang-up (EOF): ask poll which.
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 0) > 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0)
        return {IoStatus::kDisconnected, 0, EIO};
      return {IoStatus::kWouldBlock, 0, 0};
    }
    if (errno == EINTR) continue;
    const int e = errno;
    return {classify_errno(e), 0, e};
  }
}

IoResult Port::write(const std::uint8_t* buf, std::size_t n) noexcept {
  if (fd_ < 0) return {IoStatus::kClosed, 0, EBADF};
  if (n == 0) return {};
  for (;;) {
    const ssize_t r = ::write(fd_, buf, n);
    if (r >= 0) return {r == 0 ? IoStatus::kWouldBlock : IoStatus::kOk, static_cast<std::size_t>(r), 0};
    if (errno == EINTR) continue;
    const int e = errno;
    return {classify_errno(e), 0, e};
  }
}

IoResult Port::write_all(const std::uint8_t* buf, std::size_t n, double timeout_s) noexcept {
  const double end = now_s() + (timeout_s > 0.0 ? timeout_s : 0.0);
  IoResult total{};
  while (total.bytes < n) {
    const IoResult r = write(buf + total.bytes, n - total.bytes);
    total.bytes += r.bytes;
    if (r.status == IoStatus::kOk) continue;
    if (r.status != IoStatus::kWouldBlock) {
      total.status = r.status;
      total.err = r.err;
      return total;
    }
    const double left = end - now_s();
    if (left <= 0.0) {
      total.status = IoStatus::kTimeout;
      return total;
    }
    const IoStatus w = wait_writable(left);
    if (w != IoStatus::kOk && w != IoStatus::kTimeout) {
      total.status = w;
      return total;
    }
  }
  total.status = IoStatus::kOk;
  return total;
}

IoStatus Port::wait_readable(double timeout_s) noexcept { return wait_for(fd_, POLLIN, timeout_s); }
IoStatus Port::wait_writable(double timeout_s) noexcept { return wait_for(fd_, POLLOUT, timeout_s); }

}  // namespace gpt::serial
