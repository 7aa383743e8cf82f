// gpt/core/types.hpp — plain structs in and out of the control core.
//
// Stable numbers: State, CommandKind, RejectReason, FaultBit and LimitBit
// values go out in telemetry, recordings and DDS; never renumber them.
#pragma once

#include <cstddef>
#include <cstdint>

namespace gpt::core {

/// The states of Fig. 3.6 (§3.3.4).
enum class State : std::uint8_t {
  kIdle = 0,            ///< "System Idle": brake off, motor off
  kNonResisting = 1,    ///< brake off, motor forward (friction compensation)
  kResisting = 2,       ///< brake at set force (ramped over t_r), motor forward
  kResistingTimer = 3,  ///< Roff·URoff while Resisting: hold resistance for a delay
  kReeling = 4,         ///< brake off, motor reverse until the cable is in
  kManualReel = 5,      ///< brake off, motor reverse until the operator stops it
  kMotorError = 6,      ///< motor off, brake locked; latched until restart
};
inline constexpr int kStateCount = 7;
/// Names used in recordings and telemetry: Idle, NonResisting, Resisting,
/// ResistingTimer, Reeling, ManualReel, MotorError.
const char* to_string(State s) noexcept;

enum class CommandKind : std::uint8_t {
  kNone = 0,
  kStart = 1,            ///< zero the encoder, Idle → Non-Resisting
  kStop = 2,             ///< → Idle (trial saved by the runtime)
  kReel = 3,             ///< Idle → Reeling
  kManualReelStart = 4,  ///< Idle → Manual Reel
  kManualReelStop = 5,   ///< Manual Reel → Idle
  kSetParam = 6,         ///< change one runtime-tunable parameter
};
const char* to_string(CommandKind k) noexcept;

/// Runtime-tunable parameters (the Matlab GUI fields of Fig. 3.5).
enum class ParamId : std::uint8_t {
  kNone = 0,
  kRampTime_s = 1,        ///< brake.ramp_time_s (t_r)
  kReelSpeed_rad_s = 2,   ///< motor.reel_speed_rad_s (v_des)
  kReelTau0_Nm = 3,       ///< motor.reel_tau0_Nm (τ_m0)
  kFrictionComp_Nm = 4,   ///< motor.friction_comp_Nm
  kForce_N = 5,           ///< resistance force of the running trial
  kWalkingAngle_rad = 6,  ///< walking angle α for the §3.7 compensation, |α| < 1.2 rad
  kWalkingAngleComp = 7,  ///< share of the §3.7 compensation applied, 0 (off) .. 1 (full)
};
const char* to_string(ParamId p) noexcept;

/// Haptic element a force-display Start begins (§2.5).
enum class HapticKind : std::uint8_t {
  kFreeSpace = 0,      ///< §2.5.1 zero force, partial friction cancellation
  kConstantForce = 1,  ///< §2.5.1 constant force (force_N)
  kSpring = 2,         ///< §2.5.2 virtual spring F = k·(x − x0)+
  kDamper = 3,         ///< §2.5.2 virtual damper F = c·v
};
const char* to_string(HapticKind h) noexcept;

// The one-byte fields first: 48 bytes instead of 64 with padding (a
// scenario's script holds one per command for the whole run).
struct OperatorCommand {
  CommandKind kind = CommandKind::kNone;
  ParamId param = ParamId::kNone;  ///< SetParam
  // Force-display Start only (params.profile == kForceDisplay).
  HapticKind haptic = HapticKind::kFreeSpace;
  std::uint32_t seq = 0;        ///< sender's sequence number (echoed in events)
  std::int32_t subject = 0;     ///< Start: subject number
  double force_N = 0.0;         ///< Start: desired resistance force
  double value = 0.0;           ///< SetParam
  double stiffness_N_m = 0.0;   ///< force display kSpring: k
  double damping_Ns_m = 0.0;    ///< force display kDamper: c
};

enum class RejectReason : std::uint8_t {
  kNone = 0,
  kNotAllowedInState = 1,  ///< e.g. Reel while Resisting
  kOutOfRange = 2,         ///< force or parameter outside its bounds
  kNotFinite = 3,          ///< NaN or inf in a field
  kUnknownCommand = 4,
  kMotorErrorLatched = 5,  ///< nothing but restart leaves Motor Error
  kDeviceFault = 6,        ///< a device is down: nothing may drive the outputs until it is back
  /// Force display, brake off the shaft (force_display.actuators:
  /// motor_only): a constant force above motor.continuous_torque_Nm /
  /// spool.radius_m (§2.5.1: 3.94 A, 27.56 N at r = 1.27 cm).
  kBeyondMotorAlone = 7,
  /// Force display: the command needs an actuator the configuration says is
  /// off the shaft (a reel without the motor; resistance without the brake,
  /// which the motor never gives, DESIGN §9.1).
  kActuatorDisconnected = 8,
  /// Reel or Manual Reel while the load cell (tension above
  /// supervisor.tether_tension_N) or the shaft (unwinding faster than
  /// supervisor.tether_speed_rad_s) shows the person still attached (DESIGN §9.10).
  kTethered = 9,
};
const char* to_string(RejectReason r) noexcept;
/// A rejection in words for operators ("out of range"). Also names the DDS
/// bridge's own wire reasons 16..20 (duplicate / stale sequence number,
/// malformed, busy, rate limited; gpt/dds/names.hpp), so every console says the same.
const char* reject_words(std::uint8_t reason) noexcept;

/// Fault bits (ControlOutput::faults). Latched bits stay set.
enum FaultBit : std::uint32_t {
  kFaultNone = 0,
  kFaultMotorRunaway = 1u << 0,     ///< unexpected reel-direction motion (latched)
  kFaultNonFinite = 1u << 1,        ///< NaN/inf reached the safety stage (latched)
  kFaultRadioStale = 1u << 2,       ///< foot-switch data older than link_timeout_s
  kFaultEncoderStale = 1u << 3,     ///< encoder data older than link_timeout_s
  kFaultSwitchImplausible = 1u << 4,///< Roff·URoff (neither foot down) while walking
  kFaultReelTimeout = 1u << 5,      ///< Reeling did not finish in reel_timeout_s
  kFaultBackend = 1u << 6,          ///< a device reported an error (live: clears when it is back)
  kFaultSonarStale = 1u << 7,       ///< force display: sonar data stale
  kFaultLoopStall = 1u << 8,        ///< a control period exceeded supervisor.max_tick_gap_s (until the next Start)
  /// A foot-switch pattern that contradicts the gait (a stuck or dead switch,
  /// heel and toe in an impossible order; gpt/core/gait_detector.hpp): no
  /// resistance until the pattern has been plausible for gait.plausible_strides strides.
  kFaultSwitchPattern = 1u << 9,
  /// A reel stopped because the person is still attached: tension above
  /// supervisor.reel_max_tension_N, the shaft pulled out against the reel, or
  /// the reel stalled (DESIGN §9.10). Until the next Start or Reel.
  kFaultTethered = 1u << 10,
  /// The cable pulled while the brake was off: in NonResisting, with the
  /// brake command at 0 A for supervisor.free_pull_settle_s, the load cell
  /// read above supervisor.free_pull_N for supervisor.free_pull_window_s — a
  /// motor driving the reel way while the walking person's pull hides it from
  /// the §3.3.4 speed check, or a brake that holds when released. The trial
  /// ends (Idle); until the next Start (docs/safety.md).
  kFaultFreePull = 1u << 11,
};
inline constexpr int kFaultBitCount = 12;
/// Name of one fault bit as recordings and logs print it ("motor_runaway",
/// ..., "switch_pattern"); "unknown" for a bit without a name.
const char* fault_name(std::uint32_t bit) noexcept;
/// "R-M1,R-H2" for a SensorFrame::switches mask (R/U = resisted/unresisted
/// shoe, M1..M4 metatarsal, H1..H2 heel; frame.hpp layout) into buf; "" for 0.
void switch_names(std::uint16_t mask, char* buf, std::size_t size) noexcept;

/// Why a state change happened, when it is not the plain Fig. 3.6 edge:
/// carried in Event::bits of kStateChanged (0 for the Fig. 3.6 edges).
enum TransitionReason : std::uint32_t {
  kReasonNone = 0,
  kReasonStopRelease = 1,        ///< Stop while the brake was on: release first, then Idle
  kReasonSingleStanceBound = 2,  ///< resisted single stance longer than its bound (DESIGN §9.7)
  kReasonDoubleSupportBound = 3, ///< double support in Resisting longer than its bound (the person stopped)
  kReasonSwitchPattern = 4,      ///< kFaultSwitchPattern raised while resisting (DESIGN §9.9)
  kReasonDeviceFault = 5,        ///< a device went down while the brake was on: release, then Idle
  kReasonReleaseDone = 6,        ///< the release that a Stop or a device fault began has finished
  kReasonEpisodeBound = 7,       ///< a resisting episode longer than both stance caps together (DESIGN §9.7)
  kReasonReelTension = 8,        ///< a reel stopped: load-cell tension above supervisor.reel_max_tension_N (DESIGN §9.10)
  kReasonReelPulled = 9,         ///< a reel stopped: the shaft unwound against the reel torque (the person pulls)
  kReasonReelStall = 10,         ///< Reeling stopped: the cable did not come in (stalled against the person)
  kReasonCalibrationDone = 11,   ///< the calibration run's schedule ended: release, then Idle (§2.3.1)
  kReasonCalibrationForce = 12,  ///< the calibration run stopped: load cell above supervisor.max_force_N (DESIGN §9.3)
  kReasonFreePull = 13,          ///< NonResisting ended: the cable pulled with the brake off (kFaultFreePull)
  kReasonRecoil = 14,            ///< Resisting ended: the held cable pulled the person back (supervisor.recoil_*)
};
/// "stop_release", "single_stance_bound", ...; "none" for 0.
const char* transition_reason_name(std::uint32_t r) noexcept;

/// Every fault bit with its name (recordings, logs: snake_case), a few words
/// for a status panel, and its meaning in a sentence (consoles). One entry
/// per FaultBit, in bit order.
struct FaultInfo {
  std::uint32_t bit;
  const char* name;
  const char* brief;
  const char* words;
};
inline constexpr FaultInfo kFaults[] = {
    {kFaultMotorRunaway, "motor_runaway", "motor runaway", "motor runaway (motion in the reel direction)"},
    {kFaultNonFinite, "non_finite", "non-finite value", "non-finite value reached the outputs"},
    {kFaultRadioStale, "radio_stale", "foot-switch radio stale", "foot-switch radio data stale"},
    {kFaultEncoderStale, "encoder_stale", "encoder stale", "encoder data stale"},
    {kFaultSwitchImplausible, "switch_implausible", "implausible switches", "foot-switch pattern implausible"},
    {kFaultReelTimeout, "reel_timeout", "reel timeout", "reeling did not finish in time"},
    {kFaultBackend, "backend", "device down", "a device is not delivering"},
    {kFaultSonarStale, "sonar_stale", "sonar stale", "sonar data stale"},
    {kFaultLoopStall, "loop_stall", "loop stalled", "the control loop stalled (outputs were switched off)"},
    {kFaultSwitchPattern, "switch_pattern", "switch pattern against the gait",
     "a foot-switch pattern contradicts the gait (stuck or dead switch): no resistance until plausible"},
    {kFaultTethered, "tethered", "person still attached",
     "the reel stopped: the person is still attached (tension, a pull against the reel, or a stall)"},
    {kFaultFreePull, "free_pull", "pull with the brake off",
     "the cable pulled with the brake off (a motor driving the reel way, or a brake that holds): the trial ended"},
};

/// Which limit of the safety stage acted this tick (ControlOutput::limits).
enum LimitBit : std::uint32_t {
  kLimitNone = 0,
  kLimitBrakeMax = 1u << 0,     ///< brake current clamped at max
  kLimitBrakeMin = 1u << 1,     ///< brake current floored at 0 A
  kLimitBrakeRate = 1u << 2,    ///< brake slew-rate limited
  kLimitMotorMax = 1u << 3,     ///< motor current clamped at +max
  kLimitMotorMin = 1u << 4,     ///< motor current clamped at -max
  kLimitMotorRate = 1u << 5,    ///< motor slew-rate limited
  kLimitNonFinite = 1u << 6,    ///< a NaN/inf command was replaced by 0
  kLimitForceMax = 1u << 7,     ///< desired force clamped at supervisor.max_force_N
  kLimitNoReel = 1u << 8,       ///< a reel-direction motor command outside Reeling/ManualReel was zeroed
  /// Predictive gait timing (predict.enabled, gpt/core/gait_predictor.hpp)
  /// does not trust its onset or its release prediction this tick: that
  /// event follows Fig. 3.6's reactive switching.
  kLimitPredictReactive = 1u << 9,
  /// The brake acted ahead of the supervisor's state this tick: the early
  /// onset ramp in NonResisting, or the early release in Resisting.
  kLimitPredictEarly = 1u << 10,
};

enum class Side : std::uint8_t { kResisted = 0, kUnresisted = 1 };

enum class EventKind : std::uint8_t {
  kStateChanged = 0,     ///< a = from (State), b = to (State), bits = TransitionReason
  kHeelStrike = 1,       ///< side; t_s = time of the radio frame that showed it
  kToeOff = 2,           ///< side; t_s as above
  kFaultRaised = 3,      ///< bits = newly raised fault bits; with kFaultSwitchPattern among them,
                         ///< a = PatternViolation bits and seq = the suspect switches (frame.hpp layout)
  kFaultCleared = 4,     ///< bits = cleared fault bits
  kCommandAccepted = 5,  ///< seq, a = CommandKind
  kCommandRejected = 6,  ///< seq, a = CommandKind, b = RejectReason
  // 7..10 are the DDS bridge's own event kinds (gpt/dds/names.hpp).
  kWarning = 11,         ///< an accepted command with a caveat: a = WarningCode, seq, bits = its figure
};

/// Event::a of kWarning.
enum class WarningCode : std::uint8_t {
  kNone = 0,
  /// Start (or SetParam force_N) below the smallest force the brake can
  /// control (its calibration dead zone, brake.dead_zone_current_A):
  /// bits = that minimum in mN. The person feels only the residual friction.
  kForceBelowMinimum = 1,
};
/// "force below the smallest controllable force", ...
const char* warning_words(std::uint8_t code) noexcept;

struct Event {
  EventKind kind = EventKind::kStateChanged;
  double t_s = 0.0;
  Side side = Side::kResisted;
  std::uint8_t a = 0;
  std::uint8_t b = 0;
  std::uint32_t seq = 0;
  std::uint32_t bits = 0;
};

/// Gait detector output (§3.3.1, §3.3.4).
struct GaitStatus {
  bool r_on = false;            ///< Ron: any resisted-side switch on
  bool ur_on = false;           ///< URon: any unresisted-side switch on
  bool link_ok = false;         ///< a radio frame arrived within link_timeout_s
  double link_age_s = 1e9;      ///< age of the newest radio frame
  double last_r_heel_strike_s = -1.0;
  double last_r_toe_off_s = -1.0;
  double last_ur_heel_strike_s = -1.0;
  double last_ur_toe_off_s = -1.0;
  /// A switch pattern contradicted the gait and has not yet been plausible
  /// for gait.plausible_strides strides (kFaultSwitchPattern).
  bool pattern_fault = false;
  std::uint8_t violations = 0;  ///< PatternViolation bits seen since the fault was raised
  /// Switches (SensorFrame::switches bit layout) that kViolationDeadSwitch
  /// named since the fault was raised.
  std::uint16_t suspect_switches = 0;
};

inline constexpr int kMaxEventsPerStep = 8;

/// Everything one control step produces.
struct ControlOutput {
  double brake_current_A = 0.0;   ///< after the safety stage
  double motor_current_A = 0.0;   ///< after the safety stage (+ unwinds, - reels)
  State state = State::kIdle;
  double force_des_N = 0.0;       ///< desired cable force (after the ramp), 0 when not resisting
  double brake_torque_des_Nm = 0.0;
  double motor_torque_des_Nm = 0.0;
  double theta_rad = 0.0;         ///< shaft angle since Start (+ unwound)
  double omega_rad_s = 0.0;       ///< estimated shaft speed
  GaitStatus gait;
  std::uint32_t faults = 0;       ///< FaultBit mask (current)
  std::uint32_t limits = 0;       ///< LimitBit mask (this tick)
  std::uint16_t switches = 0;     ///< switch mask the decision used
  int n_events = 0;
  Event events[kMaxEventsPerStep];  ///< overflow beyond kMaxEventsPerStep is counted in events_dropped
  std::uint32_t events_dropped = 0;
};

}  // namespace gpt::core
