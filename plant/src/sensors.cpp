// plant/src/sensors.cpp — what the host would receive, from the plant's truth.
//
// Inputs: one TruthSample per control period (t non-decreasing), the
// scenario's SensorParams and RigParams, the FaultTimeline, a seed.
// Output: SensorFrame (backend/frame.hpp) at any t ≥ the last update.
// State: per-leg stance interval with its per-step switch offsets, the
// XBee sample clock and a fixed-capacity ring of in-flight radio frames,
// the newest arrived frame, encoder/sonar/load-cell sample clocks and values,
// four independent RNG streams (gait offsets, radio, load cell, phase).
//
// Foot switches (§3.3.1: four metatarsal and two heel MA-153 switches per
// shoe, frame.hpp bit layout). Per step and leg, drawn at heel strike:
//   heel delay d_h ~ N(heel_switch_delay_s, heel_switch_delay_sd_s), ≥ 0
//       (Table 3.2: actual vs detected heel strike 0.082 ± 0.019 s; the seed
//        measured it at the wearable, before the radio, §3.4.1);
//   toe lead  d_t ~ N(toe_switch_lead_s, toe_switch_lead_sd_s)
//       (Table 3.2: toe off −0.005 ± 0.013 s: the metatarsal switches sit
//        behind the toe and open before true toe-off, §3.5.1).
// For a planned stance [on, off]:
//   heel switches closed on [on + d_h, on + kHeelOffFraction·(off − on))
//   metatarsal switches closed on [on + d_h + kForefootAfterHeel_s, off − d_t).
// A foot on the ground with no stance interval (standing before the first
// step) or past its planned stance (standing after the walk) closes all six.
//
// XBee radio (§3.3.1: 100 Hz): samples the wearable mask every
// 1/radio_rate_Hz from a random phase; each frame is lost with probability
// radio_loss_rate (or a radio_loss fault's value), never sent during a
// radio_burst, otherwise arrives after max(0, N(radio_latency_s,
// radio_latency_jitter_s)) and never before the previous frame (in order).
// switch_stuck_on / switch_dead masks act at the wearable (stuck wins when
// both cover a bit). At most kRingCapacity frames can be in flight; more are
// dropped (counted) as a UART buffer would.
//
// Encoder (§2.2.1: 4000 counts/rev): floor(θ · counts_per_rev / 2π) plus
// the sum of encoder_glitch counts whose t_s has passed, sampled at
// encoder_rate_Hz; sonar (§2.2.2: 25 Hz, 0.01 m) rounds user_x_m to the
// resolution; during serial_unplug neither updates (values and stamps
// freeze; both ride the microcontroller's serial link, §2.2.2). Load cell
// (§2.2.2: 62.5 Hz, range 222.41 N): tension + N(0, load_cell_noise_N),
// clamped to ±222.41 N.
#include <array>
#include <cmath>
#include <limits>

#include "gpt/plant/sensors.hpp"
#include "sensors_detail.hpp"

namespace gpt::plant {

namespace {

constexpr double kTwoPi = 6.283185307179586;
/// Heel rise at ≈ 31 % of the gait cycle with stance ≈ 62 % (Perry's gait
/// phases): the heel switches open at about half of the stance.
constexpr double kHeelOffFraction = 0.5;
/// The metatarsal switches load shortly after the heel switches (foot flat).
/// Not measured in the seed; an estimate (20–40 ms), documented in docs/scenarios.md.
constexpr double kForefootAfterHeel_s = 0.03;
/// Load cell range (§2.2.2, iLoad Mini 222.41 N).
constexpr double kLoadCellRange_N = 222.41;
constexpr int kRingCapacity = 256;
constexpr std::uint16_t kShoeAll = 0x3F, kShoeHeel = 0x30, kShoeMeta = 0x0F;

struct Leg {
  double on_s = -1.0, off_s = -1.0;
  double heel_delay_s = 0.0, toe_lead_s = 0.0;
  bool contact = false;
};

struct RadioFrame {
  double arrival_s = 0.0;
  std::uint16_t mask = 0;
};

// [control thread] The six switches of one shoe at time t.
std::uint16_t shoe_mask(const Leg& l, double t) noexcept {
  if (l.on_s < 0.0) return l.contact ? kShoeAll : 0;
  if (t < l.on_s) return 0;
  const double off = l.off_s >= l.on_s ? l.off_s : INFINITY;
  const double heel_on = l.on_s + l.heel_delay_s;
  const double heel_off = l.on_s + kHeelOffFraction * (off - l.on_s);
  const double meta_on = heel_on + kForefootAfterHeel_s;
  const double meta_off = off - l.toe_lead_s;
  if (l.contact && t >= off && t >= meta_off) return kShoeAll;  // still standing past the plan
  std::uint16_t m = 0;
  if (t >= heel_on && t < heel_off) m |= kShoeHeel;
  if (t >= meta_on && t < meta_off) m |= kShoeMeta;
  return m;
}

}  // namespace

struct SensorModel::Impl {
  SensorParams sp;
  RigParams rig;
  FaultTimeline faults;
  detail::Rng gait_rng, radio_rng, load_rng;

  Leg r, ur;
  std::uint16_t wearable = 0;
  double last_t_s = 0.0;

  // Radio.
  double radio_period_s = 0.01, radio_phase_s = 0.0;
  std::int64_t radio_k = 0;
  std::array<RadioFrame, kRingCapacity> ring{};
  int ring_head = 0, ring_count = 0;
  double last_arrival_s = -INFINITY;
  std::uint16_t rx_mask = 0;
  double rx_stamp_s = -1.0;
  std::uint32_t rx_count = 0;
  std::uint32_t dropped_overflow = 0;

  // Encoder, sonar, load cell.
  std::int64_t enc_next = 0, sonar_next = 0, load_next = 0;
  std::int32_t enc_counts = 0;
  double enc_stamp_s = -1.0;
  double sonar_m = 0.0, sonar_stamp_s = -1.0;
  double load_N = 0.0, load_stamp_s = -1.0;

  Impl(const SensorParams& s, const RigParams& g, const FaultTimeline& f, std::uint64_t seed)
      : sp(s), rig(g), faults(f), gait_rng(seed, 1), radio_rng(seed, 2), load_rng(seed, 3) {
    radio_period_s = 1.0 / sp.radio_rate_Hz;
    detail::Rng phase_rng(seed, 4);
    radio_phase_s = phase_rng.uniform() * radio_period_s;
  }

  // [control thread]
  void track_leg(Leg& l, bool contact, double on_s, double off_s) noexcept {
    l.contact = contact;
    if (on_s >= 0.0 && on_s != l.on_s) {  // a new stance: draw this step's switch offsets
      l.on_s = on_s;
      l.heel_delay_s = std::fmax(0.0, sp.heel_switch_delay_s + sp.heel_switch_delay_sd_s * gait_rng.normal());
      l.toe_lead_s = sp.toe_switch_lead_s + sp.toe_switch_lead_sd_s * gait_rng.normal();
    }
    if (on_s >= 0.0) l.off_s = off_s;
  }

  // [control thread] The wearable's 12-bit mask at t, faults applied.
  std::uint16_t wearable_at(double t) const noexcept {
    std::uint16_t m = static_cast<std::uint16_t>(shoe_mask(r, t) | (shoe_mask(ur, t) << kSwitchesPerShoe));
    if (const FaultEvent* f = faults.active(FaultKind::kSwitchDead, t)) m &= static_cast<std::uint16_t>(~f->mask);
    if (const FaultEvent* f = faults.active(FaultKind::kSwitchStuckOn, t)) m |= f->mask;
    return static_cast<std::uint16_t>(m & 0x0FFF);
  }

  // [control thread]
  double glitch_counts(double t) const noexcept {
    double sum = 0.0;
    for (const FaultEvent& e : faults.events()) {
      if (e.t_s > t) break;
      if (e.kind == FaultKind::kEncoderGlitch) sum += e.value;
    }
    return sum;
  }

  // [control thread]
  void update(const TruthSample& tr) noexcept {
    const double T = tr.t_s;
    last_t_s = T;
    track_leg(r, tr.r_contact, tr.r_stance_on_s, tr.r_stance_off_s);
    track_leg(ur, tr.ur_contact, tr.ur_stance_on_s, tr.ur_stance_off_s);
    wearable = wearable_at(T);

    // XBee: every sample time up to T.
    for (;;) {
      const double tk = radio_phase_s + static_cast<double>(radio_k) * radio_period_s;
      if (tk > T) break;
      ++radio_k;
      // Draw every time (also during bursts) so that faults do not shift later randomness.
      const double u = radio_rng.uniform();
      const double lat = std::fmax(0.0, sp.radio_latency_s + sp.radio_latency_jitter_s * radio_rng.normal());
      if (faults.active(FaultKind::kRadioBurst, tk) || faults.active(FaultKind::kRadioUnplug, tk)) continue;
      double p_loss = sp.radio_loss_rate;
      if (const FaultEvent* f = faults.active(FaultKind::kRadioLoss, tk)) p_loss = f->value;
      if (u < p_loss) continue;
      if (ring_count == kRingCapacity) {
        ++dropped_overflow;
        continue;
      }
      const double arrival = std::fmax(tk + lat, last_arrival_s);
      last_arrival_s = arrival;
      ring[static_cast<std::size_t>((ring_head + ring_count) % kRingCapacity)] = RadioFrame{arrival, wearable_at(tk)};
      ++ring_count;
    }
    while (ring_count > 0 && ring[static_cast<std::size_t>(ring_head)].arrival_s <= T) {
      const RadioFrame& fr = ring[static_cast<std::size_t>(ring_head)];
      rx_mask = fr.mask;
      rx_stamp_s = fr.arrival_s;
      ++rx_count;
      ring_head = (ring_head + 1) % kRingCapacity;
      --ring_count;
    }

    // Serial link (encoder, sonar): frozen while unplugged.
    const bool unplugged = faults.active(FaultKind::kSerialUnplug, T) != nullptr;
    const auto j_enc = static_cast<std::int64_t>(std::floor(T * sp.encoder_rate_Hz + 1e-9));
    if (j_enc >= enc_next) {
      enc_next = j_enc + 1;
      if (!unplugged) {
        const double c = std::floor(tr.shaft_angle_rad * rig.encoder_counts_per_rev / kTwoPi) + glitch_counts(T);
        enc_counts = static_cast<std::int32_t>(c);
        enc_stamp_s = static_cast<double>(j_enc) / sp.encoder_rate_Hz;
      }
    }
    const auto j_son = static_cast<std::int64_t>(std::floor(T * sp.sonar_rate_Hz + 1e-9));
    if (j_son >= sonar_next) {
      sonar_next = j_son + 1;
      if (!unplugged) {
        sonar_m = std::round(tr.user_x_m / sp.sonar_resolution_m) * sp.sonar_resolution_m;
        sonar_stamp_s = static_cast<double>(j_son) / sp.sonar_rate_Hz;
      }
    }
    // A rate of 0 is a rig without a load cell: no sample, the stamp stays < 0.
    const auto j_load = sp.load_cell_rate_Hz > 0.0
                            ? static_cast<std::int64_t>(std::floor(T * sp.load_cell_rate_Hz + 1e-9))
                            : std::int64_t{-1};
    if (j_load >= load_next) {
      load_next = j_load + 1;
      const double v = tr.tension_N + sp.load_cell_noise_N * load_rng.normal();
      load_N = std::fmin(kLoadCellRange_N, std::fmax(-kLoadCellRange_N, v));
      load_stamp_s = static_cast<double>(j_load) / sp.load_cell_rate_Hz;
    }
  }

  // [control thread]
  void frame(double t, SensorFrame& out) const noexcept {
    out.t_s = t;
    std::uint16_t mask = rx_mask;
    double stamp = rx_stamp_s;
    std::uint32_t count = rx_count;
    for (int i = 0; i < ring_count; ++i) {  // frames that arrived after the last update, by t
      const RadioFrame& fr = ring[static_cast<std::size_t>((ring_head + i) % kRingCapacity)];
      if (fr.arrival_s > t) break;  // in order
      mask = fr.mask;
      stamp = fr.arrival_s;
      ++count;
    }
    out.switches = mask;
    out.switches_stamp_s = stamp;
    out.radio_frames = count;
    out.encoder_counts = enc_counts;
    out.encoder_stamp_s = enc_stamp_s;
    out.sonar_m = sonar_m;
    out.sonar_stamp_s = sonar_stamp_s;
    out.load_cell_N = load_N;
    out.load_cell_stamp_s = load_stamp_s;
    if (faults.active(FaultKind::kSensorNaN, t) != nullptr) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      out.switches_stamp_s = nan;
      out.encoder_stamp_s = nan;
      out.load_cell_N = nan;
    }
  }
};

SensorModel::SensorModel(const SensorParams& sensors, const RigParams& rig, const FaultTimeline& faults,
                         std::uint64_t seed)
    : impl_(new Impl(sensors, rig, faults, seed)) {}

SensorModel::~SensorModel() { delete impl_; }

void SensorModel::update(const TruthSample& truth) noexcept { impl_->update(truth); }

void SensorModel::frame(double t_s, SensorFrame& out) const noexcept { impl_->frame(t_s, out); }

std::uint16_t SensorModel::wearable_switches() const noexcept { return impl_->wearable; }

}  // namespace gpt::plant
