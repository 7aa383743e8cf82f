// gait_predictor.cpp — see gpt/core/gait_predictor.hpp (§3.3.3, §3.3.4,
// Fig. 3.6; Table 3.2 for the detection delays the anchors rely on).
#include "gpt/core/gait_predictor.hpp"

#include <cmath>

namespace gpt::core {

void GaitPredictor::History::push(double x, int capacity) noexcept {
  v[next] = x;
  next = (next + 1) % capacity;
  if (n < capacity) ++n;
}

double GaitPredictor::History::mean() const noexcept {
  if (n == 0) return 0.0;
  double s = 0.0;
  for (int k = 0; k < n; ++k) s += v[k];
  return s / static_cast<double>(n);
}

double GaitPredictor::History::spread() const noexcept {
  if (n == 0) return 0.0;
  double lo = v[0], hi = v[0];
  for (int k = 1; k < n; ++k) {
    if (v[k] < lo) lo = v[k];
    if (v[k] > hi) hi = v[k];
  }
  return hi - lo;
}

GaitPredictor::GaitPredictor(const PredictParams& p) noexcept : p_(p) {
  capacity_ = p.history_strides < 1 ? 1 : (p.history_strides > kMaxHistory ? kMaxHistory : p.history_strides);
  reset();
}

void GaitPredictor::clear() noexcept {
  on_.clear();
  off_.clear();
  last_roff_s_ = -1.0;
  last_uroff_s_ = -1.0;
  last_ = Last::kNone;
}

void GaitPredictor::reset() noexcept {
  clear();
  have_prev_ = false;
  prev_r_ = prev_ur_ = false;
}

void GaitPredictor::miss() noexcept {
  // The anchors stay (the edges did happen); the intervals start again.
  on_.clear();
  off_.clear();
}

// [control thread]
void GaitPredictor::update(double t_s, bool r_on, bool ur_on, bool usable) noexcept {
  if (!usable || !std::isfinite(t_s)) {
    clear();
    have_prev_ = false;
    return;
  }
  if (!have_prev_) {  // the first usable tick: edges are counted from the next one
    have_prev_ = true;
    prev_r_ = r_on;
    prev_ur_ = ur_on;
    return;
  }
  const bool r_toe_off = prev_r_ && !r_on;
  const bool ur_toe_off = prev_ur_ && !ur_on;
  prev_r_ = r_on;
  prev_ur_ = ur_on;
  if (r_toe_off) {
    if (last_ == Last::kUnresisted && last_uroff_s_ >= 0.0) {
      const double b = t_s - last_uroff_s_;
      if (b > p_.max_interval_s) {
        on_.clear();
        off_.clear();
      } else {
        off_.push(b, capacity_);
      }
    }
    last_roff_s_ = t_s;
    last_ = Last::kResisted;
  }
  if (ur_toe_off) {
    if (last_ == Last::kResisted && last_roff_s_ >= 0.0) {
      const double a = t_s - last_roff_s_;
      if (a > p_.max_interval_s) {
        on_.clear();
        off_.clear();
      } else {
        on_.push(a, capacity_);
      }
    }
    last_uroff_s_ = t_s;
    last_ = Last::kUnresisted;
  }
  // A pause: nothing since the anchor for longer than any interval of walking.
  const double anchor = last_ == Last::kResisted ? last_roff_s_ : (last_ == Last::kUnresisted ? last_uroff_s_ : -1.0);
  if (anchor >= 0.0 && t_s - anchor > p_.max_interval_s) {
    on_.clear();
    off_.clear();
  }
}

bool GaitPredictor::trusted() const noexcept {
  const int need = p_.min_strides < 1 ? 1 : p_.min_strides;
  return on_.n >= need && off_.n >= need && on_.spread() <= p_.max_spread_s && off_.spread() <= p_.max_spread_s;
}

double GaitPredictor::next_onset_s() const noexcept {
  if (last_ != Last::kResisted || on_.n == 0) return -1.0;
  return last_roff_s_ + on_.mean();
}

double GaitPredictor::next_release_s() const noexcept {
  if (last_ != Last::kUnresisted || off_.n == 0) return -1.0;
  return last_uroff_s_ + off_.mean();
}

}  // namespace gpt::core
