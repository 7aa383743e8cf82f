// gpt/core/haptics.hpp — haptic elements of the chapter-2 force display (§2.5).
//
// Each element maps the user's state to a desired cable force F ≥ 0 (the
// brake can only resist motion away from the base, §2.2) plus a motor torque:
//   free space     (§2.5.1): F = 0; motor +free_space_comp_Nm while the user
//                            moves away (partial friction cancellation, ≈45 %
//                            of the combined 0.051 N·m friction)
//   constant force (§2.5.1): F = F0
//   virtual spring (§2.5.2): F = k·(x − x0)+  (x = θ·r from the encoder)
//   virtual damper (§2.5.2): F = c·v+ (v = ω·r); brake branch by the sign of
//                            the shaft acceleration: accelerating → eq. 2.3.1
//                            (rising), decelerating → eq. 2.3.2 (falling)
// Pure functions; no state.
#pragma once

#include "gpt/core/brake_controller.hpp"
#include "gpt/core/types.hpp"

namespace gpt::core {

/// Speed above which the user counts as moving away [m/s] (free-space comp).
inline constexpr double kMovingAwayThreshold_m_s = 0.005;

double spring_force_N(double stiffness_N_m, double x_m, double x0_m) noexcept;
double damper_force_N(double damping_Ns_m, double v_m_s) noexcept;

struct HapticInput {
  HapticKind kind = HapticKind::kFreeSpace;
  double force_N = 0.0;         ///< constant force F0
  double stiffness_N_m = 0.0;   ///< spring k
  double damping_Ns_m = 0.0;    ///< damper c
  double x_m = 0.0;             ///< cable paid out since Start (θ·r)
  double x0_m = 0.0;            ///< spring rest position
  double v_m_s = 0.0;           ///< cable speed (ω·r), + away from the base
  double accel_rad_s2 = 0.0;    ///< shaft acceleration (damper branch, §2.5.2)
  double free_space_comp_Nm = 0.0;
};

struct HapticOutput {
  double force_N = 0.0;
  BranchHint branch = BranchHint::kByDemand;
  double motor_torque_Nm = 0.0;  ///< ≥ 0: friction cancellation only
};

/// [control thread]
HapticOutput haptic_element(const HapticInput& in) noexcept;

}  // namespace gpt::core
