// The simulated walker / hand-held user. See gpt/plant/walker.hpp and docs/plant.md §Walker.
#include "gpt/plant/walker.hpp"

#include <algorithm>
#include <cmath>

namespace gpt::plant {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.81;
constexpr double kForever = 1e9;
// Peak AP-GRF of steady walking ≈ 0.2 body weight (Fig. 3.8: the seed's
// subject peaked at 133.3 N; the verification baseline is 140 N, §3.4.1).
// This is the push-off capacity scale; the braking lobe is bounded below.
constexpr double kPeakPropulsionBW = 0.20;
// Braking bounded by speed (docs/plant.md §Walker "Braking and speed"): the
// braking impulse of a step at the preferred speed takes out at most this
// fraction of the forward momentum. 0.35 is what a 0.2 BW braking peak over a
// 0.65 s stance removes at 1.2 m/s (28.5 N·s of 84 kg·m/s), i.e. the healthy
// default is unchanged; at slower speeds the peak falls in proportion to
// speed, as the AP-GRF peaks do in Nilsson & Thorstensson (1989) and in
// Fukuchi et al. (2018)'s speed series, so the pelvis slows in early stance
// but never walks backwards.
constexpr double kBrakeMomentumFraction = 0.35;
// Stance-phase load response (docs/plant.md §Walker "Answering resistance"):
// the stance leg adds push-off in proportion to the cable load it feels,
// after a lag (reflex latency + activation + force build-up: Geyer & Herr
// 2010 use 20 ms loop delays and 10 ms activation for the ankle
// plantarflexors), from mid-stance to toe-off.
constexpr double kLoadWindowStart = 0.20;   ///< of stance: the window sin(π (ph − a)/(1 − a))
// A release the person did not expect: the unbalanced push (load response
// still working against a tension that is gone) above this fraction of body
// weight makes the next step a quick balance step.
constexpr double kReleaseJoltBW = 0.08;
// Balance step: the swing foot comes down this soon after the jolt at the
// earliest, and at least this share of a stride after its own toe-off.
constexpr double kBalanceStepDelay_s = 0.12;
constexpr double kMinSwingStride = 0.25;
// Braking AP-GRF fades out linearly below this forward speed.
constexpr double kBrakeFadeSpeed_m_s = 0.02;
// Standing: the pelvis is held by the legs like a critically damped 1 Hz spring.
constexpr double kStandHz = 1.0;
// Returning (harness off): speed servo time constant.
constexpr double kReturnTau_s = 0.3;
// Hand-held user (§2.5): the arm as a 3 Hz, ζ = 0.7 position servo.
constexpr double kHandHz = 3.0;
}  // namespace

double Rng::normal() noexcept {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u1 = uniform();
  while (u1 <= 1e-300) u1 = uniform();
  const double u2 = uniform();
  const double rad = std::sqrt(-2.0 * std::log(u1));
  spare_ = rad * std::sin(2.0 * kPi * u2);
  has_spare_ = true;
  return rad * std::cos(2.0 * kPi * u2);
}

const char* to_string(WalkerMode m) noexcept {
  switch (m) {
    case WalkerMode::kStandAttached: return "StandAttached";
    case WalkerMode::kWaiting: return "Waiting";
    case WalkerMode::kWalking: return "Walking";
    case WalkerMode::kStopping: return "Stopping";
    case WalkerMode::kHold: return "Hold";
    case WalkerMode::kReturning: return "Returning";
    case WalkerMode::kStandDetached: return "StandDetached";
    case WalkerMode::kHandMoving: return "HandMoving";
  }
  return "?";
}

Walker::Walker(const Scenario& s, std::uint64_t seed) : subj_(s.subject), plan_(s.walk), rng_(seed ^ 0x5741'4C4B'4552ull) {
  stride0_s_ = 120.0 / std::max(1.0, subj_.cadence_steps_min);
  prop0_N_ = kPeakPropulsionBW * subj_.mass_kg * kG;
  const double stance0 = subj_.stance_fraction * stride0_s_;
  brake0_N_ = std::min(prop0_N_, kBrakeMomentumFraction * subj_.mass_kg * subj_.speed_m_s * kPi / stance0);
  x_hold_m_ = plan_.start_x_m;
  for (auto& st : steps_) {
    st.on_s = 0.0;
    st.off_s = kForever;
    st.g_on_s = st.g_off_s = 0.0;
  }
}

// [control thread]
void Walker::on_start(double t) noexcept {
  ++trials_;
  pending_start_ = true;
  (void)t;
}

// [control thread]
void Walker::on_stop(double /*t*/) noexcept {
  if (mode_ == WalkerMode::kWaiting) {
    mode_ = WalkerMode::kStandAttached;  // not set off yet: stays standing (same holding law)
  } else if (mode_ == WalkerMode::kWalking && stop_steps_ == 0) {
    stop_requested_ = true;
  }
}

// [control thread]
void Walker::depart(double t0) noexcept {
  mode_ = WalkerMode::kWaiting;
  t_depart_s_ = t0 + subj_.reaction_time_s;
  pending_start_ = false;
  stop_steps_ = 0;
  stop_requested_ = false;
  impulse_Ns_ = 0.0;
  hs_count_ = 0;
}

// [control thread] Mean pelvis speed over the last step (the last stride for
// a hemiparetic gait) up to (t_s, x); v for the first step of a walk.
double Walker::mean_speed(double t_s, double x, double v) const noexcept {
  const bool hemi = std::fabs(subj_.paretic_propulsion_share - 0.5) > 1e-9 || subj_.paretic_stance_scale != 1.0;
  if (hemi && hs_count_ >= 2 && t_s - hs_t_s_[1] > 1e-3) return (x - hs_x_m_[1]) / (t_s - hs_t_s_[1]);
  if (hs_count_ >= 1 && t_s - hs_t_s_[0] > 1e-3) return (x - hs_x_m_[0]) / (t_s - hs_t_s_[0]);
  return v;
}

// [control thread] Plan the step that begins at heel strike t_hs of leg next_leg_;
// (t_s, x, v) is the pelvis state at the period boundary where the heel strike is seen.
void Walker::plan_step(double t_hs, double t_s, double x, double v) noexcept {
  const int leg = next_leg_;
  const bool paretic = subj_.paretic_is_resisted ? (leg == 0) : (leg == 1);
  const bool hemi = std::fabs(subj_.paretic_propulsion_share - 0.5) > 1e-9 || subj_.paretic_stance_scale != 1.0;
  const double leg_prop_scale = !hemi ? 1.0 : (paretic ? 2.0 * subj_.paretic_propulsion_share
                                                       : 2.0 * (1.0 - subj_.paretic_propulsion_share));
  const double stride = stride0_s_ * std::max(0.5, 1.0 + subj_.stride_variability * rng_.normal());
  const double stance = subj_.stance_fraction * stride * ((hemi && paretic) ? subj_.paretic_stance_scale : 1.0);
  const double vdes = subj_.speed_m_s;
  // The speed the person regulates: the mean pelvis speed over the last step
  // (heel strike to heel strike; over the last stride, two steps, for a
  // hemiparetic gait, whose two steps differ by design, so that both legs see
  // the same error and the propulsion share stays the subject's; the
  // instantaneous speed for the first step of a walk). The speed at heel
  // strike sits near the top of the within-step swing (the braking lobe
  // follows); regulating it settled the stride-mean speed ~15 % low.
  const double v_reg = mean_speed(t_s, x, v);
  if (hs_count_ >= 1 && t_s - hs_t_s_[0] > 1e-3) drag_N_ = impulse_Ns_ / (t_s - hs_t_s_[0]);
  hs_t_s_[1] = hs_t_s_[0];
  hs_x_m_[1] = hs_x_m_[0];
  hs_t_s_[0] = t_s;
  hs_x_m_[0] = x;
  hs_count_ = std::min(hs_count_ + 1, 2);
  Step st;
  st.on_s = t_hs;
  st.off_s = t_hs + stance;
  st.g_on_s = t_hs;
  st.g_off_s = t_hs + stance;
  const double shape = stance / kPi;  // impulse of a half-sine lobe of peak 1 over stance/2
  // Braking and propulsion impulses are planned on the unscaled stance (shape0):
  // the propulsion is split by the hemiparetic shares, so the paretic share of
  // propulsion is the subject's and both legs brake the same impulse (a shorter
  // paretic stance only shortens the lobes); over a stride braking and
  // propulsion balance, and the regulator's net impulse is not scaled by leg.
  const double shape0 = subj_.stance_fraction * stride / kPi;
  // A balance step after a sudden release brakes the speed it has now.
  const double v_brake = balance_pending_ ? std::max(v_reg, v) : v_reg;
  st.brake_N = brake0_N_ * std::clamp(v_brake / std::max(0.1, vdes), 0.0, 1.5) * shape0 / shape;
  const double v_target = stop_steps_ > 0 ? 0.0 : vdes;
  // The cable load is answered within the stance that feels it (grf_N), so the
  // stride-to-stride regulator sees only what that answer leaves.
  const double net_Ns = subj_.regulator_gain * subj_.mass_kg * (v_target - v_reg);
  double prop_Ns = leg_prop_scale * st.brake_N * shape + net_Ns;
  // Use-dependent adaptation carried from earlier trials (off by default):
  // the resisted leg keeps part of the push-off it learned against the cable.
  if (leg == 0) prop_Ns += adapt_Ns_;
  st.load_response = stop_steps_ == 0;
  if (stop_steps_ > 0) {
    // Stopping: no push-off; braking takes out half the remaining momentum per step.
    prop_Ns = 0.0;
    st.brake_N = std::max(0.0, 0.5 * subj_.mass_kg * v / shape);
  }
  if (balance_pending_) {
    balance_pending_ = false;
    ++balance_steps_;
  }
  if (leg == 0 && stop_steps_ == 0) ++load_steps_;
  st.prop_N = std::clamp(prop_Ns / shape, 0.0, subj_.max_propulsion_scale * prop0_N_ * leg_prop_scale * shape0 / shape);
  if (stop_steps_ == 2) st.off_s = kForever;  // the last stop step: this foot stays down
  if (stop_steps_ == 3) {                     // closing step: the other foot comes down and stays
    st.off_s = kForever;
    st.brake_N = st.prop_N = 0.0;
    st.g_off_s = st.g_on_s;
    st.load_response = false;
  }
  steps_[leg] = st;
  impulse_Ns_ = 0.0;
  ++steps_taken_;
  next_leg_ = 1 - leg;
  next_hs_s_ = t_hs + 0.5 * stride;
}

// [control thread]
bool Walker::begin_period(double t0, double t1, double x, double v) noexcept {
  const WalkerMode mode_before = mode_;
  const int moves_before = hand_moves_;  // a new hand move starts its reference again at t0
  const bool reinit = begin_period_law(t0, t1, x, v);
  law_unchanged_ = !reinit && hand_moves_ == moves_before && mode_ == mode_before && mode_ != WalkerMode::kWalking &&
                   mode_ != WalkerMode::kStopping;
  return reinit;
}

// [control thread] begin_period's mode logic; true when the force law jumps.
bool Walker::begin_period_law(double t0, double t1, double x, double v) noexcept {
  just_attached_ = false;
  t_period0_s_ = t0;
  bool reinit = false;
  if (plan_.kind == SubjectKind::kHand) {
    // A new Start begins another away/back move once the previous one is over
    // (a Start during a move is remembered and honoured when the hand is back).
    const double move_s = 2.0 * plan_.hand_travel_m / std::max(1e-3, hand_speed_m_s_) + plan_.hand_pause_s;
    if (pending_start_ && (mode_ != WalkerMode::kHandMoving || t0 - hand_t0_s_ >= move_s)) {
      pending_start_ = false;
      mode_ = WalkerMode::kHandMoving;
      hand_t0_s_ = t0;
      t_mode_s_ = t0;
      hand_speed_m_s_ = std::min(3.0, plan_.hand_speed_m_s + plan_.hand_speed_step_m_s * hand_moves_);
      ++hand_moves_;
    }
    return false;  // the hand's force law is continuous in time
  }
  switch (mode_) {
    case WalkerMode::kStandAttached:
      if (pending_start_) depart(t0);
      break;
    case WalkerMode::kStandDetached:
      if (pending_start_) {
        attached_ = true;  // the operator clips the harness on and takes up the slack
        just_attached_ = true;
        reinit = true;
        x_hold_m_ = x;
        depart(t0);
      }
      break;
    case WalkerMode::kWaiting:
      if (t1 > t_depart_s_) {
        // Gait initiation (docs/plant.md): the unresisted foot lifts at t_dep,
        // the resisted stance leg pushes off over half a stride.
        const double td = t_depart_s_;
        steps_[1].off_s = td;
        steps_[1].g_on_s = steps_[1].g_off_s = td;
        steps_[1].brake_N = steps_[1].prop_N = 0.0;
        steps_[0].off_s = td + 0.5 * stride0_s_;
        steps_[0].g_on_s = td - 0.5 * stride0_s_;
        steps_[0].g_off_s = td + 0.5 * stride0_s_;
        steps_[0].brake_N = 0.0;
        steps_[0].prop_N = 0.35 * subj_.mass_kg * subj_.speed_m_s * kPi / stride0_s_;
        steps_[0].load_response = true;
        steps_[1].load_response = false;
        next_leg_ = 1;
        next_hs_s_ = td + 0.4 * stride0_s_;
        mode_ = WalkerMode::kWalking;
        t_mode_s_ = td;
        reinit = true;  // the holding spring is replaced by the GRF law
      }
      break;
    case WalkerMode::kWalking:
    case WalkerMode::kStopping:
      while (next_hs_s_ < t1 && stop_steps_ < 3) {
        // Stop at the first heel strike from which the stopping steps would
        // bring the person to rest at or beyond the end of the walkway (or
        // when told to stop).
        const double t_hs = std::max(next_hs_s_, t0);
        const double end_x = plan_.start_x_m + plan_.distance_m;
        const bool near_end = x + 2.0 * std::max(0.0, v) * stride0_s_ >= end_x;
        if (stop_steps_ == 0 && (stop_requested_ || (near_end && predict_stop_x(t_hs, t0, x, v) >= end_x))) {
          stop_steps_ = 1;
        } else if (stop_steps_ > 0) {
          ++stop_steps_;
        }
        plan_step(t_hs, t0, x, v);
        if (stop_steps_ == 3) {
          mode_ = WalkerMode::kStopping;
          stop_end_s_ = std::max(steps_[0].g_off_s, steps_[1].g_off_s);
          next_hs_s_ = 1e18;
        }
      }
      if (mode_ == WalkerMode::kStopping && t0 >= stop_end_s_) {
        mode_ = WalkerMode::kHold;
        t_mode_s_ = t0;
        // The walk is over: move the carried-over push-off toward the load
        // response the resisted leg gave per step in this walk.
        if (load_steps_ > 0) adapt_Ns_ += subj_.adaptation_rate * (load_Ns_ / load_steps_ - adapt_Ns_);
        load_Ns_ = 0.0;
        load_steps_ = 0;
        x_hold_m_ = x + v / (2.0 * kPi * kStandHz);
        reinit = true;
      }
      break;
    case WalkerMode::kHold:
      if (t0 >= t_mode_s_ + plan_.detach_delay_s) {
        attached_ = false;
        mode_ = WalkerMode::kReturning;
        t_mode_s_ = t0;
        reinit = true;
      }
      break;
    case WalkerMode::kReturning:
      if (x - plan_.start_x_m < 0.02 && std::fabs(v) < 0.05) {
        mode_ = WalkerMode::kStandDetached;
        t_mode_s_ = t0;
        x_hold_m_ = plan_.start_x_m;
        reinit = true;
      }
      break;
    case WalkerMode::kHandMoving: break;
  }
  return reinit;
}

// [control thread] Where the pelvis would come to rest if the stopping steps
// began with the heel strike at t_hs (pelvis at x, v at the period start t0):
// the walker's own force law run forward on a copy of it (same planned
// strides, same random draws), semi-implicit Euler at 2 ms, the cable as the
// mean pull of the last step; the rest position is where the holding law settles.
double Walker::predict_stop_x(double t_hs, double t0, double x, double v) const noexcept {
  Walker w = *this;
  w.stop_steps_ = 1;
  w.plan_step(t_hs, t0, x, v);
  const double h = 2e-3;
  double t = t0;
  for (int k = 0; k < 5000; ++k) {
    while (w.stop_steps_ < 3 && w.next_hs_s_ < t + h) {
      ++w.stop_steps_;
      w.plan_step(std::max(w.next_hs_s_, t), t, x, v);
    }
    const double a = (w.grf_N(0, t, v) + w.grf_N(1, t, v) - (v > 0.0 ? drag_N_ : 0.0)) / subj_.mass_kg;
    v += a * h;
    x += v * h;
    t += h;
    if (w.stop_steps_ == 3 && t >= std::max(w.steps_[0].g_off_s, w.steps_[1].g_off_s)) break;
  }
  return x + v / (2.0 * kPi * kStandHz);
}

// [control thread]
void Walker::end_period(double t1, double /*x*/, double /*v*/, double cable_impulse_Ns) noexcept {
  impulse_Ns_ += cable_impulse_Ns;
  const double dt = t1 - t_period0_s_;
  if (dt <= 0.0) return;
  const double tension = cable_impulse_Ns / dt;
  const bool walking = mode_ == WalkerMode::kWalking;
  if (walking && stop_steps_ == 0 && !balance_pending_) {
    // The unbalanced push: what the load response still adds against a tension that has gone.
    const double push = subj_.load_response_gain * std::max(0.0, felt_N_ - tension) *
                        (window(0, t1) + window(1, t1));
    if (push > kReleaseJoltBW * subj_.mass_kg * kG) {
      balance_pending_ = true;
      // The swing foot comes down early (not before its own toe-off + a short swing).
      const int leg = next_leg_;
      const double earliest = std::max(t1 + kBalanceStepDelay_s, steps_[leg].off_s + kMinSwingStride * stride0_s_);
      if (steps_[leg].off_s < t1 && earliest < next_hs_s_) next_hs_s_ = earliest;
    }
  }
  if (walking && stop_steps_ == 0) load_Ns_ += subj_.load_response_gain * felt_N_ * window(0, t1) * dt;
  const double lag = std::max(1e-3, subj_.load_response_lag_s);
  felt_N_ += (tension - felt_N_) * (1.0 - std::exp(-dt / lag));
}

// [control thread] The load-response window of a leg at t: sin(π (ph − a)/(1 − a))
// over the stance phase ph ∈ [a, 1] of a step that answers load, else 0.
double Walker::window(int leg, double t) const noexcept {
  const Step& st = steps_[leg];
  if (!st.load_response || t < st.g_on_s || t > st.g_off_s || st.g_off_s <= st.g_on_s) return 0.0;
  const double ph = (t - st.g_on_s) / (st.g_off_s - st.g_on_s);
  if (ph <= kLoadWindowStart) return 0.0;
  return std::sin(kPi * (ph - kLoadWindowStart) / (1.0 - kLoadWindowStart));
}

// [control thread]
double Walker::grf_N(int leg, double t, double v) const noexcept {
  if (mode_ != WalkerMode::kWalking && mode_ != WalkerMode::kStopping) return 0.0;
  const Step& st = steps_[leg];
  if (t < st.g_on_s || t > st.g_off_s || st.g_off_s <= st.g_on_s) return 0.0;
  const double ph = (t - st.g_on_s) / (st.g_off_s - st.g_on_s);
  const double s = std::sin(2.0 * kPi * ph);
  // A braking force only decelerates a body moving forward: it fades out
  // below kBrakeFadeSpeed (it cannot push a person who has stopped backwards).
  const double lobe = ph < 0.5 ? -st.brake_N * s * std::clamp(v / kBrakeFadeSpeed_m_s, 0.0, 1.0) : -st.prop_N * s;
  return lobe + subj_.load_response_gain * felt_N_ * window(leg, t);
}

// [control thread]
bool Walker::contact(int leg, double t) const noexcept {
  if (plan_.kind == SubjectKind::kHand) return false;
  const Step& st = steps_[leg];
  return t >= st.on_s && t < st.off_s;
}

// [control thread]
double Walker::force_N(double t, double x, double v) const noexcept {
  const double m = subj_.mass_kg;
  if (plan_.kind == SubjectKind::kHand) {
    // Trapezoidal reference: away at hand_speed for hand_travel, pause, back, stop.
    double xr = plan_.start_x_m, vr = 0.0;
    if (mode_ == WalkerMode::kHandMoving) {
      const double sp = std::max(1e-3, hand_speed_m_s_);
      const double tm = plan_.hand_travel_m / sp;
      const double tau = t - hand_t0_s_;
      if (tau < tm) {
        xr += sp * tau;
        vr = sp;
      } else if (tau < tm + plan_.hand_pause_s) {
        xr += plan_.hand_travel_m;
      } else if (tau < 2 * tm + plan_.hand_pause_s) {
        xr += plan_.hand_travel_m - sp * (tau - tm - plan_.hand_pause_s);
        vr = -sp;
      }
    }
    const double w = 2.0 * kPi * kHandHz;
    return m * (w * w * (xr - x) + 2.0 * 0.7 * w * (vr - v));
  }
  switch (mode_) {
    case WalkerMode::kWalking:
    case WalkerMode::kStopping: return grf_N(0, t, v) + grf_N(1, t, v);
    case WalkerMode::kReturning: {
      const double vr = -plan_.return_speed_m_s * std::clamp((x - plan_.start_x_m) / 0.5, 0.0, 1.0);
      return m * (vr - v) / kReturnTau_s;
    }
    default: {
      const double w = 2.0 * kPi * kStandHz;
      return m * (w * w * (x_hold_m_ - x) - 2.0 * w * v);
    }
  }
}

}  // namespace gpt::plant
