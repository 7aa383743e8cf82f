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
constexpr double kPeakPropulsionBW = 0.20;
// Fraction of the previous step's cable impulse the person adds to the next
// push-off (walking against fore-aft resistance raises propulsion roughly in
// proportion, NOTES "Gait"; < 1 lets speed sag under sustained resistance).
constexpr double kResistanceCompensation = 0.6;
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
void Walker::depart(double t0) noexcept {
  mode_ = WalkerMode::kWaiting;
  t_depart_s_ = t0 + subj_.reaction_time_s;
  pending_start_ = false;
  stop_steps_ = 0;
  impulse_Ns_ = 0.0;
  hs_count_ = 0;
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
  double v_reg = v;
  if (hemi && hs_count_ >= 2 && t_s - hs_t_s_[1] > 1e-3) v_reg = (x - hs_x_m_[1]) / (t_s - hs_t_s_[1]);
  else if (hs_count_ >= 1 && t_s - hs_t_s_[0] > 1e-3) v_reg = (x - hs_x_m_[0]) / (t_s - hs_t_s_[0]);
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
  st.brake_N = prop0_N_ * std::clamp(v_reg / std::max(0.1, vdes), 0.0, 1.5) * shape0 / shape;
  const double v_target = stop_steps_ > 0 ? 0.0 : vdes;
  const double net_Ns = kResistanceCompensation * impulse_Ns_ + subj_.regulator_gain * subj_.mass_kg * (v_target - v_reg);
  double prop_Ns = leg_prop_scale * st.brake_N * shape + net_Ns;
  if (stop_steps_ > 0) {
    // Stopping: no push-off; braking takes out half the remaining momentum per step.
    prop_Ns = 0.0;
    st.brake_N = std::max(0.0, 0.5 * subj_.mass_kg * v / shape);
  }
  st.prop_N = std::clamp(prop_Ns / shape, 0.0, subj_.max_propulsion_scale * prop0_N_ * leg_prop_scale * shape0 / shape);
  if (stop_steps_ == 2) st.off_s = kForever;  // the last stop step: this foot stays down
  if (stop_steps_ == 3) {                     // closing step: the other foot comes down and stays
    st.off_s = kForever;
    st.brake_N = st.prop_N = 0.0;
    st.g_off_s = st.g_on_s;
  }
  steps_[leg] = st;
  impulse_Ns_ = 0.0;
  ++steps_taken_;
  next_leg_ = 1 - leg;
  next_hs_s_ = t_hs + 0.5 * stride;
}

// [control thread]
bool Walker::begin_period(double t0, double t1, double x, double v) noexcept {
  just_attached_ = false;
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
        if (stop_steps_ == 0 && x + v * stride0_s_ >= plan_.start_x_m + plan_.distance_m) stop_steps_ = 1;
        else if (stop_steps_ > 0) ++stop_steps_;
        plan_step(std::max(next_hs_s_, t0), t0, x, v);
        if (stop_steps_ == 3) {
          mode_ = WalkerMode::kStopping;
          stop_end_s_ = std::max(steps_[0].g_off_s, steps_[1].g_off_s);
          next_hs_s_ = 1e18;
        }
      }
      if (mode_ == WalkerMode::kStopping && t0 >= stop_end_s_) {
        mode_ = WalkerMode::kHold;
        t_mode_s_ = t0;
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

// [control thread]
void Walker::end_period(double /*t1*/, double /*x*/, double /*v*/, double cable_impulse_Ns) noexcept {
  impulse_Ns_ += cable_impulse_Ns;
}

// [control thread]
double Walker::grf_N(int leg, double t) const noexcept {
  if (mode_ != WalkerMode::kWalking && mode_ != WalkerMode::kStopping) return 0.0;
  const Step& st = steps_[leg];
  if (t < st.g_on_s || t > st.g_off_s || st.g_off_s <= st.g_on_s) return 0.0;
  const double ph = (t - st.g_on_s) / (st.g_off_s - st.g_on_s);
  const double s = std::sin(2.0 * kPi * ph);
  return ph < 0.5 ? -st.brake_N * s : -st.prop_N * s;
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
    case WalkerMode::kStopping: return grf_N(0, t) + grf_N(1, t);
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
