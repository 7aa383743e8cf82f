// gpt/serial/pty.hpp — the master side of a pseudo-terminal with a stable
// name: the wire-level emulator (gpt-plant) and the driver tests play the
// device on it, the driver under test opens the path like a tty.
//
// open(link): posix_openpt, grantpt, unlockpt, raw mode (so 0x11, 0x13,
// 0x0D, 0x7F pass untouched from the first byte), non-blocking; the slave's
// name is published as a symlink `link` (written to link.tmp and renamed, so
// a reader never sees a half-made link). close() is an unplug: the slave's
// reader gets EIO/POLLHUP. open() again is a replug: a new pty, the link
// moved to it.
//
// The master keeps a descriptor of its own slave open (hold_slave) so that
// writing while no driver has the line open does not fail with EIO; bytes
// written then wait in the line's buffer, as on a real cable (the driver
// flushes its input on open).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "gpt/serial/port.hpp"

namespace gpt::serial {

class PtyMaster {
 public:
  PtyMaster() = default;
  ~PtyMaster();
  PtyMaster(const PtyMaster&) = delete;
  PtyMaster& operator=(const PtyMaster&) = delete;

  /// Create a pty and point `link` at its slave (empty link: no symlink).
  /// Setup/service time; false with error() on failure.
  bool open(const std::string& link = {});
  /// Close the master (the driver side sees a hang-up); the link stays and
  /// dangles until the next open().
  void close() noexcept;
  /// close() and remove the link.
  void remove() noexcept;
  bool is_open() const noexcept { return fd_ >= 0; }
  int fd() const noexcept { return fd_; }
  const std::string& slave_path() const noexcept { return slave_; }
  const std::string& link() const noexcept { return link_; }
  const std::string& error() const noexcept { return error_; }

  IoResult read(std::uint8_t* buf, std::size_t n) noexcept;
  IoResult write(const std::uint8_t* buf, std::size_t n) noexcept;
  IoStatus wait_readable(double timeout_s) noexcept;

 private:
  int fd_ = -1;
  int slave_fd_ = -1;
  std::string slave_;
  std::string link_;
  std::string error_;
};

}  // namespace gpt::serial
