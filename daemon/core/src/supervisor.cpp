// supervisor.cpp — the Fig. 3.6 state machine (§3.3.4); see gpt/core/supervisor.hpp.
#include "gpt/core/supervisor.hpp"

#include <cmath>

#include "gpt/core/brake_controller.hpp"
#include "gpt/core/calibration.hpp"
#include "gpt/core/command_check.hpp"

namespace gpt::core {

namespace {
bool finite(double x) noexcept { return std::isfinite(x); }
constexpr double kTimeEps_s = 1e-9;
/// Phases a bound needs before the person's own median replaces the cap.
constexpr int kMinHistory = 3;

}  // namespace

Supervisor::Supervisor(const Params& p) noexcept
    : p_(p), min_force_N_(min_controllable_force_N(p.brake, p.spool.radius_m)) {
  reset();
}

void Supervisor::reset() noexcept {
  rt_ = initial_settings(p_);
  state_ = State::kIdle;
  faults_ = 0;
  published_faults_ = 0;
  theta_zero_rad_ = 0.0;
  subject_ = 0;
  haptic_ = HapticKind::kFreeSpace;
  stiffness_N_m_ = 0.0;
  damping_Ns_m_ = 0.0;
  pending_ = false;
  pending_id_ = ParamId::kNone;
  pending_value_ = 0.0;
  runaway_since_s_ = -1.0;
  last_omega_rad_s_ = 0.0;
  coast_until_s_ = -1.0;
  coast_limit_rad_s_ = 0.0;
  timer_entry_s_ = 0.0;
  timer_entry_stamp_s_ = -1.0;
  reel_start_s_ = 0.0;
  releasing_ = false;
  release_end_s_ = 0.0;
  restart_ramp_ = false;
  force_set_N_ = 0.0;
  force_slew_N_s_ = 0.0;
  release_time_s_ = 0.0;
  stop_pending_ = false;
  release_motor_off_ = false;
  resisted_steps_ = 0;
  phase_ = kPhaseNone;
  phase_since_s_ = 0.0;
  single_hist_s_.clear();
  double_hist_s_.clear();
  bound_latch_ = false;
  episode_since_s_ = 0.0;
  reel_tension_since_s_ = reel_pulled_since_s_ = reel_slow_since_s_ = -1.0;
  calibrating_ = false;
  calibration_start_s_ = 0.0;
  brake_free_since_s_ = 0.0;
  free_pull_since_s_ = -1.0;
  recoil_peak_N_ = recoil_rise_N_ = -1.0;
  recoil_rise_s_ = 0.0;
  recoil_armed_ = false;
}

bool Supervisor::is_walking() const noexcept {
  return state_ == State::kNonResisting || state_ == State::kResisting ||
         state_ == State::kResistingTimer;
}

void Supervisor::set_state(State s, double t_s, EventSink& ev, std::uint32_t reason) noexcept {
  if (s == state_) return;
  ev.push(Event{EventKind::kStateChanged, t_s, Side::kResisted, static_cast<std::uint8_t>(state_),
                static_cast<std::uint8_t>(s), 0, reason});
  const State from = state_;
  state_ = s;
  const bool reel_from = from == State::kReeling || from == State::kManualReel;
  const bool reel_to = s == State::kReeling || s == State::kManualReel;
  if (reel_from && !reel_to) {
    // The motor is off from now on; the spool may only coast down.
    coast_until_s_ = t_s + p_.supervisor.reel_coast_s;
    const double reel_speed = last_omega_rad_s_ < 0.0 ? -last_omega_rad_s_ : 0.0;
    coast_limit_rad_s_ = reel_speed + p_.supervisor.motor_error_speed_rad_s;
  }
  if (reel_to && !reel_from) {
    reel_tension_since_s_ = reel_pulled_since_s_ = -1.0;
    reel_slow_since_s_ = t_s;  // the shaft starts from rest: it must reach the stall speed in reel_stall_s
  }
  if (s == State::kResisting && from != State::kResistingTimer) {
    restart_ramp_ = true;  // §3.3.3
    ++resisted_steps_;     // gentle start counts resisted steps
    episode_since_s_ = t_s;
  }
  if (s != State::kResisting && s != State::kNonResisting) calibrating_ = false;
  if (s != State::kNonResisting) {
    releasing_ = false;
    stop_pending_ = false;
    release_motor_off_ = false;
  }
}

bool Supervisor::brake_on(double t_s) const noexcept {
  if (state_ == State::kResisting || state_ == State::kResistingTimer) return true;
  return state_ == State::kNonResisting && releasing_ && t_s < release_end_s_ + kTimeEps_s;
}

bool Supervisor::tethered_evidence(const SupervisorInput& in) const noexcept {
  const SupervisorParams& s = p_.supervisor;
  if (!tether_on()) return false;
  if (in.tension_fresh && in.tension_N > s.tether_tension_N) return true;
  return !in.encoder_stale && finite(in.omega_rad_s) && in.omega_rad_s > s.tether_speed_rad_s;
}

// [control thread] Debounced over tether_window_s on the frame clock (as the
// runaway window): the period that led to the first tick counts.
std::uint32_t Supervisor::reel_tether_stop(const SupervisorInput& in) noexcept {
  const SupervisorParams& s = p_.supervisor;
  if (!tether_on()) return kReasonNone;
  const double t = in.t_s;
  const auto held = [&](bool cond, double& since) {
    if (!cond) {
      since = -1.0;
      return false;
    }
    if (since < 0.0) since = t - in.dt_s;
    return t - since + kTimeEps_s >= s.tether_window_s;
  };
  if (held(in.tension_fresh && in.tension_N > s.reel_max_tension_N, reel_tension_since_s_)) return kReasonReelTension;
  const bool motion = !in.encoder_stale && finite(in.omega_rad_s);
  if (held(motion && in.omega_rad_s > s.tether_speed_rad_s, reel_pulled_since_s_)) return kReasonReelPulled;
  if (state_ != State::kReeling) return kReasonNone;  // Manual Reel: the operator judges a slow cable
  // An operator's slow reel speed must not look like a stall.
  const double half_v = 0.5 * rt_.reel_speed_rad_s;
  const double stall_below = s.reel_stall_speed_rad_s < half_v ? s.reel_stall_speed_rad_s : half_v;
  if (motion && -in.omega_rad_s >= stall_below) {
    reel_slow_since_s_ = -1.0;
  } else if (reel_slow_since_s_ < 0.0) {
    reel_slow_since_s_ = t - in.dt_s;
  }
  if (reel_slow_since_s_ >= 0.0 && t - reel_slow_since_s_ + kTimeEps_s >= s.reel_stall_s) return kReasonReelStall;
  return kReasonNone;
}

void Supervisor::warn_min_force(double force_N, std::uint32_t seq, double t_s, EventSink& ev) const noexcept {
  if (!(force_N > 0.0) || !(force_N < min_force_N_)) return;  // 0 N (the 0 % BL condition) is silent
  const double mN = min_force_N_ * 1000.0 + 0.5;
  ev.push(Event{EventKind::kWarning, t_s, Side::kResisted, static_cast<std::uint8_t>(WarningCode::kForceBelowMinimum),
                0, seq, static_cast<std::uint32_t>(mN)});
}

// [control thread]
void Supervisor::begin_release(double t_s, std::uint32_t reason, EventSink& ev, double release_s) noexcept {
  const bool was_on = brake_on(t_s);
  const bool running = state_ == State::kNonResisting && releasing_;
  if (release_s < 0.0) release_s = p_.brake.release_time_s;
  set_state(State::kNonResisting, t_s, ev, reason);
  if (!running && was_on && release_s > 0.0) {
    releasing_ = true;  // DESIGN §9.8: never a step; the motor keeps cancelling friction
    release_time_s_ = release_s;
    release_end_s_ = t_s + release_time_s_;
  } else if (!running) {
    releasing_ = false;  // brake.release_time_s = 0: off at once
    release_end_s_ = t_s;
  }
}

// [control thread]
void Supervisor::track_phase(const GaitStatus& g, double t_s) noexcept {
  if (state_ != State::kResisting && state_ != State::kResistingTimer) {
    phase_ = kPhaseNone;
    return;
  }
  const Phase now = !g.link_ok                ? kPhaseNone
                    : (g.r_on && !g.ur_on)    ? kPhaseSingle
                    : (g.r_on && g.ur_on)     ? kPhaseDouble
                                              : kPhaseOther;
  if (now == phase_) return;
  // A phase that the gait itself ended teaches the bound: single stance ends
  // at the unresisted heel strike, double support at the resisted toe-off.
  const double len = t_s - phase_since_s_;
  if (phase_ == kPhaseSingle && now == kPhaseDouble) {
    single_hist_s_.push(len);
  } else if (phase_ == kPhaseDouble && now == kPhaseOther && g.ur_on) {
    double_hist_s_.push(len);
  }
  phase_ = now;
  phase_since_s_ = t_s;
}

bool Supervisor::episode_over(double t_s) const noexcept {
  const SupervisorParams& s = p_.supervisor;
  return t_s - episode_since_s_ + kTimeEps_s >= s.single_stance_cap_s + s.double_support_cap_s;
}

double Supervisor::single_stance_bound_s() const noexcept {
  const SupervisorParams& s = p_.supervisor;
  if (single_hist_s_.size() < kMinHistory) return s.single_stance_cap_s;
  const double b = s.stance_bound_factor * single_hist_s_.median();
  return b < s.single_stance_cap_s ? b : s.single_stance_cap_s;
}

double Supervisor::double_support_bound_s() const noexcept {
  const SupervisorParams& s = p_.supervisor;
  if (double_hist_s_.size() < kMinHistory) return s.double_support_cap_s;
  double b = s.stance_bound_factor * double_hist_s_.median();
  if (b < s.double_support_min_s) b = s.double_support_min_s;
  return b < s.double_support_cap_s ? b : s.double_support_cap_s;
}

void Supervisor::accept(const OperatorCommand& cmd, double t_s, EventSink& ev) noexcept {
  ev.push(Event{EventKind::kCommandAccepted, t_s, Side::kResisted, static_cast<std::uint8_t>(cmd.kind), 0,
                cmd.seq, 0});
}

void Supervisor::reject(const OperatorCommand& cmd, RejectReason why, double t_s, EventSink& ev) noexcept {
  if (cmd.kind == CommandKind::kNone) return;
  ev.push(Event{EventKind::kCommandRejected, t_s, Side::kResisted, static_cast<std::uint8_t>(cmd.kind),
                static_cast<std::uint8_t>(why), cmd.seq, 0});
}

// Returns true iff the command changed the state.
bool Supervisor::handle_command(const SupervisorInput& in, const OperatorCommand& cmd, EventSink& ev) noexcept {
  const double t = in.t_s;
  const State before = state_;
  if (cmd.kind == CommandKind::kNone) return false;
  RejectReason why = check_command(cmd, state_, p_);
  const bool enables_outputs = cmd.kind == CommandKind::kStart || cmd.kind == CommandKind::kReel ||
                               cmd.kind == CommandKind::kManualReelStart;
  // A device that is down must come back before anything drives the outputs again.
  if (why == RejectReason::kNone && enables_outputs && (faults_ & kFaultBackend) != 0) why = RejectReason::kDeviceFault;
  // DESIGN §9.10: never reel a person who is still clipped to the cable.
  if (why == RejectReason::kNone && cmd.kind == CommandKind::kReel && tethered_evidence(in)) why = RejectReason::kTethered;
  if (why == RejectReason::kNone && cmd.kind == CommandKind::kManualReelStart && tether_on() &&
      in.tension_fresh && in.tension_N > p_.supervisor.reel_max_tension_N)
    why = RejectReason::kTethered;
  if (why != RejectReason::kNone) {
    reject(cmd, why, t, ev);
    return false;
  }
  accept(cmd, t, ev);
  switch (cmd.kind) {
    case CommandKind::kStart: {
      const bool display = p_.profile == DeviceProfile::kForceDisplay;
      if (display) {
        haptic_ = cmd.haptic;
        stiffness_N_m_ = cmd.stiffness_N_m;
        damping_Ns_m_ = cmd.damping_Ns_m;
      }
      theta_zero_rad_ = in.theta_raw_rad;  // §3.3.4: "the GPT zeros the motor encoder reading"
      subject_ = cmd.subject;
      rt_.force_N = cmd.force_N;
      force_set_N_ = cmd.force_N;
      force_slew_N_s_ = 0.0;
      resisted_steps_ = 0;  // gentle start: a new trial fades in again
      single_hist_s_.clear();  // the bounds learn this person's strides afresh
      double_hist_s_.clear();
      bound_latch_ = false;
      faults_ &= ~(kFaultReelTimeout | kFaultLoopStall | kFaultTethered | kFaultFreePull);
      if (!display && p_.calibration.enabled) {
        // §2.3.1: the brake steps through the schedule from this tick on.
        calibrating_ = true;
        calibration_start_s_ = t;
        set_state(State::kResisting, t, ev);
        break;
      }
      set_state(display ? State::kResisting : State::kNonResisting, t, ev);
      if (display) restart_ramp_ = true;
      warn_min_force(cmd.force_N, cmd.seq, t, ev);
      break;
    }
    case CommandKind::kStop:
      // DESIGN §9.8: a person leaning into the resistance is not dropped;
      // the brake is released over brake.release_time_s, then Idle.
      if (p_.profile == DeviceProfile::kGpt && brake_on(t) && p_.brake.release_time_s > 0.0) {
        if (!stop_pending_) begin_release(t, kReasonStopRelease, ev);
        stop_pending_ = true;
      } else {
        set_state(State::kIdle, t, ev);
      }
      break;
    case CommandKind::kManualReelStop:
      set_state(State::kIdle, t, ev);
      break;
    case CommandKind::kReel:
      reel_start_s_ = t;
      faults_ &= ~(kFaultReelTimeout | kFaultTethered);
      set_state(State::kReeling, t, ev);
      break;
    case CommandKind::kManualReelStart:
      faults_ &= ~kFaultTethered;
      set_state(State::kManualReel, t, ev);
      break;
    case CommandKind::kSetParam:
      if (cmd.param == ParamId::kForce_N) warn_min_force(cmd.value, cmd.seq, t, ev);
      pending_ = true;  // takes effect from the next tick
      pending_id_ = cmd.param;
      pending_value_ = cmd.value;
      break;
    case CommandKind::kNone:
      break;
  }
  return state_ != before;
}

// [control thread]
Decision Supervisor::step(const SupervisorInput& in, const OperatorCommand& cmd, EventSink& ev) noexcept {
  const double t = in.t_s;
  const double dt = in.dt_s;
  // 0. A SetParam accepted on the previous tick takes effect now.
  if (pending_) {
    pending_ = false;
    if (pending_id_ == ParamId::kForce_N) {
      rt_.force_N = pending_value_;
      // Slew to the new force over one ramp time, never as a step.
      const double tr = rt_.ramp_time_s > dt ? rt_.ramp_time_s : dt;
      force_slew_N_s_ = std::fabs(rt_.force_N - force_set_N_) / tr;
    } else if (const OperatorParamInfo* info = find_operator_param(pending_id_)) {
      rt_.*(info->field) = pending_value_;
    }
  }

  // 1. Motor Error detection (§3.3.4: highest priority, from every state).
  if (state_ != State::kMotorError) {
    const bool reel_commanded =
        state_ == State::kReeling || state_ == State::kManualReel || in.display_reel_recent;
    const bool coasting = !reel_commanded && t < coast_until_s_;
    bool runaway = false;
    if (!in.encoder_stale && finite(in.omega_rad_s)) {
      const double reel_speed = -in.omega_rad_s;
      if (reel_commanded) {
        runaway = reel_speed > p_.supervisor.reel_overspeed_rad_s;
      } else if (coasting) {
        runaway = reel_speed > coast_limit_rad_s_ || reel_speed > p_.supervisor.reel_overspeed_rad_s;
      } else {
        runaway = reel_speed > p_.supervisor.motor_error_speed_rad_s;
      }
    }
    // The window is measured on the frame clock: the period that led to the
    // first runaway tick counts, so with a constant period this is the same
    // as summing periods, and skipped cycles do not stretch it.
    if (!runaway) {
      runaway_since_s_ = -1.0;
    } else if (runaway_since_s_ < 0.0) {
      runaway_since_s_ = t - dt;
    }
    if (runaway && t - runaway_since_s_ + kTimeEps_s >= p_.supervisor.motor_error_window_s) {
      faults_ |= kFaultMotorRunaway;
      set_state(State::kMotorError, t, ev);
    }
  }
  if (finite(in.omega_rad_s)) last_omega_rad_s_ = in.omega_rad_s;
  if (state_ == State::kMotorError) {
    reject(cmd, RejectReason::kMotorErrorLatched, t, ev);
    return decide(in);
  }

  // 1b. A device that stopped delivering, or a control period far longer
  // than nominal (the loop stalled): nothing measured can be trusted, so the
  // outputs go off on this very tick and the trial ends (DESIGN §9.6).
  // A device fault while the brake holds the person releases it first
  // (DESIGN §9.8; the motor is off), unless the loop itself stalled.
  if (in.tick_gap) faults_ |= kFaultLoopStall;
  if (in.device_fault) {
    faults_ |= kFaultBackend;
  } else {
    faults_ &= ~kFaultBackend;
  }
  if (in.tick_gap && state_ != State::kIdle) {
    set_state(State::kIdle, t, ev);
  } else if (in.device_fault && state_ != State::kIdle) {
    if (p_.profile == DeviceProfile::kGpt && brake_on(t) && p_.brake.release_time_s > 0.0) {
      if (!stop_pending_) begin_release(t, kReasonDeviceFault, ev);
      stop_pending_ = true;
      release_motor_off_ = true;
    } else if (!stop_pending_) {
      set_state(State::kIdle, t, ev);
    }
  }

  // 2. The operator command.
  const bool changed = handle_command(in, cmd, ev);

  // 3. Automatic transitions (skipped when the command changed the state).
  const GaitStatus& g = in.gait;
  const bool gpt_profile = p_.profile == DeviceProfile::kGpt;
  if (gpt_profile && !calibrating_) track_phase(g, t);
  if (bound_latch_ && (!g.r_on || g.ur_on)) bound_latch_ = false;  // the gait moved on
  if (!changed) {
    const bool gpt = gpt_profile;
    switch (state_) {
      case State::kNonResisting:
        if (stop_pending_) {
          if (!releasing_ || t + kTimeEps_s >= release_end_s_) set_state(State::kIdle, t, ev, kReasonReleaseDone);
        } else if (gpt && free_pull(in)) {
          faults_ |= kFaultFreePull;
          set_state(State::kIdle, t, ev, kReasonFreePull);
        } else if (gpt && g.link_ok && g.r_on && !g.ur_on && !bound_latch_ && !g.pattern_fault) {
          set_state(State::kResisting, t, ev);
        }
        break;
      case State::kResisting:
        if (!gpt) break;
        if (calibrating_) {
          // §2.3.1 run: only its own end, or a force above the limit, leaves it.
          if (in.tension_fresh && in.tension_N > p_.supervisor.max_force_N) {
            begin_release(t, kReasonCalibrationForce, ev);
            stop_pending_ = true;
          } else if (calibration_level(p_.calibration, t - calibration_start_s_) < 0) {
            begin_release(t, kReasonCalibrationDone, ev);
            stop_pending_ = true;
          }
          break;
        }
        if (episode_over(t)) {
          // A resisted stance is one single stance + one double support: no
          // gait, however it flickers, holds the brake longer (DESIGN §9.7).
          begin_release(t, kReasonEpisodeBound, ev);
          bound_latch_ = true;
        } else if (!g.link_ok || (!g.r_on && !g.ur_on)) {
          timer_entry_s_ = t;
          timer_entry_stamp_s_ = in.radio_stamp_s;
          set_state(State::kResistingTimer, t, ev);
        } else if (!g.r_on && g.ur_on) {
          set_state(State::kNonResisting, t, ev);  // the seed's end of a resisted step (§3.2)
        } else if (g.pattern_fault) {
          begin_release(t, kReasonSwitchPattern, ev);  // DESIGN §9.9
        } else if (phase_ == kPhaseSingle && t - phase_since_s_ + kTimeEps_s >= single_stance_bound_s()) {
          begin_release(t, kReasonSingleStanceBound, ev);  // DESIGN §9.7
          bound_latch_ = true;
        } else if (phase_ == kPhaseDouble && t - phase_since_s_ + kTimeEps_s >= double_support_bound_s()) {
          begin_release(t, kReasonDoubleSupportBound, ev);  // the person stopped (DESIGN §9.7)
        } else if (recoil(in)) {
          // The held cable pulls the person back, or is about to
          // (docs/safety.md): let go over supervisor.recoil_release_time_s,
          // by default brake.release_time_s like the stance bounds (a faster
          // release lets the stretched cable throw the spool out into slack,
          // which a later reel then meets late), and no new episode until
          // the gait moves on.
          begin_release(t, kReasonRecoil, ev, p_.supervisor.recoil_release_time_s);
          bound_latch_ = true;
        }
        break;
      case State::kResistingTimer: {
        const bool fresh = g.link_ok && in.radio_stamp_s > timer_entry_stamp_s_;
        if (episode_over(t)) {
          // The episode clock runs on through the Resisting Timer: a gait that
          // alternates Resisting and the timer cannot renew it.
          begin_release(t, kReasonEpisodeBound, ev);
          bound_latch_ = true;
        } else if (fresh && g.pattern_fault) {
          begin_release(t, kReasonSwitchPattern, ev);
        } else if (fresh && g.r_on) {
          set_state(State::kResisting, t, ev);  // brake was held: no ramp restart
        } else if (fresh && g.ur_on) {
          set_state(State::kNonResisting, t, ev);
        } else if (t - timer_entry_s_ + kTimeEps_s >= p_.supervisor.resisting_timer_s) {
          set_state(State::kNonResisting, t, ev);
          releasing_ = true;  // DESIGN §9.4: release smoothly over t_r
          release_time_s_ = rt_.ramp_time_s;
          release_end_s_ = t + rt_.ramp_time_s;
        }
        break;
      }
      case State::kReeling: {
        const double theta = in.theta_raw_rad - theta_zero_rad_;
        if (in.encoder_stale) {
          set_state(State::kIdle, t, ev);
        } else if (theta <= p_.supervisor.reel_done_angle_rad) {
          set_state(State::kIdle, t, ev);
        } else if (t - reel_start_s_ + kTimeEps_s >= p_.supervisor.reel_timeout_s) {
          faults_ |= kFaultReelTimeout;
          set_state(State::kIdle, t, ev);
        } else if (const std::uint32_t why = reel_tether_stop(in); why != kReasonNone) {
          faults_ |= kFaultTethered;  // DESIGN §9.10
          set_state(State::kIdle, t, ev, why);
        }
        break;
      }
      case State::kManualReel:
        if (in.encoder_stale) {
          set_state(State::kIdle, t, ev);
        } else if (const std::uint32_t why = reel_tether_stop(in); why != kReasonNone) {
          faults_ |= kFaultTethered;  // the same force bound as Reeling
          set_state(State::kIdle, t, ev, why);
        }
        break;
      default:
        break;
    }
  }

  // 4. Current (non-latched) faults.
  const bool gpt = p_.profile == DeviceProfile::kGpt;
  std::uint32_t live = 0;
  const bool gait_used = gpt && is_walking() && !calibrating_;  // the calibration run uses no gait
  if (gait_used && !in.gait.link_ok) live |= kFaultRadioStale;
  if (gait_used && in.gait.link_ok && !in.gait.r_on && !in.gait.ur_on) live |= kFaultSwitchImplausible;
  if (gait_used && in.gait.pattern_fault) live |= kFaultSwitchPattern;
  if (in.encoder_stale) live |= kFaultEncoderStale;
  if (!gpt && state_ == State::kResisting && in.sonar_stale) live |= kFaultSonarStale;
  constexpr std::uint32_t kLive =
      kFaultRadioStale | kFaultSwitchImplausible | kFaultEncoderStale | kFaultSonarStale | kFaultSwitchPattern;
  faults_ = (faults_ & ~kLive) | live;
  pattern_violations_ = in.gait.violations;
  suspect_switches_ = in.gait.suspect_switches;
  // The brake neither on, ramping ahead of a stance, nor in a resisting state.
  const bool brake_free =
      state_ != State::kResisting && state_ != State::kResistingTimer && !brake_on(t) && !in.brake_ahead;
  // The free phase begins on the first tick after the brake was last on.
  if (state_ != State::kNonResisting || !brake_free) {
    brake_free_since_s_ = t;
    free_pull_since_s_ = -1.0;
  }
  if (state_ != State::kResisting) recoil_peak_N_ = recoil_rise_N_ = -1.0;
  // The stop-ahead rule is armed by the shaft paying out at walking speed
  // while the brake is on or ramping ahead of a stance, and disarmed while
  // it is free.
  if (brake_free)
    recoil_armed_ = false;
  else if (!in.encoder_stale && finite(in.omega_rad_s) &&
           std::fabs(in.omega_rad_s) >= 2.0 * p_.supervisor.recoil_still_speed_rad_s)
    recoil_armed_ = true;
  return decide(in);
}

// [control thread] Debounced on the frame clock like the runaway window: the
// period that led to the first tick above the bound counts.
bool Supervisor::free_pull(const SupervisorInput& in) noexcept {
  const SupervisorParams& s = p_.supervisor;
  const double t = in.t_s;
  const bool settled = !brake_on(t) && t - brake_free_since_s_ + kTimeEps_s >= s.free_pull_settle_s;
  if (s.free_pull_N <= 0.0 || calibrating_ || !settled || !in.tension_fresh || !(in.tension_N > s.free_pull_N)) {
    free_pull_since_s_ = -1.0;
    return false;
  }
  if (free_pull_since_s_ < 0.0) free_pull_since_s_ = t - in.dt_s;
  return t - free_pull_since_s_ + kTimeEps_s >= s.free_pull_window_s;
}

// [control thread] With the shaft standing the cable's length is fixed, so a
// load cell falling from its peak is the pelvis moving back towards the
// device: the energy the person put into the stretched cable comes back to
// them. Any turn of the shaft (the brake slipping, the person walking on)
// starts the peak afresh; so does a stale load cell or encoder.
// The stop ahead of it: the pelvis's speed is the cable paid out (r·ω) plus
// the cable's stretch (its tension's rise over its stiffness), so a shaft
// slower than recoil_still_speed_rad_s with a load cell that has not risen
// recoil_still_rise_N within recoil_still_s is a person who has come to a
// stop against the brake; the next thing the stretched cable does is pull
// them back. It is armed once the shaft has paid out faster than twice that
// speed with the brake on (or ramping ahead of the stance): a person who
// walked into the stance, not one who starts to walk from standing (the
// first step creeps the shaft out just as slowly, and speeds up).
bool Supervisor::recoil(const SupervisorInput& in) noexcept {
  const SupervisorParams& s = p_.supervisor;
  const bool usable = s.recoil_drop_N > 0.0 && !calibrating_ && in.tension_fresh && finite(in.tension_N) &&
                      !in.encoder_stale && finite(in.omega_rad_s);
  const bool standing = usable && std::fabs(in.omega_rad_s) < s.recoil_speed_rad_s;
  const bool slow = usable && s.recoil_still_rise_N > 0.0 && std::fabs(in.omega_rad_s) < s.recoil_still_speed_rad_s;
  if (!standing) recoil_peak_N_ = -1.0;
  if (!slow) recoil_rise_N_ = -1.0;
  if (standing) {
    if (in.tension_N > recoil_peak_N_) recoil_peak_N_ = in.tension_N;
    if (recoil_peak_N_ - in.tension_N + 1e-9 >= s.recoil_drop_N) return true;
  }
  if (!slow || !recoil_armed_) return false;
  // The still window starts with the shaft slow and restarts with every rise
  // of recoil_still_rise_N.
  if (recoil_rise_N_ < 0.0 || in.tension_N >= recoil_rise_N_ + s.recoil_still_rise_N) {
    recoil_rise_N_ = in.tension_N;
    recoil_rise_s_ = in.t_s;
    return false;
  }
  return in.tension_N >= s.recoil_still_min_N && in.t_s - recoil_rise_s_ + kTimeEps_s >= s.recoil_still_s;
}

Decision Supervisor::decide(const SupervisorInput& in) noexcept {
  Decision d;
  d.state = state_;
  const bool gpt = p_.profile == DeviceProfile::kGpt;
  switch (state_) {
    case State::kIdle:
      break;
    case State::kNonResisting:
      d.motor = (in.encoder_stale || release_motor_off_) ? MotorMode::kOff : MotorMode::kFrictionComp;
      if (releasing_ && in.t_s < release_end_s_ + kTimeEps_s) {
        d.brake = BrakeMode::kRelease;
        d.release_time_s = release_time_s_;
      } else {
        releasing_ = false;
      }
      break;
    case State::kResisting:
    case State::kResistingTimer:
      d.brake = BrakeMode::kResist;
      if (gpt && calibrating_) {
        d.brake = BrakeMode::kSchedule;
        d.brake_current_A = calibration_current_A(p_.calibration, in.t_s - calibration_start_s_);
      }
      if (gpt) {
        d.motor = in.encoder_stale ? MotorMode::kOff : MotorMode::kFrictionComp;
      } else {
        d.motor = MotorMode::kHaptic;
        d.allow_reel = true;  // §2.4.2 reel strategy (display_reel limits it)
      }
      break;
    case State::kReeling:
    case State::kManualReel:
      d.motor = MotorMode::kReel;
      d.allow_reel = true;
      break;
    case State::kMotorError:
      d.brake = BrakeMode::kLock;
      break;
  }
  // Force setpoint: slews to the target while resisting; outside, follows it.
  if (d.brake == BrakeMode::kResist && !restart_ramp_) {
    const double step = force_slew_N_s_ * in.dt_s;
    if (force_set_N_ < rt_.force_N) {
      force_set_N_ = (rt_.force_N - force_set_N_ <= step) ? rt_.force_N : force_set_N_ + step;
    } else if (force_set_N_ > rt_.force_N) {
      force_set_N_ = (force_set_N_ - rt_.force_N <= step) ? rt_.force_N : force_set_N_ - step;
    }
  } else {
    force_set_N_ = rt_.force_N;
  }
  d.force_N = force_set_N_;
  // Gentle start (DESIGN §9.8): the k-th resisted step gets k/N of the force.
  const int n_gentle = p_.supervisor.gentle_start_steps;
  if (gpt && d.brake == BrakeMode::kResist && resisted_steps_ < n_gentle) {
    d.force_N *= static_cast<double>(resisted_steps_ > 0 ? resisted_steps_ : 1) / static_cast<double>(n_gentle);
  }
  d.restart_ramp = restart_ramp_ && d.brake == BrakeMode::kResist;
  if (d.brake == BrakeMode::kResist || d.brake == BrakeMode::kSchedule) restart_ramp_ = false;
  return d;
}

void Supervisor::on_non_finite(double t_s, EventSink& ev) noexcept {
  faults_ |= kFaultNonFinite;
  if (state_ != State::kMotorError) set_state(State::kIdle, t_s, ev);
}

void Supervisor::publish_faults(double t_s, EventSink& ev) noexcept {
  const std::uint32_t raised = faults_ & ~published_faults_;
  const std::uint32_t cleared = published_faults_ & ~faults_;
  if (raised) {
    // A switch-pattern fault says which rule and which switches (types.hpp, Event).
    const bool pattern = (raised & kFaultSwitchPattern) != 0;
    ev.push(Event{EventKind::kFaultRaised, t_s, Side::kResisted, pattern ? pattern_violations_ : std::uint8_t{0}, 0,
                  pattern ? suspect_switches_ : 0u, raised});
  }
  if (cleared) ev.push(Event{EventKind::kFaultCleared, t_s, Side::kResisted, 0, 0, 0, cleared});
  published_faults_ = faults_;
}

}  // namespace gpt::core
