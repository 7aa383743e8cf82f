// gpt/canopen/slcan_server.hpp — the adapter side of slcan, and a CiA 402
// drive behind it: what a USB–CAN adapter with one drive on its bus looks
// like from the host's serial port. Pure (bytes in → bytes out; the caller
// gives the time); gpt-plant runs it on a pseudo-terminal.
//
// SlcanAdapter follows the LAWICEL rules: the bit rate (Sn) may be set
// only while the channel is closed; O opens, C closes (each BEL when it is
// already so); frames are accepted (answered "z"/"Z") and delivered to the
// host only while open; V, N, F, Zn answer; anything else, or a malformed
// line, is answered with BEL. A frame the host sends is passed to the bus.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "gpt/canopen/drive_emulator.hpp"
#include "gpt/canopen/frame.hpp"
#include "gpt/canopen/slcan.hpp"

namespace gpt::canopen::slcan {

class SlcanAdapter {
 public:
  /// Host bytes in; answers appended to `reply`; transmitted frames to `to_bus`.
  void feed(const char* data, std::size_t n, Outbox& to_bus, std::string& reply);
  /// A frame from the bus, forwarded to the host while the channel is open
  /// (with a time stamp of now_s after Z1).
  void deliver(const CanFrame& f, double now_s, std::string& reply);

  bool is_open() const noexcept { return open_; }
  int bitrate_code() const noexcept { return bitrate_; }  ///< -1 until Sn
  std::uint32_t errors() const noexcept { return errors_; }  ///< lines answered with BEL
  std::uint32_t frames_from_host() const noexcept { return from_host_; }
  /// Power off and on: closed, no bit rate.
  void reset() noexcept;

 private:
  void line(std::string_view s, Outbox& to_bus, std::string& reply);
  LineSplitter split_;
  bool open_ = false;
  int bitrate_ = -1;
  bool timestamps_ = false;
  std::uint32_t errors_ = 0;
  std::uint32_t from_host_ = 0;
};

/// One drive on the bus of one adapter.
class SlcanDrive {
 public:
  explicit SlcanDrive(DriveEmulatorConfig c = {}) : drive_(c) {}
  /// Host bytes in at now_s; bytes for the host appended to `reply`.
  void feed(const char* data, std::size_t n, double now_s, std::string& reply);
  /// The drive's own timing (boot-up, heartbeat, RPDO deadline).
  void poll(double now_s, std::string& reply);
  DriveEmulator& drive() noexcept { return drive_; }
  SlcanAdapter& adapter() noexcept { return adapter_; }

 private:
  void flush(double now_s, std::string& reply);
  DriveEmulator drive_;
  SlcanAdapter adapter_;
  Outbox to_bus_;
  Outbox from_drive_;
};

}  // namespace gpt::canopen::slcan
