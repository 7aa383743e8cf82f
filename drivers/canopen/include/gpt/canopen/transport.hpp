// gpt/canopen/transport.hpp — one CAN bus as the drive's I/O thread sees
// it: open, send a frame, receive a frame with a timeout, close. Two
// implementations: SocketCAN (gpt/canopen/socketcan.hpp) and the slcan
// serial-line adapter (gpt/canopen/slcan_transport.hpp).
//
// Threads: one thread uses a transport at a time (the drive's I/O thread;
// open/close also at setup). send() and receive() never block longer than
// their timeout. kDisconnected means the adapter or interface is gone:
// close and open again.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "gpt/canopen/frame.hpp"

namespace gpt::canopen {

enum class LinkStatus : std::uint8_t {
  kOk = 0,
  kTimeout = 1,       ///< nothing arrived (receive) / no room (send) in time
  kDisconnected = 2,  ///< adapter unplugged, interface down, pty closed
  kError = 3,         ///< anything else; error() says what
};
const char* to_string(LinkStatus s) noexcept;

class CanTransport {
 public:
  virtual ~CanTransport() = default;
  CanTransport(const CanTransport&) = delete;
  CanTransport& operator=(const CanTransport&) = delete;

  /// "socketcan" or "slcan".
  virtual const char* kind() const noexcept = 0;
  /// Setup/service time. On failure error() names the device and the cause.
  virtual LinkStatus open() = 0;
  virtual void close() noexcept = 0;
  virtual bool is_open() const noexcept = 0;
  virtual LinkStatus send(const CanFrame& f, double timeout_s) noexcept = 0;
  /// Wait up to timeout_s for one frame.
  virtual LinkStatus receive(CanFrame& out, double timeout_s) noexcept = 0;

  /// The last failure, with the device's name (not for the control thread).
  const std::string& error() const noexcept { return error_; }
  /// Received input that was no valid frame (malformed slcan lines, CAN
  /// error frames).
  std::uint32_t bad_frames() const noexcept { return bad_frames_; }
  /// Errors the adapter itself reported (slcan BEL answers).
  std::uint32_t adapter_errors() const noexcept { return adapter_errors_; }

 protected:
  CanTransport() = default;
  std::string error_;
  std::uint32_t bad_frames_ = 0;
  std::uint32_t adapter_errors_ = 0;
};

}  // namespace gpt::canopen
