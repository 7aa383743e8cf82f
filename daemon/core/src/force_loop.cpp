// force_loop.cpp — see gpt/core/force_loop.hpp (§3.3.3, eq. 3.3.2, §3.7,
// Tables 3.2/3.3).
#include "gpt/core/force_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "gpt/core/brake_controller.hpp"

namespace gpt::core {

namespace {
bool fin(double x) noexcept { return std::isfinite(x); }
/// Tension samples below this share of the target are not a plateau (the
/// cable is slack or the person stopped pulling).
constexpr double kMinPlateauShare = 0.3;
/// Extra tension allowed above the plateau before the motor trims, as a
/// share of the set force (the load cell's 0.3 N noise and the brake's
/// ripple must not keep the motor busy).
constexpr double kTrimDeadband = 0.02;
/// The drag compensation with its damping term never exceeds this share of
/// the friction it cancels (drag_comp.friction_Nm): the spool cannot unwind
/// by itself.
constexpr double kDragCeiling = 0.95;
/// A segment of fewer load-cell samples (62.5 Hz: 80 ms) teaches the aim nothing.
constexpr int kMinSegmentSamples = 5;
/// A segment still open this long after the release ends there (the person
/// stopped against the cable, a pause).
constexpr double kSegmentTimeout_s = 0.5;
}  // namespace

ForceLoop::ForceLoop(const Params& p) noexcept
    : f_(p.force_loop),
      rb_(p.release_boost),
      dc_(p.drag_comp),
      radius_m_(p.spool.radius_m),
      motor_cont_Nm_(p.motor.continuous_torque_Nm),
      model_(p.brake.gpt) {
  reset();
}

void ForceLoop::reset() noexcept {
  for (int j = 0; j < kNodes; ++j) {
    correction_[j] = f_.correction_initial;
    learned_[j] = false;
    aim_[j] = std::clamp(f_.plateau_ratio, f_.aim_min, f_.aim_max);
    aim_learned_[j] = false;
  }
  seg_state_ = Segment::kIdle;
  seg_sum_N_ = 0.0;
  seg_n_ = 0;
  seg_force_N_ = 0.0;
  seg_released_s_ = -1.0;
  segments_learned_ = 0;
  step_force_N_ = 0.0;
  brake_model_Nm_ = 0.0;
  model_true_Nm_ = 0.0;
  model_i_A_ = 0.0;
  ramp_fraction_ = 0.0;
  lag_A_ = 0.0;
  last_u_A_ = 0.0;
  ramp_done_s_ = -1.0;
  trim_Nm_ = 0.0;
  last_motor_Nm_ = 0.0;
  tension_est_N_ = 0.0;
  last_stamp_s_ = -1.0;
  ratio_log_sum_ = 0.0;
  ratio_n_ = 0;
  steps_learned_ = 0;
  was_resisting_ = false;
  boost_until_s_ = -1.0;
  boost_omega_rad_s_ = 0.0;
  resist_force_N_ = 0.0;
  trim_T_N_ = 0.0;
  omega_lp_rad_s_ = 0.0;
}

// The tension the loop works on: the load cell when the source allows and it
// is fresh, else the shaft model (r·cos α·T̂ = φ̂/c + τ_mf + b ω + J ω̇ − τ_m).
double ForceLoop::tension_for_loop(const ForceLoopInput& in) const noexcept {
  const bool cell_ok = in.tension_fresh && f_.source != TensionSource::kEstimate;
  if (cell_ok) return in.tension_N;
  if (f_.source == TensionSource::kLoadCell) return -1.0;  // nothing to work on
  return tension_est_N_;
}

// Node position of a force on the correction table (linear hat weights).
static void nodes_for(double force_N, int& j0, double& w1) noexcept {
  double x = (fin(force_N) ? force_N : 0.0) / ForceLoop::kNodeSpacing_N;
  if (x < 0.0) x = 0.0;
  if (x > static_cast<double>(ForceLoop::kNodes - 1)) x = static_cast<double>(ForceLoop::kNodes - 1);
  j0 = static_cast<int>(x);
  if (j0 >= ForceLoop::kNodes - 1) j0 = ForceLoop::kNodes - 2;
  w1 = x - static_cast<double>(j0);
}

// One learning step of a node table (the correction, the aim) at a force:
// ln x −= rate·w·log_err at the two nodes around it, clamped to [lo, hi];
// nodes no step has reached yet take the nearest learned value, so a new
// force level starts from its neighbours', not from the initial value.
static void learn_nodes(double* table, bool* learned, double force_N, double log_err, double rate, double lo,
                        double hi) noexcept {
  int j0 = 0;
  double w1 = 0.0;
  nodes_for(force_N, j0, w1);
  const int js[2] = {j0, j0 + 1};
  const double ws[2] = {1.0 - w1, w1};
  for (int q = 0; q < 2; ++q) {
    const int j = js[q];
    const double x = table[j] * std::exp(-rate * ws[q] * log_err);
    if (fin(x)) table[j] = std::clamp(x, lo, hi);
    if (ws[q] > 0.0) learned[j] = true;
  }
  for (int j = 0; j < ForceLoop::kNodes; ++j) {
    if (learned[j]) continue;
    int best = -1;
    for (int k = 0; k < ForceLoop::kNodes; ++k)
      if (learned[k] && (best < 0 || std::abs(k - j) < std::abs(best - j))) best = k;
    if (best >= 0) table[j] = table[best];
  }
}

static double at_nodes(const double* table, double force_N) noexcept {
  int j0 = 0;
  double w1 = 0.0;
  nodes_for(force_N, j0, w1);
  // Interpolated in logs: both tables hold gains.
  return std::exp((1.0 - w1) * std::log(table[j0]) + w1 * std::log(table[j0 + 1]));
}

void ForceLoop::end_step() noexcept {
  if (ratio_n_ >= 3 && f_.enabled && step_force_N_ > 0.0) {
    // c ← c·(T_target/T_brake)^rate: ln c −= rate·w·mean ln(T_brake/T_target).
    learn_nodes(correction_, learned_, step_force_N_, ratio_log_sum_ / static_cast<double>(ratio_n_), f_.adapt_rate,
                f_.correction_min, f_.correction_max);
    ++steps_learned_;
  }
  ratio_log_sum_ = 0.0;
  ratio_n_ = 0;
}

// The Table 3.3 segment of the last step is complete: the plateau aim
// learns q ← q·(F / segment mean)^rate.
void ForceLoop::end_segment() noexcept {
  if (seg_n_ >= kMinSegmentSamples && seg_force_N_ > 0.0 && seg_sum_N_ > 0.0) {
    const double mean_N = seg_sum_N_ / static_cast<double>(seg_n_);
    learn_nodes(aim_, aim_learned_, seg_force_N_, std::log(mean_N / seg_force_N_), f_.aim_rate, f_.aim_min,
                f_.aim_max);
    ++segments_learned_;
  }
  seg_state_ = Segment::kIdle;
  seg_sum_N_ = 0.0;
  seg_n_ = 0;
  seg_force_N_ = 0.0;
  seg_released_s_ = -1.0;
}

double ForceLoop::correction_at(double force_N) const noexcept { return at_nodes(correction_, force_N); }
double ForceLoop::aim_at(double force_N) const noexcept {
  return f_.learn_aim ? at_nodes(aim_, force_N) : f_.plateau_ratio;
}

// Samples of the running step's Table 3.3 segment (Fig. 3.9): from the first
// load-cell sample at or above segment_level_N after the brake came on to the
// last one before the first below it after the brake went off.
void ForceLoop::track_segment(const ForceLoopInput& in, bool resisting, bool new_cell_sample) noexcept {
  if (!f_.learn_aim || f_.source == TensionSource::kEstimate) return;
  if (resisting && seg_state_ != Segment::kIdle && seg_released_s_ >= 0.0) end_segment();  // the next step began
  if (resisting) {
    if (seg_state_ == Segment::kIdle) seg_state_ = Segment::kWaiting;
    seg_force_N_ = std::max(seg_force_N_, in.force_N);
  } else if (seg_state_ != Segment::kIdle && seg_released_s_ < 0.0) {
    seg_released_s_ = in.t_s;
  }
  if (seg_state_ != Segment::kIdle && new_cell_sample) {
    const double T = in.tension_N;
    if (seg_state_ == Segment::kWaiting && T >= f_.segment_level_N) seg_state_ = Segment::kIn;
    if (seg_state_ == Segment::kIn) {
      if (seg_released_s_ >= 0.0 && in.tension_stamp_s >= seg_released_s_ && T < f_.segment_level_N) {
        end_segment();
        return;
      }
      seg_sum_N_ += T;
      ++seg_n_;
    }
  }
  if (seg_released_s_ >= 0.0 && in.t_s - seg_released_s_ > kSegmentTimeout_s) end_segment();
}

// [control thread]
ForceLoopOutput ForceLoop::step(const ForceLoopInput& in) noexcept {
  ForceLoopOutput out;
  const double dt = in.dt_s;
  const double r = radius_m_;
  const double ca = (fin(in.cos_alpha) && in.cos_alpha > 0.1) ? in.cos_alpha : 1.0;

  // Shaft-model estimate of the tension, from last tick's commands (the
  // motor's current follows within a millisecond; the brake's through φ̂).
  if (f_.enabled) {
    const double w = fin(in.omega_rad_s) ? in.omega_rad_s : 0.0;
    const double a = fin(in.accel_rad_s2) ? in.accel_rad_s2 : 0.0;
    const double brake_true_Nm = brake_model_Nm_;
    const double sgn = w > 0.0 ? 1.0 : (w < 0.0 ? -1.0 : 0.0);
    const double rt = brake_true_Nm * sgn + f_.motor_friction_Nm * sgn + f_.damping_Nms * w + f_.inertia_kgm2 * a -
                      last_motor_Nm_;
    tension_est_N_ = rt > 0.0 ? rt / (r * ca) : 0.0;
  }

  // End of a resisted step: learn from its plateau; arm the release boost.
  if (was_resisting_ && !in.resist) {
    end_step();
    if (rb_.torque_Nm > 0.0 && rb_.time_s > 0.0) {
      boost_until_s_ = in.t_s + rb_.time_s;
      boost_omega_rad_s_ = fin(in.omega_rad_s) ? in.omega_rad_s : 0.0;
    }
  }
  if (in.resist && !was_resisting_) {
    boost_until_s_ = -1.0;
    resist_force_N_ = 0.0;
  }
  // The step's set force: its largest (a predicted release lowers it before the step ends).
  if (in.resist && fin(in.force_N) && in.force_N > resist_force_N_) resist_force_N_ = in.force_N;
  was_resisting_ = in.resist;

  const double loop_T = tension_for_loop(in);
  const bool new_cell_sample = in.tension_fresh && fin(in.tension_stamp_s) && in.tension_stamp_s > last_stamp_s_;
  if (new_cell_sample) last_stamp_s_ = in.tension_stamp_s;
  // A set force inside the brake's dead zone (0 % BL) resists nothing: the
  // spool is as free as when not resisting.
  const bool resisting = in.resist && in.force_N >= in.min_force_N && in.force_N > 0.0;
  if (f_.enabled) track_segment(in, resisting, new_cell_sample);
  const double aim = aim_at(in.force_N);  // the plateau aimed at / set force, this tick

  // ---- brake
  if (in.resist) {
    if (in.restart_ramp) {
      ramp_fraction_ = 0.0;
      ramp_done_s_ = -1.0;
    }
    if (!f_.enabled) {
      out.brake_current_A = 0.0;  // not used: the caller keeps the seed's law
    } else {
      if (in.ramp_time_s > 0.0 && dt > 0.0) {
        ramp_fraction_ = std::min(1.0, ramp_fraction_ + dt / in.ramp_time_s);
      } else {
        ramp_fraction_ = 1.0;
      }
      if (ramp_fraction_ >= 1.0 && ramp_done_s_ < 0.0) ramp_done_s_ = in.t_s;
      const double c = correction_at(in.force_N);
      const double target_Nm = c * aim * in.torque_des_Nm;
      // The ramp and its lead act on the current, as the seed's ramp does
      // (§3.3.3, Fig. 3.4): a current that jumps from 0 A makes the particle
      // chains overshoot (docs/plant.md), a ramp in torque would jump where
      // eq. 3.3.2 leaves its zero.
      const double i_target = power_model_current_A(model_, target_Nm);
      const double phi_d = ramp_fraction_ * i_target;
      double u = phi_d;
      if (f_.brake_lag_s > 0.0) {
        const double lead = f_.brake_lag_s / f_.shaped_lag_s;
        u = lag_A_ + lead * (phi_d - lag_A_);
        u = std::clamp(u, 0.0, f_.boost_max * i_target);
      }
      out.brake_current_A = u;
      last_u_A_ = u;
      // Modelled brake torque for the estimate: the target scaled by the lag
      // state (eq. 3.3.2 is monotonic; proportional is close enough on the
      // plateau, where the estimate matters).
      model_true_Nm_ = target_Nm / c;
      model_i_A_ = i_target;
      // Samples of the plateau for the correction.
      const bool settled = ramp_done_s_ >= 0.0 && in.t_s - ramp_done_s_ >= f_.settle_s;
      const double T_target = in.force_N * aim;
      if (settled && new_cell_sample && f_.source != TensionSource::kEstimate && T_target > 0.0) {
        const double T_brake = in.tension_N + trim_Nm_ / (r * ca);
        step_force_N_ = in.force_N;
        if (T_brake > kMinPlateauShare * T_target) {
          ratio_log_sum_ += std::log(T_brake / T_target);
          ++ratio_n_;
        }
      }
    }
  } else {
    ramp_fraction_ = 0.0;
    ramp_done_s_ = -1.0;
    last_u_A_ = 0.0;
  }
  // Lag model of the brake's current→torque response (first order, brake_lag_s).
  if (f_.enabled) {
    const double tau = f_.brake_lag_s;
    const double k = (tau > 0.0 && dt > 0.0) ? std::min(1.0, dt / tau) : 1.0;
    lag_A_ += k * (last_u_A_ - lag_A_);
    // After the step the modelled torque decays with the lag, as the field does.
    brake_model_Nm_ = model_i_A_ > 0.0 ? model_true_Nm_ * std::min(1.5, lag_A_ / model_i_A_) : 0.0;
  }

  // ω̄ for the drag compensation's damping.
  {
    const double w = fin(in.omega_rad_s) ? in.omega_rad_s : 0.0;
    const double k = (dc_.speed_filter_s > 0.0 && dt > 0.0) ? std::min(1.0, dt / dc_.speed_filter_s) : 1.0;
    omega_lp_rad_s_ += k * (w - omega_lp_rad_s_);
  }

  // ---- motor (forward only)
  double motor = in.seed_comp_Nm > 0.0 ? in.seed_comp_Nm : 0.0;
  trim_Nm_ = 0.0;
  if (in.resist && f_.enabled && loop_T >= 0.0) {
    const double k = (f_.trim_filter_s > 0.0 && dt > 0.0) ? std::min(1.0, dt / f_.trim_filter_s) : 1.0;
    trim_T_N_ += k * (loop_T - trim_T_N_);
  } else {
    trim_T_N_ = 0.0;
  }
  if (in.friction_comp) {
    if (resisting) {
      if (f_.enabled && loop_T >= 0.0 && in.force_N > 0.0) {
        const double thresh = in.force_N * (aim + kTrimDeadband);
        const double excess = trim_T_N_ - thresh;
        if (excess > 0.0) trim_Nm_ = std::min(f_.trim_max_Nm, f_.trim_gain_Nm_N * excess);
        const double w = fin(in.omega_rad_s) ? in.omega_rad_s : 0.0;
        motor += std::clamp(trim_Nm_ + f_.active_damping_Nms * (omega_lp_rad_s_ - w), 0.0, f_.trim_max_Nm);
      }
    } else if (in.t_s < boost_until_s_) {
      // Release boost; it ends once the tension is shed (a fresh load cell,
      // else the shaft model) or the spool runs ahead of the person.
      const double shed_T = in.tension_fresh ? in.tension_N : (f_.enabled ? tension_est_N_ : 1e9);
      const double w = fin(in.omega_rad_s) ? in.omega_rad_s : 0.0;
      if (shed_T < rb_.end_tension_N || w > boost_omega_rad_s_ + rb_.overspeed_rad_s) {
        boost_until_s_ = -1.0;
      } else {
        // In proportion to the step's set force below reference_force_N.
        const double ref = rb_.reference_force_N;
        motor += ref > 0.0 && resist_force_N_ < ref ? rb_.torque_Nm * std::max(0.0, resist_force_N_) / ref
                                                     : rb_.torque_Nm;
      }
    } else if (dc_.torque_Nm > 0.0) {
      const double w = fin(in.omega_rad_s) ? in.omega_rad_s : 0.0;
      double share = w > 0.0 ? std::min(1.0, w / dc_.full_speed_rad_s) : 0.0;
      if (in.tension_fresh && dc_.min_tension_N > 0.0 && in.tension_N < dc_.min_tension_N)
        share *= std::max(0.0, in.tension_N) / dc_.min_tension_N;
      const double extra = dc_.torque_Nm - motor;
      if (extra > 0.0) motor += share * extra;
      motor -= dc_.damping_Nms * (w - omega_lp_rad_s_);
      motor = std::clamp(motor, 0.0, kDragCeiling * dc_.friction_Nm);
    }
    motor = std::clamp(motor, 0.0, motor_cont_Nm_);
    out.motor_torque_Nm = motor;
  }
  last_motor_Nm_ = in.friction_comp ? out.motor_torque_Nm : 0.0;
  return out;
}

}  // namespace gpt::core
