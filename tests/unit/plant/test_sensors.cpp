// Unit tests: FaultTimeline and SensorModel statistics over a synthetic gait
// truth (1 kHz updates): switch offsets, radio rate/loss/latency/bursts,
// stuck/dead masks, encoder/sonar/load-cell quantisation and rates,
// determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numeric>
#include <vector>

#include "gpt/plant/sensors.hpp"
#include "synth_gait.hpp"

namespace gp = gpt::plant;
using gp::test::SynthGait;

namespace {

constexpr double kDt = 0.001;  // 1 kHz control period
constexpr double kTwoPi = 6.283185307179586;

double mean(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size()); }
double sd(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}
double tick(long i) { return static_cast<double>(i) * kDt; }

gp::FaultEvent fault(double t, double dur, gp::FaultKind k, double value = 0.0, std::uint16_t mask = 0) {
  gp::FaultEvent f;
  f.t_s = t;
  f.duration_s = dur;
  f.kind = k;
  f.value = value;
  f.mask = mask;
  return f;
}

}  // namespace

// ---- FaultTimeline ------------------------------------------------------------

TEST(FaultTimeline, SortsAndAnswersWindows) {
  const gp::FaultTimeline tl({fault(5.0, 1.0, gp::FaultKind::kRadioBurst), fault(1.0, 0.5, gp::FaultKind::kRadioBurst),
                              fault(2.0, 0.0, gp::FaultKind::kCableSnap),
                              fault(1.2, 0.1, gp::FaultKind::kSwitchDead, 0, 0x3)});
  ASSERT_EQ(tl.events().size(), 4u);
  EXPECT_EQ(tl.events()[0].t_s, 1.0);
  EXPECT_EQ(tl.events()[3].t_s, 5.0);
  EXPECT_EQ(tl.active(gp::FaultKind::kRadioBurst, 0.999), nullptr);
  ASSERT_NE(tl.active(gp::FaultKind::kRadioBurst, 1.0), nullptr);        // t_s ≤ t
  EXPECT_EQ(tl.active(gp::FaultKind::kRadioBurst, 1.0)->t_s, 1.0);
  EXPECT_EQ(tl.active(gp::FaultKind::kRadioBurst, 1.5), nullptr);        // t < t_s + duration
  EXPECT_EQ(tl.active(gp::FaultKind::kRadioBurst, 5.5)->t_s, 5.0);
  EXPECT_EQ(tl.active(gp::FaultKind::kCableSnap, 1.9), nullptr);
  EXPECT_NE(tl.active(gp::FaultKind::kCableSnap, 1e6), nullptr);         // duration 0 = open-ended
  EXPECT_EQ(tl.active(gp::FaultKind::kSwitchDead, 1.25)->mask, 0x3);
  EXPECT_EQ(tl.active(gp::FaultKind::kMotorRunaway, 3.0), nullptr);
  EXPECT_EQ(gp::FaultTimeline{}.active(gp::FaultKind::kRadioLoss, 0.0), nullptr);
}

// ---- foot switches at the wearable ------------------------------------------

TEST(SensorModel, HeelDelayAndToeLeadMatchTable32) {
  const gp::SensorParams sp;  // Table 3.2 defaults: heel 0.082 ± 0.019 s, toe −0.005 ± 0.013 s
  gp::SensorModel m(sp, gp::RigParams{}, gp::FaultTimeline{}, 42);
  const SynthGait g;
  std::vector<double> heel_delay, toe_lead;
  double cur_on = -1, first_heel = -1, last_meta = -1, cur_off = -1;
  const long n = static_cast<long>(400.0 / kDt);
  for (long i = 1; i <= n; ++i) {
    const gp::TruthSample tr = g.at(tick(i));
    if (tr.r_stance_on_s != cur_on) {  // a new resisted stance: close the previous one
      if (cur_on >= 0 && first_heel >= 0) heel_delay.push_back(first_heel - cur_on);
      if (cur_on >= 0 && last_meta >= 0) toe_lead.push_back(cur_off - last_meta);
      cur_on = tr.r_stance_on_s;
      cur_off = tr.r_stance_off_s;
      first_heel = last_meta = -1;
    }
    m.update(tr);
    const std::uint16_t w = m.wearable_switches();
    if ((w & gpt::kResistedHeelMask) && first_heel < 0) first_heel = tr.t_s;
    if (w & 0x000F) last_meta = tr.t_s;
    // The metatarsal switches close only after the heel switches (foot flat follows heel strike).
    if ((w & 0x000F) && cur_on >= 0) { EXPECT_GE(first_heel, 0.0) << "meta before heel at t " << tr.t_s; }
  }
  ASSERT_GT(heel_delay.size(), 350u);
  ASSERT_GT(toe_lead.size(), 350u);
  // Measured at 1 kHz ticks: first-on is late by U(0,1 ms), last-on early by U(0,1 ms) → +0.5 ms bias.
  EXPECT_NEAR(mean(heel_delay), sp.heel_switch_delay_s + 0.0005, 0.004);
  EXPECT_NEAR(sd(heel_delay), sp.heel_switch_delay_sd_s, 0.003);
  EXPECT_NEAR(mean(toe_lead), sp.toe_switch_lead_s + 0.0005, 0.003);
  EXPECT_NEAR(sd(toe_lead), sp.toe_switch_lead_sd_s, 0.003);
}

TEST(SensorModel, SwitchOffsetsFollowParameters) {
  gp::SensorParams sp;
  sp.heel_switch_delay_s = 0.030;
  sp.heel_switch_delay_sd_s = 0.0;
  sp.toe_switch_lead_s = 0.040;
  sp.toe_switch_lead_sd_s = 0.0;
  gp::SensorModel m(sp, gp::RigParams{}, gp::FaultTimeline{}, 1);
  const SynthGait g;  // resisted stance [0.5, 1.1), unresisted [1.0, 1.6)
  auto at = [&](double t) {
    m.update(g.at(t));
    return m.wearable_switches();
  };
  EXPECT_EQ(at(0.100), 0);             // nobody on the ground yet (synthetic: no standing)
  EXPECT_EQ(at(0.529), 0);             // heel contact at 0.5, switch closes 30 ms later
  EXPECT_EQ(at(0.531), 0x0030);        // heel switches only
  EXPECT_EQ(at(0.561), 0x003F);        // metatarsals join (foot flat)
  EXPECT_EQ(at(0.801), 0x000F);        // heel rise at half of stance
  EXPECT_EQ(at(1.059), 0x0C0F);        // R metatarsals still on; UR heel on (1.0 + 0.03), UR meta not yet
  EXPECT_EQ(at(1.061), 0x0FC0);        // R metatarsals opened 40 ms before toe-off at 1.1; UR foot flat
}

TEST(SensorModel, StandingClosesAllSwitches) {
  gp::SensorModel m(gp::SensorParams{}, gp::RigParams{}, gp::FaultTimeline{}, 1);
  gp::TruthSample tr;
  tr.t_s = 0.01;
  tr.r_contact = tr.ur_contact = true;  // no stance interval yet: standing
  m.update(tr);
  EXPECT_EQ(m.wearable_switches(), 0x0FFF);
  // After a planned stance that ended while the foot is still down (walker stopped).
  tr.t_s = 5.0;
  tr.r_stance_on_s = 3.0;
  tr.r_stance_off_s = 3.6;
  tr.ur_stance_on_s = 3.5;
  tr.ur_stance_off_s = 4.1;
  m.update(tr);
  EXPECT_EQ(m.wearable_switches(), 0x0FFF);
}

TEST(SensorModel, StuckAndDeadMasksAtTheWearableAndHost) {
  gp::SensorParams sp;
  sp.radio_loss_rate = 0.0;
  const gp::FaultTimeline tl({fault(1.0, 1.0, gp::FaultKind::kSwitchDead, 0, 0x0C00),
                              fault(3.0, 1.0, gp::FaultKind::kSwitchStuckOn, 0, 0x0001),
                              fault(3.5, 1.0, gp::FaultKind::kSwitchDead, 0, 0x0001)});
  gp::SensorModel m(sp, gp::RigParams{}, tl, 9);
  gpt::SensorFrame f;
  for (long i = 1; i <= 5000; ++i) {
    gp::TruthSample tr;
    tr.t_s = tick(i);
    tr.r_contact = tr.ur_contact = true;  // standing: all switches closed
    m.update(tr);
    m.frame(tr.t_s, f);
    const double t = tr.t_s;
    const std::uint16_t w = m.wearable_switches();
    if (t < 1.0 || (t >= 2.0 && t < 3.0) || t >= 4.5) { EXPECT_EQ(w, 0x0FFF) << t; }
    if (t >= 1.0 && t < 2.0) { EXPECT_EQ(w, 0x03FF) << t; }  // unresisted heels dead
    if (t >= 3.0 && t < 4.0) { EXPECT_EQ(w, 0x0FFF) << t; }  // stuck on an already-closed bit; stuck wins over dead
    if (t >= 4.0 && t < 4.5) { EXPECT_EQ(w, 0x0FFE) << t; }  // only dead left
    if (t >= 1.1 && t < 2.0) { EXPECT_EQ(f.switches, 0x03FF) << t; }  // the host sees it after the radio
    if (t >= 4.1 && t < 4.5) { EXPECT_EQ(f.switches, 0x0FFE) << t; }
  }
  // Stuck on with the foot in the air.
  gp::SensorModel m2(sp, gp::RigParams{}, gp::FaultTimeline({fault(0.5, 0, gp::FaultKind::kSwitchStuckOn, 0, 0x0041)}),
                     9);
  gp::TruthSample air;
  air.t_s = 0.6;
  m2.update(air);
  EXPECT_EQ(m2.wearable_switches(), 0x0041);
}

// ---- XBee radio ---------------------------------------------------------------

namespace {
struct RadioRun {
  std::uint32_t frames = 0;
  double duration_s = 0;
};
RadioRun run_radio(const gp::SensorParams& sp, const gp::FaultTimeline& tl, double T, std::uint64_t seed) {
  gp::SensorModel m(sp, gp::RigParams{}, tl, seed);
  const SynthGait g;
  gpt::SensorFrame f;
  std::uint32_t last = 0;
  double last_stamp = -1;
  const long n = static_cast<long>(T / kDt);
  for (long i = 1; i <= n; ++i) {
    m.update(g.at(tick(i)));
    m.frame(tick(i), f);
    EXPECT_GE(f.radio_frames, last);
    EXPECT_GE(f.switches_stamp_s, last_stamp);  // in order
    EXPECT_LE(f.switches_stamp_s, tick(i));     // never from the future
    last = f.radio_frames;
    last_stamp = f.switches_stamp_s;
  }
  return {last, T};
}
}  // namespace

TEST(SensorModel, RadioRateAndLossRate) {
  gp::SensorParams sp;
  sp.radio_loss_rate = 0.0;
  const RadioRun clean = run_radio(sp, {}, 100.0, 3);
  EXPECT_NEAR(clean.frames, 100.0 * sp.radio_rate_Hz, 2.0);  // 100 Hz (§3.3.1)
  sp.radio_loss_rate = 0.2;
  const RadioRun lossy = run_radio(sp, {}, 100.0, 3);
  EXPECT_NEAR(lossy.frames / (100.0 * sp.radio_rate_Hz), 0.8, 0.015);  // σ ≈ 0.004
  sp.radio_loss_rate = 0.0;
  sp.radio_rate_Hz = 50.0;
  EXPECT_NEAR(run_radio(sp, {}, 100.0, 3).frames, 5000.0, 2.0);
  // A radio_loss fault window overrides the rate: 50 % loss over half of the run.
  gp::SensorParams sp2;
  sp2.radio_loss_rate = 0.0;
  const RadioRun win = run_radio(sp2, gp::FaultTimeline({fault(50.0, 50.0, gp::FaultKind::kRadioLoss, 0.5)}), 100.0, 3);
  EXPECT_NEAR(win.frames, 5000.0 + 2500.0, 120.0);  // σ ≈ 35
}

TEST(SensorModel, RadioLatencyMeanAndJitter) {
  for (double latency : {0.008, 0.030}) {
    gp::SensorParams sp;
    sp.radio_loss_rate = 0.0;
    sp.radio_latency_s = latency;
    sp.radio_latency_jitter_s = 0.003;
    // A switch that flips on at known times (stuck-on windows at incommensurate starts).
    std::vector<gp::FaultEvent> ev;
    std::vector<double> starts;
    for (int i = 0; i < 300; ++i) {
      const double s = 1.0 + i * 0.5037;
      starts.push_back(s);
      ev.push_back(fault(s, 0.2, gp::FaultKind::kSwitchStuckOn, 0, 0x0800));
    }
    gp::SensorModel m(sp, gp::RigParams{}, gp::FaultTimeline(ev), 11);
    gpt::SensorFrame f;
    std::vector<double> delay;
    std::size_t next = 0;
    bool was_on = false;
    for (long i = 1; i <= static_cast<long>(155.0 / kDt); ++i) {
      gp::TruthSample tr;
      tr.t_s = tick(i);
      m.update(tr);
      m.frame(tr.t_s, f);
      const bool on = f.switches & 0x0800;
      if (on && !was_on && next < starts.size()) delay.push_back(f.switches_stamp_s - starts[next++]);
      was_on = on;
    }
    ASSERT_EQ(delay.size(), starts.size());
    // Sampling waits U(0, 10 ms) for the next 100 Hz sample, then the air latency.
    const double expect = 0.5 / sp.radio_rate_Hz + latency;
    EXPECT_NEAR(mean(delay), expect, 0.0012) << "latency " << latency;
    const double expect_sd = std::sqrt(0.01 * 0.01 / 12 + 0.003 * 0.003);
    EXPECT_NEAR(sd(delay), expect_sd, 0.0012);
  }
}

TEST(SensorModel, RadioBurstDeliversNothing) {
  gp::SensorParams sp;
  sp.radio_loss_rate = 0.0;
  gp::SensorModel m(sp, gp::RigParams{}, gp::FaultTimeline({fault(10.0, 2.0, gp::FaultKind::kRadioBurst)}), 5);
  const SynthGait g;
  gpt::SensorFrame f;
  std::uint32_t at_burst = 0, at_end = 0, after = 0;
  double stamp_at_end = 0;
  for (long i = 1; i <= 14000; ++i) {
    m.update(g.at(tick(i)));
    m.frame(tick(i), f);
    if (i == 10050) at_burst = f.radio_frames;  // frames sampled before 10 s have landed (latency ≤ 23 ms)
    if (i == 12000) {
      at_end = f.radio_frames;
      stamp_at_end = f.switches_stamp_s;
    }
    if (i == 13000) after = f.radio_frames;
  }
  EXPECT_EQ(at_end, at_burst);             // nothing arrives during the burst
  EXPECT_LT(stamp_at_end, 10.05);          // the newest frame is stale
  EXPECT_NEAR(after - at_end, 100.0, 2.0); // and the link comes back at 100 Hz
}

// ---- encoder, sonar, load cell ------------------------------------------------

TEST(SensorModel, EncoderQuantisationGlitchAndUnplug) {
  gp::RigParams rig;  // 4000 counts/rev (§2.2.1)
  const gp::FaultTimeline tl({fault(5.0, 0.0, gp::FaultKind::kEncoderGlitch, 400.0),
                              fault(6.0, 1.0, gp::FaultKind::kSerialUnplug)});
  gp::SensorModel m(gp::SensorParams{}, rig, tl, 1);
  gpt::SensorFrame f;
  std::int32_t frozen_counts = 0;
  double frozen_stamp = 0, frozen_sonar = 0;
  int stamp_changes = 0;
  double last_stamp = -1;
  for (long i = 1; i <= 9000; ++i) {
    gp::TruthSample tr;
    tr.t_s = tick(i);
    tr.shaft_angle_rad = 4.0 * std::sin(0.7 * tr.t_s) - 1.0;  // both signs
    tr.user_x_m = 1.0 + 0.5 * tr.t_s;
    m.update(tr);
    m.frame(tr.t_s, f);
    const double exact = tr.shaft_angle_rad * rig.encoder_counts_per_rev / kTwoPi;
    const double offset = tr.t_s >= 5.0 ? 400.0 : 0.0;
    if (tr.t_s < 6.0 || tr.t_s >= 7.0) {
      EXPECT_LE(f.encoder_counts - offset, exact + 1e-9) << tr.t_s;
      EXPECT_GT(f.encoder_counts - offset + 1.0, exact) << tr.t_s;
      EXPECT_NEAR(f.encoder_stamp_s, tr.t_s, 1e-9);  // 1 kHz updates
    }
    if (i == 5999) {
      frozen_counts = f.encoder_counts;
      frozen_stamp = f.encoder_stamp_s;
      frozen_sonar = f.sonar_stamp_s;
    }
    if (tr.t_s >= 6.0 && tr.t_s < 7.0) {  // serial unplugged: data stop arriving
      EXPECT_EQ(f.encoder_counts, frozen_counts);
      EXPECT_EQ(f.encoder_stamp_s, frozen_stamp);
      EXPECT_EQ(f.sonar_stamp_s, frozen_sonar);
    }
    if (f.encoder_stamp_s != last_stamp) ++stamp_changes;
    last_stamp = f.encoder_stamp_s;
  }
  EXPECT_NEAR(stamp_changes, 8000, 2);
}

TEST(SensorModel, SonarRateAndResolution) {
  const gp::SensorParams sp;  // 25 Hz, 0.01 m (§2.2.2)
  gp::SensorModel m(sp, gp::RigParams{}, gp::FaultTimeline{}, 1);
  gpt::SensorFrame f;
  int updates = 0;
  double last_stamp = -1;
  auto x_of = [](double t) { return 0.3 + 0.437 * t; };
  for (long i = 1; i <= 10000; ++i) {
    gp::TruthSample tr;
    tr.t_s = tick(i);
    tr.user_x_m = x_of(tr.t_s);
    m.update(tr);
    m.frame(tr.t_s, f);
    if (f.sonar_stamp_s != last_stamp) {
      ++updates;
      last_stamp = f.sonar_stamp_s;
      const double q = f.sonar_m / sp.sonar_resolution_m;
      EXPECT_NEAR(q, std::round(q), 1e-6);                           // multiple of 0.01 m
      EXPECT_LE(std::fabs(f.sonar_m - x_of(f.sonar_stamp_s)), 0.005 + 1e-9);
    }
  }
  EXPECT_NEAR(updates, 250, 1);  // 10 s at 25 Hz
}

TEST(SensorModel, LoadCellRateAndNoise) {
  gp::SensorParams sp;  // 62.5 Hz (§2.2.2)
  gp::SensorModel m(sp, gp::RigParams{}, gp::FaultTimeline{}, 77);
  gpt::SensorFrame f;
  std::vector<double> v;
  double last_stamp = -1;
  for (long i = 1; i <= 32000; ++i) {
    gp::TruthSample tr;
    tr.t_s = tick(i);
    tr.tension_N = 50.0;
    m.update(tr);
    m.frame(tr.t_s, f);
    if (f.load_cell_stamp_s != last_stamp) {
      v.push_back(f.load_cell_N);
      last_stamp = f.load_cell_stamp_s;
    }
  }
  EXPECT_NEAR(static_cast<double>(v.size()), 32.0 * 62.5, 1.0);
  EXPECT_NEAR(mean(v), 50.0, 0.05);
  EXPECT_NEAR(sd(v), sp.load_cell_noise_N, 0.03);
  // Saturates at the 222.41 N range (§2.2.2).
  gp::SensorModel big(sp, gp::RigParams{}, gp::FaultTimeline{}, 1);
  gp::TruthSample tr;
  tr.t_s = 0.1;
  tr.tension_N = 500.0;
  big.update(tr);
  big.frame(0.1, f);
  EXPECT_EQ(f.load_cell_N, 222.41);
}

// A rig without a load cell (load_cell_rate_Hz 0): no sample, ever; the
// stamp stays negative, which the core reads as "no load cell".
TEST(SensorModel, NoLoadCellDeliversNoSample) {
  gp::SensorParams sp;
  sp.load_cell_rate_Hz = 0.0;
  gp::SensorModel m(sp, gp::RigParams{}, gp::FaultTimeline{}, 77);
  gpt::SensorFrame f;
  for (long i = 1; i <= 5000; ++i) {
    gp::TruthSample tr;
    tr.t_s = tick(i);
    tr.tension_N = 50.0;
    m.update(tr);
    m.frame(tr.t_s, f);
    ASSERT_LT(f.load_cell_stamp_s, 0.0) << "t " << tr.t_s;
    ASSERT_TRUE(std::isfinite(f.load_cell_N));
  }
  EXPECT_GT(f.encoder_stamp_s, 4.9) << "the other sensors run on";
}

// ---- determinism ----------------------------------------------------------------

namespace {
std::vector<gpt::SensorFrame> record(std::uint64_t seed) {
  gp::SensorParams sp;
  sp.radio_loss_rate = 0.05;
  const gp::FaultTimeline tl({fault(3.0, 0.5, gp::FaultKind::kRadioBurst), fault(4.0, 1.0, gp::FaultKind::kRadioLoss, 0.3),
                              fault(6.0, 0.5, gp::FaultKind::kSwitchDead, 0, 0x0030)});
  gp::SensorModel m(sp, gp::RigParams{}, tl, seed);
  const SynthGait g;
  std::vector<gpt::SensorFrame> out;
  for (long i = 1; i <= 10000; ++i) {
    gp::TruthSample tr = g.at(tick(i));
    tr.shaft_angle_rad = 0.5 * tr.t_s;
    tr.tension_N = 10.0;
    m.update(tr);
    gpt::SensorFrame f;
    m.frame(tr.t_s, f);
    out.push_back(f);
  }
  return out;
}
bool same(const gpt::SensorFrame& a, const gpt::SensorFrame& b) {
  return a.t_s == b.t_s && a.switches == b.switches && a.switches_stamp_s == b.switches_stamp_s &&
         a.radio_frames == b.radio_frames && a.encoder_counts == b.encoder_counts &&
         a.encoder_stamp_s == b.encoder_stamp_s && a.sonar_m == b.sonar_m && a.sonar_stamp_s == b.sonar_stamp_s &&
         a.load_cell_N == b.load_cell_N && a.load_cell_stamp_s == b.load_cell_stamp_s;
}
}  // namespace

TEST(SensorModel, SameSeedSameFramesDifferentSeedDifferent) {
  const auto a = record(123), b = record(123), c = record(124);
  ASSERT_EQ(a.size(), b.size());
  std::size_t diff_ab = 0, diff_ac = 0, diff_switch_ac = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff_ab += !same(a[i], b[i]);
    diff_ac += !same(a[i], c[i]);
    diff_switch_ac += a[i].switches != c[i].switches || a[i].switches_stamp_s != c[i].switches_stamp_s;
  }
  EXPECT_EQ(diff_ab, 0u);
  EXPECT_GT(diff_ac, 1000u);
  EXPECT_GT(diff_switch_ac, 100u);
}
