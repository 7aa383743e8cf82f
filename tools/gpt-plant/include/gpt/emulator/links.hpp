// gpt/emulator/links.hpp — the wire side of gpt-plant: each link plays one
// of the rig's devices on a pseudo-terminal, speaking its real protocol.
//
//   XbeeLink      the wearable's radio: an XBee API receive frame (0x81,
//                 wearable payload) for every frame the plant's radio model
//                 delivers (its rate, latency, loss and bursts);
//   McuLink       the stationary microcontroller: answers the handshake,
//                 sends sensor reports (encoder, sonar, load cell) at its
//                 report rate, takes set-points and zeroes them after its
//                 command timeout (gpt/mcu/protocol.hpp, DeviceSide).
//   ActuatorLink  the interface of a link that carries actuator set-points
//                 to the plant (McuLink here; a CAN drive emulator on the
//                 slcan link implements the same), so gpt-plant applies
//                 whichever the configuration chooses.
//
// Wire faults: unplug() closes the pty (the driver reads EIO/hang-up),
// replug() makes a new one behind the same symlink; set_corruption(p)
// corrupts each outgoing byte with probability p.
// Every link runs on gpt-plant's one loop thread (no locking).
#pragma once

#include <cstdint>
#include <random>
#include <string>

#include "gpt/backend/frame.hpp"
#include "gpt/mcu/protocol.hpp"
#include "gpt/serial/pty.hpp"
#include "gpt/xbee/codec.hpp"

namespace gpt::emulator {

/// A pty link with the shared wire faults.
class WireLink {
 public:
  WireLink(std::string link_path, std::uint64_t seed) : path_(std::move(link_path)), rng_(seed) {}
  virtual ~WireLink() = default;
  WireLink(const WireLink&) = delete;
  WireLink& operator=(const WireLink&) = delete;

  /// Create the pty and its symlink; false with error().
  bool open();
  void unplug();
  bool replug() { return open(); }
  bool plugged() const noexcept { return pty_.is_open(); }
  void remove() noexcept { pty_.remove(); }
  const std::string& path() const noexcept { return path_; }
  const std::string& error() const noexcept { return pty_.error(); }
  void set_corruption(double p) noexcept { corrupt_p_ = p; }
  std::uint64_t bytes_sent() const noexcept { return sent_; }
  std::uint64_t bytes_corrupted() const noexcept { return corrupted_; }
  std::uint64_t bytes_dropped() const noexcept { return dropped_; }

 protected:
  /// Send bytes (corrupted per the fault); a full line drops them (counted).
  void send(const std::uint8_t* p, std::size_t n) noexcept;
  /// Bytes from the host, if any.
  std::size_t receive(std::uint8_t* buf, std::size_t cap) noexcept;
  virtual void on_reopen() noexcept {}

  serial::PtyMaster pty_;

 private:
  std::string path_;
  std::mt19937_64 rng_;
  double corrupt_p_ = 0.0;
  std::uint64_t sent_ = 0, corrupted_ = 0, dropped_ = 0;
};

class XbeeLink : public WireLink {
 public:
  XbeeLink(std::string link_path, xbee::ApiMode mode, bool resisted_left, std::uint64_t seed)
      : WireLink(std::move(link_path), seed), mode_(mode), resisted_left_(resisted_left) {}
  /// Send one wearable frame with this SensorFrame-layout mask; seq is the
  /// wearable's frame number (gaps where the radio lost frames).
  void send_switches(std::uint16_t frame_mask, std::uint16_t seq, std::uint8_t battery_pct) noexcept;
  std::uint32_t frames_sent() const noexcept { return frames_; }

 private:
  xbee::ApiMode mode_;
  bool resisted_left_;
  std::uint32_t frames_ = 0;
};

/// A link that carries actuator set-points to the plant.
class ActuatorLink {
 public:
  virtual ~ActuatorLink() = default;
  /// The currents the amplifiers apply at device time now_s (zero when the
  /// host's commands have stopped).
  virtual ActuatorCommand outputs(double now_s) noexcept = 0;
  virtual const char* link_name() const noexcept = 0;
};

class McuLink : public WireLink, public ActuatorLink {
 public:
  McuLink(std::string link_path, std::uint8_t caps, double report_Hz, std::int64_t encoder_offset,
          std::uint64_t seed);
  /// Read the host's bytes, answer the handshake, take set-points.
  void poll(double now_s) noexcept;
  /// Send a sensor report if one is due at now_s (report rate), from the
  /// plant's SensorFrame.
  void report(double now_s, const SensorFrame& f) noexcept;
  ActuatorCommand outputs(double now_s) noexcept override;
  const char* link_name() const noexcept override { return "mcu"; }
  bool greeted() const noexcept { return dev_.greeted(); }
  std::uint32_t setpoints() const noexcept { return dev_.setpoints(); }
  std::uint32_t reports_sent() const noexcept { return reports_; }
  const mcu::StreamCounters& rx_counters() const noexcept { return dev_.counters(); }

 protected:
  void on_reopen() noexcept override { dev_.reset(); }

 private:
  mcu::DeviceSide dev_;
  double period_s_;
  double next_s_ = 0.0;
  std::int64_t encoder_offset_;
  std::uint16_t seq_ = 0;
  std::uint32_t reports_ = 0;
  double sonar_stamp_s_ = -1.0, load_stamp_s_ = -1.0;
};

}  // namespace gpt::emulator
