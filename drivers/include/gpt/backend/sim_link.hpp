// gpt/backend/sim_link.hpp — the simulation side channel.
//
// What only a simulation has never crosses the device seam: the operator's
// cues that make the simulated person walk (a real person hears the
// operator, the plant is told the accepted commands), and the plant's ground
// truth for the true_* recording columns. The runtime talks to a SimLink
// when it was given one (gptd --sim); a hardware rig has none. The same
// link can be carried to a plant in another process.
#pragma once

#include <cstdint>

namespace gpt {

/// Operator-level happenings the simulated person reacts to.
enum class OperatorCue : std::uint8_t { kStart = 0, kStop = 1, kReel = 2, kManualReelStart = 3, kManualReelStop = 4 };

/// Ground truth of the virtual plant at its current time.
struct GroundTruth {
  bool valid = false;
  bool r_contact = false;          ///< resisted foot truly on the ground
  bool ur_contact = false;         ///< unresisted foot truly on the ground
  double tension_N = 0.0;          ///< cable tension at the harness
  double path_force_N = 0.0;       ///< force along the walking path (tension · cos α)
  double pelvis_x_m = 0.0;         ///< pelvis distance from the device
  double pelvis_v_m_s = 0.0;       ///< pelvis speed, + away from the device
  double grf_r_N = 0.0;            ///< resisted leg AP ground reaction force (+ propulsion)
  double grf_ur_N = 0.0;           ///< unresisted leg AP ground reaction force
  double brake_torque_Nm = 0.0;    ///< torque the brake applies to the shaft (signed, opposing motion)
  double motor_torque_Nm = 0.0;    ///< torque the motor applies to the shaft (+ unwinds)
  double shaft_angle_rad = 0.0;    ///< true shaft angle, + unwound
  double shaft_speed_rad_s = 0.0;  ///< true shaft speed
  double brake_applied_A = 0.0;    ///< brake current the plant applies (after its own clamp)
  double motor_applied_A = 0.0;    ///< motor current the plant applies (after faults)
  std::uint16_t wearable_switches = 0;  ///< switch mask at the shoes, before the radio
  std::uint8_t walker_mode = 0;    ///< the walker's mode (plant-defined numbering)
  bool attached = false;           ///< harness attached to the cable
};

class SimLink {
 public:
  virtual ~SimLink() = default;
  /// [control thread] An accepted operator command, at daemon time now_s.
  virtual void cue(OperatorCue c, double now_s) noexcept = 0;
  /// [control thread] The truth at the plant's current time.
  virtual void truth(GroundTruth& out) const noexcept = 0;
};

}  // namespace gpt
