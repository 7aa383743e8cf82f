// gpt/canopen/socketcan.hpp — a Linux SocketCAN raw socket (PF_CAN,
// SOCK_RAW, CAN_RAW, <linux/can.h>) bound to one interface (can0, vcan0).
//
// The bit rate is the interface's (`ip link set can0 type can bitrate
// 500000`), not ours. open() fails with kError naming the cause when the
// kernel has no PF_CAN (EAFNOSUPPORT) or the interface does not exist;
// ENETDOWN / ENODEV / ENXIO during I/O are kDisconnected. Error frames
// (CAN_ERR_FLAG) count as bad frames.
#pragma once

#include <string>

#include "gpt/canopen/transport.hpp"

namespace gpt::canopen {

class SocketCanTransport : public CanTransport {
 public:
  explicit SocketCanTransport(std::string interface) : ifname_(std::move(interface)) {}
  ~SocketCanTransport() override { close(); }
  const char* kind() const noexcept override { return "socketcan"; }
  LinkStatus open() override;
  void close() noexcept override;
  bool is_open() const noexcept override { return fd_ >= 0; }
  LinkStatus send(const CanFrame& f, double timeout_s) noexcept override;
  LinkStatus receive(CanFrame& out, double timeout_s) noexcept override;

  /// True when this kernel can make a PF_CAN socket at all.
  static bool kernel_supported() noexcept;

 private:
  LinkStatus io_fail(int err) noexcept;
  std::string ifname_;
  int fd_ = -1;
};

}  // namespace gpt::canopen
