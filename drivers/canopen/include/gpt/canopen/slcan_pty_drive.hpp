// gpt/canopen/slcan_pty_drive.hpp — the emulated CiA 402 drive behind an
// emulated slcan adapter, served on a pseudo-terminal: what gpt-plant runs
// as DIR/can, and what the driver tests talk to.
//
// serve(now_s) does one non-blocking round: read what the host wrote,
// answer, let the drive do its timing (heartbeat, RPDO deadline), write
// what it sends. The caller runs it every millisecond or so and couples the
// drive to a plant through drive() (current_A() out, set_feedback() in).
// close() is an unplug (the host sees a hang-up); open() again is a replug:
// the adapter comes back closed (as a re-plugged USB adapter does); the
// drive keeps its state (it has its own power supply).
#pragma once

#include <string>

#include "gpt/canopen/slcan_server.hpp"
#include "gpt/serial/pty.hpp"

namespace gpt::canopen {

class SlcanPtyDrive {
 public:
  explicit SlcanPtyDrive(DriveEmulatorConfig c = {}) : server_(c) {}
  /// Make the pty and point `link` at it. False with error() on failure.
  bool open(const std::string& link);
  void close() noexcept { pty_.close(); }
  bool is_open() const noexcept { return pty_.is_open(); }
  const std::string& error() const noexcept { return pty_.error(); }
  const std::string& link() const noexcept { return pty_.link(); }

  /// One round of I/O and drive timing at now_s (monotonic seconds).
  void serve(double now_s);

  DriveEmulator& drive() noexcept { return server_.drive(); }
  slcan::SlcanAdapter& adapter() noexcept { return server_.adapter(); }

 private:
  serial::PtyMaster pty_;
  slcan::SlcanDrive server_;
  std::string reply_;
};

}  // namespace gpt::canopen
