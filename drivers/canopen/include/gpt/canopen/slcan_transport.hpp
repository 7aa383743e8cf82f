// gpt/canopen/slcan_transport.hpp — a CAN bus through a LAWICEL/slcan
// adapter on a serial line (gpt::serial::Port: a USB CDC tty, a real UART,
// or a pseudo-terminal with an emulator on the other side).
//
// open(): open the port (raw, non-blocking), send "C" (close the channel
// in case it was left open; its answer is discarded), then "Sn" (the CAN
// bit rate) and "O", each of which must be answered with CR within
// `answer_timeout_s` (BEL or silence fails, naming the command).
// receive(): t/T/r/R lines are frames (an optional time stamp is dropped);
// CR and z/Z acknowledgements are skipped; BEL counts as an adapter error;
// a malformed or overlong line counts as a bad frame and is skipped.
// A hang-up or EIO from the port is kDisconnected. close() sends "C" first
// when the line is still there.
#pragma once

#include <cstdint>
#include <string>

#include "gpt/canopen/slcan.hpp"
#include "gpt/canopen/transport.hpp"
#include "gpt/serial/port.hpp"

namespace gpt::canopen {

struct SlcanConfig {
  std::string path;                ///< the adapter's tty (or a pty / symlink)
  int baud = 0;                    ///< serial line speed; 0 = leave it (USB CDC, pty)
  std::uint32_t bitrate = 500000;  ///< CAN bit rate: one of slcan's S0..S8
  double answer_timeout_s = 0.5;   ///< for the S and O answers at open()
};

class SlcanTransport : public CanTransport {
 public:
  explicit SlcanTransport(SlcanConfig c) : c_(std::move(c)) {}
  ~SlcanTransport() override { close(); }
  const char* kind() const noexcept override { return "slcan"; }
  LinkStatus open() override;
  void close() noexcept override;
  bool is_open() const noexcept override { return port_.is_open(); }
  LinkStatus send(const CanFrame& f, double timeout_s) noexcept override;
  LinkStatus receive(CanFrame& out, double timeout_s) noexcept override;

 private:
  LinkStatus command(const char* cmd, bool need_ok);
  LinkStatus status_of(serial::IoStatus s) noexcept;
  /// Take the next line event out of buffered bytes; false when none.
  bool next_event(slcan::LineSplitter::Event& ev) noexcept;
  LinkStatus fill(double timeout_s) noexcept;

  SlcanConfig c_;
  serial::Port port_;
  slcan::LineSplitter split_;
  std::uint8_t buf_[512]{};
  std::size_t len_ = 0;
  std::size_t at_ = 0;
};

}  // namespace gpt::canopen
