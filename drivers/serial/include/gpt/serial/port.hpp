// gpt/serial/port.hpp — a serial line (tty, USB adapter, pseudo-terminal)
// in raw mode, non-blocking, with every error sorted into "nothing now",
// "disconnected" and "other".
//
// Open:    open(path, O_RDWR|O_NOCTTY|O_NONBLOCK|O_CLOEXEC), termios raw
//          (cfmakeraw: 8N1, no echo, no flow control, no CR/NL mapping),
//          VMIN = VTIME = 0, input and output queues flushed; the speed is
//          set when a baud is given (9600 … 921600), left as it is for
//          baud 0 (pseudo-terminals have no line speed).
// I/O:     read()/write() never block; wait_readable()/wait_writable() poll
//          with a timeout. EAGAIN/EWOULDBLOCK/EINTR = kWouldBlock (nothing now);
//          EIO, ENODEV, ENXIO, EBADF, EPIPE and POLLHUP/POLLERR/POLLNVAL =
//          kDisconnected (the adapter was unplugged, the pty master closed);
//          anything else = kError with the errno kept.
// Threads: a Port is used by one thread at a time (the driver's own I/O
//          thread); open() and close() are setup/service-time calls.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace gpt::serial {

enum class IoStatus : std::uint8_t {
  kOk = 0,            ///< bytes moved (maybe fewer than asked)
  kWouldBlock = 1,    ///< nothing to read / no room to write now; try later
  kTimeout = 2,       ///< a wait ended without the port becoming ready
  kDisconnected = 3,  ///< the device is gone (unplug, hang-up); close and reopen
  kError = 4,         ///< another failure (errno in IoResult::err)
  kClosed = 5,        ///< the Port is not open
};
const char* to_string(IoStatus s) noexcept;

struct IoResult {
  IoStatus status = IoStatus::kOk;
  std::size_t bytes = 0;  ///< bytes read or written
  int err = 0;            ///< errno of a failure, 0 otherwise
};

/// The errno → status classification described above.
IoStatus classify_errno(int err) noexcept;

/// True for the bauds Port accepts: 0 (leave the speed alone) and the
/// standard rates 9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600.
bool baud_supported(int baud) noexcept;

struct PortConfig {
  std::string path;  ///< /dev/ttyUSB0, /dev/serial/by-id/..., a pty or a symlink to one
  int baud = 0;      ///< 0: do not set a speed (pseudo-terminals)
};

class Port {
 public:
  Port() = default;
  ~Port();
  Port(const Port&) = delete;
  Port& operator=(const Port&) = delete;
  Port(Port&& o) noexcept;
  Port& operator=(Port&& o) noexcept;

  /// Open and configure (closes first if open). On failure the port stays
  /// closed, the status is returned and error() says what failed, with the
  /// path and strerror ("open /dev/ttyUSB0: No such file or directory").
  IoStatus open(const PortConfig& cfg);
  void close() noexcept;
  bool is_open() const noexcept { return fd_ >= 0; }
  int fd() const noexcept { return fd_; }
  const PortConfig& config() const noexcept { return cfg_; }
  /// Text of the last open() failure or I/O error (not for the control thread).
  const std::string& error() const noexcept { return error_; }

  /// Read up to n bytes that are there now.
  IoResult read(std::uint8_t* buf, std::size_t n) noexcept;
  /// Write as much of buf as fits now (may be partial).
  IoResult write(const std::uint8_t* buf, std::size_t n) noexcept;
  /// Write all of buf, waiting for room at most timeout_s in total;
  /// kTimeout leaves IoResult::bytes written.
  IoResult write_all(const std::uint8_t* buf, std::size_t n, double timeout_s) noexcept;

  /// Wait until bytes can be read (kOk), timeout_s passes (kTimeout) or the
  /// line hangs up (kDisconnected). A hang-up with bytes still buffered
  /// reports kOk until they are read.
  IoStatus wait_readable(double timeout_s) noexcept;
  IoStatus wait_writable(double timeout_s) noexcept;

 private:
  IoStatus fail(const char* what, int err);
  int fd_ = -1;
  PortConfig cfg_;
  std::string error_;
};

}  // namespace gpt::serial
