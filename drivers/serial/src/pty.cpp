// Pseudo-terminal master with a stable symlink; see gpt/serial/pty.hpp.
#include "gpt/serial/pty.hpp"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace gpt::serial {

PtyMaster::~PtyMaster() { close(); }

bool PtyMaster::open(const std::string& link) {
  close();
  link_ = link;
  error_.clear();
  fd_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    error_ = std::string("posix_openpt: ") + std::strerror(errno);
    return false;
  }
  char name[128] = {};
  if (::grantpt(fd_) != 0 || ::unlockpt(fd_) != 0 || ::ptsname_r(fd_, name, sizeof name) != 0) {
    error_ = std::string("pty set-up: ") + std::strerror(errno);
    close();
    return false;
  }
  slave_ = name;
  termios t{};
  if (::tcgetattr(fd_, &t) == 0) {
    ::cfmakeraw(&t);
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    (void)::tcsetattr(fd_, TCSANOW, &t);
  }
  slave_fd_ = ::open(slave_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (slave_fd_ >= 0 && ::tcgetattr(slave_fd_, &t) == 0) {
    ::cfmakeraw(&t);
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    (void)::tcsetattr(slave_fd_, TCSANOW, &t);
  }
  if (!link_.empty()) {
    const std::string tmp = link_ + ".tmp";
    (void)::unlink(tmp.c_str());
    if (::symlink(slave_.c_str(), tmp.c_str()) != 0 || ::rename(tmp.c_str(), link_.c_str()) != 0) {
      error_ = "symlink " + link_ + " -> " + slave_ + ": " + std::strerror(errno);
      close();
      return false;
    }
  }
  return true;
}

void PtyMaster::close() noexcept {
  if (slave_fd_ >= 0) {
    (void)::close(slave_fd_);
    slave_fd_ = -1;
  }
  if (fd_ >= 0) {
    (void)::close(fd_);
    fd_ = -1;
  }
}

void PtyMaster::remove() noexcept {
  close();
  if (!link_.empty()) (void)::unlink(link_.c_str());
}

IoResult PtyMaster::read(std::uint8_t* buf, std::size_t n) noexcept {
  if (fd_ < 0) return {IoStatus::kClosed, 0, EBADF};
  for (;;) {
    const ssize_t r = ::read(fd_, buf, n);
    if (r > 0) return {IoStatus::kOk, static_cast<std::size_t>(r), 0};
    if (r == 0) return {IoStatus::kWouldBlock, 0, 0};
    if (errno == EINTR) continue;
    const int e = errno;
    // EIO on a master: no slave has the line open just now (not a fault of ours).
    if (e == EIO) return {IoStatus::kWouldBlock, 0, e};
    return {classify_errno(e), 0, e};
  }
}

IoResult PtyMaster::write(const std::uint8_t* buf, std::size_t n) noexcept {
  if (fd_ < 0) return {IoStatus::kClosed, 0, EBADF};
  for (;;) {
    const ssize_t r = ::write(fd_, buf, n);
    if (r >= 0) return {r == 0 ? IoStatus::kWouldBlock : IoStatus::kOk, static_cast<std::size_t>(r), 0};
    if (errno == EINTR) continue;
    const int e = errno;
    if (e == EIO) return {IoStatus::kWouldBlock, 0, e};
    return {classify_errno(e), 0, e};
  }
}

IoStatus PtyMaster::wait_readable(double timeout_s) noexcept {
  if (fd_ < 0) return IoStatus::kClosed;
  pollfd p{fd_, POLLIN, 0};
  const int ms = timeout_s > 0.0 ? static_cast<int>(std::ceil(timeout_s * 1000.0)) : 0;
  const int r = ::poll(&p, 1, ms);
  if (r < 0) return errno == EINTR ? IoStatus::kTimeout : classify_errno(errno);
  if (r == 0) return IoStatus::kTimeout;
  if ((p.revents & POLLIN) != 0) return IoStatus::kOk;
  return IoStatus::kTimeout;
}

}  // namespace gpt::serial
