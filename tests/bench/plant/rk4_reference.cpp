// gpt_bench_rk4 — figure 2's reference of tools/bench: the same closed-loop
// trial (gptd's Session tick, the control core with the daemon's embedded
// configuration, the virtual plant) stepped by CVODE as shipped, then by a
// plain fixed-step classical RK4 of the same model (Stepper::set_fixed_step_rk4)
// at steps h = period, period/2, period/4, ... until the RK4 run matches
// the CVODE run within the tolerance below, or h falls below H_MIN.
//
// Agreement (the stated tolerance): over every tick of the run, the pelvis
// position and the cable paid out (shaft angle × spool radius) differ from
// the CVODE run's by at most TOL_M (default 1 mm), and the run completes
// (an explicit method diverges when h is too long for the stiff shaft mode
// of gpt/plant/stepper.hpp). Real-time factor = simulated time / wall time
// of the loop (this process, one thread; no recording, no DDS).
//
// usage: gpt_bench_rk4 [--scenario FILE] [--duration S] [--tol-m M] [--h-min S]
// Prints one JSON object on stdout. Exit 1 when the CVODE run fails.
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "gpt/config/config.hpp"
#include "gpt/core/controller.hpp"
#include "gpt/gptd/devices.hpp"
#include "gpt/gptd/script.hpp"
#include "gpt/plant/scenario.hpp"
#include "gpt/plant/virtual_plant.hpp"
#include "gpt/runtime/session.hpp"

namespace {

struct Run {
  bool completed = false;
  double sim_s = 0.0;
  double wall_s = 0.0;
  double rhs_per_period = 0.0;
  std::uint64_t steps = 0, reinits = 0;  // the integrator's internal steps and re-initialisations
  std::vector<double> pelvis_m, cable_m;
};

Run run(const gpt::plant::Scenario& s, const gpt::core::Params& params, double dt, double end_s, double rk4_h) {
  Run r;
  gpt::gptd::Rig rig = gpt::gptd::make_sim_rig(s, dt);
  if (rk4_h > 0.0) rig.plant->use_fixed_step_rk4(rk4_h);
  rig.devices->start();
  gpt::core::Controller ctrl(params);
  ctrl.reset();
  gpt::runtime::Session session(*rig.devices, ctrl, gpt::gptd::translate_script(s.script, params), rig.sim, nullptr);
  const long n = static_cast<long>(end_s / dt + 0.5);
  r.pelvis_m.reserve(static_cast<std::size_t>(n) + 1);
  r.cable_m.reserve(static_cast<std::size_t>(n) + 1);
  const double radius_m = rig.plant->model_params().r_m;
  const auto t0 = std::chrono::steady_clock::now();
  long k = 0;
  for (; k <= n; ++k) {
    const gpt::runtime::TelemetrySample& x =
        session.tick(static_cast<std::uint64_t>(k), static_cast<double>(k) * dt, dt);
    if (rig.plant->failed()) break;
    r.pelvis_m.push_back(x.truth.pelvis_x_m);
    r.cable_m.push_back(x.truth.shaft_angle_rad * radius_m);
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.completed = k > n;
  r.sim_s = static_cast<double>(k) * dt;
  const auto st = rig.plant->stats();
  r.rhs_per_period = st.periods ? static_cast<double>(st.rhs_evals) / static_cast<double>(st.periods) : 0.0;
  r.steps = st.steps;
  r.reinits = st.reinits;
  rig.devices->stop();
  return r;
}

double max_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) m = std::fmax(m, std::fabs(a[i] - b[i]));
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenario_file;
  double duration_s = -1.0, tol_m = 1e-3, h_min_s = 0.5e-6;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--scenario") scenario_file = argv[i + 1];
    else if (a == "--duration") duration_s = std::atof(argv[i + 1]);
    else if (a == "--tol-m") tol_m = std::atof(argv[i + 1]);
    else if (a == "--h-min") h_min_s = std::atof(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: %s [--scenario FILE] [--duration S] [--tol-m M] [--h-min S]\n", argv[0]);
      return 2;
    }
  }
  if ((argc - 1) % 2 != 0) {
    std::fprintf(stderr, "usage: %s [--scenario FILE] [--duration S] [--tol-m M] [--h-min S]\n", argv[0]);
    return 2;
  }
  const gpt::plant::Scenario s =
      scenario_file.empty() ? gpt::plant::default_scenario() : gpt::plant::load_scenario(scenario_file);
  const gpt::core::Params params = gpt::config::defaults().params;
  const double dt = 1.0 / params.control_rate_Hz;
  const double end_s = duration_s > 0 ? std::fmin(duration_s, s.end_time_s) : s.end_time_s;

  const Run cv = run(s, params, dt, end_s, 0.0);
  std::printf("{\"scenario\": \"%s\", \"simulated_s\": %.3f, \"period_s\": %g, \"tolerance_m\": %g,\n", s.name.c_str(),
              end_s, dt, tol_m);
  std::printf(" \"cvode\": {\"completed\": %s, \"wall_s\": %.4f, \"rtf\": %.1f, \"rhs_per_period\": %.3f, "
              "\"steps\": %llu, \"reinits\": %llu},\n",
              cv.completed ? "true" : "false", cv.wall_s, cv.sim_s / cv.wall_s, cv.rhs_per_period,
              static_cast<unsigned long long>(cv.steps), static_cast<unsigned long long>(cv.reinits));
  std::printf(" \"rk4\": [");
  double match_h = 0.0, match_rtf = 0.0;
  bool first = true;
  for (double h = dt; h >= h_min_s * (1.0 - 1e-9); h *= 0.5) {
    const Run rk = run(s, params, dt, end_s, h);
    const double dx = max_diff(rk.pelvis_m, cv.pelvis_m), dc = max_diff(rk.cable_m, cv.cable_m);
    const bool ok = rk.completed && dx <= tol_m && dc <= tol_m;
    std::printf("%s\n  {\"h_s\": %.6g, \"completed\": %s, \"max_pelvis_diff_m\": %.3g, \"max_cable_diff_m\": %.3g, "
                "\"wall_s\": %.4f, \"rtf\": %.1f, \"rhs_per_period\": %.1f, \"matches\": %s}",
                first ? "" : ",", h, rk.completed ? "true" : "false", std::isfinite(dx) ? dx : 1e300,
                std::isfinite(dc) ? dc : 1e300, rk.wall_s, rk.sim_s / rk.wall_s, rk.rhs_per_period,
                ok ? "true" : "false");
    std::fflush(stdout);
    first = false;
    if (ok) {
      match_h = h;
      match_rtf = rk.sim_s / rk.wall_s;
      break;
    }
  }
  std::printf("],\n \"match_h_s\": %s, \"match_rtf\": %s}\n",
              match_h > 0 ? std::to_string(match_h).c_str() : "null",
              match_h > 0 ? std::to_string(match_rtf).c_str() : "null");
  return cv.completed ? 0 : 1;
}
