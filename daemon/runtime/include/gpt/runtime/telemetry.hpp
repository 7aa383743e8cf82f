// gpt/runtime/telemetry.hpp — the one record the control thread publishes
// per tick (DESIGN §3: "telemetry ring ... to DDS publisher, recorder, log").
//
// Plain, fixed-size, trivially copyable: it travels through SpscRing from
// the control thread to the recorder/logger, the status line and (later)
// the DDS bridge. Units are SI and in every name.
#pragma once

#include <cstdint>

#include "gpt/backend/device.hpp"
#include "gpt/backend/frame.hpp"
#include "gpt/backend/sim_link.hpp"
#include "gpt/core/controller.hpp"
#include "gpt/core/types.hpp"
#include "gpt/runtime/loop_stats.hpp"
#include "gpt/rt/spsc_ring.hpp"

namespace gpt::runtime {

/// Operator parameters in force this tick (the GUI fields of Fig. 3.5):
/// the core's settings (force_N, ramp_time_s, reel_speed_rad_s,
/// reel_tau0_Nm, friction_comp_Nm, walking_angle_rad) plus the subject.
struct OperatorParams : core::OperatorSettings {
  std::int32_t subject = 0;        ///< subject number of the running trial
};

/// Sample flags (TelemetrySample::flags).
enum SampleFlag : std::uint32_t {
  kSampleDegraded = 1u << 0,    ///< real-time scheduling / memory locking refused
  kSampleInTrial = 1u << 1,     ///< this tick belongs to trial `trial`
  kSampleTrialBegin = 1u << 2,  ///< first tick of the trial (Start accepted)
  kSampleTrialEnd = 1u << 3,    ///< last tick of the trial (back in Idle, or shutdown)
  kSampleFinal = 1u << 4,       ///< last sample of the run: outputs were set to safe off
  kSampleFastMode = 1u << 5,    ///< virtual time (--fast)
  kSampleBackendError = 1u << 6,///< backend read or write did not return kOk
  kSampleShutdown = 1u << 7,    ///< the run ends because of a signal (SIGTERM/SIGINT)
  kSampleHaptic = 1u << 8,      ///< force-display profile: `haptic` names the element in force
  kSampleCalibrating = 1u << 9, ///< a brake calibration run (§2.3.1) is going on (Controller::calibrating)
};

/// How a trial came back to Idle (TelemetrySample::trial_end on its last
/// sample), from the state events' reason bits (core::TransitionReason): the
/// first cause seen in the trial wins, so a release that a Stop began stays
/// "stop" however the release ends.
enum class TrialEnd : std::uint8_t {
  kNone = 0,             ///< the trial has not ended (or the run ended first)
  kStop = 1,             ///< the operator's Stop (kReasonStopRelease, or Stop straight to Idle)
  kCalibrationDone = 2,  ///< the calibration run's schedule ended (kReasonCalibrationDone, §2.3.1)
  kForceLimit = 3,       ///< the calibration run hit supervisor.max_force_N (kReasonCalibrationForce)
  kFault = 4,            ///< a device fault, a stalled loop or another fault took the trial to Idle
};

struct TelemetrySample {
  std::uint64_t tick = 0;        ///< control-cycle index (skipped cycles advance it too)
  double t_s = 0.0;              ///< tick · period (virtual or monotonic since start)
  core::State state = core::State::kIdle;
  bool r_on = false;             ///< Ron (resisted foot in stance per the switches)
  bool ur_on = false;            ///< URon
  bool link_ok = false;
  std::uint16_t switches = 0;    ///< mask, frame.hpp layout
  double link_age_s = 0.0;
  double theta_rad = 0.0;
  double omega_rad_s = 0.0;
  double force_des_N = 0.0;
  double brake_cmd_A = 0.0;      ///< what was written to the backend
  double motor_cmd_A = 0.0;      ///< what was written to the backend (+ unwinds)
  std::uint32_t faults = 0;      ///< core::FaultBit mask
  std::uint32_t limits = 0;      ///< core::LimitBit mask
  BackendStatus read_status = BackendStatus::kOk;
  BackendStatus write_status = BackendStatus::kOk;
  std::uint8_t n_events = 0;
  core::Event events[core::kMaxEventsPerStep];
  std::uint32_t events_dropped = 0;
  std::uint32_t flags = 0;       ///< SampleFlag bits
  std::uint32_t trial = 0;       ///< trials started since the daemon started (0: none yet)
  TrialEnd trial_end = TrialEnd::kNone;  ///< on the kSampleTrialEnd sample: how the trial ended
  OperatorParams op;
  core::HapticKind haptic = core::HapticKind::kFreeSpace;  ///< element of the force display (kSampleHaptic)
  SensorFrame frame;             ///< the sensors as the devices delivered them this tick
  double dt_s = 0.0;             ///< measured period handed to the core
  LoopStatsSnapshot loop;
  std::uint64_t recorder_drops = 0;  ///< samples the recorder ring dropped so far (real time)
  DeviceCounters devices;        ///< every device's link counters, summed (DeviceSet::counters)
  GroundTruth truth;             ///< simulation side channel only (truth.valid)

  bool degraded() const noexcept { return (flags & kSampleDegraded) != 0; }
  bool in_trial() const noexcept { return (flags & kSampleInTrial) != 0; }
};

/// Why the trial that `s` closes ended, as the trial YAML (stop.reason) and
/// the run summary say it: "shutdown" (SIGTERM/SIGINT), "end-of-run" (the
/// run's end), else the TrialEnd of a trial back in Idle: "stop",
/// "calibration-done", "force-limit", "fault"; "recorder-end" when `s` does
/// not close a trial (the producer ended without closing it).
const char* trial_end_reason(const TelemetrySample& s) noexcept;

using TelemetryRing = rt::SpscRing<TelemetrySample>;

}  // namespace gpt::runtime
