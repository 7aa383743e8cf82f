// gpt/core/params.hpp — every tunable number of the control core.
//
// Defaults are the seed's values (thesis chapters 2 and 3); each cites its
// section or equation. The key, unit, bound and source of every field are
// listed once in gpt/core/params_fields.hpp, which the config loader, the
// canonical YAML writer and the core's own check all walk; config/gpt.yaml
// ships the same values explicitly (key = field path, e.g. `brake.ramp_time_s`).
#pragma once

#include <array>
#include <cstdint>

#include "gpt/core/calibration.hpp"

namespace gpt::core {

/// Which device the daemon drives (DESIGN §1).
enum class DeviceProfile : std::uint8_t {
  kGpt = 0,           ///< chapter 3: Gait Propulsion Trainer
  kForceDisplay = 1,  ///< chapter 2: hybrid haptic force display
};

/// Which inverse brake model turns a torque into a current.
/// Which actuators the force display's shaft carries (Fig. 2.3, §2.2.3):
/// either can be uncoupled, a bearing then supports the shaft (Fig. 2.3c).
enum class Actuators : std::uint8_t {
  kBoth = 0,       ///< the hybrid device (Fig. 2.3b)
  kBrakeOnly = 1,  ///< motor off the shaft: no friction compensation, no reel (§2.5.1)
  kMotorOnly = 2,  ///< brake off the shaft: free space only (§2.5.1)
};

enum class BrakeModel : std::uint8_t {
  kGptPower = 0,               ///< eq. 3.3.2, single curve
  kForceDisplayHysteresis = 1, ///< eqs. 2.3.1 (rising) / 2.3.2 (falling)
};

/// i(τ) = c0 + c1·τ^(1/2) + c2·τ^(1/3) + c3·τ^(1/4)  [A, τ in N·m]
struct PowerModel {
  double c0_A = 0.0;
  double c1_A = 0.0;
  double c2_A = 0.0;
  double c3_A = 0.0;
  bool operator==(const PowerModel&) const = default;
};

struct SpoolParams {
  double radius_m = 0.0159;           ///< §3.3.2: spool diameter 3.18 cm
  int encoder_counts_per_rev = 4000;  ///< §2.2.1
};

struct BrakeParams {
  BrakeModel model = BrakeModel::kGptPower;
  /// eq. 3.3.2 (GPT brake S90MPA-B45D75S)
  PowerModel gpt{-0.05951, 0.01538, 0.2644, -0.09759};
  /// eq. 2.3.1, rising current (force display brake B28D37H38)
  PowerModel rising{-0.8713, 2.844, -10.48, 8.651};
  /// eq. 2.3.2, falling current
  PowerModel falling{-0.5317, 2.004, -6.792, 5.458};
  double max_torque_Nm = 6.78;       ///< §3.3.2 rated maximum of the GPT brake
  double max_current_A = 0.5;        ///< coil current command clamp (eq. 3.3.2 gives 0.32 A at 6.78 N·m)
  double ramp_time_s = 0.060;        ///< §3.3.3, Fig. 3.4: t_r, linear from 0 A
  double lock_torque_Nm = 6.78;      ///< §3.3.4 Motor Error: "high magnitude torque"
  double rate_limit_A_s = 1000.0;    ///< safety stage slew limit (not from the seed)
  bool compensate_walking_angle = false;  ///< §3.7: τ·cos α when α is known (the operator's walking_angle_comp starts at 1)
  /// Releases that are not the end of a resisted step (Stop, a device
  /// fault, the stance bounds, a switch-pattern fault; DESIGN §9.8) bring
  /// the current linearly to 0 A over this time; the seed drops it at once
  /// (0 = the seed's Stop). 0.2 s: with the plant's field lag the tension
  /// then falls at ≤ 1 N/ms from 186 N (tests/integration/plant
  /// SafetyRelease.*) instead of 5 N/ms, and the spool does not whip.
  /// The end of the Resisting Timer still releases over t_r (§3.3.3): the
  /// foot is probably in the air then, so shorter is better.
  double release_time_s = 0.2;
  /// Calibration dead zone: up to this coil current the particles add no
  /// torque to the inherent friction τ_0 (eq. 3.3.2 itself puts τ_0 =
  /// 0.11 N·m at i = 0.016 A; docs/plant.md "brake dead zone"). The smallest
  /// controllable force is the force whose model current first exceeds it
  /// (6.91 N on the GPT: ≈ τ_0 / r); a Start below it is accepted with a warning.
  double dead_zone_current_A = 0.016;
};

struct MotorParams {
  double kt_Nm_A = 0.08;              ///< eq. 3.3.1 k_t used by the controller
  double max_current_A = 3.94;        ///< §2.5.1 continuous current limit
  /// Table 2.1 / §2.2.1: maximum continuous torque 0.35 N·m; §2.5.1 turns it
  /// into the largest force the motor alone holds, 0.35 / 0.0127 = 27.56 N.
  double continuous_torque_Nm = 0.35;
  double friction_comp_Nm = 0.06;     ///< §3.3.3 forward friction compensation
  /// eq. 3.3.1 τ_m0 feed-forward. The seed prints 0.12 N·m ("slightly larger
  /// than the brake's inherent friction"), but that is below the 0.131 N·m of
  /// brake (0.11) plus motor (0.021) friction that the 0 % BL residual of
  /// Table 3.3 implies (NOTES "puzzles"), so with K = 1.27e-4 the reel would
  /// stall; τ_m0 is an operator field of the GUI (Fig. 3.5). Our default 0.14
  /// N·m makes the proportional law settle near v_des on the calibrated plant
  /// (controller k_t 0.08 vs true K_t 0.076): 0.95·(0.14 + K(v_des − v)) =
  /// 0.131 + b·v ⇒ v ≈ 25 rad/s. The seed value remains settable.
  double reel_tau0_Nm = 0.14;
  double reel_gain_Nms = 1.27e-4;     ///< eq. 3.3.1 K
  double reel_speed_rad_s = 25.13;    ///< eq. 3.3.1 v_des
  double rate_limit_A_s = 2000.0;     ///< safety stage slew limit (not from the seed)
};

struct GaitParams {
  /// A radio frame older than this counts as lost (§3.3.1: 100 Hz frames).
  double link_timeout_s = 0.1;
  /// Switch-pattern plausibility (gpt/core/gait_detector.hpp, DESIGN §9.9):
  /// false gives the seed's Ron = "any resisted switch on" and no
  /// kFaultSwitchPattern (Fig. 3.6 caption).
  bool check_plausibility = true;
  /// After a pattern violation, resistance resumes once this many resisted
  /// strides (heel strike to heel strike) have passed without one.
  int plausible_strides = 2;
  /// A switch that has worked (been seen open and closed) and then stays
  /// unchanged while its own foot strikes the ground this many times (seen
  /// by the shoe's other switches) is dead (kViolationDeadSwitch); 0 = off.
  int dead_switch_strides = 2;
};

struct SupervisorParams {
  /// Resisting Timer delay (Fig. 3.6). Not printed in the seed; our
  /// default is 0.1 s: ten radio periods at 100 Hz, longer than the few
  /// frames a retried XBee unicast can be late (~40 ms) but shorter than
  /// double support (≈10 % of a 1 s stride), so a genuine Roff·URoff
  /// misread cannot hold resistance into the next swing.
  double resisting_timer_s = 0.1;
  /// Motor Error detection: reel-direction motion (θ decreasing) that no
  /// state commanded, faster than this speed ...
  double motor_error_speed_rad_s = 3.0;
  /// ... sustained for this long (debounces encoder noise, cable recoil).
  double motor_error_window_s = 0.02;
  /// In Reeling/Manual Reel, reel speed above this is a runaway too.
  double reel_overspeed_rad_s = 60.0;
  /// After Reeling/Manual Reel ends the motor is off and the spool coasts
  /// down (≈20 ms from v_des on the calibrated plant, longer than
  /// motor_error_window_s). For this long after a reel, reel-direction
  /// motion is a runaway only if the reel speed RISES above its value when
  /// the reel ended (+ motor_error_speed_rad_s) or exceeds
  /// reel_overspeed_rad_s: an unpowered spool can only slow down.
  double reel_coast_s = 0.3;
  /// Reeling ends (→ Idle) when the shaft is back within this angle of the
  /// zero set at Start.
  double reel_done_angle_rad = 0.5;
  /// Reeling gives up (→ Idle) after this long (cable jammed / sensor lost).
  double reel_timeout_s = 60.0;
  /// Cable force command limit (safety invariant 3).
  double max_force_N = 140.0;
  /// A control period longer than this (the loop stalled or skipped cycles)
  /// is a fault: outputs go safe off and the trial ends (DESIGN §9.6). 50 ms
  /// is half the Resisting Timer delay: a stall this long is already longer
  /// than anything the state machine tolerates from its sensors.
  double max_tick_gap_s = 0.05;
  /// Gentle start: the k-th resisted step of a trial gets k/N of the trial
  /// force, k = 1..N (N = this; 1 = the seed's full force on the first step,
  /// §3.3.4). Gait initiation is when balance is poorest; with 140 N on the
  /// first step the plant's walker is pushed back at 0.12 m/s.
  int gentle_start_steps = 3;
  /// Bounded resistance (DESIGN §9.7). Fig. 3.6 leaves Resisting only when
  /// the resisted foot lifts or data go stale; a person who stops with the
  /// resisted foot down would be held until Stop. Resisting is released
  /// (over brake.release_time_s) when the present single stance (Ron·URoff)
  /// lasts longer than stance_bound_factor × the median of the last five
  /// resisted single stances (single_stance_cap_s until three are known, and
  /// never more), or the present double support (Ron·URon) longer than
  /// stance_bound_factor × the median double support, at least
  /// double_support_min_s and at most double_support_cap_s.
  /// On the plant's healthy walker (110 steps/min) the single stance seen
  /// by the switches is 0.47–0.55 s and the double support 0–0.10 s
  /// (heel switches close 82 ms late, Table 3.2), so the bounds are
  /// ≈ 0.77 s and 0.15 s; a stroke survivor's longer phases raise them.
  double stance_bound_factor = 1.5;
  double single_stance_cap_s = 1.0;
  double double_support_min_s = 0.15;
  double double_support_cap_s = 0.5;
  /// Tether check (DESIGN §9.10): the motor must not reel a person who is
  /// still clipped to the cable. false = the seed's reel (§3.3.4: the
  /// operator judges). Evidence, in Idle: the load cell (when it delivers,
  /// fresh within load_cell_timeout_s) above tether_tension_N, or the shaft
  /// unwinding faster than tether_speed_rad_s (someone pulls the cable out):
  /// Reel and Manual Reel are refused (kTethered). During a reel: tension
  /// above reel_max_tension_N, or the shaft unwinding faster than
  /// tether_speed_rad_s against the reel torque, for tether_window_s; or
  /// (Reeling only) a reel speed below reel_stall_speed_rad_s for
  /// reel_stall_s — the cable does not come in: Idle with kFaultTethered.
  bool tether_check = true;
  /// A free cable end carries no tension; the plant's load cell has 0.3 N
  /// noise. A person standing on a cable that the idle brake's friction holds
  /// (0.131 N·m / r = 8.2 N at most) shows more.
  double tether_tension_N = 2.0;
  double tether_speed_rad_s = 1.0;
  /// Reel force bound: a free cable end needs no tension to come in; on the
  /// calibrated plant a reel stalled on a standing person pulls ≈ 5 N (the
  /// reel law's 0.143 N·m at most, eq. 3.3.1, against the brake's and motor's
  /// friction), and the idle spool's friction already holds ≈ 5 N on them.
  double reel_max_tension_N = 3.0;
  double tether_window_s = 0.05;
  /// A reel settles near v_des = 25.13 rad/s (eq. 3.3.1) within ≈ 0.1 s on the
  /// calibrated plant; a reel held below 2 rad/s for 0.3 s pulls against
  /// something that does not come (9.4 N on a standing person).
  double reel_stall_speed_rad_s = 2.0;
  double reel_stall_s = 0.3;
  /// Load cell samples at 62.5 Hz (§2.2.2); older than this it is not used.
  double load_cell_timeout_s = 0.1;
  /// Free-phase pull check (kFaultFreePull, docs/safety.md). With the brake
  /// off the walking person feels only the drag the motor's friction
  /// compensation leaves (§3.3.3; Table 3.3 at 0 % BL: 4.5 ± 1.1 N). A motor
  /// that drives the reel way against a person who walks away is invisible
  /// to the Motor Error speed check (§3.3.4) until they stop: the shaft still
  /// pays out. In NonResisting, once the brake command has been 0 A for
  /// free_pull_settle_s (after a 140 N step the brake's field and particles
  /// still hold up to ≈ 15 N at 0.3 s on the calibrated plant), a load cell
  /// reading above free_pull_N for free_pull_window_s ends the trial (Idle).
  /// On the plant the highest drag held for 0.1 s by walkers of 0.6–1.6 m/s
  /// and 50–110 kg at 0–100 % BL stays below 14 N, and a runaway of −2 A
  /// (≈ +12 N) is caught within one stride. 0 = off (the seed, §3.3.4);
  /// without a load cell the check cannot run.
  double free_pull_N = 14.0;
  double free_pull_window_s = 0.1;
  double free_pull_settle_s = 0.3;
  /// Recoil release (kReasonRecoil, docs/safety.md). While Resisting the
  /// brake holds the spool; a person who stops and sways back (at the end of
  /// the walkway, or to regain balance) is then pulled back by the cable
  /// they stretched: with the shaft standing the cable's length is fixed, so
  /// a falling load cell means the pelvis is moving towards the device and
  /// the cable does positive work on the person. A walking person keeps the
  /// pelvis moving away through the resisted stance (§3.4.2), so with the
  /// shaft standing the tension only rises. When the load cell has fallen
  /// recoil_drop_N below its highest reading since the shaft last turned
  /// faster than recoil_speed_rad_s, the brake is released over
  /// brake.release_time_s, as by the stance bounds. 0 = off (the seed, Fig. 3.6 holds the brake until
  /// Roff); without a load cell the rule cannot run.
  double recoil_drop_N = 3.0;
  double recoil_speed_rad_s = 0.5;
  /// The stop ahead of the recoil: the pelvis moves away as fast as the
  /// cable pays out (r·ω) plus as fast as it stretches (the tension's rise
  /// over the cable's stiffness), so a shaft slower than
  /// recoil_still_speed_rad_s with a load cell that has not risen
  /// recoil_still_rise_N within recoil_still_s, above recoil_still_min_N, is
  /// a person who has come to a stop against the brake and is about to be
  /// pulled back: released as the recoil. Armed once the shaft has paid out
  /// faster than 2 × recoil_still_speed_rad_s with the brake on (a person
  /// starting to walk from standing creeps it out as slowly). 0 N =
  /// off (only the drop, the shipped configurations); off with the drop.
  /// The cost (docs/safety.md): the cable's stretch, let go while the person
  /// still moves on, leaves the cable slack at the walk's end, so a Reel
  /// pressed while they are still attached is no longer refused on the load
  /// cell and is stopped by the stall rule instead.
  double recoil_still_rise_N = 0.0;
  double recoil_still_speed_rad_s = 4.0;
  double recoil_still_s = 0.04;
  double recoil_still_min_N = 10.0;
  /// The recoil's release time (a person being pulled back gains from every
  /// millisecond the cable holds; the spool, unloaded that fast, throws out
  /// the cable's stretch as slack, which a motor that only cancels friction
  /// does not take up); < 0: brake.release_time_s.
  double recoil_release_time_s = -1.0;
};

/// Where the force loop reads the cable tension (gpt/core/force_loop.hpp).
enum class TensionSource : std::uint8_t {
  kAuto = 0,      ///< the load cell while it delivers fresh samples, else the shaft-model estimate
  kLoadCell = 1,  ///< the load cell only (no correction while it is stale)
  kEstimate = 2,  ///< the shaft-model estimate only (a rig without a load cell)
};

/// Controller options beyond the seed (docs/control-core.md "Options beyond
/// the seed"). Each is off in the defaults (= config/gpt.yaml, the seed's
/// controllers of §3.3.3) and on in config/gpt-plus.yaml.
struct ForceLoopParams {
  /// Force on target. Off: the seed's open-loop inverse model (eq. 3.3.2)
  /// through the linear ramp (§3.3.3). On: the inverse model's torque is
  /// scaled by a correction learned from the measured tension of each
  /// resisted step, the ramp is shaped against the brake's current→torque
  /// lag, and the motor sheds tension above the set force (forward only).
  bool enabled = false;
  TensionSource source = TensionSource::kAuto;
  /// Fraction of the logarithmic plateau error corrected after each resisted step.
  double adapt_rate = 0.6;
  /// The correction starts here (1 = eq. 3.3.2 as printed; a calibration may set it).
  double correction_initial = 1.0;
  double correction_min = 0.4;
  double correction_max = 2.0;
  /// The plateau aimed at, relative to the set force. Above 1 it offsets
  /// the rise and fall that the Table 3.3 segment mean includes (Fig. 3.9):
  /// on the plant 1.10 brings that mean within ≈ 2 % of the set force.
  double plateau_ratio = 1.10;
  /// Learn the plateau aim from the force as Table 3.3 measures it: after
  /// each step, from the load cell's samples of its segment (Fig. 3.9: from
  /// the first at or above segment_level_N to the last before the tension
  /// falls below it after the release, the rise and the decay included),
  /// aim ← aim·(set force / segment mean)^aim_rate, one aim per 10 N node
  /// as the correction, within [aim_min, aim_max], starting at
  /// plateau_ratio. The rise and the decay take a share of the segment that
  /// depends on the force and the gait, which one fixed plateau_ratio cannot
  /// offset at every level.
  bool learn_aim = false;
  double aim_rate = 0.3;
  double segment_level_N = 4.5;
  double aim_min = 0.9;
  double aim_max = 1.3;
  /// Tension samples of a step count for the correction from this long
  /// after the ramp ended (the brake's field has settled).
  double settle_s = 0.08;
  /// First-order estimate of the brake's current→torque lag (coil plus
  /// field; Table 3.2's 51 ms onset includes it) and the lag the shaped
  /// ramp makes the torque follow instead: the command leads by the
  /// difference, at most boost_max × the target torque.
  double brake_lag_s = 0.06;
  double shaped_lag_s = 0.02;
  double boost_max = 1.6;
  /// Motor trim: forward torque per newton of tension above the set force
  /// (× r would cancel it all), at most trim_max_Nm; never reels.
  double trim_gain_Nm_N = 0.008;
  double trim_max_Nm = 0.25;
  /// The trim works on the tension through a first-order low-pass of this
  /// time constant: the cable and spool ring near 14 Hz (k = EA/L ≈ 3 kN/m
  /// on J/r² ≈ 0.4 kg) and the load cell holds each 62.5 Hz sample for 16 ms,
  /// a loop on the raw samples rings with them.
  double trim_filter_s = 0.05;
  /// Active damping while resisting: the motor adds active_damping_Nms ×
  /// (ω̄ − ω) forward, ω̄ the shaft speed low-passed over
  /// drag_comp.speed_filter_s, within [0, trim_max_Nm] above the friction
  /// compensation: it damps the cable's ring (≈ 14 Hz) after the brake grabs.
  double active_damping_Nms = 0.012;
  /// Shaft model of the tension estimate: r T = τ_b + τ_mf + b ω + J ω̇ − τ_m.
  double inertia_kgm2 = 1.0e-4;      ///< spool, brake rotor, coupler and motor (Table 2.1 motor 5.98e-5 with coupler)
  double motor_friction_Nm = 0.021;  ///< §2.2.1, Table 2.1
  double damping_Nms = 7.45e-5;      ///< Table 2.1
};

/// Faster release: at the end of a resisted step the motor unwinds with a
/// forward torque for a bounded time, shedding the cable's tension faster
/// than the brake's field decays (Table 3.2: termination 113 ms). Forward
/// only: the motor never reels while the person is tethered (DESIGN §9.10).
struct ReleaseBoostParams {
  double torque_Nm = 0.0;  ///< 0 = off (the seed)
  /// > 0: the boost is torque_Nm × (set force / this), at most torque_Nm: the
  /// tension to shed grows with the set force, and a boost sized for a high
  /// one throws the spool ahead of the person at a low one (slack cable).
  /// 0: torque_Nm at every force.
  double reference_force_N = 0.0;
  double time_s = 0.04;    ///< at most this long after the step ends
  /// With a fresh load cell the boost ends early once the tension is below
  /// this (the cable must not be driven slack).
  double end_tension_N = 6.0;
  /// The boost ends once the shaft unwinds this much faster than when the
  /// step ended: the spool would run ahead of the person (slack cable). The
  /// cable's own stretch throws the spool ahead by ≈ 40 rad/s when the brake
  /// lets go (it is the tension being shed), so the bound sits above that.
  double overspeed_rad_s = 80.0;
};

/// Less drag when not resisting: forward compensation of the brake's and
/// motor's friction beyond the seed's 0.06 N·m (§3.3.3), only while the
/// cable pays out, kept below the friction it cancels so the spool never
/// unwinds by itself (no slack, no positive work on the person).
struct DragCompParams {
  double torque_Nm = 0.0;            ///< 0 = off (the seed's motor.friction_comp_Nm alone)
  /// Full compensation from this unwinding speed up; linear to the seed's
  /// compensation at standstill.
  double full_speed_rad_s = 10.0;
  /// Brake τ_0 (0.11 N·m, §3.3.2) plus motor friction (0.021 N·m, Table 2.1):
  /// torque_Nm must stay below it.
  double friction_Nm = 0.131;
  /// With a fresh load cell, the compensation backs off as the tension
  /// falls below this (0 = no back-off).
  double min_tension_N = 1.0;
  /// Active damping of the spool against the cable: the cable (EA/L) and
  /// the spool (J/r²) ring near 14 Hz, and with less friction a slack cable
  /// snaps taut and throws the spool ahead again. The compensation drops by
  /// damping_Nms × (ω − ω̄), ω̄ the shaft speed low-passed over speed_filter_s
  /// (the person's pace), clamped to [0, 0.95 × friction_Nm]: a spool
  /// running ahead of the person gets more of its friction, one the person
  /// pulls gets more compensation. On the plant this halves the slack that
  /// less friction alone causes.
  double damping_Nms = 0.012;
  double speed_filter_s = 0.01;
};

/// Predictive gait timing (gpt/core/gait_predictor.hpp): the brake acts
/// ahead of the supervisor's reactive switching of Fig. 3.6 (§3.3.4) by the
/// measured lags of radio, processing, the t_r ramp (§3.3.3) and the brake's
/// field. Each event's timing is the mean of its last history_strides
/// intervals from a detected toe-off (resisted toe-off → unresisted toe-off:
/// the onset; unresisted toe-off → resisted toe-off: the release) or from the
/// detected heel strike before it, whichever scatters less.
struct PredictParams {
  bool enabled = false;      ///< false: the seed's reactive switching alone
  /// Intervals averaged per side (at most GaitPredictor::kMaxHistory).
  int history_strides = 4;
  /// Intervals needed on each side before a prediction is used: the first
  /// strides of a walk, and every restart after a fallback, are reactive.
  int min_strides = 2;
  /// Irregular gait: a standard deviation of an event's recent intervals
  /// above this at both anchors falls back to reactive switching for it.
  double max_sd_s = 0.04;
  /// The onset ramp starts this long before the predicted start of Ron·URoff
  /// (detection 6–18 ms + t_r and field rise 33–40 ms above 4.5 N).
  double lead_on_s = 0.05;
  /// The brake is released this long before the predicted resisted toe-off
  /// (detection + the field's decay below 4.5 N, 26–79 ms at 28–84 N).
  double lead_off_s = 0.05;
  /// The release also leads by what the measured decay of the tension
  /// exceeds decay_allowance_s: with a fresh load cell, the time from each
  /// resisted step's release to the first sample below release_level_N
  /// (Table 3.3's residual), the median of the last history_strides steps
  /// (scaled by the set force when it changes), and the lead grows by the
  /// excess, at most by max_extra_lead_s. The field decays longer from a
  /// larger force (26–82 ms from 28–84 N on the plant), which a fixed lead
  /// cannot cover at every level. 0 (the default) keeps the fixed lead:
  /// docs/control-core.md, "Early release", says why.
  double release_level_N = 4.5;
  double decay_allowance_s = 0.03;
  double max_extra_lead_s = 0.0;
  /// A predicted event that has not come this long after its time is a
  /// miss: an early ramp is taken back; two in a row restart the history.
  double cancel_tol_s = 0.06;
  /// An interval longer than this is not walking (a pause): start again.
  double max_interval_s = 1.5;
  /// No early action on a tick whose newest radio frame is older than this
  /// (100 Hz frames, §2.2.2, arrive every 10 ms plus the radio's latency);
  /// a lost link (gait.link_timeout_s) also clears the history.
  double max_frame_age_s = 0.03;
};

/// Force display (chapter 2) parameters.
struct ForceDisplayParams {
  Actuators actuators = Actuators::kBoth; ///< Fig. 2.3c: what is coupled to the shaft
  double reel_threshold_rad = 3.0;        ///< eq. 2.4.1 δ_th
  double free_space_comp_Nm = 0.023;      ///< §2.5.1: ≈45 % of 0.051 N·m combined friction
  double sonar_timeout_s = 0.2;           ///< sonar older than this is stale (25 Hz)
  /// §2.5.2 virtual damper: time constant of the low-pass on the cable speed
  /// ω·r that the damper force c·v uses (0 = unfiltered).
  double damper_filter_s = 0.1;
  /// Reel PD (eq. 2.3.4 with identified J, b) gains.
  double reel_kp_1_s2 = 400.0;
  double reel_kd_1_s = 40.0;
  double inertia_kgm2 = 8.03e-5;          ///< Table 2.1 hybrid device
  double damping_Nms = 7.45e-5;           ///< Table 2.1
  double friction_Nm = 0.051;             ///< Table 2.1 hybrid minimum friction
};

/// Adaptive identification (eqs. 2.3.3–2.3.6).
struct IdentParams {
  double amplitude_rad = 25.0;            ///< eq. 2.3.6
  double kp_1_s2 = 100.0;                 ///< eq. 2.3.4 K_p
  double kd_1_s = 20.0;                   ///< eq. 2.3.4 K_d
  double friction_Nm = 0.021;             ///< §2.3.2 τ_f
  double gamma_J = 1e-9;                  ///< adaptation gain (P scaling) for Ĵ
  double gamma_b = 1e-8;                  ///< adaptation gain for b̂
  double J0_kgm2 = 3e-5;                  ///< initial estimate
  double b0_Nms = 3e-5;                   ///< initial estimate
};

struct Params {
  DeviceProfile profile = DeviceProfile::kGpt;
  SpoolParams spool;
  BrakeParams brake;
  MotorParams motor;
  GaitParams gait;
  SupervisorParams supervisor;
  ForceDisplayParams force_display;
  IdentParams ident;
  CalibrationParams calibration;          ///< §2.3.1 calibration run (gpt/core/calibration.hpp)
  ForceLoopParams force_loop;
  ReleaseBoostParams release_boost;
  DragCompParams drag_comp;
  PredictParams predict;                  ///< predictive gait timing (off: the seed)
  double control_rate_Hz = 1000.0;        ///< DESIGN §3: default 1 kHz
};

/// The seed's own Fig. 3.6 behaviour, for research and for tests of the
/// loop's time base: the defaults with the safety additions of DESIGN
/// §9.7–§9.10 switched off (one-step gentle start, immediate Stop release, no
/// stance bounds, no switch-pattern check, no tether check). config/gpt-seed.yaml ships it.
Params seed_behaviour_params();

/// Defaults for the chapter-2 force display (brake B28D37H38, r = 1.27 cm).
Params force_display_defaults();

}  // namespace gpt::core
