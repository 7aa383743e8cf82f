// supervisor.cpp — the Fig. 3.6 state machine (§3.3.4); see gpt/core/supervisor.hpp.
#include "gpt/core/supervisor.hpp"

#include <cmath>

#include "gpt/core/command_check.hpp"

namespace gpt::core {

namespace {
bool finite(double x) noexcept { return std::isfinite(x); }
constexpr double kTimeEps_s = 1e-9;
}  // namespace

Supervisor::Supervisor(const Params& p) noexcept : p_(p) { reset(); }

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
}

bool Supervisor::is_walking() const noexcept {
  return state_ == State::kNonResisting || state_ == State::kResisting ||
         state_ == State::kResistingTimer;
}

void Supervisor::set_state(State s, double t_s, EventSink& ev) noexcept {
  if (s == state_) return;
  ev.push(Event{EventKind::kStateChanged, t_s, Side::kResisted, static_cast<std::uint8_t>(state_),
                static_cast<std::uint8_t>(s), 0, 0});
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
  if (s == State::kResisting && from != State::kResistingTimer) restart_ramp_ = true;  // §3.3.3
  if (s != State::kNonResisting) releasing_ = false;
  if (s == State::kIdle || s == State::kReeling || s == State::kManualReel || s == State::kMotorError) {
    releasing_ = false;
  }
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
      faults_ &= ~(kFaultReelTimeout | kFaultLoopStall);
      set_state(display ? State::kResisting : State::kNonResisting, t, ev);
      if (display) restart_ramp_ = true;
      break;
    }
    case CommandKind::kStop:
    case CommandKind::kManualReelStop:
      set_state(State::kIdle, t, ev);
      break;
    case CommandKind::kReel:
      reel_start_s_ = t;
      faults_ &= ~kFaultReelTimeout;
      set_state(State::kReeling, t, ev);
      break;
    case CommandKind::kManualReelStart:
      set_state(State::kManualReel, t, ev);
      break;
    case CommandKind::kSetParam:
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
  if (in.tick_gap) faults_ |= kFaultLoopStall;
  if (in.device_fault) {
    faults_ |= kFaultBackend;
  } else {
    faults_ &= ~kFaultBackend;
  }
  if ((in.tick_gap || in.device_fault) && state_ != State::kIdle) set_state(State::kIdle, t, ev);

  // 2. The operator command.
  const bool changed = handle_command(in, cmd, ev);

  // 3. Automatic transitions (skipped when the command changed the state).
  if (!changed) {
    const GaitStatus& g = in.gait;
    const bool gpt = p_.profile == DeviceProfile::kGpt;
    switch (state_) {
      case State::kNonResisting:
        if (gpt && g.link_ok && g.r_on && !g.ur_on) set_state(State::kResisting, t, ev);
        break;
      case State::kResisting:
        if (!gpt) break;
        if (!g.link_ok || (!g.r_on && !g.ur_on)) {
          timer_entry_s_ = t;
          timer_entry_stamp_s_ = in.radio_stamp_s;
          set_state(State::kResistingTimer, t, ev);
        } else if (!g.r_on && g.ur_on) {
          set_state(State::kNonResisting, t, ev);
        }
        break;
      case State::kResistingTimer: {
        const bool fresh = g.link_ok && in.radio_stamp_s > timer_entry_stamp_s_;
        if (fresh && g.r_on) {
          set_state(State::kResisting, t, ev);  // brake was held: no ramp restart
        } else if (fresh && g.ur_on) {
          set_state(State::kNonResisting, t, ev);
        } else if (t - timer_entry_s_ + kTimeEps_s >= p_.supervisor.resisting_timer_s) {
          set_state(State::kNonResisting, t, ev);
          releasing_ = true;  // DESIGN §9.4: release smoothly over t_r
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
        }
        break;
      }
      case State::kManualReel:
        if (in.encoder_stale) set_state(State::kIdle, t, ev);
        break;
      default:
        break;
    }
  }

  // 4. Current (non-latched) faults.
  const bool gpt = p_.profile == DeviceProfile::kGpt;
  std::uint32_t live = 0;
  if (gpt && is_walking() && !in.gait.link_ok) live |= kFaultRadioStale;
  if (gpt && is_walking() && in.gait.link_ok && !in.gait.r_on && !in.gait.ur_on) live |= kFaultSwitchImplausible;
  if (in.encoder_stale) live |= kFaultEncoderStale;
  if (!gpt && state_ == State::kResisting && in.sonar_stale) live |= kFaultSonarStale;
  constexpr std::uint32_t kLive =
      kFaultRadioStale | kFaultSwitchImplausible | kFaultEncoderStale | kFaultSonarStale;
  faults_ = (faults_ & ~kLive) | live;
  return decide(in);
}

Decision Supervisor::decide(const SupervisorInput& in) noexcept {
  Decision d;
  d.state = state_;
  const bool gpt = p_.profile == DeviceProfile::kGpt;
  switch (state_) {
    case State::kIdle:
      break;
    case State::kNonResisting:
      d.motor = in.encoder_stale ? MotorMode::kOff : MotorMode::kFrictionComp;
      if (releasing_ && in.t_s < release_end_s_ + kTimeEps_s) {
        d.brake = BrakeMode::kRelease;
      } else {
        releasing_ = false;
      }
      break;
    case State::kResisting:
    case State::kResistingTimer:
      d.brake = BrakeMode::kResist;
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
  d.restart_ramp = restart_ramp_ && d.brake == BrakeMode::kResist;
  if (d.brake == BrakeMode::kResist) restart_ramp_ = false;
  return d;
}

void Supervisor::on_non_finite(double t_s, EventSink& ev) noexcept {
  faults_ |= kFaultNonFinite;
  if (state_ != State::kMotorError) set_state(State::kIdle, t_s, ev);
}

void Supervisor::publish_faults(double t_s, EventSink& ev) noexcept {
  const std::uint32_t raised = faults_ & ~published_faults_;
  const std::uint32_t cleared = published_faults_ & ~faults_;
  if (raised) ev.push(Event{EventKind::kFaultRaised, t_s, Side::kResisted, 0, 0, 0, raised});
  if (cleared) ev.push(Event{EventKind::kFaultCleared, t_s, Side::kResisted, 0, 0, 0, cleared});
  published_faults_ = faults_;
}

}  // namespace gpt::core
