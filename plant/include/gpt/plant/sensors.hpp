// gpt/plant/sensors.hpp — sensor models and the fault timeline.
//
// The plant's dynamics produce a TruthSample at the end of every control
// period; SensorModel turns the sequence of truths into what the host would
// receive (SensorFrame, backend/frame.hpp): foot switches with placement
// offsets sampled by the 100 Hz XBee radio with latency, loss and bursts;
// the 4000 count/rev encoder; the 25 Hz, 0.01 m sonar; the 62.5 Hz load cell.
// FaultTimeline answers "is fault X active at t" for sensors and dynamics.
//
// Deterministic: all randomness comes from the seed given at construction.
// update()/frame() run on the control thread: no allocation after
// construction (fixed-capacity queues).
#pragma once

#include <cstdint>
#include <vector>

#include "gpt/backend/frame.hpp"
#include "gpt/plant/scenario.hpp"

namespace gpt::plant {

/// Ground truth at one instant, as the sensor models need it.
struct TruthSample {
  double t_s = 0.0;
  bool r_contact = false;         ///< resisted foot on the ground
  bool ur_contact = false;
  /// The current (or most recent) stance interval of each leg, [on, off],
  /// as planned by the gait clock (off is known at heel strike, so toe
  /// switches can open slightly before true toe-off). <0: none yet.
  double r_stance_on_s = -1.0, r_stance_off_s = -1.0;
  double ur_stance_on_s = -1.0, ur_stance_off_s = -1.0;
  double shaft_angle_rad = 0.0;   ///< + unwound
  double user_x_m = 0.0;          ///< harness/hand distance from the device (sonar target)
  double tension_N = 0.0;         ///< cable tension (load cell)
};

class FaultTimeline {
 public:
  FaultTimeline() = default;
  explicit FaultTimeline(std::vector<FaultEvent> events);  // sorts by t_s
  /// [control thread] The first event of this kind active at t (t_s ≤ t < t_s + duration_s,
  /// duration 0 = open-ended), or nullptr.
  const FaultEvent* active(FaultKind kind, double t_s) const noexcept;
  const std::vector<FaultEvent>& events() const noexcept { return events_; }

 private:
  std::vector<FaultEvent> events_;
};

class SensorModel {
 public:
  SensorModel(const SensorParams& sensors, const RigParams& rig, const FaultTimeline& faults, std::uint64_t seed);
  /// [control thread] Feed the truth at the end of a control period (t non-decreasing).
  void update(const TruthSample& truth) noexcept;
  /// [control thread] What the host sees at time t_s (≥ last update's t).
  void frame(double t_s, SensorFrame& out) const noexcept;
  /// [control thread] The switch mask the wearable currently reads (before the radio), for tests.
  std::uint16_t wearable_switches() const noexcept;

 private:
  struct Impl;
  Impl* impl_;  // allocated once in the constructor
 public:
  ~SensorModel();
  SensorModel(const SensorModel&) = delete;
  SensorModel& operator=(const SensorModel&) = delete;
};

}  // namespace gpt::plant
