// gpt/plant/scenario.hpp — everything a simulated session needs:
// rig (which device, physical parameters), subject, walk plan, sensors,
// faults, the operator script and the end time.
//
// Loaded from YAML (config/scenarios/*.yaml) by load_scenario(), validated
// with gpt::yamlcheck (every error names file, line, column and key path),
// never half-applied. Every field has a default so a scenario file only
// states what differs. Units are SI and in every name.
//
// The plant never includes control-core headers: the operator script is
// kept in the plant's own terms (ScriptCommand) and the runtime translates.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace gpt::plant {

enum class RigKind : std::uint8_t {
  kGpt = 0,           ///< chapter 3 rig: S90MPA-B45D75S brake, r = 1.59 cm
  kForceDisplay = 1,  ///< chapter 2 rig: B28D37H38 brake, r = 1.27 cm
};

/// Which actuators the shaft carries (Fig. 2.3). The force display's motor
/// and brake are joined to the centre shaft by flexible couplers and either
/// can be taken off (§2.2.3); with one actuator a self-aligning bearing
/// supports the free end (Fig. 2.3c). A disconnected actuator adds neither
/// torque nor friction; its driver may still be commanded.
enum class ShaftCoupling : std::uint8_t {
  kBoth = 0,       ///< Fig. 2.3b: motor and brake on the shaft, no bearing
  kBrakeOnly = 1,  ///< Fig. 2.3c: brake and bearing, motor off the shaft
  kMotorOnly = 2,  ///< Fig. 2.3c: motor and bearing, brake off the shaft
};

/// Physical parameters of the rig (the plant's truth, not the controller's
/// belief). Defaults: the GPT rig of §3.3.2 with the motor of §2.2.1/§2.3.2.
/// The plant owner documents each in docs/plant.md.
struct RigParams {
  RigKind kind = RigKind::kGpt;
  double spool_radius_m = 0.0159;          ///< §3.3.2
  double inertia_kgm2 = 1.0e-4;            ///< total shaft inertia (motor+coupler+brake rotor+spool), plant owner documents
  double damping_Nms = 7.45e-5;            ///< §2.3.2 b
  double motor_kt_Nm_A = 0.076;            ///< §2.3.2 K_t (true), the controller believes 0.08
  double motor_friction_Nm = 0.021;        ///< §2.3.2 τ_f
  double motor_current_lag_s = 0.0005;     ///< current amplifier (OPA548 linear driver) lag
  double motor_max_current_A = 3.94;       ///< §2.5.1 continuous limit (driver saturates here)
  double brake_friction_Nm = 0.11;         ///< §3.3.2 inherent friction (0.034 for the force display)
  double brake_max_torque_Nm = 6.78;       ///< §3.3.2
  int encoder_counts_per_rev = 4000;       ///< §2.2.1
  double cable_EA_N = 10000.0;             ///< braided line ≈0.8 % strain at 85 N, NOTES "Physics" (plant owner documents: docs/plant.md)
  double cable_damping_ratio = 0.1;        ///< ζ, NOTES "Physics"
  double cable_initial_length_m = 1.0;     ///< cable out when the harness is at start_x_m
  /// Force display only: which actuators drive the shaft (Fig. 2.3c).
  ShaftCoupling shaft = ShaftCoupling::kBoth;
  /// Friction of the self-aligning bearing that supports the shaft when one
  /// actuator is off it (Fig. 2.3c). §2.5.1: the brake alone is felt as
  /// ≈ 4 N at r = 1.27 cm, "from the inherent friction of the brake and the
  /// bearing": 4 N · 0.0127 m − 0.034 N·m ≈ 0.017 N·m. Applies only when
  /// `shaft` is not kBoth.
  double bearing_friction_Nm = 0.017;
  // The brake's true curve, field lags and overshoot are plant-internal
  // (calibrated, see docs/plant.md); overrides may be added by the plant owner.
};

/// The person (or, for the force display, the hand-held user).
struct SubjectParams {
  double mass_kg = 70.0;                   ///< body mass (point-mass pelvis)
  double speed_m_s = 1.2;                  ///< preferred over-ground walking speed
  double cadence_steps_min = 110.0;        ///< steps per minute (two steps per stride)
  double stance_fraction = 0.60;           ///< of the stride, DESIGN §7
  /// Hemiparesis (Bowden et al. 2006): paretic share of total propulsion;
  /// 0.5 = symmetric. The paretic stance may be shorter or longer.
  double paretic_propulsion_share = 0.5;
  /// Paretic stance duration × this, in (0, 1.5]; the loader requires
  /// stance_fraction × paretic_stance_scale in (0.5, 0.9): walking has no
  /// flight phase (both stances longer than half a stride) and some swing.
  double paretic_stance_scale = 1.0;
  bool paretic_is_resisted = true;         ///< the resisted leg is the paretic one
  double walking_angle_rad = 0.0;          ///< §3.7 angle α to the device axis
  double reaction_time_s = 0.5;            ///< Start pressed → first step
  double stride_variability = 0.02;        ///< relative stride-time noise (σ)
  /// Stride-to-stride regulator: fraction of the speed error corrected per
  /// step (error of the mean speed over the last step, or stride for a
  /// hemiparetic gait; docs/plant.md §Walker), and how much extra propulsion
  /// the person can find (× normal).
  double regulator_gain = 0.5;
  double max_propulsion_scale = 2.0;
  /// Stance-phase load response (docs/plant.md §Walker "Answering resistance"):
  /// the leg in stance adds load_response_gain × the felt cable tension to its
  /// AP-GRF from mid-stance to toe-off (a sin window over 20–100 % of stance);
  /// the felt tension is the cable tension through a first-order lag.
  double load_response_gain = 1.3;
  double load_response_lag_s = 0.05;
  /// Adaptation across trials (0 = off): after each walk the resisted leg's
  /// carried-over push-off moves this fraction of the way toward the mean
  /// load-response impulse it gave per step in that walk, and is added to
  /// its push-off in later walks (an after-effect; docs/plant.md §Walker).
  double adaptation_rate = 0.0;
};

enum class SubjectKind : std::uint8_t { kWalker = 0, kHand = 1 };

/// What the person does in each trial.
struct WalkPlan {
  SubjectKind kind = SubjectKind::kWalker;
  double start_x_m = 0.5;                  ///< standing distance from the device
  double distance_m = 10.0;                ///< §3.4: 10 m walkway
  double detach_delay_s = 2.0;             ///< after stopping: unhook the harness
  double return_speed_m_s = 1.0;           ///< walking back (cable detached)
  // Hand-held user (§2.5): away and back at this speed, pausing between.
  double hand_speed_m_s = 0.3;             ///< slow ≈ 0.3, fast ≈ 1.0 (§2.5.1)
  double hand_travel_m = 1.5;
  double hand_pause_s = 1.0;
  /// Each move after the first is this much faster (move k at hand_speed_m_s
  /// + k·step, at most 3 m/s): a range of speeds for force against velocity
  /// (the virtual damper of §2.5.2, Fig. 2.8c/d). 0 = every move alike.
  double hand_speed_step_m_s = 0.0;
};

/// Sensor models (§2.2.2, §3.3.1).
struct SensorParams {
  double radio_rate_Hz = 100.0;            ///< XBee foot-switch frames, §3.3.1
  double radio_latency_s = 0.008;          ///< mean air+UART latency (NOTES: ~0.5 ms + 32 µs/B, retries up to 40 ms)
  double radio_latency_jitter_s = 0.003;
  double radio_loss_rate = 0.01;           ///< independent frame loss probability
  double heel_switch_delay_s = 0.082;      ///< heel switch closes after true heel contact (Table 3.2)
  double heel_switch_delay_sd_s = 0.019;
  double toe_switch_lead_s = 0.005;        ///< metatarsal switches open before true toe-off (Table 3.2: −0.005 s)
  double toe_switch_lead_sd_s = 0.013;
  double encoder_rate_Hz = 1000.0;         ///< microcontroller encoder updates to the host
  double sonar_rate_Hz = 25.0;             ///< §2.2.2
  double sonar_resolution_m = 0.01;        ///< §2.2.2
  double load_cell_rate_Hz = 62.5;         ///< §2.2.2; 0 = no load cell (a rig without one: no sample ever)
  double load_cell_noise_N = 0.3;
};

enum class FaultKind : std::uint8_t {
  kRadioLoss = 0,      ///< frame loss probability `value` during the window
  kRadioBurst = 1,     ///< no frames at all during the window (burst dropout)
  kSwitchStuckOn = 2,  ///< switch bits in `mask` read on
  kSwitchDead = 3,     ///< switch bits in `mask` read off
  kMotorRunaway = 4,   ///< driver adds `value` A in the reel direction (negative)
  kEncoderGlitch = 5,  ///< encoder jumps by `value` counts at t_s (once)
  kCableSnap = 6,      ///< cable tension 0 from t_s on (permanent)
  kSerialUnplug = 7,   ///< encoder/serial data stop updating during the window (gpt-plant: the mcu line is closed)
  kRadioUnplug = 8,    ///< the radio's serial line is gone during the window (in-process: no frames; gpt-plant: the xbee line is closed)
  kWireCorrupt = 9,    ///< gpt-plant only: each byte on every wire link is corrupted with probability `value`
  /// A driver delivers garbage: during the window the frame's radio and
  /// encoder stamps and the load cell read NaN (the values of a broken
  /// parser; the core must neither act on them nor pass them to an output).
  kSensorNaN = 10,
  /// gpt-plant --actuators can only: the slcan adapter's line (DIR/can) is
  /// gone during the window (its pty closed, reopened after); the drive
  /// behind it keeps running and removes its torque at its RPDO deadline.
  /// In-process nothing (the plant has no CAN link).
  kCanUnplug = 11,
};

struct FaultEvent {
  double t_s = 0.0;
  double duration_s = 0.0;   ///< 0 = until the end (where it makes sense)
  FaultKind kind = FaultKind::kRadioLoss;
  double value = 0.0;
  std::uint16_t mask = 0;    ///< switch mask (frame.hpp layout) for switch faults
};

enum class ScriptKind : std::uint8_t {
  kStart = 0, kStop = 1, kReel = 2, kManualReelStart = 3, kManualReelStop = 4, kSet = 5,
};

/// One operator action at a time. `start` takes subject and a force given
/// either as force_N or as percent_bl of baseline_N (resolved at load time).
/// Force-display starts (§2.5) may also name a haptic element.
// Numbers first, then the name, then the one-byte fields: 80 bytes instead
// of 96 with padding (the loaded script holds one per command).
struct ScriptCommand {
  double t_s = 0.0;
  double force_N = 0.0;
  double stiffness_N_m = 0.0;  ///< kStart: spring k, 0..1e5 N/m (core::ParamBounds)
  double damping_Ns_m = 0.0;   ///< kStart: damper c, 0..1e4 N·s/m (core::ParamBounds)
  double value = 0.0;  ///< kSet
  std::string param;   ///< kSet: a name of the daemon's operator table (docs/parameters.md)
  int subject = 0;
  ScriptKind kind = ScriptKind::kStart;
  /// kStart, force display: haptic element in the core's numbering
  /// (core::HapticKind, not included here): 0 free_space, 1 constant_force,
  /// 2 spring, 3 damper. Ignored by the GPT profile.
  std::uint8_t haptic = 0;
  /// The scenario expects the daemon to refuse this command when it arrives
  /// (`expect: rejected`, e.g. Reel after a Motor Error): gptd's exit code
  /// then says whether every command met its expectation.
  bool expect_rejected = false;
};

struct Scenario {
  std::string name = "default";
  std::string description;
  std::string source = "<embedded default scenario>";  ///< file it came from
  std::uint64_t seed = 1;
  double end_time_s = 40.0;
  RigParams rig;
  SubjectParams subject;
  WalkPlan walk;
  SensorParams sensors;
  std::vector<FaultEvent> faults;     ///< sorted by t_s
  std::vector<ScriptCommand> script;  ///< sorted by t_s
};

/// The daemon's own verdict on one script command (the plant does not know
/// the controller's rules): "" when it would be accepted for its fields, else
/// why not. The loader reports the message at the command's line.
using ScriptCheck = std::function<std::string(const ScriptCommand&)>;

/// Load and validate. Throws gpt::yamlcheck::LoadError listing every problem.
/// `set` takes any `param` name; with `check` the daemon's operator table
/// decides which names and values are valid (gptd always passes it).
Scenario load_scenario(const std::string& path, const ScriptCheck& check = {});
Scenario load_scenario_string(const std::string& text, const std::string& display_name,
                              const ScriptCheck& check = {});
/// The embedded default: one 40 %-BL trial (56 N) started at t = 1.0 s,
/// stop after the walk, detach, reel; end after the cable is in.
Scenario default_scenario();
/// Canonical YAML of every value (recordings embed it), written by yaml-cpp's
/// emitter; text (name, description, a set command's param) double-quoted with
/// escapes. load_scenario_string(to_yaml(s)) gives the same values and bytes.
std::string to_yaml(const Scenario& s);

const char* to_string(ScriptKind k) noexcept;
const char* to_string(FaultKind k) noexcept;
/// "both", "brake_only", "motor_only" (the scenario key rig.shaft).
const char* to_string(ShaftCoupling c) noexcept;

}  // namespace gpt::plant
