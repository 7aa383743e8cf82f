// controller.cpp — composes the control core (DESIGN §3):
//   GaitDetector → VelocityEstimator → Supervisor (Fig. 3.6) → brake/motor laws
//   (eqs. 3.3.1, 3.3.2, 2.3.1/2.3.2, 2.3.4, 2.4.1, §2.5 haptics) → SafetyStage.
#include "gpt/core/controller.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "gpt/core/brake_controller.hpp"
#include "gpt/core/event_sink.hpp"
#include "gpt/core/force_loop.hpp"
#include "gpt/core/gait_detector.hpp"
#include "gpt/core/gait_predictor.hpp"
#include "gpt/core/haptics.hpp"
#include "gpt/core/motor_controller.hpp"
#include "gpt/core/params_fields.hpp"
#include "gpt/core/safety_stage.hpp"
#include "gpt/core/supervisor.hpp"
#include "gpt/core/velocity_estimator.hpp"

namespace gpt::core {

namespace {

constexpr double kTwoPi = 6.283185307179586476925;
/// Force display: sonar speed low-pass cut-off (25 Hz samples, 0.01 m steps).
constexpr double kSonarSpeedCutoff_Hz = 5.0;

bool fin(double x) { return std::isfinite(x); }

/// Walks the field list (gpt/core/params_fields.hpp) and throws at the
/// first field outside its bound, naming its key path.
struct ParamCheck : KeyPath {
  [[noreturn]] void fail(const char* k, const std::string& what) const {
    throw std::invalid_argument("gpt::core::Params: " + key(k) + " " + what);
  }
  static std::string interval(const Bound& b) {
    return std::string(b.lo_open ? "(" : "[") + fmt_num(b.lo) + ", " + fmt_num(b.hi) + (b.hi_open ? ")" : "]");
  }
  static std::string fmt_num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
  }
  void real(const char* key, double v, const Bound& b, const char* unit, const char*) const {
    if (!b.contains(v)) fail(key, "must be finite and in " + interval(b) + " " + unit);
  }
  void integer(const char* key, int v, const Bound& b, const char* unit, const char*) const {
    if (!b.contains(static_cast<double>(v))) fail(key, "must be in " + interval(b) + " " + unit);
  }
  void flag(const char*, bool, const char*) const {}
  template <class E, std::size_t N>
  void choice(const char* key, E v, const std::array<const char*, N>&, const char*) const {
    if (static_cast<std::size_t>(v) >= N) fail(key, "unknown");
  }
};

void validate(const Params& p) {
  if (p.profile != DeviceProfile::kGpt && p.profile != DeviceProfile::kForceDisplay)
    throw std::invalid_argument("gpt::core::Params: profile must be gpt or force_display");
  ParamCheck check;
  visit_params(p, check);
  check_params_consistency(p, [](const char* section, const char* key, const char* msg) {
    throw std::invalid_argument(std::string("gpt::core::Params: ") + section + "." + key + " " + msg);
  });
}

}  // namespace

struct Controller::Impl {
  explicit Impl(const Params& p)
      : params(p),
        gait(p.gait.link_timeout_s, p.gait.plausible_strides, p.gait.check_plausibility, p.gait.dead_switch_strides),
        velocity(p.gait.link_timeout_s),
        supervisor(p),
        brake(p.brake, p.spool.radius_m),
        safety(p),
        floop(p),
        predictor(p.predict),
        predict_on(p.profile == DeviceProfile::kGpt && p.predict.enabled),
        options(p.profile == DeviceProfile::kGpt &&
                (p.force_loop.enabled || p.release_boost.torque_Nm > 0.0 || p.drag_comp.torque_Nm > 0.0)) {
    decays = IntervalHistory(p.predict.history_strides);
  }

  void reset() noexcept {
    gait.reset();
    velocity.reset();
    supervisor.reset();
    brake.reset();
    safety.reset();
    floop.reset();
    predictor.reset();
    ramp_on = false;
    early_on = false;
    onset_missed = false;
    shaping = Shaping::kNone;
    scale = 1.0;
    early_off = false;
    early_off_checked = false;
    brake_was_on = false;
    step_force_N = 0.0;
    decay_from_s = -1.0;
    decay_force_N = 0.0;
    decays.clear();
    decays_force_N = 0.0;
    release_due_s = -1.0;
    out = ControlOutput{};
    last_display_reel_s = -1e9;
    sonar_have = false;
    sonar_last_stamp_s = -1.0;
    sonar_last_m = 0.0;
    sonar_speed_m_s = 0.0;
    sonar_x0_m = 0.0;
    damper_v_m_s = 0.0;
    damper_accel_m_s2 = 0.0;
  }

  // [control thread] Sonar (force display): freshness and a low-passed speed.
  bool update_sonar(const SensorFrame& f) noexcept {
    const bool valid = fin(f.sonar_stamp_s) && f.sonar_stamp_s >= 0.0 && fin(f.sonar_m);
    if (valid && (!sonar_have || f.sonar_stamp_s > sonar_last_stamp_s)) {
      if (sonar_have) {
        const double span = f.sonar_stamp_s - sonar_last_stamp_s;
        const double raw = (f.sonar_m - sonar_last_m) / span;
        const double a = span / (span + 1.0 / (kTwoPi * kSonarSpeedCutoff_Hz));
        sonar_speed_m_s += a * (raw - sonar_speed_m_s);
      }
      sonar_have = true;
      sonar_last_stamp_s = f.sonar_stamp_s;
      sonar_last_m = f.sonar_m;
    }
    return sonar_have && fin(f.t_s) && (f.t_s - sonar_last_stamp_s) <= params.force_display.sonar_timeout_s;
  }

  // [control thread] Predictive gait timing (gpt/core/gait_predictor.hpp):
  // the brake acts ahead of Fig. 3.6's reactive switching (§3.3.4) by the
  // measured lags, never in a state where the reactive brake could not act.
  //   Early onset: walking NonResisting with Resisting armed (resist_armed(),
  //     the link up, no switch-pattern fault), the unresisted foot down
  //     (Roff·URon or Ron·URon: the phases Ron·URoff follows; once started
  //     it runs on through Roff·URoff), the prediction
  //     trusted, and the predicted start of Ron·URoff (the supervisor's next
  //     Resisting) within lead_on_s: the §3.3.3 ramp starts now at the next
  //     step's force. The supervisor's entry into Resisting then keeps the
  //     running ramp. If Resisting has not begun cancel_tol_s after its
  //     predicted time (the unresisted foot still down), or the conditions
  //     above fail, the early ramp is taken back: its force falls linearly
  //     to 0 over t_r (DESIGN §9.8: no release is a step); a Resisting that
  //     begins during the take-back brings the force back over t_r from
  //     there, without a 0 A gap.
  //   Early release: Resisting, the prediction trusted, the predicted
  //     resisted toe-off within lead_off_s: the brake goes off as at the
  //     seed's Roff·URon, for the rest of the step (a release is always the
  //     safe side: it is never taken back). A toe-off that has not come
  //     cancel_tol_s after its prediction restarts the history.
  // Everything else (untrusted, a late frame, data loss, faults, the Resisting Timer, the
  // releases of Stop, faults and the bounds) is the supervisor's decision.
  // Returns the LimitBit flags of the mode (kLimitPredictReactive,
  // kLimitPredictEarly).
  std::uint32_t predict(const GaitStatus& g, const Decision& d, Decision& e, double t, double dt,
                        double ramp_s, bool tension_fresh, double tension_N, double tension_stamp_s) noexcept {
    const PredictParams& q = params.predict;
    const State s = d.state;
    // The Resisting Timer counts as walking: Roff·URoff between a toe-off and
    // a late heel-strike detection (Table 3.2: 82 ms) is part of a fast
    // walker's every stride; the radio's health is link_ok's.
    const bool walking = s == State::kNonResisting || s == State::kResisting || s == State::kResistingTimer;
    const bool usable = walking && g.link_ok && !g.pattern_fault &&
                        (supervisor.faults() & (kFaultRadioStale | kFaultSwitchPattern | kFaultBackend)) == 0;
    predictor.update(t, g.r_on, g.ur_on, usable);
    // A frame older than max_frame_age_s (the link not yet lost, but the
    // switches not seen lately): no early action on this tick.
    // Each event on its own: a gait whose onset is predictable and whose
    // release is not (or the other way round) gets the early action it can.
    const bool fresh = usable && g.link_age_s <= q.max_frame_age_s;
    const bool trusted_on = fresh && predictor.onset_trusted();
    const bool trusted_off = fresh && predictor.release_trusted();
    bool early = false;
    // Early onset.
    bool on_now = false;
    // It starts with the unresisted foot down and runs on through Roff·URoff,
    // the gap between the unresisted toe-off and the late detection of the
    // resisted heel strike (Table 3.2: 82 ms) on a fast walker.
    if (s == State::kNonResisting && d.brake == BrakeMode::kOff && supervisor.resist_armed() && trusted_on &&
        (g.ur_on || (ramp_on && !g.r_on))) {
      const double tp = predictor.next_onset_s();
      if (tp >= 0.0 && t + 1e-9 >= tp - q.lead_on_s) {
        if (t <= tp + q.cancel_tol_s) {
          on_now = true;
        } else if (!onset_missed) {
          predictor.miss();  // the predicted Resisting did not come: an early ramp is taken back
          onset_missed = true;
        }
      }
    }
    if (on_now) {
      e.brake = BrakeMode::kResist;
      e.force_N = supervisor.next_resist_force_N();
      e.restart_ramp = !ramp_on;  // §3.3.3 ramp from 0 A on the first tick
      early = true;
      shaping = Shaping::kNone;
      scale = 1.0;
    } else if (s == State::kResisting && d.restart_ramp && ramp_on) {
      e.restart_ramp = false;  // Resisting entered: the early ramp runs on
    } else if (ramp_on && s == State::kNonResisting && d.brake == BrakeMode::kOff) {
      shaping = Shaping::kTakingBack;  // the force falls linearly over t_r (DESIGN §9.8)
    }
    // The take-back scales the early ramp's force down to 0 over t_r; a
    // Resisting that begins meanwhile scales it back up over t_r from where
    // it is (no 0 A gap, no step), the brake's ramp running on throughout.
    const double step = ramp_s > 0.0 ? dt / ramp_s : 1.0;
    if (shaping == Shaping::kTakingBack) {
      if (s == State::kNonResisting && d.brake == BrakeMode::kOff) {
        scale -= step;
        if (scale > 0.0) {
          e.brake = BrakeMode::kResist;
          e.force_N = supervisor.next_resist_force_N() * scale;
          e.restart_ramp = false;
          early = true;
        } else {
          shaping = Shaping::kNone;  // done: the brake is off (e = d)
          scale = 1.0;
        }
      } else if (s == State::kResisting && d.brake == BrakeMode::kResist) {
        shaping = Shaping::kResuming;  // from this tick on, below
      } else {
        shaping = Shaping::kNone;  // Stop, a fault, a release: the supervisor's decision alone
        scale = 1.0;
      }
    }
    if (shaping == Shaping::kResuming) {
      if (s == State::kResisting && d.brake == BrakeMode::kResist) {
        scale += step;
        if (scale >= 1.0) {
          scale = 1.0;
          shaping = Shaping::kNone;
        }
        e.force_N = d.force_N * scale;
        e.restart_ramp = false;
      } else {
        shaping = Shaping::kNone;
        scale = 1.0;
      }
    }
    if (s == State::kResisting) onset_missed = false;
    ramp_on = on_now;
    early_on = on_now || shaping == Shaping::kTakingBack;
    // Early release.
    if (s != State::kResisting && s != State::kResistingTimer) {
      early_off = false;
      early_off_checked = false;
    } else if (d.brake == BrakeMode::kResist) {
      if (!early_off && s == State::kResisting && trusted_off && !e.restart_ramp && g.r_on) {
        const double tp = predictor.next_release_s();
        if (tp >= 0.0 && t + 1e-9 >= tp - q.lead_off_s - extra_lead_s(e.force_N)) {
          early_off = true;
          early_off_checked = false;
          release_due_s = tp;
        }
      }
      if (early_off) {
        e.brake = BrakeMode::kOff;
        early = true;
        if (!early_off_checked && t > release_due_s + q.cancel_tol_s) {
          early_off_checked = true;
          if (g.r_on) predictor.miss();
        }
      }
    }
    if (q.max_extra_lead_s > 0.0) measure_decay(d, e, t, tension_fresh, tension_N, tension_stamp_s);
    std::uint32_t bits = trusted_on && trusted_off ? 0u : static_cast<std::uint32_t>(kLimitPredictReactive);
    if (early) bits |= kLimitPredictEarly;
    return bits;
  }

  // The tension's decay after each resisted step's release (the early
  // release's learned lead, predict.decay_allowance_s): the time from the
  // brake going off to the first fresh load-cell sample below
  // release_level_N; the median of the last history_strides steps. Only
  // with the learned lead on (predict.max_extra_lead_s > 0).
  static constexpr double kMaxDecay_s = 0.5;
  void measure_decay(const Decision& d, const Decision& e, double t, bool fresh, double T_N,
                     double stamp_s) noexcept {
    const bool on = e.brake == BrakeMode::kResist && e.force_N > 0.0;
    if (on) {
      step_force_N = std::max(step_force_N, e.force_N);
      decay_from_s = -1.0;
    } else if (brake_was_on && (d.state == State::kNonResisting || d.state == State::kResisting ||
                                d.state == State::kResistingTimer)) {
      decay_from_s = t;  // released in a walking state (a ramped release counts too; the median keeps one odd decay out)
      decay_force_N = step_force_N;
    }
    if (!on && brake_was_on) step_force_N = 0.0;
    brake_was_on = on;
    if (decay_from_s >= 0.0 && fresh && stamp_s > decay_from_s && T_N < params.predict.release_level_N) {
      const double x = stamp_s - decay_from_s;
      if (x <= kMaxDecay_s) {  // longer is not a decay (the person stopped pulling, a pause)
        if (decays.size() > 0 && std::abs(decay_force_N - decays_force_N) > 0.1 * decays_force_N) decays.clear();
        decays.push(x);
        decays_force_N = decay_force_N;
      }
      decay_from_s = -1.0;
    }
    if (decay_from_s >= 0.0 && t - decay_from_s > kMaxDecay_s) decay_from_s = -1.0;
  }
  /// The early release's lead beyond lead_off_s for a step at force_N.
  double extra_lead_s(double force_N) const noexcept {
    const PredictParams& q = params.predict;
    if (q.max_extra_lead_s <= 0.0 || decays.size() == 0 || !(decays_force_N > 0.0)) return 0.0;
    const double expected = decays.median() * std::max(0.0, force_N) / decays_force_N;
    return std::clamp(expected - q.decay_allowance_s, 0.0, q.max_extra_lead_s);
  }

  Params params;
  GaitDetector gait;
  VelocityEstimator velocity;
  Supervisor supervisor;
  BrakeController brake;
  SafetyStage safety;
  /// Controller options beyond the seed (gpt/core/force_loop.hpp); GPT only.
  ForceLoop floop;
  /// Predictive gait timing (gpt/core/gait_predictor.hpp); GPT only.
  GaitPredictor predictor;
  bool predict_on;
  bool ramp_on = false;            ///< the early onset ramp ran on the last tick
  bool early_on = false;           ///< ... or its take-back: the brake was on ahead of the state
  bool onset_missed = false;       ///< this step's predicted Resisting has been judged late
  /// What shapes the early ramp's force after its tick: nothing, its take-back
  /// (the predicted Resisting did not come), or its resumption (Resisting
  /// began during the take-back: the force comes back from where it is).
  enum class Shaping : std::uint8_t { kNone, kTakingBack, kResuming };
  Shaping shaping = Shaping::kNone;
  double scale = 1.0;              ///< share of the force during a take-back or its resumption
  bool early_off = false;          ///< this resisted step's brake was released early
  bool early_off_checked = false;  ///< ... and whether its toe-off came has been judged
  double release_due_s = -1.0;     ///< the predicted resisted toe-off of the early release
  bool brake_was_on = false;       ///< the brake resisted on the last tick (measure_decay)
  double step_force_N = 0.0;       ///< the running step's largest set force
  double decay_from_s = -1.0;      ///< the last release, awaiting the tension's decay (< 0: none)
  double decay_force_N = 0.0;      ///< ... and its step's set force
  IntervalHistory decays;          ///< measured decays (capacity predict.history_strides)
  double decays_force_N = 0.0;     ///< the set force the decays were measured at
  bool options;
  ControlOutput out{};
  double last_display_reel_s = -1e9;
  bool sonar_have = false;
  double sonar_last_stamp_s = -1.0;
  double sonar_last_m = 0.0;
  double sonar_speed_m_s = 0.0;
  /// Sonar reading when Start was accepted: θ is zeroed at Start (§3.3.4),
  /// so eq. 2.4.1 compares θ with the distance moved since then.
  double sonar_x0_m = 0.0;
  /// Virtual damper (§2.5.2): cable speed ω·r through a first-order low-pass
  /// of force_display.damper_filter_s, and its rate of change.
  double damper_v_m_s = 0.0;
  double damper_accel_m_s2 = 0.0;
};

Controller::Controller(const Params& p) {
  validate(p);
  impl_ = new Impl(p);
  impl_->reset();
}

Controller::~Controller() { delete impl_; }

void Controller::reset() noexcept { impl_->reset(); }

// [control thread]
const ControlOutput& Controller::step(const SensorFrame& frame, const OperatorCommand& cmd, double dt_s) noexcept {
  Impl& m = *impl_;
  const Params& p = m.params;
  ControlOutput& out = m.out;
  out.n_events = 0;
  out.events_dropped = 0;
  out.limits = 0;
  EventSink ev(out);

  // Non-finite time or period: nothing can be trusted this tick.
  if (!fin(frame.t_s) || !fin(dt_s) || !(dt_s > 0.0)) {
    const double t = fin(frame.t_s) ? frame.t_s : 0.0;
    m.supervisor.reject(cmd, m.supervisor.state() == State::kMotorError ? RejectReason::kMotorErrorLatched
                                                                        : RejectReason::kNotFinite,
                        t, ev);
    m.supervisor.on_non_finite(t, ev);
    const bool lock = m.supervisor.state() == State::kMotorError;
    const double b = lock ? m.brake.lock() : m.brake.off();
    const SafetyResult r = m.safety.apply(SafetyRequest{b, 0.0, false, lock}, 0.0);
    out.brake_current_A = r.brake_A;
    out.motor_current_A = r.motor_A;
    out.limits = r.limits | kLimitNonFinite;
    out.state = m.supervisor.state();
    out.force_des_N = 0.0;
    out.brake_torque_des_Nm = m.brake.torque_des_Nm();
    out.motor_torque_des_Nm = 0.0;
    m.supervisor.publish_faults(t, ev);
    out.faults = m.supervisor.faults();
    return out;
  }

  const double t = frame.t_s;
  const double theta_raw =
      static_cast<double>(frame.encoder_counts) * kTwoPi / static_cast<double>(p.spool.encoder_counts_per_rev);
  const GaitStatus& g = m.gait.update(frame, ev);
  m.velocity.update(theta_raw, frame.encoder_stamp_s, t, dt_s);
  const bool display = p.profile == DeviceProfile::kForceDisplay;
  const bool sonar_fresh = display ? m.update_sonar(frame) : false;

  SupervisorInput in;
  in.t_s = t;
  in.dt_s = dt_s;
  in.gait = g;
  in.radio_stamp_s = m.gait.last_stamp_s();
  in.theta_raw_rad = theta_raw;
  in.omega_rad_s = m.velocity.omega_rad_s();
  in.encoder_stale = m.velocity.stale();
  in.sonar_stale = !sonar_fresh;
  // Force display: the reel counts as commanded for supervisor.reel_coast_s
  // after its last tick, as after a GPT reel (the unpowered spool coasts in
  // the reel direction; with the motor alone on the shaft, Fig. 2.3c, the
  // coast lasts longer than with the brake's friction), for Motor Error detection.
  in.display_reel_recent = (t - m.last_display_reel_s) <= p.supervisor.reel_coast_s;
  in.device_fault = (frame.backend_flags & kBackendDeviceFault) != 0;
  in.tick_gap = dt_s > p.supervisor.max_tick_gap_s;
  // The load cell (§2.2.2) where the rig has one: only a finite, fresh sample counts.
  in.tension_fresh = fin(frame.load_cell_N) && fin(frame.load_cell_stamp_s) && frame.load_cell_stamp_s >= 0.0 &&
                     t - frame.load_cell_stamp_s <= p.supervisor.load_cell_timeout_s;
  in.tension_N = in.tension_fresh ? frame.load_cell_N : 0.0;
  in.brake_ahead = m.early_on;
  const State state_before = m.supervisor.state();
  const Decision d = m.supervisor.step(in, cmd, ev);
  if (display && cmd.kind == CommandKind::kStart && state_before == State::kIdle && d.state != State::kIdle) {
    m.sonar_x0_m = m.sonar_have ? m.sonar_last_m : 0.0;
  }
  const OperatorSettings& rt = m.supervisor.runtime();
  // Predictive gait timing: `e` is the decision the brake and motor laws act
  // on; without the option it is the supervisor's exactly.
  Decision e = d;
  std::uint32_t predict_bits = 0;
  if (m.predict_on)
    predict_bits = m.predict(g, d, e, t, dt_s, rt.ramp_time_s, in.tension_fresh, in.tension_N,
                             in.tension_fresh ? frame.load_cell_stamp_s : -1.0);
  const double theta = theta_raw - m.supervisor.theta_zero_rad();
  const double omega = m.velocity.omega_rad_s();
  if (display) {
    // §2.5.2 damper speed. The brake's field lags its current by tens of
    // milliseconds while the cable-shaft mode is a few milliseconds fast, so
    // F = c·ω·r on the raw speed chatters (the shaft sticks and slips); the
    // low-pass makes the force follow the user's speed instead.
    const double v_raw = omega * p.spool.radius_m;
    const double tau = p.force_display.damper_filter_s;
    const double a = tau > 0.0 ? dt_s / (dt_s + tau) : 1.0;
    const double v_new = m.damper_v_m_s + a * (v_raw - m.damper_v_m_s);
    m.damper_accel_m_s2 = (v_new - m.damper_v_m_s) / dt_s;
    m.damper_v_m_s = v_new;
  }

  // Force display reel strategy first (§2.4.2): while the motor reels the
  // slack cable in, the brake is off (it would fight the reel).
  // Fig. 2.3c: an actuator off the shaft gets no current (§2.5.1: alone,
  // the brake is "not activated at all" in free space and cannot reel; the
  // motor alone displays free space only, command_check refuses the rest).
  const bool motor_coupled = !display || p.force_display.actuators != Actuators::kBrakeOnly;
  const bool brake_coupled = !display || p.force_display.actuators != Actuators::kMotorOnly;
  DisplayReelOutput display_reel_out{};
  if (d.motor == MotorMode::kHaptic && motor_coupled) {
    DisplayReelInput ri;
    ri.theta_rad = theta;
    ri.omega_rad_s = omega;
    ri.x_m = m.sonar_last_m - m.sonar_x0_m;  // eq. 2.4.1 x, from where the hand was at Start
    ri.v_m_s = m.sonar_speed_m_s;
    ri.sonar_fresh = sonar_fresh && !in.encoder_stale;
    display_reel_out = display_reel(p.force_display, p.spool.radius_m, ri);
  }

  // Options beyond the seed (gpt/core/force_loop.hpp): off in the defaults,
  // where the laws below are the seed's exactly.
  ForceLoopOutput fl{};
  if (m.options) {
    ForceLoopInput fi;
    fi.t_s = t;
    fi.dt_s = dt_s;
    fi.resist = e.brake == BrakeMode::kResist;
    fi.restart_ramp = e.restart_ramp;
    fi.friction_comp = e.motor == MotorMode::kFrictionComp;
    std::uint32_t unused = 0;  // the brake law below reports the clamp
    fi.force_N = m.safety.clamp_force(e.force_N, unused);
    fi.min_force_N = m.supervisor.min_force_N();
    fi.torque_des_Nm =
        brake_torque_for_force_Nm(fi.force_N, p.spool.radius_m, rt.walking_angle_comp, rt.walking_angle_rad);
    fi.ramp_time_s = rt.ramp_time_s;
    fi.seed_comp_Nm = friction_comp_torque_Nm(rt.friction_comp_Nm);
    fi.tension_fresh = in.tension_fresh;
    fi.tension_N = in.tension_N;
    fi.tension_stamp_s = in.tension_fresh ? frame.load_cell_stamp_s : -1.0;
    fi.omega_rad_s = omega;
    fi.accel_rad_s2 = m.velocity.accel_rad_s2();
    fi.cos_alpha = std::cos(rt.walking_angle_rad);
    fl = m.floop.step(fi);
  }

  // Brake law.
  std::uint32_t limits = 0;
  double force_N = 0.0;
  double brake_A = 0.0;
  double motor_torque_Nm = 0.0;
  bool allow_reel = false;
  HapticOutput haptic{};
  if (e.restart_ramp) m.brake.restart_ramp();
  switch (e.brake) {
    case BrakeMode::kOff: brake_A = m.brake.off(); break;
    case BrakeMode::kLock: brake_A = m.brake.lock(); break;
    case BrakeMode::kRelease: brake_A = m.brake.release(e.release_time_s, dt_s); break;
    case BrakeMode::kSchedule: brake_A = m.brake.hold(e.brake_current_A); break;  // §2.3.1 run
    case BrakeMode::kResist: {
      if (display_reel_out.reeling) {
        brake_A = m.brake.off();  // re-arms the onset ramp for the next pull
        break;
      }
      BranchHint hint = BranchHint::kByDemand;
      double demand_N = e.force_N;
      if (display) {
        HapticInput hi;
        hi.kind = m.supervisor.haptic();
        hi.force_N = e.force_N;
        hi.stiffness_N_m = m.supervisor.stiffness_N_m();
        hi.damping_Ns_m = m.supervisor.damping_Ns_m();
        hi.x_m = theta * p.spool.radius_m;  // x from θ·r (§2.2.3: cable rigid, r constant)
        hi.x0_m = 0.0;                      // θ zeroed at Start
        hi.v_m_s = omega * p.spool.radius_m;
        hi.accel_rad_s2 = m.velocity.accel_rad_s2();
        if (hi.kind == HapticKind::kDamper) {
          hi.v_m_s = m.damper_v_m_s;
          hi.accel_rad_s2 = m.damper_accel_m_s2 / p.spool.radius_m;
        }
        hi.free_space_comp_Nm = p.force_display.free_space_comp_Nm;
        haptic = haptic_element(hi);
        demand_N = haptic.force_N;
        hint = haptic.branch;
      }
      force_N = m.safety.clamp_force(demand_N, limits);
      if (!brake_coupled) {
        force_N = 0.0;
        brake_A = m.brake.off();
        break;
      }
      if (m.options && p.force_loop.enabled) {
        brake_A = m.brake.resist_current(fl.brake_current_A,
                                         brake_torque_for_force_Nm(force_N, p.spool.radius_m, rt.walking_angle_comp,
                                                                   rt.walking_angle_rad));
      } else {
        brake_A = m.brake.resist(force_N, rt.ramp_time_s, dt_s, rt.walking_angle_rad, hint, rt.walking_angle_comp);
      }
      break;
    }
  }

  // Motor law.
  switch (e.motor) {
    case MotorMode::kOff: break;
    case MotorMode::kFrictionComp:
      motor_torque_Nm = m.options ? fl.motor_torque_Nm : friction_comp_torque_Nm(rt.friction_comp_Nm);
      break;
    case MotorMode::kReel:
      motor_torque_Nm = reel_torque_Nm(rt.reel_tau0_Nm, p.motor.reel_gain_Nms, rt.reel_speed_rad_s, omega);
      allow_reel = true;
      break;
    case MotorMode::kHaptic:
      if (display_reel_out.reeling) {
        motor_torque_Nm = display_reel_out.torque_Nm;
        allow_reel = true;
        m.last_display_reel_s = t;
      } else {
        motor_torque_Nm = haptic.motor_torque_Nm;
      }
      break;
  }
  if (!motor_coupled) {
    motor_torque_Nm = 0.0;
    allow_reel = false;
  }
  const double motor_A = motor_current_for_torque_A(motor_torque_Nm, p.motor.kt_Nm_A);

  SafetyResult r = m.safety.apply(SafetyRequest{brake_A, motor_A, allow_reel && d.allow_reel,
                                                d.brake == BrakeMode::kLock},
                                  dt_s);
  limits |= r.limits;
  if (r.non_finite || (limits & kLimitNonFinite)) {
    m.supervisor.on_non_finite(t, ev);
    const bool lock = m.supervisor.state() == State::kMotorError;
    const double b = lock ? m.brake.lock() : m.brake.off();
    r = m.safety.apply(SafetyRequest{b, 0.0, false, lock}, 0.0);
    limits |= r.limits | kLimitNonFinite;
    force_N = 0.0;
    motor_torque_Nm = 0.0;
  }

  out.brake_current_A = r.brake_A;
  out.motor_current_A = r.motor_A;
  out.state = m.supervisor.state();
  out.force_des_N = (e.brake == BrakeMode::kResist && out.state == d.state) ? force_N : 0.0;
  out.brake_torque_des_Nm = m.brake.torque_des_Nm();
  out.motor_torque_des_Nm = motor_torque_Nm;
  out.theta_rad = theta;
  out.omega_rad_s = omega;
  out.gait = g;
  out.limits = limits | predict_bits;
  out.switches = frame.switches;
  m.supervisor.publish_faults(t, ev);
  out.faults = m.supervisor.faults();
  return out;
}

ActuatorCommand Controller::actuator_command() const noexcept {
  return ActuatorCommand{impl_->out.brake_current_A, impl_->out.motor_current_A};
}

State Controller::state() const noexcept { return impl_->supervisor.state(); }
const Params& Controller::params() const noexcept { return impl_->params; }
std::int32_t Controller::trial_subject() const noexcept { return impl_->supervisor.subject(); }

HapticKind Controller::haptic() const noexcept { return impl_->supervisor.haptic(); }

OperatorSettings Controller::operator_settings() const noexcept { return impl_->supervisor.runtime(); }
double Controller::min_force_N() const noexcept { return impl_->supervisor.min_force_N(); }
bool Controller::calibrating() const noexcept { return impl_->supervisor.calibrating(); }

}  // namespace gpt::core
