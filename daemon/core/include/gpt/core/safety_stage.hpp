// gpt/core/safety_stage.hpp — the compulsory stage between the laws and the outputs.
//
// In order, every tick (limits that acted are reported as LimitBit):
//  1. non-finite brake/motor current → 0 A (kLimitNonFinite; the caller raises
//     kFaultNonFinite and the supervisor goes to Idle)
//  2. reel-direction (negative) motor current when reeling is not allowed
//     (outside Reeling/ManualReel and the force-display reel mode) → 0 A
//     (kLimitNoReel) — DESIGN §9.1
//  3. brake clamp [0, brake.max_current_A] (kLimitBrakeMin / kLimitBrakeMax)
//  4. motor clamp ±motor.max_current_A (kLimitMotorMax / kLimitMotorMin)
//  5. slew limits brake.rate_limit_A_s / motor.rate_limit_A_s that bound only
//     INCREASES of |i|; decreases toward 0 A are immediate (the safe
//     direction), so Motor Error zeroes the motor in one tick. A motor sign
//     change passes through 0 (the new sign may grow by rate·dt). The Motor
//     Error brake lock bypasses the brake slew limit (§3.3.4 "immediately").
// Desired-force clamping at supervisor.max_force_N (kLimitForceMax) is
// clamp_force(), applied before the brake law.
#pragma once

#include <cstdint>

#include "gpt/core/params.hpp"

namespace gpt::core {

struct SafetyRequest {
  double brake_A = 0.0;
  double motor_A = 0.0;
  bool allow_reel = false;          ///< negative motor current permitted this tick
  bool bypass_brake_rate = false;   ///< Motor Error lock
};

struct SafetyResult {
  double brake_A = 0.0;
  double motor_A = 0.0;
  std::uint32_t limits = 0;  ///< LimitBit mask
  bool non_finite = false;
};

class SafetyStage {
 public:
  explicit SafetyStage(const Params& p) noexcept;
  void reset() noexcept;

  /// [control thread] Clamp desired force to [0, max_force_N]; non-finite → 0.
  double clamp_force(double force_N, std::uint32_t& limits) const noexcept;
  /// [control thread] One tick of steps 1–5.
  SafetyResult apply(const SafetyRequest& r, double dt_s) noexcept;

  double last_brake_A() const noexcept { return last_brake_A_; }
  double last_motor_A() const noexcept { return last_motor_A_; }

 private:
  double brake_max_A_, motor_max_A_, brake_rate_A_s_, motor_rate_A_s_, max_force_N_;
  double last_brake_A_ = 0.0;
  double last_motor_A_ = 0.0;
};

}  // namespace gpt::core
