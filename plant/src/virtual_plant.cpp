// The virtual plant as a device component and side channel. See gpt/plant/virtual_plant.hpp.
#include "gpt/plant/virtual_plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gpt::plant {

namespace {
// Re-initialise CVODE when a command jumps by more than this in one period;
// smaller changes (the 60 ms brake ramp moves ~2 mA per 1 ms period) are
// left to CVODE's error control.
constexpr double kBrakeJumpA = 0.01;
constexpr double kMotorJumpA = 0.1;
// §3.3.3: a command jump from (near) zero produces the stiction-like overshoot.
constexpr double kOvershootFromA = 0.005;
constexpr double kOvershootStepA = 0.02;
// Run-ahead: CVODE's internal steps span at most kRunAheadPeriods control
// periods while the inputs move; after kSteadyPeriods periods in which no
// input changed the bound is kSteadyRunAheadPeriods (error control alone,
// bounded so that a re-init discards little).
constexpr double kRunAheadPeriods = 2.0;
constexpr double kSteadyRunAheadPeriods = 50.0;
constexpr int kSteadyPeriods = 10;
// Hand-held user (§2.5): effective mass of hand + arm on the cable.
constexpr double kHandMassKg = 2.0;

ModelParams params_for(const Scenario& s) {
  ModelParams p = make_model_params(s.rig, s.subject);
  if (s.walk.kind == SubjectKind::kHand) p.mass_kg = kHandMassKg;
  return p;
}
}  // namespace

struct VirtualPlant::Impl {
  Impl(const Scenario& s, double dt, double rtol)
      : dt_s(dt),
        p(params_for(s)),
        faults(s.faults),
        sensors(s.sensors, s.rig, faults, s.seed),
        walker(s, s.seed),
        stepper(p, 0.0, initial_state(s), rtol) {
    // CVODE may run one period past a boundary (internal steps ≤ 2 periods):
    // one BDF step per 2 ms instead of one per period halves the plant's cost
    // (docs/performance.md, figure 2), while small command changes (the
    // 60 ms brake ramp, §3.3.3, moves ~2 mA per period; the reel law, eq.
    // 3.3.1) reach the plant at most one period late. Jumps above
    // kBrakeJumpA / kMotorJumpA still re-initialise at the period start.
    // With steady inputs the bound is lifted (run_ahead()).
    stepper.set_run_ahead(kRunAheadPeriods * dt);
    u.x_attach_m = s.walk.start_x_m;
    u.theta_attach_rad = 0.0;
    u.attached = true;
    u.ext = ExternalForce{&Walker::force_thunk, &walker};
    out = gpt::plant::outputs(0.0, stepper.state().data(), u, p);
    fill_truth(0.0);
    sensors.update(truth);
  }

  static StateVec initial_state(const Scenario& s) {
    StateVec x{};
    x[kPos] = s.walk.start_x_m;
    return x;
  }

  void fill_truth(double t) {
    const StateVec& x = stepper.state();
    truth.t_s = t;
    truth.r_contact = walker.contact(0, t);
    truth.ur_contact = walker.contact(1, t);
    const Step& r = walker.last_step(0);
    const Step& ur = walker.last_step(1);
    truth.r_stance_on_s = r.on_s;
    truth.r_stance_off_s = r.off_s;
    truth.ur_stance_on_s = ur.on_s;
    truth.ur_stance_off_s = ur.off_s;
    truth.shaft_angle_rad = x[kTheta];
    truth.user_x_m = x[kPos];
    truth.tension_N = out.tension_N;
  }

  // [control thread] One chunk [t0, t1], t1 - t0 <= dt.
  void period(double t0, double t1) {
    const StateVec& x = stepper.state();
    bool disc = false;
    advance_currents(u, p, t0);  // the current lags continue from their values at t0 (old command)
    if (!u.snapped && faults.active(FaultKind::kCableSnap, t0) != nullptr) {
      u.snapped = true;
      disc = true;
    }
    double motor = std::isfinite(cmd.motor_current_A) ? cmd.motor_current_A : 0.0;
    if (const FaultEvent* f = faults.active(FaultKind::kMotorRunaway, t0)) motor += f->value;
    const double brake = std::max(0.0, std::isfinite(cmd.brake_current_A) ? cmd.brake_current_A : 0.0);
    if (std::fabs(brake - u.brake_cmd_A) > kBrakeJumpA) disc = true;
    // The start and the end of a brake ramp (§3.3.3) restart CVODE at the
    // period start, so they reach the plant on time even when CVODE ran ahead.
    if ((u.brake_cmd_A > 0.0) != (brake > 0.0)) disc = true;
    if (std::fabs(motor - u.motor_cmd_A) > kMotorJumpA) disc = true;
    if (u.brake_cmd_A < kOvershootFromA && brake - u.brake_cmd_A > kOvershootStepA) {
      u.overshoot0 = p.overshoot_amp * std::min(1.0, (brake - u.brake_cmd_A) / 0.1);
      u.t_overshoot_s = t0;
      disc = true;
    }
    if (brake < kOvershootFromA && u.overshoot0 > 0.0) {  // chains dissolved
      u.overshoot0 = 0.0;
      disc = true;
    }
    u.brake_cmd_A = brake;
    u.motor_cmd_A = motor;
    // Hysteresis memory (peak of the rising branch), updated per period.
    const double ib = std::max(0.0, u.brake_i0_A);
    u.brake_peak_A = ib < 1e-4 ? 0.0 : std::max(u.brake_peak_A, ib);
    if (walker.begin_period(t0, t1, x[kPos], x[kVel])) disc = true;
    if (walker.attached() != u.attached) {
      u.attached = walker.attached();
      disc = true;
    }
    if (walker.just_attached()) {
      u.x_attach_m = x[kPos];
      u.theta_attach_rad = x[kTheta];
      disc = true;
    }
    if (run_ahead(t0, disc, brake, motor)) disc = true;
    if (!stepper.advance(t1, u, disc)) failed = true;
    const double f_prev = out.path_force_N;
    out = gpt::plant::outputs(t1, stepper.state().data(), u, p);
    walker.end_period(t1, stepper.state()[kPos], stepper.state()[kVel],
                      0.5 * (f_prev + out.path_force_N) * (t1 - t0));
    fill_truth(t1);
    sensors.update(truth);
  }

  // [control thread] The step bound for this period. Inputs are steady when
  // neither command nor the brake's hysteresis memory changed, nothing was
  // re-initialised and the walker's force law is the previous period's: then
  // CVODE's steps are left to its error control (bounded by
  // kSteadyRunAheadPeriods), because nothing it integrates past the boundary
  // can be invalidated by an input that stays. The first change after such a
  // stretch that finds CVODE more than one period ahead returns true: a
  // re-init at t0, so that the change reaches the plant on time and no input
  // is ever applied more than one period late (the two-period bound's
  // guarantee).
  bool run_ahead(double t0, bool disc, double brake, double motor) noexcept {
    const bool steady = !disc && brake == last_brake_A && motor == last_motor_A &&
                        u.brake_peak_A == last_peak_A && walker.force_law_unchanged();
    last_brake_A = brake;
    last_motor_A = motor;
    last_peak_A = u.brake_peak_A;
    steady_periods = steady ? steady_periods + 1 : 0;
    const bool restart = !steady && !disc && run_ahead_periods > kRunAheadPeriods &&
                         stepper.integrator_time_s() > t0 + dt_s * (1.0 + 1e-9);
    const double want = steady_periods >= kSteadyPeriods ? kSteadyRunAheadPeriods : kRunAheadPeriods;
    if (want != run_ahead_periods) {
      run_ahead_periods = want;
      stepper.set_run_ahead(want * dt_s);
    }
    return restart;
  }

  double dt_s;
  ModelParams p;
  FaultTimeline faults;
  SensorModel sensors;
  Walker walker;
  Stepper stepper;
  ModelInput u;
  ModelOutputs out;
  TruthSample truth;
  ActuatorCommand cmd;
  bool failed = false;
  // run_ahead()'s memory: the previous period's inputs.
  double last_brake_A = 0.0;
  double last_motor_A = 0.0;
  double last_peak_A = 0.0;
  int steady_periods = 0;
  double run_ahead_periods = kRunAheadPeriods;
};

VirtualPlant::VirtualPlant(const Scenario& s, double dt, double rtol) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("VirtualPlant: control period must be > 0");
  if (!(rtol > 0.0 && rtol < 0.1)) throw std::invalid_argument("VirtualPlant: rtol must be in (0, 0.1)");
  impl_ = std::make_unique<Impl>(s, dt, rtol);
}

VirtualPlant::~VirtualPlant() = default;

// [control thread]
BackendStatus VirtualPlant::do_read(double now_s, SensorFrame& out) noexcept {
  auto& m = *impl_;
  double t = m.stepper.time_s();
  while (now_s - t > 1e-12 && !m.failed) {
    const double t1 = (now_s - t > m.dt_s * (1.0 + 1e-9)) ? t + m.dt_s : now_s;
    m.period(t, t1);
    t = m.stepper.time_s();
  }
  m.sensors.frame(now_s, out);
  return m.failed ? BackendStatus::kError : BackendStatus::kOk;
}

// [control thread]
BackendStatus VirtualPlant::do_write(const ActuatorCommand& cmd) noexcept {
  impl_->cmd = cmd;
  if (!std::isfinite(cmd.brake_current_A) || !std::isfinite(cmd.motor_current_A)) {
    impl_->cmd = ActuatorCommand{};
    return BackendStatus::kInvalidArgument;
  }
  return BackendStatus::kOk;
}

// [control thread]
void VirtualPlant::truth(GroundTruth& g) const noexcept {
  const auto& m = *impl_;
  const StateVec& x = m.stepper.state();
  const double t = m.stepper.time_s();
  g.valid = true;
  g.r_contact = m.truth.r_contact;
  g.ur_contact = m.truth.ur_contact;
  g.tension_N = m.out.tension_N;
  g.path_force_N = m.out.path_force_N;
  g.pelvis_x_m = x[kPos];
  g.pelvis_v_m_s = x[kVel];
  g.grf_r_N = m.walker.grf_N(0, t, x[kVel]);
  g.grf_ur_N = m.walker.grf_N(1, t, x[kVel]);
  g.brake_torque_Nm = m.out.brake_torque_Nm;
  g.motor_torque_Nm = m.out.motor_torque_Nm;
  g.shaft_angle_rad = x[kTheta];
  g.shaft_speed_rad_s = x[kOmega];
  g.brake_applied_A = m.u.brake_cmd_A;
  g.motor_applied_A = m.u.motor_cmd_A;
  g.wearable_switches = m.sensors.wearable_switches();
  g.walker_mode = static_cast<std::uint8_t>(m.walker.mode());
  g.attached = m.u.attached && !m.u.snapped;
}

// [control thread]
void VirtualPlant::cue(OperatorCue c, double now_s) noexcept {
  // The person sets off when told the trial has started (walker reaction
  // time) and, told to stop while walking, comes to a halt in two steps;
  // the walk plan says when they unhook and turn back.
  if (c == OperatorCue::kStart) impl_->walker.on_start(now_s);
  if (c == OperatorCue::kStop) impl_->walker.on_stop(now_s);
}

double VirtualPlant::time_s() const noexcept { return impl_->stepper.time_s(); }
const StateVec& VirtualPlant::state() const noexcept { return impl_->stepper.state(); }
const ModelOutputs& VirtualPlant::outputs() const noexcept { return impl_->out; }
const TruthSample& VirtualPlant::truth_sample() const noexcept { return impl_->truth; }
const ModelParams& VirtualPlant::model_params() const noexcept { return impl_->p; }
const Walker& VirtualPlant::walker() const noexcept { return impl_->walker; }
StepperStats VirtualPlant::stats() const noexcept { return impl_->stepper.stats(); }
void VirtualPlant::use_fixed_step_rk4(double h_s) noexcept { impl_->stepper.set_fixed_step_rk4(h_s); }
ActuatorCommand VirtualPlant::applied_command() const noexcept {
  return ActuatorCommand{impl_->u.brake_cmd_A, impl_->u.motor_cmd_A};
}
std::uint16_t VirtualPlant::wearable_switches() const noexcept { return impl_->sensors.wearable_switches(); }
bool VirtualPlant::failed() const noexcept { return impl_->failed; }

}  // namespace gpt::plant
