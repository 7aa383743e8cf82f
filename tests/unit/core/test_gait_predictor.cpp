// Predictive gait timing (gpt/core/gait_predictor.hpp) on synthetic switch
// sequences, and the controller's early ramp and early release
// (predict.enabled) on a scripted gait: regular strides give predictions,
// irregular ones and data loss fall back to reactive switching, the first
// strides are reactive, a predicted toe-off that does not come is cancelled.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "gpt/core/controller.hpp"
#include "gpt/core/gait_predictor.hpp"
#include "gpt/core/params.hpp"

using namespace gpt::core;

namespace {

/// One stride of the resisted (R) and unresisted (UR) foot, detected flags:
/// starting at the R heel strike: double support (Ron·URon) for ds_s, R single
/// stance (Ron·URoff) for ss_s, double support for ds_s, UR single stance
/// (Roff·URon) for ss_s.
struct Gait {
  double ds_s = 0.11;
  double ss_s = 0.44;
  double stride_s() const { return 2 * (ds_s + ss_s); }
};

/// Phase of a stride at time u in [0, stride): r_on, ur_on.
void phase(const Gait& g, double u, bool& r, bool& ur) {
  if (u < g.ds_s) {
    r = ur = true;
  } else if (u < g.ds_s + g.ss_s) {
    r = true;
    ur = false;
  } else if (u < 2 * g.ds_s + g.ss_s) {
    r = ur = true;
  } else {
    r = false;
    ur = true;
  }
}

/// Feeds strides (each with its own scale) to the predictor at 1 kHz.
struct Feed {
  GaitPredictor& p;
  double t = 0.0;
  void stride(const Gait& g, bool usable = true) {
    const int n = static_cast<int>(std::lround(g.stride_s() / 1e-3));
    for (int k = 0; k < n; ++k) {
      bool r = false, ur = false;
      phase(g, k * 1e-3, r, ur);
      p.update(t, r, ur, usable);
      t += 1e-3;
    }
  }
};

PredictParams on_params() {
  PredictParams q;
  q.enabled = true;
  return q;
}

TEST(GaitPredictor, RegularStridesPredictTheNextToeOffs) {
  GaitPredictor p(on_params());
  Feed f{p};
  const Gait g;
  f.stride(g);
  EXPECT_FALSE(p.trusted()) << "the first stride is reactive";
  f.stride(g);
  EXPECT_FALSE(p.trusted()) << "min_strides = 2 intervals of each kind";
  for (int i = 0; i < 3; ++i) f.stride(g);
  ASSERT_TRUE(p.trusted());
  // Onset interval: R toe-off → Ron·URoff (the UR toe-off here) = UR single
  // stance + double support; release interval: UR toe-off → R toe-off.
  EXPECT_NEAR(p.onset_mean_s(), g.ss_s + g.ds_s, 2e-3);
  EXPECT_NEAR(p.release_mean_s(), g.ss_s + g.ds_s, 2e-3);
  EXPECT_LE(p.onset_sd_s(), 1e-3);
  // The stride ends in UR single stance: the last toe-off was the resisted
  // one, so the next event is the unresisted toe-off of the coming stride.
  EXPECT_LT(p.next_release_s(), 0.0);
  const double next_uroff = f.t + g.ds_s;  // next stride: after its double support
  EXPECT_NEAR(p.next_onset_s(), next_uroff, 3e-3);
  // Run into the next R single stance: now the release is predicted.
  const double t0 = f.t;
  for (int k = 0; k < static_cast<int>((g.ds_s + 0.05) / 1e-3); ++k) {
    bool r = false, ur = false;
    phase(g, f.t - t0, r, ur);
    p.update(f.t, r, ur, true);
    f.t += 1e-3;
  }
  EXPECT_LT(p.next_onset_s(), 0.0);
  EXPECT_NEAR(p.next_release_s(), t0 + g.ds_s + g.ss_s + g.ds_s, 3e-3);
}

TEST(GaitPredictor, IrregularStridesFallBack) {
  GaitPredictor p(on_params());
  Feed f{p};
  // Both the single stances and the double supports vary: neither onset
  // anchor is steady (R toe-off → UR toe-off spans one stride's single
  // stance and the next one's double support, the heel anchor the latter).
  const double scale[] = {1.0, 1.15, 0.88, 1.12, 0.9, 1.15, 0.86};
  const double ds_scale[] = {1.0, 1.0, 1.6, 0.6, 1.5, 0.6, 1.6};
  for (int i = 0; i < 7; ++i) {
    Gait g;
    g.ds_s *= ds_scale[i];
    g.ss_s *= scale[i];
    f.stride(g);
  }
  EXPECT_GE(p.onset_intervals(), 3);
  EXPECT_GT(p.onset_sd_s(), on_params().max_sd_s);
  EXPECT_GT(p.onset_heel_sd_s(), on_params().max_sd_s);
  EXPECT_FALSE(p.onset_trusted()) << "standard deviation above max_sd_s at both anchors";
  EXPECT_FALSE(p.trusted());
  EXPECT_LT(p.next_onset_s(), 0.0) << "no prediction while untrusted";
  // Back to regular strides: the irregular ones leave the history, trust returns.
  for (int i = 0; i < 5; ++i) f.stride(Gait{});
  EXPECT_TRUE(p.trusted());
}

TEST(GaitPredictor, AVariableSwingIsPredictedFromTheHeelStrike) {
  // Hemiparetic-like: the single stances (the swing of the other leg) vary
  // from stride to stride, the double supports do not. The toe-off anchor's
  // intervals (a single stance plus a double support) scatter; the heel
  // anchor's (the double support after the detected heel strike) do not.
  GaitPredictor p(on_params());
  Feed f{p};
  const double scale[] = {1.0, 1.3, 0.75, 1.25, 0.8, 1.3, 0.7};
  for (double s : scale) {
    Gait g;
    g.ss_s *= s;
    f.stride(g);
  }
  const Gait g0;
  EXPECT_GT(p.onset_sd_s(), on_params().max_sd_s);
  EXPECT_GT(p.release_sd_s(), on_params().max_sd_s);
  EXPECT_LE(p.onset_heel_sd_s(), 1e-3);
  EXPECT_NEAR(p.onset_heel_mean_s(), g0.ds_s, 2e-3);
  EXPECT_NEAR(p.release_heel_mean_s(), g0.ds_s, 2e-3);
  ASSERT_TRUE(p.onset_trusted());
  ASSERT_TRUE(p.release_trusted());
  EXPECT_EQ(p.onset_anchor(), 1);
  EXPECT_EQ(p.release_anchor(), 1);
  // The walk ended in UR single stance: the next onset is predicted only once
  // the next resisted heel strike has been seen, from that heel strike.
  EXPECT_LT(p.next_onset_s(), 0.0);
  const double heel = f.t;
  bool r = false, ur = false;
  phase(g0, 0.0, r, ur);
  p.update(f.t, r, ur, true);
  EXPECT_NEAR(p.next_onset_s(), heel + g0.ds_s, 2e-3);
  // A double support shorter than the lead leaves no time to act ahead: that
  // anchor is not usable (here: the heel detected late, at the other toe-off).
  GaitPredictor q(on_params());
  Feed fq{q};
  for (double s : scale) {
    Gait g;
    g.ds_s = 0.03;
    g.ss_s *= s;
    fq.stride(g);
  }
  EXPECT_LE(q.onset_heel_sd_s(), 1e-3);
  EXPECT_FALSE(q.onset_trusted()) << "heel interval 0.03 s < lead_on_s";
}

TEST(GaitPredictor, DataLossStartsAgain) {
  GaitPredictor p(on_params());
  Feed f{p};
  for (int i = 0; i < 5; ++i) f.stride(Gait{});
  ASSERT_TRUE(p.trusted());
  p.update(f.t, true, true, false);  // the radio went stale / a switch-pattern fault
  EXPECT_FALSE(p.trusted());
  EXPECT_EQ(p.onset_intervals(), 0);
  EXPECT_LT(p.next_onset_s(), 0.0);
  f.stride(Gait{});
  f.stride(Gait{});
  EXPECT_FALSE(p.trusted()) << "first strides after the loss are reactive";
  f.stride(Gait{});
  EXPECT_TRUE(p.trusted());
}

TEST(GaitPredictor, MissAndPauseStartAgain) {
  GaitPredictor p(on_params());
  Feed f{p};
  for (int i = 0; i < 5; ++i) f.stride(Gait{});
  ASSERT_TRUE(p.trusted());
  p.miss();
  EXPECT_TRUE(p.trusted()) << "one late event: that step only";
  p.miss();
  EXPECT_FALSE(p.trusted()) << "a second miss in the same or the next step: start again";
  for (int i = 0; i < 4; ++i) f.stride(Gait{});
  ASSERT_TRUE(p.trusted());
  // Standing in double support for longer than max_interval_s: a pause.
  for (int k = 0; k < 1600; ++k) {
    p.update(f.t, true, true, true);
    f.t += 1e-3;
  }
  EXPECT_FALSE(p.trusted());
}

// ---- The controller with predict.enabled on a scripted gait.

struct Tick {
  double t;
  bool r, ur;
  double brake_A;
  State state;
  std::uint32_t limits;
};

/// Walks `strides` strides through the controller (predict on or off): Start
/// at t = 0, radio frames every 10 ms (the radio's 100 Hz, §2.2.2), encoder
/// fresh. `stall_uroff` ≥ 0: in that stride the unresisted foot stays down
/// through its single stance (a predicted toe-off that does not come).
/// `decay_s` > 0: a load cell (62.5 Hz, §2.2.2) reads 56 N while the brake
/// is on and a tension falling linearly to 0 over decay_s after it goes off.
std::vector<Tick> walk(bool predict, int strides, int stall_stride = -1, int loss_stride = -1,
                       double decay_s = -1.0) {
  Params p;
  p.predict.enabled = predict;
  if (decay_s > 0.0) p.predict.max_extra_lead_s = 0.06;  // the learned release lead on
  p.supervisor.gentle_start_steps = 1;
  Controller c(p);
  std::vector<Tick> out;
  const Gait g;
  const double dt = 1e-3;
  double radio_stamp = -1.0;
  std::uint16_t sw = 0;
  double cell_N = 0.0, cell_stamp = -1.0, off_at = -1.0;
  bool brake_on = false;
  const int per = static_cast<int>(std::lround(g.stride_s() / dt));
  for (int k = 0; k < strides * per; ++k) {
    const double t = k * dt;
    const int stride = k / per;
    bool r = false, ur = false;
    phase(g, (k % per) * dt, r, ur);
    if (stride == stall_stride) ur = true;
    const bool lost = stride == loss_stride;
    gpt::SensorFrame f;
    f.t_s = t;
    if (k % 10 == 0 && !lost) {
      sw = static_cast<std::uint16_t>((r ? 0x003Fu : 0u) | (ur ? 0x0FC0u : 0u));
      radio_stamp = t;
    }
    f.switches = sw;
    f.switches_stamp_s = radio_stamp;
    f.encoder_counts = 0;
    f.encoder_stamp_s = t;
    if (decay_s > 0.0) {
      if (k % 16 == 0) {
        cell_N = brake_on ? 56.0 : (off_at >= 0.0 ? 56.0 * std::max(0.0, 1.0 - (t - off_at) / decay_s) : 0.0);
        cell_stamp = t;
      }
      f.load_cell_N = cell_N;
      f.load_cell_stamp_s = cell_stamp;
    }
    OperatorCommand cmd;
    if (k == 0) {
      cmd.kind = CommandKind::kStart;
      cmd.force_N = 56.0;
      cmd.seq = 1;
    }
    const ControlOutput& o = c.step(f, cmd, dt);
    if (brake_on && o.brake_current_A <= 0.0) off_at = t;
    brake_on = o.brake_current_A > 0.0;
    out.push_back(Tick{t, o.gait.r_on, o.gait.ur_on, o.brake_current_A, o.state, o.limits});
  }
  return out;
}

/// Per stride: how long before the detected unresisted / resisted toe-offs
/// the brake first comes on / goes off.
void episodes(const std::vector<Tick>& v, std::vector<double>& on_lead, std::vector<double>& off_lead) {
  for (std::size_t k = 1; k < v.size(); ++k) {
    if (v[k - 1].brake_A <= 0.0 && v[k].brake_A > 0.0) {
      std::size_t j = k;
      while (j < v.size() && !(v[j - 1].ur && !v[j].ur)) ++j;  // the detected UR toe-off
      if (j < v.size() && j - k < 300) on_lead.push_back(v[j].t - v[k].t);
    }
    if (v[k - 1].brake_A > 0.0 && v[k].brake_A <= 0.0) {
      std::size_t j = k;
      while (j < v.size() && !(v[j - 1].r && !v[j].r)) ++j;  // the detected R toe-off
      if (j < v.size() && j - k < 300) off_lead.push_back(v[j].t - v[k].t);
    }
  }
}

TEST(PredictiveBrake, EarlyRampBeforeTheUnresistedToeOffAndEarlyRelease) {
  const std::vector<Tick> reactive = walk(false, 8);
  const std::vector<Tick> ahead = walk(true, 8);
  ASSERT_EQ(reactive.size(), ahead.size());
  // Seed bit for bit with the option off: never an early or reactive flag.
  for (const Tick& x : reactive) EXPECT_EQ(x.limits & (kLimitPredictReactive | kLimitPredictEarly), 0u);
  std::vector<double> ron, roff, aon, aoff;
  episodes(reactive, ron, roff);
  episodes(ahead, aon, aoff);
  ASSERT_GE(ron.size(), 7u);
  ASSERT_EQ(aon.size(), ron.size());
  // Reactive: the brake comes on at the detected UR toe-off (lead 0) and off at the R toe-off.
  for (double x : ron) EXPECT_NEAR(x, 0.0, 1.5e-3);
  for (double x : roff) EXPECT_NEAR(x, 0.0, 1.5e-3);
  // Predicting: the first strides are reactive, the later ones lead by lead_on_s / lead_off_s.
  EXPECT_NEAR(aon.front(), 0.0, 1.5e-3);
  EXPECT_NEAR(aoff.front(), 0.0, 1.5e-3);
  const PredictParams q;
  EXPECT_NEAR(aon.back(), q.lead_on_s, 0.012);
  EXPECT_NEAR(aoff.back(), q.lead_off_s, 0.012);
  int early = 0, fallback = 0;
  for (const Tick& x : ahead) {
    if (x.limits & kLimitPredictEarly) ++early;
    if (x.limits & kLimitPredictReactive) ++fallback;
    // Never an early brake outside walking.
    if (x.state == State::kIdle) {
      EXPECT_EQ(x.brake_A, 0.0);
    }
  }
  EXPECT_GT(early, 100);
  EXPECT_GT(fallback, 1000) << "the first strides are reactive";
}

TEST(PredictiveBrake, TheReleaseLeadsByTheMeasuredDecay) {
  // With a load cell the early release leads the predicted toe-off by
  // lead_off_s plus what the measured decay below release_level_N exceeds
  // decay_allowance_s (at most max_extra_lead_s, 0.06 s here); without one, by lead_off_s.
  PredictParams q;
  q.max_extra_lead_s = 0.06;
  auto last_lead = [](double decay_s) {
    std::vector<double> on, off;
    episodes(walk(true, 9, -1, -1, decay_s), on, off);
    return off.empty() ? -1.0 : off.back();
  };
  const double none = last_lead(-1.0), slow = last_lead(0.08), fast = last_lead(0.03);
  EXPECT_NEAR(none, q.lead_off_s, 0.012);
  EXPECT_NEAR(fast, q.lead_off_s, 0.012) << "a decay within decay_allowance_s adds nothing";
  // 56 N falling linearly over 0.08 s is below 4.5 N after 0.074 s, seen at
  // the next 16 ms sample: 0.074–0.090 s, 0.044–0.060 s beyond the allowance.
  EXPECT_GE(slow, q.lead_off_s + 0.044 - 0.012);
  EXPECT_LE(slow, q.lead_off_s + q.max_extra_lead_s + 0.012);
  EXPECT_GT(slow, none + 0.03);
}

TEST(PredictiveBrake, AMissingToeOffTakesTheEarlyRampBack) {
  const std::vector<Tick> v = walk(true, 9, /*stall_stride=*/6);
  const Gait g;
  const int per = static_cast<int>(std::lround(g.stride_s() / 1e-3));
  // Stride 6: the UR foot never lifts, so Resisting is never entered; the
  // early ramp starts, then is taken back once cancel_tol_s has passed:
  // released linearly over t_r (DESIGN §9.8), down to 0 A.
  int first = -1, peak_k = -1, last = -1;
  double peak = 0.0;
  bool resisted = false;
  for (int k = 6 * per; k < 7 * per; ++k) {
    const Tick& x = v[static_cast<std::size_t>(k)];
    if (x.state == State::kResisting) resisted = true;
    if (x.brake_A > 0.0) {
      if (first < 0) first = k;
      last = k;
      EXPECT_EQ(x.state, State::kNonResisting);
      EXPECT_NE(x.limits & kLimitPredictEarly, 0u);
      if (x.brake_A > peak) {
        peak = x.brake_A;
        peak_k = k;
      }
    }
  }
  EXPECT_FALSE(resisted);
  ASSERT_GE(first, 0) << "the early ramp started";
  const PredictParams q;
  const BrakeParams b;
  // Rising (then held) for at most lead_on_s + cancel_tol_s (+ a radio
  // frame), then falling for at most t_r; never rising again.
  int fall = peak_k;
  while (fall <= last && !(v[static_cast<std::size_t>(fall)].brake_A < v[static_cast<std::size_t>(fall - 1)].brake_A)) ++fall;
  EXPECT_LE(fall - first, static_cast<int>((q.lead_on_s + q.cancel_tol_s + 0.01) / 1e-3));
  EXPECT_LE(last - fall, static_cast<int>(b.ramp_time_s / 1e-3) + 2);
  for (int k = fall; k <= last + 1; ++k)
    EXPECT_LE(v[static_cast<std::size_t>(k)].brake_A, v[static_cast<std::size_t>(k - 1)].brake_A + 1e-12);
  EXPECT_EQ(v[static_cast<std::size_t>(last + 1)].brake_A, 0.0);
}

TEST(PredictiveBrake, LinkLossFallsBackToReactive) {
  const std::vector<Tick> v = walk(true, 10, -1, /*loss_stride=*/6);
  const Gait g;
  const int per = static_cast<int>(std::lround(g.stride_s() / 1e-3));
  int early_before = 0, early_after = 0;
  for (int k = 4 * per; k < 6 * per; ++k) early_before += (v[static_cast<std::size_t>(k)].limits & kLimitPredictEarly) != 0;
  // After the loss: the stride after it and the next are reactive (min_strides).
  for (int k = 6 * per; k < 8 * per; ++k) early_after += (v[static_cast<std::size_t>(k)].limits & kLimitPredictEarly) != 0;
  EXPECT_GT(early_before, 0);
  EXPECT_EQ(early_after, 0);
  // During the loss the brake never comes on in NonResisting.
  for (int k = 6 * per; k < 7 * per; ++k) {
    const Tick& x = v[static_cast<std::size_t>(k)];
    if (x.state == State::kNonResisting) {
      EXPECT_EQ(x.brake_A, 0.0) << "t " << x.t;
    }
  }
}

}  // namespace
