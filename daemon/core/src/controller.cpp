// controller.cpp — composes the control core (DESIGN §3):
//   GaitDetector → VelocityEstimator → Supervisor (Fig. 3.6) → brake/motor laws
//   (eqs. 3.3.1, 3.3.2, 2.3.1/2.3.2, 2.3.4, 2.4.1, §2.5 haptics) → SafetyStage.
#include "gpt/core/controller.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "gpt/core/brake_controller.hpp"
#include "gpt/core/event_sink.hpp"
#include "gpt/core/gait_detector.hpp"
#include "gpt/core/haptics.hpp"
#include "gpt/core/motor_controller.hpp"
#include "gpt/core/safety_stage.hpp"
#include "gpt/core/supervisor.hpp"
#include "gpt/core/velocity_estimator.hpp"

namespace gpt::core {

namespace {

constexpr double kTwoPi = 6.283185307179586476925;
/// Force display: the reel counts as commanded for this long after the last
/// reel tick (the shaft coasts in the reel direction), for Motor Error detection.
constexpr double kDisplayReelGrace_s = 0.1;
/// Force display: sonar speed low-pass cut-off (25 Hz samples, 0.01 m steps).
constexpr double kSonarSpeedCutoff_Hz = 5.0;

void require(bool ok, const char* field, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("gpt::core::Params: ") + field + " " + what);
}
bool fin(double x) { return std::isfinite(x); }

void validate(const Params& p) {
  require(p.profile == DeviceProfile::kGpt || p.profile == DeviceProfile::kForceDisplay, "profile",
          "must be gpt or force_display");
  require(fin(p.control_rate_Hz) && p.control_rate_Hz > 0, "control_rate_Hz", "must be finite and > 0");
  require(fin(p.spool.radius_m) && p.spool.radius_m > 0, "spool.radius_m", "must be finite and > 0");
  require(p.spool.encoder_counts_per_rev > 0, "spool.encoder_counts_per_rev", "must be > 0");
  require(p.brake.model == BrakeModel::kGptPower || p.brake.model == BrakeModel::kForceDisplayHysteresis,
          "brake.model", "unknown");
  const PowerModel* models[] = {&p.brake.gpt, &p.brake.rising, &p.brake.falling};
  for (const PowerModel* m : models) {
    require(fin(m->c0_A) && fin(m->c1_A) && fin(m->c2_A) && fin(m->c3_A), "brake.{gpt,rising,falling}",
            "coefficients must be finite");
  }
  require(fin(p.brake.max_torque_Nm) && p.brake.max_torque_Nm > 0, "brake.max_torque_Nm", "must be > 0");
  require(fin(p.brake.max_current_A) && p.brake.max_current_A > 0, "brake.max_current_A", "must be > 0");
  require(fin(p.brake.ramp_time_s) && p.brake.ramp_time_s >= 0 && p.brake.ramp_time_s <= ParamBounds::kRampMax_s,
          "brake.ramp_time_s", "must be in [0, 0.5] s");
  require(fin(p.brake.lock_torque_Nm) && p.brake.lock_torque_Nm > 0 &&
              p.brake.lock_torque_Nm <= p.brake.max_torque_Nm,
          "brake.lock_torque_Nm", "must be in (0, brake.max_torque_Nm]");
  require(fin(p.brake.rate_limit_A_s) && p.brake.rate_limit_A_s > 0, "brake.rate_limit_A_s", "must be > 0");
  require(fin(p.motor.kt_Nm_A) && p.motor.kt_Nm_A > 0, "motor.kt_Nm_A", "must be > 0");
  require(fin(p.motor.max_current_A) && p.motor.max_current_A > 0, "motor.max_current_A", "must be > 0");
  require(fin(p.motor.friction_comp_Nm) && p.motor.friction_comp_Nm >= 0 &&
              p.motor.friction_comp_Nm <= ParamBounds::kFrictionCompMax_Nm,
          "motor.friction_comp_Nm", "must be in [0, 0.15] N·m");
  require(fin(p.motor.reel_tau0_Nm) && p.motor.reel_tau0_Nm >= 0 && p.motor.reel_tau0_Nm <= ParamBounds::kTau0Max_Nm,
          "motor.reel_tau0_Nm", "must be in [0, 0.3] N·m");
  require(fin(p.motor.reel_gain_Nms) && p.motor.reel_gain_Nms >= 0, "motor.reel_gain_Nms", "must be >= 0");
  require(fin(p.motor.reel_speed_rad_s) && p.motor.reel_speed_rad_s >= ParamBounds::kReelSpeedMin_rad_s &&
              p.motor.reel_speed_rad_s <= ParamBounds::kReelSpeedMax_rad_s,
          "motor.reel_speed_rad_s", "must be in [1, 60] rad/s");
  require(fin(p.motor.rate_limit_A_s) && p.motor.rate_limit_A_s > 0, "motor.rate_limit_A_s", "must be > 0");
  require(fin(p.gait.link_timeout_s) && p.gait.link_timeout_s > 0, "gait.link_timeout_s", "must be > 0");
  const auto& s = p.supervisor;
  require(fin(s.resisting_timer_s) && s.resisting_timer_s >= 0, "supervisor.resisting_timer_s", "must be >= 0");
  require(fin(s.motor_error_speed_rad_s) && s.motor_error_speed_rad_s > 0, "supervisor.motor_error_speed_rad_s",
          "must be > 0");
  require(fin(s.motor_error_window_s) && s.motor_error_window_s >= 0, "supervisor.motor_error_window_s",
          "must be >= 0");
  require(fin(s.reel_overspeed_rad_s) && s.reel_overspeed_rad_s > p.motor.reel_speed_rad_s,
          "supervisor.reel_overspeed_rad_s", "must be > motor.reel_speed_rad_s");
  require(fin(s.reel_done_angle_rad) && s.reel_done_angle_rad >= 0, "supervisor.reel_done_angle_rad",
          "must be >= 0");
  require(fin(s.reel_timeout_s) && s.reel_timeout_s > 0, "supervisor.reel_timeout_s", "must be > 0");
  require(fin(s.max_force_N) && s.max_force_N > 0, "supervisor.max_force_N", "must be > 0");
  const auto& f = p.force_display;
  require(fin(f.reel_threshold_rad) && f.reel_threshold_rad >= 0, "force_display.reel_threshold_rad", "must be >= 0");
  require(fin(f.free_space_comp_Nm) && f.free_space_comp_Nm >= 0, "force_display.free_space_comp_Nm",
          "must be >= 0");
  require(fin(f.sonar_timeout_s) && f.sonar_timeout_s > 0, "force_display.sonar_timeout_s", "must be > 0");
  require(fin(f.reel_kp_1_s2) && f.reel_kp_1_s2 >= 0, "force_display.reel_kp_1_s2", "must be >= 0");
  require(fin(f.reel_kd_1_s) && f.reel_kd_1_s >= 0, "force_display.reel_kd_1_s", "must be >= 0");
  require(fin(f.inertia_kgm2) && f.inertia_kgm2 > 0, "force_display.inertia_kgm2", "must be > 0");
  require(fin(f.damping_Nms) && f.damping_Nms >= 0, "force_display.damping_Nms", "must be >= 0");
  require(fin(f.friction_Nm) && f.friction_Nm >= 0, "force_display.friction_Nm", "must be >= 0");
}

}  // namespace

struct Controller::Impl {
  explicit Impl(const Params& p)
      : params(p),
        gait(p.gait.link_timeout_s),
        velocity(p.gait.link_timeout_s),
        supervisor(p),
        brake(p.brake, p.spool.radius_m),
        safety(p) {}

  void reset() noexcept {
    gait.reset();
    velocity.reset();
    supervisor.reset();
    brake.reset();
    safety.reset();
    out = ControlOutput{};
    last_display_reel_s = -1e9;
    sonar_have = false;
    sonar_last_stamp_s = -1.0;
    sonar_last_m = 0.0;
    sonar_speed_m_s = 0.0;
    sonar_x0_m = 0.0;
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

  Params params;
  GaitDetector gait;
  VelocityEstimator velocity;
  Supervisor supervisor;
  BrakeController brake;
  SafetyStage safety;
  ControlOutput out{};
  double last_display_reel_s = -1e9;
  bool sonar_have = false;
  double sonar_last_stamp_s = -1.0;
  double sonar_last_m = 0.0;
  double sonar_speed_m_s = 0.0;
  /// Sonar reading when Start was accepted: θ is zeroed at Start (§3.3.4),
  /// so eq. 2.4.1 compares θ with the distance moved since then.
  double sonar_x0_m = 0.0;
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
  in.display_reel_recent = (t - m.last_display_reel_s) <= kDisplayReelGrace_s;
  const State state_before = m.supervisor.state();
  const Decision d = m.supervisor.step(in, cmd, ev);
  if (display && cmd.kind == CommandKind::kStart && state_before == State::kIdle && d.state != State::kIdle) {
    m.sonar_x0_m = m.sonar_have ? m.sonar_last_m : 0.0;
  }
  const RuntimeParams& rt = m.supervisor.runtime();
  const double theta = theta_raw - m.supervisor.theta_zero_rad();
  const double omega = m.velocity.omega_rad_s();

  // Force display reel strategy first (§2.4.2): while the motor reels the
  // slack cable in, the brake is off (it would fight the reel).
  DisplayReelOutput display_reel_out{};
  if (d.motor == MotorMode::kHaptic) {
    DisplayReelInput ri;
    ri.theta_rad = theta;
    ri.omega_rad_s = omega;
    ri.x_m = m.sonar_last_m - m.sonar_x0_m;  // eq. 2.4.1 x, from where the hand was at Start
    ri.v_m_s = m.sonar_speed_m_s;
    ri.sonar_fresh = sonar_fresh && !in.encoder_stale;
    display_reel_out = display_reel(p.force_display, p.spool.radius_m, ri);
  }

  // Brake law.
  std::uint32_t limits = 0;
  double force_N = 0.0;
  double brake_A = 0.0;
  double motor_torque_Nm = 0.0;
  bool allow_reel = false;
  HapticOutput haptic{};
  if (d.restart_ramp) m.brake.restart_ramp();
  switch (d.brake) {
    case BrakeMode::kOff: brake_A = m.brake.off(); break;
    case BrakeMode::kLock: brake_A = m.brake.lock(); break;
    case BrakeMode::kRelease: brake_A = m.brake.release(rt.ramp_time_s, dt_s); break;
    case BrakeMode::kResist: {
      if (display_reel_out.reeling) {
        brake_A = m.brake.off();  // re-arms the onset ramp for the next pull
        break;
      }
      BranchHint hint = BranchHint::kByDemand;
      double demand_N = d.force_N;
      if (display) {
        HapticInput hi;
        hi.kind = m.supervisor.haptic();
        hi.force_N = d.force_N;
        hi.stiffness_N_m = m.supervisor.stiffness_N_m();
        hi.damping_Ns_m = m.supervisor.damping_Ns_m();
        hi.x_m = theta * p.spool.radius_m;  // x from θ·r (§2.2.3: cable rigid, r constant)
        hi.x0_m = 0.0;                      // θ zeroed at Start
        hi.v_m_s = omega * p.spool.radius_m;
        hi.accel_rad_s2 = m.velocity.accel_rad_s2();
        hi.free_space_comp_Nm = p.force_display.free_space_comp_Nm;
        haptic = haptic_element(hi);
        demand_N = haptic.force_N;
        hint = haptic.branch;
      }
      force_N = m.safety.clamp_force(demand_N, limits);
      brake_A = m.brake.resist(force_N, rt.ramp_time_s, dt_s, rt.walking_angle_rad, hint);
      break;
    }
  }

  // Motor law.
  switch (d.motor) {
    case MotorMode::kOff: break;
    case MotorMode::kFrictionComp: motor_torque_Nm = friction_comp_torque_Nm(rt.friction_comp_Nm); break;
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
  out.force_des_N = (d.brake == BrakeMode::kResist && out.state == d.state) ? force_N : 0.0;
  out.brake_torque_des_Nm = m.brake.torque_des_Nm();
  out.motor_torque_des_Nm = motor_torque_Nm;
  out.theta_rad = theta;
  out.omega_rad_s = omega;
  out.gait = g;
  out.limits = limits;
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

OperatorSettings Controller::operator_settings() const noexcept {
  const RuntimeParams& r = impl_->supervisor.runtime();
  return OperatorSettings{r.ramp_time_s,       r.reel_speed_rad_s, r.reel_tau0_Nm,
                          r.friction_comp_Nm, r.force_N,          r.walking_angle_rad};
}

}  // namespace gpt::core
