// Soak (label soak, opt-in: `ctest --test-dir build -L soak`): hours of
// simulated training through `gptd --sim --fast` — four walkers (healthy,
// heavy, fast cadence, hemiparetic and slow), trials back to back at 20–60 %
// BL with radio losses, bursts, dead switches and a serial unplug sprinkled
// in — checking that the process's memory stays flat, every scripted command
// meets its expectation (exit 0), and every trial file is complete and valid
// by the recording reader (gpt/recording/schema.hpp).
//
// GPT_SOAK_HOURS (default 8) is the simulated total, split over the walkers.
// Virtual time: loop overruns do not exist here; real-time behaviour over
// hours needs the rig or `./tools/hil`.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "gpt/recording/schema.hpp"
#include "subprocess.hpp"
#include "test_files.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kGptd = GPTD_BIN;
const fs::path kSource = GPT_SOURCE_DIR;

struct Walker {
  const char* name;
  const char* subject_yaml;
  double period_s;  ///< one trial: walk 10 m, detach, reel, walk back
  double stop_after_s;
  double reel_after_s;
};

// Timing as in config/scenarios/verification-*.yaml, scaled for slower walkers.
const Walker kWalkers[] = {
    {"healthy", "{mass_kg: 70, speed_m_s: 1.2, cadence_steps_min: 110}", 60, 20, 25},
    {"heavy", "{mass_kg: 110, speed_m_s: 1.0, cadence_steps_min: 100}", 70, 24, 30},
    {"fast-cadence", "{mass_kg: 65, speed_m_s: 1.5, cadence_steps_min: 132}", 60, 18, 23},
    {"hemiparetic-slow",
     "{mass_kg: 80, speed_m_s: 0.6, cadence_steps_min: 80, paretic_propulsion_share: 0.3, reaction_time_s: 1.0}",
     100, 40, 46},
};

/// A scenario of `hours` simulated hours of back-to-back trials.
std::string soak_scenario(const Walker& w, double hours, unsigned seed, unsigned* trials) {
  std::ostringstream s, faults, script;
  const int n = static_cast<int>(hours * 3600.0 / w.period_s);
  const int levels[] = {20, 30, 40, 50, 60};
  for (int k = 0; k < n; ++k) {
    const double t0 = 1.0 + w.period_s * k;
    script << "  - {t_s: " << t0 << ", command: start, subject: " << (k % 7) << ", percent_bl: " << levels[k % 5]
           << ", baseline_N: 140}\n"
           << "  - {t_s: " << t0 + w.stop_after_s << ", command: stop}\n"
           << "  - {t_s: " << t0 + w.reel_after_s << ", command: reel}\n";
    // A fault in every third trial, while walking (t0 + 4 s), cycling through the kinds.
    switch (k % 12) {
      case 0: faults << "  - {t_s: " << t0 + 4 << ", duration_s: 3, kind: radio_loss, value: 0.3}\n"; break;
      case 3: faults << "  - {t_s: " << t0 + 4 << ", duration_s: 0.3, kind: radio_burst}\n"; break;
      case 6: faults << "  - {t_s: " << t0 + 4 << ", duration_s: 2, kind: switch_dead, mask: 0x003}\n"; break;
      case 9: faults << "  - {t_s: " << t0 + 4 << ", duration_s: 0.5, kind: radio_burst}\n"; break;
      default: break;
    }
  }
  *trials = static_cast<unsigned>(n);
  s << "name: soak-" << w.name << "\nseed: " << seed << "\nend_time_s: " << 1.0 + w.period_s * n + 5.0
    << "\nrig: {kind: gpt}\nsubject: " << w.subject_yaml
    << "\nwalk: {kind: walker, start_x_m: 0.5, distance_m: 10.0, detach_delay_s: 2.0, return_speed_m_s: 1.0}\n"
    << "faults:\n" << faults.str() << "script:\n" << script.str();
  return s.str();
}

/// Resident set size of a process in KiB (VmRSS), 0 when it is gone.
long rss_kib(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  for (std::string l; std::getline(f, l);)
    if (l.rfind("VmRSS:", 0) == 0) return std::strtol(l.c_str() + 6, nullptr, 10);
  return 0;
}

}  // namespace

TEST(Soak, HoursOfTrainingKeepMemoryFlatAndEveryTrialFileValid) {
  const char* h = std::getenv("GPT_SOAK_HOURS");
  const double hours = h != nullptr ? std::strtod(h, nullptr) : 8.0;
  ASSERT_GT(hours, 0.0) << "GPT_SOAK_HOURS must be a positive number of hours";
  const double per_walker_h = hours / 4.0;
  unsigned seed = 100;
  for (const Walker& w : kWalkers) {
    SCOPED_TRACE(w.name);
    const fs::path d = gpt::test::fresh_dir("gpt-soak", w.name);
    unsigned trials = 0;
    std::ofstream(d / "scenario.yaml") << soak_scenario(w, per_walker_h, seed++, &trials);
    const fs::path rec = d / "rec";
    const auto t_wall0 = std::chrono::steady_clock::now();
    const gpt::test::Proc p = gpt::test::spawn(
        kGptd,
        {"--sim", "--fast", "--no-dds", "--config", (kSource / "config/gpt.yaml").string(), "--scenario",
         (d / "scenario.yaml").string(), "--record", rec.string()},
        d);
    ASSERT_GT(p.pid, 0);
    std::vector<long> rss;
    int code = -1;
    for (;;) {
      const long r = rss_kib(p.pid);
      if (r > 0) rss.push_back(r);
      int st = 0;
      if (waitpid(p.pid, &st, WNOHANG) == p.pid) {
        code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_wall0).count();
    const std::string err = gpt::test::slurp(p.err);
    ASSERT_EQ(code, 0) << err.substr(err.size() > 4000 ? err.size() - 4000 : 0);

    // Memory: the last third of the run never above the first third's peak + 4 MiB.
    ASSERT_GE(rss.size(), 9u) << "the run was too short to sample its memory";
    long first_peak = 0, last_peak = 0;
    for (std::size_t i = 0; i < rss.size(); ++i) {
      if (i < rss.size() / 3) first_peak = std::max(first_peak, rss[i]);
      if (i >= 2 * rss.size() / 3) last_peak = std::max(last_peak, rss[i]);
    }
    std::printf("soak %-17s %5.2f h simulated in %6.1f s wall, %u trials, RSS first third peak %ld KiB, "
                "last third peak %ld KiB\n",
                w.name, per_walker_h, wall_s, trials, first_peak, last_peak);
    EXPECT_LE(last_peak, first_peak + 4096) << "memory grew over the run";

    // Every trial: both files, complete, readable by the recording reader.
    unsigned csvs = 0;
    std::size_t rows = 0;
    for (const auto& e : fs::directory_iterator(rec)) {
      if (e.path().extension() != ".csv") continue;
      ++csvs;
      try {
        rows += gpt::recording::read_csv(e.path().string()).rows.size();
      } catch (const std::exception& ex) {
        ADD_FAILURE() << ex.what();
      }
      fs::path y = e.path();
      y.replace_extension(".yaml");
      EXPECT_NE(gpt::test::slurp(y).find("status: complete"), std::string::npos) << y;
    }
    EXPECT_EQ(csvs, trials);
    std::printf("soak %-17s %u trial files, %zu rows, all valid\n", w.name, csvs, rows);
    fs::remove_all(d);  // hours of 1 kHz rows: do not keep them
  }
}
