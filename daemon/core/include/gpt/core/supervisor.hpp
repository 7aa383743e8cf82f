// gpt/core/supervisor.hpp — the GPT state machine of Fig. 3.6 (§3.3.4).
//
// Inputs : per tick, the gait status (Ron/URon, link health), the shaft angle
//          and speed and the encoder's health, one operator command.
// Outputs: Decision — the state and what the brake and motor laws must do;
//          events (state changes, command accepted/rejected, faults).
// State  : Fig. 3.6 state, θ_zero (set at Start), trial force and subject,
//          runtime-tunable parameters (SetParam), timers, latched faults.
//
// Priority per tick: (1) Motor Error detection (highest, from every state);
// (2) the operator command; (3) automatic transitions (gait, timer, reel
// done/timeout, stale encoder) — skipped on a tick whose command changed
// the state, so every state lasts at least one tick.
//
// Transitions (GPT profile):
//   Idle --Start--> NonResisting (θ := 0 at this tick)
//   NonResisting --Ron·URoff, link_ok--> Resisting (ramp restarts from 0 A)
//   Resisting --Roff·URon--> NonResisting (brake off)
//   Resisting --Roff·URoff or link lost--> ResistingTimer (brake held)
//   Resisting --Ron·URon--> Resisting (double support: resist until resisted toe-off, §3.2)
//   ResistingTimer --Ron·(any UR), fresh frame newer than the timer's entry--> Resisting (no ramp restart)
//   ResistingTimer --Roff·URon, fresh--> NonResisting (brake off)
//   ResistingTimer --timer expired--> NonResisting, brake released linearly over t_r (DESIGN §9.4)
//   Stop: NonResisting/Resisting/ResistingTimer/Reeling/ManualReel → Idle
//   Idle --Reel--> Reeling --θ ≤ reel_done_angle_rad--> Idle; --reel_timeout_s--> Idle + kFaultReelTimeout
//   Idle --ManualReelStart--> ManualReel --ManualReelStop/Stop--> Idle
//   Reeling/ManualReel --encoder stale--> Idle (motor off)
//   any --runaway--> MotorError (latched; every command rejected kMotorErrorLatched)
//   walking/reeling --tick gap--> Idle, outputs off this tick (kFaultLoopStall
//     stays until the next Start)
//   walking/reeling --device fault--> Idle, outputs off this tick; but with the
//     brake on (GPT) the brake is first released over brake.release_time_s in
//     NonResisting with the motor off, then Idle (kFaultBackend while a device
//     is down: Start and the reels are refused with kDeviceFault)
// Safety additions to Fig. 3.6 (GPT profile; DESIGN §9.7–§9.9; the seed's
// behaviour is reachable by config, see params.hpp):
//   Stop with the brake on (Resisting, ResistingTimer, or a release running)
//     --> NonResisting, brake released over brake.release_time_s, motor
//     friction compensation on; --release done--> Idle (kReasonStopRelease,
//     kReasonReleaseDone in the state events' bits)
//   Resisting --single stance or double support longer than its bound-->
//     NonResisting, brake released (kReasonSingleStanceBound /
//     kReasonDoubleSupportBound); Resisting is not entered again until the
//     gait leaves Ron·URoff
//   Resisting/ResistingTimer --episode (since the entry into Resisting from
//     NonResisting) longer than single_stance_cap_s + double_support_cap_s
//     --> NonResisting, brake released (kReasonEpisodeBound), tried first:
//     phases that keep changing, or a gait that flickers between Resisting
//     and the Resisting Timer, cannot hold it
// The whole table: gpt/core/transitions.hpp (checked against this code and
// against the SPIN model daemon/core/model/supervisor.pml).
//   Resisting/ResistingTimer --kFaultSwitchPattern--> NonResisting, brake
//     released (kReasonSwitchPattern); NonResisting never enters Resisting
//     while the fault is set
//   gentle start: the k-th resisted step of a trial gets min(1, k/N) of the
//     force, N = supervisor.gentle_start_steps
//   tether check (DESIGN §9.10, supervisor.tether_check): Reel is refused
//     (kTethered) while the load cell reads above tether_tension_N or the
//     shaft unwinds faster than tether_speed_rad_s; Manual Reel while the
//     load cell reads above reel_max_tension_N. Reeling/ManualReel
//     --tension above reel_max_tension_N, or unwinding faster than
//     tether_speed_rad_s, for tether_window_s--> Idle + kFaultTethered
//     (kReasonReelTension / kReasonReelPulled); Reeling --reel speed below
//     reel_stall_speed_rad_s for reel_stall_s--> Idle + kFaultTethered
//     (kReasonReelStall)
//   NonResisting --the load cell above free_pull_N for free_pull_window_s,
//     the brake off for free_pull_settle_s--> Idle + kFaultFreePull
//     (kReasonFreePull): a pull nobody commanded (docs/safety.md)
//   Resisting --the load cell recoil_drop_N below its peak with the shaft
//     standing (below recoil_speed_rad_s)--> NonResisting, released over
//     brake.release_time_s (kReasonRecoil): the held cable pulls the person
//     back; latched like the stance bounds until the gait moves on
//   minimum force: a Start (or SetParam force_N) in (0, min_force_N()) is
//     accepted with a kWarning event (kForceBelowMinimum, bits = the
//     minimum in mN; min_controllable_force_N, brake_controller.hpp)
// Command rules and bounds: gpt/core/command_check.hpp (one checker for every
// front end); SetParam applies through the operator table
// (gpt/core/operator_params.hpp).
// Calibration run (calibration.enabled, GPT profile; gpt/core/calibration.hpp,
// §2.3.1): Start → Resisting with the brake on the current schedule
// (BrakeMode::kSchedule) and the motor on friction compensation; the gait is
// not used (nobody walks: the experimenter pulls the cable), so neither the
// gait transitions nor the gait bounds of DESIGN §9.7 apply and the radio
// faults are not raised. The run ends through the brake release
// (brake.release_time_s, then Idle): when the schedule is over
// (kReasonCalibrationDone), when the load cell reads above
// supervisor.max_force_N (kReasonCalibrationForce), on Stop
// (kReasonStopRelease) and on a device fault; Motor Error, the tick-gap and
// the runaway checks are those of every state. Like the force display, the
// run is not in the transition table (gpt/core/transitions.hpp).
// Force-display profile: Start → Resisting means "haptic element active"
// (the gait is ignored); Stop → Idle; the reel commands are the same.
#pragma once

#include <cstdint>

#include "gpt/core/event_sink.hpp"
#include "gpt/core/interval_history.hpp"
#include "gpt/core/operator_params.hpp"
#include "gpt/core/params.hpp"
#include "gpt/core/types.hpp"

namespace gpt::core {

/// kSchedule: the calibration run's open-loop current (Decision::brake_current_A).
enum class BrakeMode : std::uint8_t { kOff = 0, kResist = 1, kRelease = 2, kLock = 3, kSchedule = 4 };
enum class MotorMode : std::uint8_t { kOff = 0, kFrictionComp = 1, kReel = 2, kHaptic = 3 };

struct SupervisorInput {
  double t_s = 0.0;
  double dt_s = 0.001;
  GaitStatus gait{};
  double radio_stamp_s = -1.0;   ///< arrival time of the newest radio frame
  double theta_raw_rad = 0.0;    ///< counts·2π/counts_per_rev, before zeroing
  double omega_rad_s = 0.0;
  bool encoder_stale = true;
  bool sonar_stale = true;       ///< force display only
  bool display_reel_recent = false;  ///< force display reel commanded recently
  bool device_fault = false;     ///< a device component is not delivering (SensorFrame::backend_flags)
  bool tick_gap = false;         ///< this period exceeded supervisor.max_tick_gap_s
  double tension_N = 0.0;        ///< load cell (SensorFrame::load_cell_N), when tension_fresh
  bool tension_fresh = false;    ///< a finite load-cell sample within supervisor.load_cell_timeout_s
  /// The brake acted ahead of this state machine on the last tick (the
  /// predictive early ramp in NonResisting, gpt/core/gait_predictor.hpp):
  /// the free phase of the free-pull check has not begun.
  bool brake_ahead = false;
};

struct Decision {
  State state = State::kIdle;
  BrakeMode brake = BrakeMode::kOff;
  MotorMode motor = MotorMode::kOff;
  bool restart_ramp = false;
  bool allow_reel = false;
  double force_N = 0.0;          ///< force setpoint (slewed on changes, gentle start) for kResist
  double release_time_s = 0.0;   ///< kRelease: the current falls to 0 A over this time
  double brake_current_A = 0.0;  ///< kSchedule: the calibration schedule's current
};

class Supervisor {
 public:
  explicit Supervisor(const Params& p) noexcept;
  void reset() noexcept;

  /// [control thread] One tick. Exactly one accepted/rejected event per command.
  Decision step(const SupervisorInput& in, const OperatorCommand& cmd, EventSink& ev) noexcept;

  /// [control thread] A non-finite value reached the outputs (or the inputs):
  /// latch kFaultNonFinite and go to Idle (Motor Error stays Motor Error).
  void on_non_finite(double t_s, EventSink& ev) noexcept;
  /// [control thread] Reject a command without processing (non-finite tick).
  void reject(const OperatorCommand& cmd, RejectReason why, double t_s, EventSink& ev) noexcept;
  /// [control thread] Emit kFaultRaised/kFaultCleared for the changes of this tick.
  void publish_faults(double t_s, EventSink& ev) noexcept;

  State state() const noexcept { return state_; }
  std::uint32_t faults() const noexcept { return faults_; }
  double theta_zero_rad() const noexcept { return theta_zero_rad_; }
  const OperatorSettings& runtime() const noexcept { return rt_; }
  std::int32_t subject() const noexcept { return subject_; }
  HapticKind haptic() const noexcept { return haptic_; }
  double stiffness_N_m() const noexcept { return stiffness_N_m_; }
  double damping_Ns_m() const noexcept { return damping_Ns_m_; }
  /// A calibration run is going on (Resisting on the schedule, or its release).
  bool calibrating() const noexcept { return calibrating_; }
  /// The smallest controllable force (brake.dead_zone_current_A), N.
  double min_force_N() const noexcept { return min_force_N_; }
  /// GPT, walking NonResisting with nothing but the gait between it and the
  /// next Resisting (Fig. 3.6: Ron·URoff with the link up and no switch-pattern
  /// fault, which the caller checks on the gait): no Stop or release running,
  /// no calibration, no stance-bound latch. The predictive early ramp acts
  /// only here, so it never fires where the reactive one could not.
  bool resist_armed() const noexcept {
    return p_.profile == DeviceProfile::kGpt && state_ == State::kNonResisting && !stop_pending_ && !releasing_ &&
           !calibrating_ && !bound_latch_;
  }
  /// The force the next resisted step will be set to on its entry into
  /// Resisting: the trial's force with the gentle start's k/N (DESIGN §9.8).
  double next_resist_force_N() const noexcept {
    const int n = p_.supervisor.gentle_start_steps;
    const int k = resisted_steps_ + 1;
    return k < n ? rt_.force_N * static_cast<double>(k) / static_cast<double>(n) : rt_.force_N;
  }

 private:
  void set_state(State s, double t_s, EventSink& ev, std::uint32_t reason = kReasonNone) noexcept;
  /// Leave Resisting/ResistingTimer (or finish Stop/a device fault) through a
  /// release over brake.release_time_s in NonResisting (DESIGN §9.8).
  void begin_release(double t_s, std::uint32_t reason, EventSink& ev, double release_s = -1.0) noexcept;
  /// The brake is on now (resisting, held, or a release running).
  bool brake_on(double t_s) const noexcept;
  /// Phase of the gait inside a resisting episode, and its bound.
  void track_phase(const GaitStatus& g, double t_s) noexcept;
  double single_stance_bound_s() const noexcept;
  double double_support_bound_s() const noexcept;
  /// The resisting episode (Resisting and the Resisting Timer since the entry
  /// from NonResisting) has lasted single_stance_cap_s + double_support_cap_s.
  bool episode_over(double t_s) const noexcept;
  bool handle_command(const SupervisorInput& in, const OperatorCommand& cmd, EventSink& ev) noexcept;
  void accept(const OperatorCommand& cmd, double t_s, EventSink& ev) noexcept;
  Decision decide(const SupervisorInput& in) noexcept;
  bool is_walking() const noexcept;
  /// The tether check runs (GPT profile, supervisor.tether_check).
  bool tether_on() const noexcept {
    return p_.supervisor.tether_check && p_.profile == DeviceProfile::kGpt;
  }
  /// Idle: does the load cell or the shaft show the person still attached?
  bool tethered_evidence(const SupervisorInput& in) const noexcept;
  /// During a reel: the reason to stop it (kReasonNone: carry on).
  std::uint32_t reel_tether_stop(const SupervisorInput& in) noexcept;
  void warn_min_force(double force_N, std::uint32_t seq, double t_s, EventSink& ev) const noexcept;
  /// NonResisting: has the cable pulled with the brake off for the window?
  bool free_pull(const SupervisorInput& in) noexcept;
  /// Resisting: has the held cable started to pull the person back?
  bool recoil(const SupervisorInput& in) noexcept;

  Params p_;
  OperatorSettings rt_{};
  State state_ = State::kIdle;
  std::uint32_t faults_ = 0;
  std::uint32_t published_faults_ = 0;
  std::uint8_t pattern_violations_ = 0;  ///< GaitStatus::violations of the last step
  std::uint16_t suspect_switches_ = 0;   ///< GaitStatus::suspect_switches of the last step
  double theta_zero_rad_ = 0.0;
  std::int32_t subject_ = 0;
  HapticKind haptic_ = HapticKind::kFreeSpace;
  double stiffness_N_m_ = 0.0;
  double damping_Ns_m_ = 0.0;
  // pending SetParam (takes effect from the next tick)
  bool pending_ = false;
  ParamId pending_id_ = ParamId::kNone;
  double pending_value_ = 0.0;
  // timers
  double runaway_since_s_ = -1.0;  ///< frame time the runaway began (< 0: none)
  double last_omega_rad_s_ = 0.0;   ///< speed estimate of the previous tick
  double coast_until_s_ = -1.0;     ///< end of the post-reel coast-down window
  double coast_limit_rad_s_ = 0.0;  ///< reel speed that counts as runaway while coasting
  double timer_entry_s_ = 0.0;
  double timer_entry_stamp_s_ = -1.0;
  double reel_start_s_ = 0.0;
  bool releasing_ = false;
  double release_end_s_ = 0.0;
  bool restart_ramp_ = false;
  // force setpoint slewing (a force change while resisting goes through the ramp)
  double force_set_N_ = 0.0;
  double force_slew_N_s_ = 0.0;
  // releases (DESIGN §9.8)
  double release_time_s_ = 0.0;    ///< duration of the release running
  bool stop_pending_ = false;      ///< Idle follows when the release has finished
  bool release_motor_off_ = false; ///< a device fault: no motor during the release
  // gentle start
  int resisted_steps_ = 0;         ///< resisted steps since Start
  // bounded resistance (DESIGN §9.7)
  static constexpr int kHistory = 5;
  enum Phase : std::uint8_t { kPhaseNone = 0, kPhaseSingle = 1, kPhaseDouble = 2, kPhaseOther = 3 };
  Phase phase_ = kPhaseNone;
  double phase_since_s_ = 0.0;
  IntervalHistory single_hist_s_{kHistory};  ///< the person's last single stances
  IntervalHistory double_hist_s_{kHistory};  ///< ... and terminal double supports
  bool bound_latch_ = false;       ///< released by a bound: wait until the gait leaves Ron·URoff
  double episode_since_s_ = 0.0;   ///< entry into Resisting from NonResisting
  // tether check (DESIGN §9.10)
  double min_force_N_ = 0.0;
  double reel_tension_since_s_ = -1.0;  ///< tension above the bound since (< 0: not)
  double reel_pulled_since_s_ = -1.0;   ///< unwinding against the reel since
  double reel_slow_since_s_ = -1.0;     ///< reel speed below the stall speed since
  // free-phase pull check (kFaultFreePull)
  double brake_free_since_s_ = 0.0;  ///< last tick the brake was on, or the state not NonResisting
  double free_pull_since_s_ = -1.0;  ///< tension above free_pull_N since (< 0: not)
  // recoil release (kReasonRecoil)
  double recoil_peak_N_ = -1.0;  ///< highest load cell since the shaft last turned (< 0: none yet)
  double recoil_rise_N_ = -1.0;  ///< the load cell when it last rose recoil_still_rise_N (< 0: none yet)
  double recoil_rise_s_ = 0.0;   ///< ... and when
  bool recoil_armed_ = false;    ///< the shaft paid out at walking speed since the brake was last free
  // calibration run (§2.3.1)
  bool calibrating_ = false;
  double calibration_start_s_ = 0.0;
};

}  // namespace gpt::core
