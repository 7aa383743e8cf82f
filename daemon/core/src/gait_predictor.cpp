// gait_predictor.cpp — see gpt/core/gait_predictor.hpp (§3.3.3, §3.3.4,
// Fig. 3.6; Table 3.2 for the detection delays the anchors rely on).
#include "gpt/core/gait_predictor.hpp"

#include <cmath>

namespace gpt::core {

GaitPredictor::GaitPredictor(const PredictParams& p) noexcept
    : p_(p),
      on_(p.history_strides),
      off_(p.history_strides),
      on_heel_(p.history_strides),
      off_heel_(p.history_strides) {
  reset();
}

void GaitPredictor::clear_intervals() noexcept {
  on_.clear();
  off_.clear();
  on_heel_.clear();
  off_heel_.clear();
}

void GaitPredictor::clear() noexcept {
  clear_intervals();
  last_roff_s_ = -1.0;
  last_uroff_s_ = -1.0;
  last_ron_s_ = -1.0;
  last_uron_s_ = -1.0;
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
    clear_intervals();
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
  const bool r_heel = !prev_r_ && r_on;
  const bool ur_heel = !prev_ur_ && ur_on;
  const bool entry = !(prev_r_ && !prev_ur_) && (r_on && !ur_on);  // Ron·URoff begins (Fig. 3.6)
  prev_r_ = r_on;
  prev_ur_ = ur_on;
  auto push = [&](IntervalHistory& h, double x) {
    if (x > p_.max_interval_s) {  // a pause, not a step
      clear_intervals();
    } else {
      h.push(x);
    }
  };
  // Heel strikes (the heel anchors) count once their foot's toe-off has
  // opened the step: the resisted one while the entry is awaited, the
  // unresisted one while the resisted toe-off is.
  if (r_heel && awaiting_entry_ && last_ron_s_ < 0.0) last_ron_s_ = t_s;
  if (ur_heel && awaiting_release_ && last_uron_s_ < 0.0) last_uron_s_ = t_s;
  if (r_toe_off) {
    if (awaiting_release_) {
      push(off_, t_s - last_uroff_s_);
      if (last_uron_s_ >= 0.0) push(off_heel_, t_s - last_uron_s_);
    }
    last_roff_s_ = t_s;
    last_ron_s_ = -1.0;
    awaiting_entry_ = true;
    awaiting_release_ = false;
  }
  if (ur_toe_off && last_roff_s_ >= 0.0) {
    last_uroff_s_ = t_s;
    last_uron_s_ = -1.0;
    awaiting_release_ = true;
  }
  if (entry && awaiting_entry_) {
    push(on_, t_s - last_roff_s_);
    if (last_ron_s_ >= 0.0) push(on_heel_, t_s - last_ron_s_);
    awaiting_entry_ = false;
  }
  if (r_toe_off && !missed_this_step_) misses_ = 0;  // a step without a miss
  if (r_toe_off) missed_this_step_ = false;
  // A pause: nothing since the last toe-off for longer than any interval of walking.
  const double anchor = last_uroff_s_ > last_roff_s_ ? last_uroff_s_ : last_roff_s_;
  if (anchor >= 0.0 && t_s - anchor > p_.max_interval_s) clear_intervals();
}

bool GaitPredictor::usable(const IntervalHistory& h, double lead_s) const noexcept {
  const int need = p_.min_strides < 1 ? 1 : p_.min_strides;
  return h.size() >= need && h.sd() <= p_.max_sd_s && h.mean() > lead_s;
}

namespace {
/// The heel anchor replaces a usable toe-off anchor only when its spread is
/// smaller by this much: the toe-off anchor's prediction is known earlier
/// (from the toe-off, not the heel strike), and a few milliseconds are below
/// the switches' own scatter (Table 3.2: toe-off ± 13 ms).
constexpr double kHeelMargin_s = 0.005;
}  // namespace

// 1: the heel anchor, 0: the toe-off anchor, −1: neither; the smaller spread wins.
int GaitPredictor::choose(bool toe_ok, const IntervalHistory& toe, bool heel_ok,
                          const IntervalHistory& heel) noexcept {
  if (toe_ok && heel_ok) return heel.sd() + kHeelMargin_s < toe.sd() ? 1 : 0;
  if (toe_ok) return 0;
  return heel_ok ? 1 : -1;
}

int GaitPredictor::onset_anchor() const noexcept {
  return choose(usable(on_, p_.lead_on_s), on_, usable(on_heel_, p_.lead_on_s), on_heel_);
}

int GaitPredictor::release_anchor() const noexcept {
  return choose(usable(off_, p_.lead_off_s), off_, usable(off_heel_, p_.lead_off_s), off_heel_);
}

bool GaitPredictor::onset_trusted() const noexcept { return onset_anchor() >= 0; }
bool GaitPredictor::release_trusted() const noexcept { return release_anchor() >= 0; }

double GaitPredictor::next_onset_s() const noexcept {
  if (!awaiting_entry_) return -1.0;
  switch (onset_anchor()) {
    case 0: return last_roff_s_ + on_.mean();
    case 1: return last_ron_s_ >= 0.0 ? last_ron_s_ + on_heel_.mean() : -1.0;
    default: return -1.0;
  }
}

double GaitPredictor::next_release_s() const noexcept {
  if (!awaiting_release_) return -1.0;
  switch (release_anchor()) {
    case 0: return last_uroff_s_ + off_.mean();
    case 1: return last_uron_s_ >= 0.0 ? last_uron_s_ + off_heel_.mean() : -1.0;
    default: return -1.0;
  }
}

}  // namespace gpt::core
