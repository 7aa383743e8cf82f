// gpt-plant's CAN link; see gpt/emulator/can_link.hpp.
#include "gpt/emulator/can_link.hpp"

namespace gpt::emulator {

CanLink::CanLink(std::string link_path, canopen::DriveEmulatorConfig drive, canopen::DriveMount mount,
                 int plant_counts_per_rev, std::uint64_t seed)
    : WireLink(std::move(link_path), seed), server_(drive), mount_(mount), plant_cpr_(plant_counts_per_rev) {
  reply_.reserve(4096);
}

void CanLink::poll(double now_s) noexcept {
  std::uint8_t buf[512];
  for (int i = 0; i < 16; ++i) {
    const std::size_t n = receive(buf, sizeof buf);
    if (n == 0) break;
    server_.feed(reinterpret_cast<const char*>(buf), n, now_s, reply_);
  }
  server_.poll(now_s, reply_);  // also while unplugged: the drive's deadline runs out
  if (!reply_.empty()) {
    send(reinterpret_cast<const std::uint8_t*>(reply_.data()), reply_.size());
    reply_.clear();
  }
}

void CanLink::report(double now_s, const SensorFrame& f) noexcept {
  constexpr double kTwoPi = 6.283185307179586;
  const double angle = f.encoder_counts * kTwoPi / plant_cpr_;
  if (last_s_ < 0.0) {
    last_s_ = now_s;
    last_angle_rad_ = angle;
  } else if (now_s - last_s_ >= 0.01) {
    speed_rad_s_ = (angle - last_angle_rad_) / (now_s - last_s_);
    last_s_ = now_s;
    last_angle_rad_ = angle;
  }
  mount_.feed(server_.drive(), angle, speed_rad_s_);
}

ActuatorCommand CanLink::outputs(double) noexcept {
  ActuatorCommand u;
  u.motor_current_A = mount_.motor_current_A(server_.drive());
  return u;
}

}  // namespace gpt::emulator
