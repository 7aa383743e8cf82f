// Analyses of the verification test (§3.4.1, §3.5.1, Fig. 3.9) on recorded
// closed-loop samples: Table 3.3 force magnitudes and Table 3.2 delays.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "closed_loop.hpp"

namespace gpt::plant::test {

struct Stat {
  double sum = 0, sum2 = 0;
  long n = 0;
  void add(double v) { sum += v; sum2 += v * v; ++n; }
  double mean() const { return n ? sum / static_cast<double>(n) : NAN; }
  double sd() const {
    const double m = static_cast<double>(n);
    return n > 1 ? std::sqrt(std::max(0.0, (sum2 - sum * sum / m) / (m - 1))) : NAN;
  }
};

struct Verification {
  Stat walk_tension_N;      ///< all samples while walking away (0 % BL statistic)
  Stat active_tension_N;    ///< samples between detected onset and termination (20–60 % BL)
  Stat onset_s, termination_s, heel_strike_s, toe_off_s;
  std::vector<double> onset_each_s;  ///< onset_s's samples, episode by episode
  int episodes = 0;
  double work_neg_J = 0, work_pos_J = 0;  ///< cable work on the walker while the brake acts
  int episodes_with_net_positive_work = 0;
};

inline Verification analyse(const std::vector<Sample>& s, double residual_N = 4.5) {
  Verification v;
  const double dt = s.size() > 1 ? s[1].t_s - s[0].t_s : 1e-3;
  auto walking = [](const Sample& a) { return a.mode == WalkerMode::kWalking || a.mode == WalkerMode::kStopping; };
  std::vector<double> r_to, ur_to;  // true toe-offs while walking
  for (std::size_t k = 1; k < s.size(); ++k) {
    const Sample& a = s[k - 1];
    const Sample& b = s[k];
    if (walking(b)) v.walk_tension_N.add(b.tension_N);
    for (int leg = 0; leg < 2; ++leg) {
      const bool ca = leg == 0 ? a.r_contact : a.ur_contact;
      const bool cb = leg == 0 ? b.r_contact : b.ur_contact;
      if (!walking(b) || ca == cb) continue;
      if (!cb) (leg == 0 ? r_to : ur_to).push_back(b.t_s);
      const std::uint16_t mask = leg == 0 ? kResistedMask : kUnresistedMask;
      // Matching wearable edge (Table 3.2: true event vs the wearable's switch signal).
      const long k0 = std::max<long>(1, static_cast<long>(k) - static_cast<long>(0.1 / dt));
      const long k1 = std::min<long>(static_cast<long>(s.size()) - 1, static_cast<long>(k) + static_cast<long>(0.3 / dt));
      double best = NAN;
      for (long j = k0; j <= k1; ++j) {
        const bool wa = (s[j - 1].wearable & mask) != 0, wb = (s[j].wearable & mask) != 0;
        if (wa != wb && wb == cb) {
          const double d = s[j].t_s - b.t_s;
          if (std::isnan(best) || std::fabs(d) < std::fabs(best)) best = d;
        }
      }
      if (!std::isnan(best)) (cb ? v.heel_strike_s : v.toe_off_s).add(best);
    }
  }
  auto latest_before = [](const std::vector<double>& ev, double t, double win) {
    double best = NAN;
    for (double e : ev)
      if (e <= t && t - e <= win) best = e;
    return best;
  };
  // Brake episodes.
  for (std::size_t k = 1; k < s.size(); ++k) {
    if (!(s[k - 1].brake_cmd_A <= 0.0 && s[k].brake_cmd_A > 0.0)) continue;
    const std::size_t ka = k;
    std::size_t kr = ka;
    while (kr < s.size() && s[kr].brake_cmd_A > 0.0) ++kr;
    if (kr >= s.size()) break;
    std::size_t kon = ka;
    while (kon < kr && s[kon].tension_N <= residual_N) ++kon;
    std::size_t koff = kr;
    while (koff < s.size() && s[koff].tension_N >= residual_N) ++koff;
    if (koff >= s.size()) break;
    if (s[ka].mode != WalkerMode::kWalking || s[koff].mode != WalkerMode::kWalking) {  // walking data only
      k = koff;
      continue;
    }
    ++v.episodes;
    const double io = latest_before(ur_to, s[ka].t_s, 0.3);
    const double it = latest_before(r_to, s[kr].t_s, 0.3);
    if (!std::isnan(io) && kon < kr) {
      const double onset = s[kon].t_s - io;
      v.onset_s.add(onset);
      v.onset_each_s.push_back(onset);
    }
    if (!std::isnan(it)) v.termination_s.add(s[koff].t_s - it);
    double w = 0;
    for (std::size_t j = kon; j < koff; ++j) v.active_tension_N.add(s[j].tension_N);
    for (std::size_t j = ka; j < koff; ++j) {
      const double p = -s[j].path_force_N * s[j].v_m_s * dt;
      (p > 0 ? v.work_pos_J : v.work_neg_J) += p;
      w += p;
    }
    if (w > 0) ++v.episodes_with_net_positive_work;
    k = koff;
  }
  return v;
}

inline void print(const char* name, const Verification& v) {
  std::printf("[%s] walk T %.2f±%.2f N | active T %.2f±%.2f N (n=%ld) | onset %.3f±%.3f (%ld) term %.3f±%.3f (%ld) "
              "HS %.3f±%.3f (%ld) TO %.3f±%.3f (%ld) | episodes %d W- %.1f J W+ %.3f J netpos %d\n",
              name, v.walk_tension_N.mean(), v.walk_tension_N.sd(), v.active_tension_N.mean(), v.active_tension_N.sd(),
              v.active_tension_N.n, v.onset_s.mean(), v.onset_s.sd(), v.onset_s.n, v.termination_s.mean(),
              v.termination_s.sd(), v.termination_s.n, v.heel_strike_s.mean(), v.heel_strike_s.sd(),
              v.heel_strike_s.n, v.toe_off_s.mean(), v.toe_off_s.sd(), v.toe_off_s.n, v.episodes, v.work_neg_J,
              v.work_pos_J, v.episodes_with_net_positive_work);
}

}  // namespace gpt::plant::test
