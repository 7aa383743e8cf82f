// gait_predictor.cpp — see gpt/core/gait_predictor.hpp (§3.3.3, §3.3.4,
// Fig. 3.6; Table 3.2 for the detection delays the anchors rely on).
#include "gpt/core/gait_predictor.hpp"

#include <cmath>

namespace gpt::core {

GaitPredictor::GaitPredictor(const PredictParams& p) noexcept
    : p_(p), on_(p.history_strides), off_(p.history_strides) {
  reset();
}

void GaitPredictor::clear() noexcept {
  on_.clear();
  off_.clear();
  last_roff_s_ = -1.0;
  last_uroff_s_ = -1.0;
  awaiting_entry_ = false;
  awaiting_release_ = false;
  misses_ = 0;
}

void GaitPredictor::reset() noexcept {
  clear();
  have_prev_ = false;
  prev_r_ = prev_ur_ = false;
}

void GaitPredictor::miss() noexcept {
  // One late event is one long interval (it enters the history, and the
  // spread bound, when it comes); a second miss in a row means the timing
  // has changed: the intervals start again (the anchors stay, the edges did happen).
  missed_this_step_ = true;
  if (++misses_ >= 2) {
    on_.clear();
    off_.clear();
    misses_ = 0;
  }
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
  const bool entry = !(prev_r_ && !prev_ur_) && (r_on && !ur_on);  // Ron·URoff begins (Fig. 3.6)
  prev_r_ = r_on;
  prev_ur_ = ur_on;
  auto push = [&](IntervalHistory& h, double x) {
    if (x > p_.max_interval_s) {  // a pause, not a step
      on_.clear();
      off_.clear();
    } else {
      h.push(x);
    }
  };
  if (r_toe_off) {
    if (awaiting_release_) push(off_, t_s - last_uroff_s_);
    last_roff_s_ = t_s;
    awaiting_entry_ = true;
    awaiting_release_ = false;
  }
  if (ur_toe_off && last_roff_s_ >= 0.0) {
    last_uroff_s_ = t_s;
    awaiting_release_ = true;
  }
  if (entry && awaiting_entry_) {
    push(on_, t_s - last_roff_s_);
    awaiting_entry_ = false;
  }
  if (r_toe_off && !missed_this_step_) misses_ = 0;  // a step without a miss
  if (r_toe_off) missed_this_step_ = false;
  // A pause: nothing since the last toe-off for longer than any interval of walking.
  const double anchor = last_uroff_s_ > last_roff_s_ ? last_uroff_s_ : last_roff_s_;
  if (anchor >= 0.0 && t_s - anchor > p_.max_interval_s) {
    on_.clear();
    off_.clear();
  }
}

bool GaitPredictor::trusted() const noexcept {
  const int need = p_.min_strides < 1 ? 1 : p_.min_strides;
  return on_.size() >= need && off_.size() >= need && on_.sd() <= p_.max_sd_s && off_.sd() <= p_.max_sd_s;
}

double GaitPredictor::next_onset_s() const noexcept {
  if (!awaiting_entry_ || on_.size() == 0) return -1.0;
  return last_roff_s_ + on_.mean();
}

double GaitPredictor::next_release_s() const noexcept {
  if (!awaiting_release_ || off_.size() == 0) return -1.0;
  return last_uroff_s_ + off_.mean();
}

}  // namespace gpt::core
