// gpt/emulator/can_link.hpp — gpt-plant's CAN link: a CiA 402 torque drive
// (gpt/canopen/drive_emulator.hpp) behind an emulated slcan adapter
// (gpt/canopen/slcan_server.hpp) on the pty DIR/can.
//
// The drive drives the motor: outputs() is its applied current in gptd's
// sign (zero unless Operation enabled; zero after its RPDO deadline when the
// host's commands stop), the brake stays with the other actuator link. The
// drive's position (0x6064) and velocity (0x606C) follow the plant's shaft
// through report() (encoder counts → angle; speed from their difference
// over 10 ms). Unplug closes the pty; on replug the adapter comes back
// closed and the drive keeps its state (faulted by its deadline, reset by
// the host's bring-up). Wire corruption applies to the bytes it sends.
#pragma once

#include <string>

#include "gpt/canopen/drive_emulator.hpp"
#include "gpt/canopen/slcan_server.hpp"
#include "gpt/emulator/links.hpp"

namespace gpt::emulator {

class CanLink : public WireLink, public ActuatorLink {
 public:
  /// plant_counts_per_rev: the plant's encoder counts per revolution (the
  /// SensorFrame's encoder_counts), mount: the drive's increments and direction.
  CanLink(std::string link_path, canopen::DriveEmulatorConfig drive, canopen::DriveMount mount,
          int plant_counts_per_rev, std::uint64_t seed);
  /// Read the host's bytes, answer, let the drive keep its time.
  void poll(double now_s) noexcept;
  /// The plant's shaft into the drive's feedback.
  void report(double now_s, const SensorFrame& f) noexcept;
  ActuatorCommand outputs(double now_s) noexcept override;
  const char* link_name() const noexcept override { return "can"; }

  const canopen::DriveEmulator& drive() noexcept { return server_.drive(); }
  std::uint32_t frames_from_host() noexcept { return server_.adapter().frames_from_host(); }
  std::uint32_t adapter_errors() noexcept { return server_.adapter().errors(); }

 protected:
  void on_reopen() noexcept override { server_.adapter().reset(); }

 private:
  canopen::slcan::SlcanDrive server_;
  canopen::DriveMount mount_;
  int plant_cpr_;
  std::string reply_;
  double last_angle_rad_ = 0.0;
  double last_s_ = -1.0;
  double speed_rad_s_ = 0.0;
};

}  // namespace gpt::emulator
