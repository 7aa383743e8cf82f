// gpt/backend/frame.hpp — the plain structs that cross the backend boundary.
//
// The device components (the virtual plant, the real drivers; see
// gpt/backend/device.hpp) together fill a SensorFrame in read() and consume
// an ActuatorCommand in write(). The control core consumes SensorFrame and produces
// ActuatorCommand. Neither side includes the other's headers: this file is
// the port between them (DESIGN §4, Drake-style ports).
//
// Sign convention (used everywhere in gptd):
//   * Shaft angle/encoder counts increase when the cable UNWINDS, i.e. when a
//     person walks away from the device.
//   * Positive motor current/torque unwinds the cable (turns the shaft the
//     way a person walking away does); negative motor current reels in.
//   * Brake current is >= 0 (a magnetic particle brake resists either way,
//     §3.3.3: negative current brakes the same as positive).
//
// Units: seconds, metres, newtons, amperes, radians (SI), in every name.
#pragma once

#include <cstdint>

namespace gpt {

/// Number of event switches per shoe (§3.3.1: four metatarsal, two heel).
inline constexpr int kSwitchesPerShoe = 6;
inline constexpr int kSwitchCount = 2 * kSwitchesPerShoe;

/// Bit layout of SensorFrame::switches (a 12-bit mask, 1 = contact):
///   bits 0..3  resisted shoe, metatarsal switches M1..M4
///   bits 4..5  resisted shoe, heel switches H1..H2
///   bits 6..9  unresisted shoe, metatarsal switches
///   bits 10..11 unresisted shoe, heel switches
/// The backend maps physical left/right to resisted/unresisted using the
/// device profile's `resisted_side`; the core only sees R/UR.
inline constexpr std::uint16_t kResistedMask = 0x003F;
inline constexpr std::uint16_t kUnresistedMask = 0x0FC0;
inline constexpr std::uint16_t kResistedHeelMask = 0x0030;
inline constexpr std::uint16_t kUnresistedHeelMask = 0x0C00;

/// One reading of every sensor, as the backend last saw it at time t_s.
/// Each sensor carries the time its newest sample arrived, so the core can
/// compute ages and never mistakes stale data for fresh (DESIGN §9.4).
struct SensorFrame {
  double t_s = 0.0;  ///< time of this read (backend clock, monotonic)

  // Foot switches, received over the XBee radio at nominally 100 Hz (§3.3.1).
  std::uint16_t switches = 0;          ///< mask, layout above
  double switches_stamp_s = -1.0;      ///< arrival time of newest radio frame; <0: never
  std::uint32_t radio_frames = 0;      ///< radio frames received so far (monotonic counter)

  // Motor encoder, 4000 counts/rev (§2.2.1), read by the microcontroller.
  std::int32_t encoder_counts = 0;     ///< raw counts since the backend started; + = unwinding
  double encoder_stamp_s = -1.0;       ///< arrival time of newest encoder reading; <0: never

  // Sonar (force display only, §2.2.2): 25 Hz, 0.01 m resolution.
  double sonar_m = 0.0;
  double sonar_stamp_s = -1.0;

  // Load cell (§2.2.2): the seed validated forces with it; the core uses it
  // only for the tether check before and during a reel (DESIGN §9.10).
  double load_cell_N = 0.0;
  double load_cell_stamp_s = -1.0;

  std::uint32_t backend_flags = 0;     ///< BackendFlag bits
};

/// Bits of SensorFrame::backend_flags: conditions the backend itself saw.
enum BackendFlag : std::uint32_t {
  kBackendSerialLost = 1u << 0,   ///< microcontroller link (encoder) not answering
  kBackendRadioLost = 1u << 1,    ///< XBee link reports no frames (backend's own judgement)
  kBackendEncoderGlitch = 1u << 2,///< backend saw an implausible encoder jump
  kBackendDeviceFault = 1u << 3,  ///< a device component is not Active (failed, recovering, awaiting consent)
};

/// What the controller asks of the actuators for one period.
struct ActuatorCommand {
  double brake_current_A = 0.0;  ///< >= 0, magnetic particle brake coil current
  double motor_current_A = 0.0;  ///< + unwinds, - reels in (sign convention above)
};

}  // namespace gpt
