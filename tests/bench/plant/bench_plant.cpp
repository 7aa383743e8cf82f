// Benchmark (label bench): a 60 s walking trial in virtual time, one core.
//   plant+core : the shipped loop (Session) around the virtual plant and the core (seed settings, 40 % BL = 56 N)
//   plant only : VirtualPlant with the same walker, open-loop commands
// Prints the real-time factor (simulated / wall time), RHS evaluations and
// CVODE re-initialisations. Best of N repetitions (N = argv[1], default 5).
// Not a pass/fail timing test: it exits 0 unless the simulation fails.
#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "gpt/core/controller.hpp"
#include "gpt/gptd/devices.hpp"
#include "gpt/gptd/script.hpp"
#include "gpt/plant/virtual_plant.hpp"
#include "gpt/runtime/session.hpp"

using namespace gpt::plant;

namespace {

Scenario walking_60s() {
  Scenario s = default_scenario();
  s.name = "bench-walk-60s";
  s.end_time_s = 60.0;
  s.walk.distance_m = 200.0;  // walks for the whole minute
  ScriptCommand start;
  start.t_s = 0.5;
  start.kind = ScriptKind::kStart;
  start.force_N = 56.0;  // 40 % of the 140 N baseline (§3.4.1)
  s.script = {start};
  s.faults.clear();
  return s;
}

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Row {
  double wall_s = 1e9;
  double cpu_s = 1e9;
  StepperStats st;
  bool ok = true;
};

Row run(const Scenario& s, bool with_core) {
  const double dt = 1e-3;
  gpt::core::Params params;
  params.supervisor.motor_error_window_s = 0.06;
  gpt::gptd::Rig rig = gpt::gptd::make_sim_rig(s, dt);
  rig.devices->start();
  VirtualPlant& be = *rig.plant;
  gpt::core::Controller ctrl(params);
  // The closed loop is the one gptd ships (the runtime's Session tick).
  gpt::runtime::Session session(*rig.devices, ctrl, gpt::gptd::translate_script(s.script, params), rig.sim,
                                nullptr);
  gpt::SensorFrame f;
  const long n = static_cast<long>(s.end_time_s / dt + 0.5);
  bool started = false;
  double t_on = -1.0;  // open loop: start of the current resisted single stance
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = thread_cpu_s();
  for (long k = 1; k <= n; ++k) {
    const double t = static_cast<double>(k) * dt;
    if (with_core) {
      (void)session.tick(static_cast<std::uint64_t>(k), t, dt);
    } else {
      be.read(t, f);
      if (!started && t >= s.script[0].t_s) {
        started = true;
        be.cue(gpt::OperatorCue::kStart, t);
      }
      // Open loop: brake on in resisted single stance (truth), 60 ms ramp (§3.3.3).
      const auto& tr = be.truth_sample();
      const bool resist = tr.r_contact && !tr.ur_contact;
      if (resist && t_on < 0) t_on = t;
      if (!resist) t_on = -1;
      const double i = resist ? 0.1146 * std::min(1.0, (t - t_on) / 0.06) : 0.0;  // eq. 3.3.2 at 56 N
      be.write(gpt::ActuatorCommand{i, 0.75});
    }
  }
  Row r;
  r.cpu_s = thread_cpu_s() - c0;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.st = be.stats();
  r.ok = !be.failed() && be.walker().steps_taken() > 50;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const Scenario s = walking_60s();
  std::printf("gpt_plant_bench: %s, %.0f s simulated at 1 kHz, best of %d, one thread\n", s.name.c_str(), s.end_time_s,
              reps);
  std::printf("%-12s %8s %9s %8s %9s %10s %10s %8s %8s %8s\n", "config", "wall_s", "RTF_wall", "cpu_s", "RTF_cpu",
              "rhs_evals", "rhs/period", "steps", "reinits", "failures");
  bool ok = true;
  for (int mode = 0; mode < 2; ++mode) {
    Row best;
    for (int r = 0; r < reps; ++r) {
      Row x = run(s, mode == 0);
      ok = ok && x.ok;
      if (x.wall_s < best.wall_s) best = x;
    }
    std::printf("%-12s %8.4f %9.0f %8.4f %9.0f %10llu %10.2f %8llu %8llu %8llu\n", mode == 0 ? "plant+core" : "plant only",
                best.wall_s, s.end_time_s / best.wall_s, best.cpu_s, s.end_time_s / best.cpu_s,
                static_cast<unsigned long long>(best.st.rhs_evals),
                static_cast<double>(best.st.rhs_evals) / static_cast<double>(best.st.periods),
                static_cast<unsigned long long>(best.st.steps), static_cast<unsigned long long>(best.st.reinits),
                static_cast<unsigned long long>(best.st.failures));
  }
  return ok ? 0 : 1;
}
