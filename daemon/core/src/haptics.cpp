// haptics.cpp — see gpt/core/haptics.hpp (§2.5.1, §2.5.2).
#include "gpt/core/haptics.hpp"

#include <cmath>

namespace gpt::core {

double spring_force_N(double k, double x_m, double x0_m) noexcept {
  const double s = x_m - x0_m;
  return s > 0.0 ? k * s : 0.0;  // §2.5.2: proportional to the distance moved away
}

double damper_force_N(double c, double v_m_s) noexcept {
  return v_m_s > 0.0 ? c * v_m_s : 0.0;  // §2.5.2: proportional to the speed away
}

// [control thread]
HapticOutput haptic_element(const HapticInput& in) noexcept {
  HapticOutput out;
  switch (in.kind) {
    case HapticKind::kFreeSpace:
      out.force_N = 0.0;
      break;
    case HapticKind::kConstantForce:
      out.force_N = in.force_N;
      break;
    case HapticKind::kSpring:
      out.force_N = spring_force_N(in.stiffness_N_m, in.x_m, in.x0_m);
      break;
    case HapticKind::kDamper:
      out.force_N = damper_force_N(in.damping_Ns_m, in.v_m_s);
      // §2.5.2: accelerating → eq. 2.3.1, decelerating → eq. 2.3.2
      if (in.accel_rad_s2 > 0.0) {
        out.branch = BranchHint::kRising;
      } else if (in.accel_rad_s2 < 0.0) {
        out.branch = BranchHint::kFalling;
      }
      break;
  }
  // §2.4.1 / §2.5.1: the motor partially cancels friction while the user moves away.
  if (in.v_m_s > kMovingAwayThreshold_m_s && in.free_space_comp_Nm > 0.0) {
    out.motor_torque_Nm = in.free_space_comp_Nm;
  }
  if (!std::isfinite(out.force_N)) out.force_N = 0.0;
  return out;
}

}  // namespace gpt::core
