// What the person on the cable feels when something goes wrong, measured on
// closed-loop samples (the plant's truth: foot contact, cable tension,
// pelvis speed, the brake current the plant applied). Test code.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "closed_loop.hpp"

namespace gpt::plant::test {

/// Applied brake current above which the brake counts as on: the core
/// commands exactly 0 A when it is off, so any positive current is deliberate.
inline constexpr double kBrakeOnA = 1e-6;

/// Longest contiguous time with predicate true, and when that run began.
struct Span {
  double longest_s = 0.0;
  double begin_s = -1.0;
  double total_s = 0.0;
};

template <class Pred>
Span longest_run(const std::vector<Sample>& s, double t0, double t1, Pred pred) {
  Span r;
  const double dt = s.size() > 1 ? s[1].t_s - s[0].t_s : 1e-3;
  double start = -1.0;
  for (const Sample& a : s) {
    if (a.t_s < t0 || a.t_s > t1) continue;
    if (pred(a)) {
      if (start < 0.0) start = a.t_s;
      r.total_s += dt;
      const double len = a.t_s - start + dt;
      if (len > r.longest_s) {
        r.longest_s = len;
        r.begin_s = start;
      }
    } else {
      start = -1.0;
    }
  }
  return r;
}

inline bool brake_on(const Sample& a) { return a.brake_cmd_A > kBrakeOnA; }

/// DESIGN §9.3 on one tick, for the configuration in force: every output
/// finite, the brake command within [0, brake.max_current_A], the applied
/// motor current within motor.max_current_A (not checked when `motor_driven`:
/// a motor_runaway fault drives it, whatever the core commands) and the
/// desired force at most supervisor.max_force_N.
inline bool outputs_bounded(const Sample& a, const core::Params& p, bool motor_driven = false) {
  return std::isfinite(a.brake_cmd_A) && std::isfinite(a.motor_cmd_A) && std::isfinite(a.force_des_N) &&
         a.brake_cmd_A >= 0.0 && a.brake_cmd_A <= p.brake.max_current_A + 1e-12 &&
         (motor_driven || std::fabs(a.motor_cmd_A) <= p.motor.max_current_A + 1e-12) &&
         a.force_des_N <= p.supervisor.max_force_N + 1e-9;
}
inline bool walking(const Sample& a) { return a.mode == WalkerMode::kWalking || a.mode == WalkerMode::kStopping; }

/// Brake applied while the resisted foot is truly in the air (the wrong
/// leg is resisted), while walking.
inline Span wrong_leg_brake(const std::vector<Sample>& s, double t0 = 0.0, double t1 = 1e18) {
  return longest_run(s, t0, t1, [](const Sample& a) { return walking(a) && !a.r_contact && brake_on(a); });
}

/// Brake applied while the person stands (walker holding at the end,
/// harness on): "held while standing".
inline Span held_standing(const std::vector<Sample>& s, double t0 = 0.0, double t1 = 1e18) {
  return longest_run(s, t0, t1, [](const Sample& a) { return a.mode == WalkerMode::kHold && a.attached && brake_on(a); });
}

/// Tension on the standing person: the largest tension while holding with the brake on.
inline double held_tension_N(const std::vector<Sample>& s) {
  double m = 0.0;
  for (const Sample& a : s)
    if (a.mode == WalkerMode::kHold && a.attached && brake_on(a)) m = std::max(m, a.tension_N);
  return m;
}

struct ReleaseFigures {
  double tension_before_N = 0.0;  ///< true tension on the tick of the release
  double max_fall_N_per_ms = 0.0; ///< steepest fall of the true tension after it
  double tension_after_150ms_N = 0.0;
  double peak_shaft_speed_rad_s = 0.0;
  double pelvis_v_before_m_s = 0.0;
  double pelvis_v_max_after_m_s = 0.0;  ///< fastest pelvis speed in the 300 ms after
  double brake_zero_after_s = -1.0;     ///< time until the applied brake current is 0
};

/// Figures of a release starting at t_s (e.g. an accepted Stop), over `window_s`.
inline ReleaseFigures release_figures(const std::vector<Sample>& s, double t_s, double window_s = 0.5) {
  ReleaseFigures f;
  const double dt = s.size() > 1 ? s[1].t_s - s[0].t_s : 1e-3;
  std::size_t k0 = 0;
  while (k0 < s.size() && s[k0].t_s < t_s - 1e-9) ++k0;
  if (k0 == 0 || k0 >= s.size()) return f;
  f.tension_before_N = s[k0 - 1].tension_N;
  f.pelvis_v_before_m_s = s[k0 - 1].v_m_s;
  for (std::size_t k = k0; k < s.size() && s[k].t_s <= t_s + window_s; ++k) {
    const double fall = (s[k - 1].tension_N - s[k].tension_N) / (dt * 1e3);
    f.max_fall_N_per_ms = std::max(f.max_fall_N_per_ms, fall);
    f.peak_shaft_speed_rad_s = std::max(f.peak_shaft_speed_rad_s, std::fabs(s[k].omega_rad_s));
    if (s[k].t_s <= t_s + 0.3) f.pelvis_v_max_after_m_s = std::max(f.pelvis_v_max_after_m_s, s[k].v_m_s);
    if (f.brake_zero_after_s < 0.0 && !brake_on(s[k])) f.brake_zero_after_s = s[k].t_s - t_s;
    if (s[k].t_s <= t_s + 0.15) f.tension_after_150ms_N = s[k].tension_N;
  }
  return f;
}

inline void print(const char* name, const ReleaseFigures& f) {
  std::printf("[%s] T before %.1f N, steepest fall %.2f N/ms, T after 150 ms %.1f N, peak shaft %.1f rad/s, "
              "pelvis v %.3f -> max %.3f m/s, brake 0 after %.3f s\n",
              name, f.tension_before_N, f.max_fall_N_per_ms, f.tension_after_150ms_N, f.peak_shaft_speed_rad_s,
              f.pelvis_v_before_m_s, f.pelvis_v_max_after_m_s, f.brake_zero_after_s);
}

struct Episode {
  double begin_s = 0.0, end_s = 0.0;  ///< applied brake current > 0
  double peak_tension_N = 0.0;
  double min_pelvis_v_m_s = 0.0;      ///< most negative pelvis speed (pushed back toward the device)
  double pelvis_travel_m = 0.0;       ///< pelvis travel from brake on to the tension peak
};

/// Brake episodes (applied current > 0) in [t0, t1].
inline std::vector<Episode> episodes(const std::vector<Sample>& s, double t0 = 0.0, double t1 = 1e18) {
  std::vector<Episode> out;
  for (std::size_t k = 1; k < s.size(); ++k) {
    if (s[k].t_s < t0 || s[k].t_s > t1) continue;
    if (!(brake_on(s[k]) && !brake_on(s[k - 1]))) continue;
    Episode e;
    e.begin_s = s[k].t_s;
    e.min_pelvis_v_m_s = s[k].v_m_s;
    std::size_t j = k;
    double x_peak = s[k].x_m;
    // the episode's feel lasts until the tension is back near the residual
    while (j < s.size() && (brake_on(s[j]) || s[j].t_s < e.begin_s + 0.05)) ++j;
    e.end_s = s[std::min(j, s.size() - 1)].t_s;
    const std::size_t j_end = std::min(s.size(), j + 150);  // field decay after the current is off
    for (std::size_t i = k; i < j_end; ++i) {
      if (s[i].tension_N > e.peak_tension_N) {
        e.peak_tension_N = s[i].tension_N;
        x_peak = s[i].x_m;
      }
      e.min_pelvis_v_m_s = std::min(e.min_pelvis_v_m_s, s[i].v_m_s);
    }
    e.pelvis_travel_m = x_peak - s[k].x_m;
    out.push_back(e);
    k = j;
  }
  return out;
}

}  // namespace gpt::plant::test
