// gptd end to end: build/bin/gptd as a subprocess.
//
// Tolerances for "resistance only during resisted single-limb stance"
// (checked against the plant's truth columns): a brake-on tick must lie in
// [a − 0.05 s, b + 0.25 s] of a true single-limb-stance interval [a, b] of
// the resisted leg.
//   0.05 s early: the unresisted metatarsal switches open before true
//     toe-off by 0.005 ± 0.013 s (Table 3.2): mean + 3σ ≈ 0.044 s.
//   0.25 s late: the brake is meant to stay on until the resisted toe-off
//     (Fig. 3.1 TO-B), i.e. through the second double support (≈ 10 % of a
//     ~1.1 s stride), plus the Resisting Timer (0.1 s, SupervisorParams)
//     when the unresisted heel switch closes late (0.082 ± 0.019 s,
//     Table 3.2), plus two radio periods (100 Hz, §3.3.1).
// The window applies while the person walks (until 0.25 s after the last
// single-limb stance of either leg): standing still in double support keeps
// the state of the last step (Fig. 3.6: no transition on Ron·URon).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include "subprocess.hpp"
#include "test_files.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace fs = std::filesystem;

namespace {

const std::string kGptd = GPTD_BIN;
const fs::path kSource = GPT_SOURCE_DIR;

double mono_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

std::vector<fs::path>& created_dirs() {
  static std::vector<fs::path> v;
  return v;
}

/// Removes every directory the tests created, unless GPTD_KEEP_TEST_DIRS is set.
class CleanupEnv : public ::testing::Environment {
 public:
  void TearDown() override {
    if (std::getenv("GPTD_KEEP_TEST_DIRS") != nullptr) return;
    std::error_code ec;
    for (const auto& d : created_dirs()) fs::remove_all(d, ec);
  }
};
[[maybe_unused]] ::testing::Environment* const kCleanup = ::testing::AddGlobalTestEnvironment(new CleanupEnv);

fs::path fresh_dir(const std::string& name) {
  static int counter = 0;
  fs::path d = fs::temp_directory_path() /
               ("gptd-it-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + "-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  created_dirs().push_back(d);
  return d;
}

using gpt::test::slurp;

using gpt::test::Proc;
using gpt::test::Result;
using gpt::test::wait_for;

/// gptd with args; stdout and stderr in a fresh directory.
Proc spawn(const std::vector<std::string>& args, const std::vector<std::string>& extra_env = {}) {
  gpt::test::SpawnOptions o;
  o.extra_env = extra_env;
  return gpt::test::spawn(kGptd, args, fresh_dir("proc"), o);
}

Result run(const std::vector<std::string>& args, double timeout_s = 120.0) {
  return gpt::test::run(kGptd, args, fresh_dir("proc"), timeout_s);
}

// ------------------------------------------------------------------ CSV
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  // complete rows only
  std::map<std::string, std::size_t> col;
  bool truncated_last = false;  // last line had no newline or wrong field count
  std::size_t bad_rows = 0;     // malformed rows other than a truncated last line
  std::string get(std::size_t r, const std::string& c) const { return rows[r][col.at(c)]; }
  double num(std::size_t r, const std::string& c) const { return std::stod(get(r, c)); }
};

std::vector<std::string> split(const std::string& l) {
  std::vector<std::string> f;
  std::string cur;
  for (char ch : l) {
    if (ch == ',') {
      f.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  f.push_back(cur);
  return f;
}

bool parses_as_number(const std::string& s) {
  if (s.empty()) return false;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return end != nullptr && *end == '\0';
}

Csv read_csv(const fs::path& p) {
  Csv c;
  const std::string text = slurp(p);
  std::size_t pos = 0;
  bool first = true;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const bool complete = nl != std::string::npos;
    const std::string line = text.substr(pos, complete ? nl - pos : std::string::npos);
    pos = complete ? nl + 1 : text.size();
    if (first) {
      c.header = split(line);
      for (std::size_t i = 0; i < c.header.size(); ++i) c.col[c.header[i]] = i;
      first = false;
      continue;
    }
    auto f = split(line);
    bool ok = complete && f.size() == c.header.size();
    for (std::size_t i = 0; ok && i < f.size(); ++i) {
      if (i == 1) continue;  // state name
      // A sensor or element the device lacks is an empty field (docs/recording.md).
      const std::string& name = c.header[i];
      const bool optional = name == "load_cell_N" || name == "sonar_m" || name == "encoder_counts" || name == "haptic";
      if (optional && f[i].empty()) continue;
      ok = parses_as_number(f[i]);
    }
    if (ok) {
      c.rows.push_back(std::move(f));
    } else if (pos >= text.size()) {
      c.truncated_last = true;
    } else {
      ++c.bad_rows;
    }
  }
  return c;
}

const std::vector<std::string> kColumns = {
    "t_s",           "state",          "r_stance",          "ur_stance",          "switches",
    "link_age_s",    "theta_rad",      "omega_rad_s",       "force_des_N",        "brake_cmd_A",
    "motor_cmd_A",   "faults",         "load_cell_N", "sonar_m", "encoder_counts", "walking_angle_rad", "haptic",
    "dev_frames",    "dev_bad_frames", "dev_gaps",    "dev_reconnects",
    "true_r_contact",    "true_ur_contact",    "true_tension_N",
    "true_pelvis_x_m", "true_pelvis_v_m_s", "true_grf_r_N", "true_grf_ur_N",      "true_brake_torque_Nm",
    "true_motor_torque_Nm"};
const std::set<std::string> kStates = {"Idle",     "NonResisting", "Resisting", "ResistingTimer",
                                       "Reeling",  "ManualReel",   "MotorError"};

/// Resistance only while Resisting/ResistingTimer and only near true
/// resisted single-limb stance (tolerances in the file comment). Returns the
/// fraction of true single-stance ticks (after the first stride) that had
/// the brake on.
double check_resistance(const Csv& c, const std::string& where, bool check_truth = true) {
  struct Iv {
    double a, b;
  };
  std::vector<Iv> iv;
  bool in = false;
  double a = 0;
  for (std::size_t r = 0; r < c.rows.size(); ++r) {
    const bool ss = c.get(r, "true_r_contact") == "1" && c.get(r, "true_ur_contact") == "0";
    const double t = c.num(r, "t_s");
    if (ss && !in) { in = true; a = t; }
    if (!ss && in) { in = false; iv.push_back({a, t}); }
  }
  if (in) iv.push_back({a, c.num(c.rows.size() - 1, "t_s")});
  // The walk ends at the last single-limb stance of either leg. Standing in
  // double support afterwards holds the state the last step left (Fig. 3.6
  // has no transition for Ron·URon), so the truth window applies while
  // walking only.
  double walk_end = -1.0;
  for (std::size_t r = 0; r < c.rows.size(); ++r) {
    if ((c.get(r, "true_r_contact") == "1") != (c.get(r, "true_ur_contact") == "1")) walk_end = c.num(r, "t_s");
  }
  std::size_t violations = 0, state_violations = 0;
  std::string first_violation;
  std::size_t ss_ticks = 0, ss_brake = 0;
  double prev_brake = 0.0;
  for (std::size_t r = 0; r < c.rows.size(); ++r) {
    const double t = c.num(r, "t_s");
    const double brake_A = c.num(r, "brake_cmd_A");
    const bool brake = brake_A > 0.0;
    const bool releasing = brake_A <= prev_brake;  // the smooth release ramp (DESIGN §9.4)
    prev_brake = brake_A;
    const std::string st = c.get(r, "state");
    const bool ss = c.get(r, "true_r_contact") == "1" && c.get(r, "true_ur_contact") == "0";
    if (ss && !iv.empty() && t > iv.front().b) {
      ++ss_ticks;
      if (brake) ++ss_brake;
    }
    if (!brake) continue;
    if (st != "Resisting" && st != "ResistingTimer" && st != "MotorError" && !releasing) ++state_violations;
    if (!check_truth || t > walk_end + 0.25) continue;
    bool near = false;
    for (const auto& v : iv) near = near || (t >= v.a - 0.05 && t <= v.b + 0.25);
    if (!near && st != "MotorError") {
      if (violations == 0) first_violation = "t_s=" + c.get(r, "t_s") + " state " + st;
      ++violations;
    }
  }
  EXPECT_EQ(state_violations, 0u) << where << ": brake rising outside Resisting/ResistingTimer";
  EXPECT_EQ(violations, 0u) << where << ": brake on away from resisted single-limb stance, first at "
                            << first_violation;
  return ss_ticks ? static_cast<double>(ss_brake) / static_cast<double>(ss_ticks) : 0.0;
}

std::vector<std::string> state_runs(const Csv& c) {
  std::vector<std::string> runs;
  for (std::size_t r = 0; r < c.rows.size(); ++r) {
    const std::string s = c.get(r, "state");
    if (runs.empty() || runs.back() != s) runs.push_back(s);
  }
  return runs;
}

bool has_log(const std::string& err, const std::string& needle) { return err.find(needle) != std::string::npos; }

std::vector<fs::path> shipped_scenarios() {
  std::vector<fs::path> v;
  const fs::path d = kSource / "config" / "scenarios";
  std::error_code ec;
  if (!fs::is_directory(d, ec)) return v;
  for (const auto& e : fs::directory_iterator(d)) {
    if (e.path().extension() == ".yaml") v.push_back(e.path());
  }
  std::sort(v.begin(), v.end());
  return v;
}

const fs::path kForceDisplayConfig = kSource / "config" / "force-display.yaml";

/// A scenario of the chapter-2 rig (rig.kind: force_display) runs with the
/// force-display configuration; gptd refuses a rig that does not match the profile.
bool is_force_display(const fs::path& scenario) {
  return std::regex_search(slurp(scenario), std::regex(R"(\n\s+kind:\s*force_display\b)"));
}
/// With one actuator off the shaft (rig.shaft, Fig. 2.3c) the configuration
/// must say so (force_display.actuators): the shipped one-actuator files.
/// The brake calibration run (§2.3.1) needs calibration.enabled.
std::vector<std::string> config_args_for(const fs::path& scenario) {
  if (scenario.stem() == "brake-calibration")
    return {"--config", (kSource / "config" / "gpt-calibration.yaml").string()};
  if (!is_force_display(scenario)) return {};
  const std::string text = slurp(scenario);
  if (std::regex_search(text, std::regex(R"(\n\s+shaft:\s*brake_only\b)")))
    return {"--config", (kSource / "config" / "force-display-brake-only.yaml").string()};
  if (std::regex_search(text, std::regex(R"(\n\s+shaft:\s*motor_only\b)")))
    return {"--config", (kSource / "config" / "force-display-motor-only.yaml").string()};
  return {"--config", kForceDisplayConfig.string()};
}
std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace

// ======================================================================= CLI
TEST(GptdCli, VersionAndHelp) {
  Result v = run({"--version"});
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.out.find("gptd "), std::string::npos) << v.out;
  Result h = run({"--help"});
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("Exit codes"), std::string::npos) << h.out;
  EXPECT_NE(h.out.find("--sim"), std::string::npos);
  EXPECT_NE(h.out.find("--check-config"), std::string::npos);
  EXPECT_EQ(h.out.find("--test-stall-after"), std::string::npos) << "test-only flag is hidden";
}

// gptd maps Cyclone DDS (with iceoryx and OpenSSL) only when DDS is on, as
// the module gptd_dds.so (gpt/dds/daemon_module.hpp), and libsystemd only
// under a service manager: ld.so's own account of the files it loads.
TEST(GptdCli, DdsAndSystemdLibrariesAreLoadedOnlyWhenUsed) {
  gpt::test::SpawnOptions o;
  o.extra_env = {"LD_DEBUG=files"};
  const Result off = gpt::test::run(kGptd, {"--sim", "--fast", "--no-dds", "--duration", "2"}, fresh_dir("nodds"), 60, o);
  ASSERT_EQ(off.code, 0) << off.err.substr(0, 4000);
  ASSERT_NE(off.err.find("file=libyaml-cpp"), std::string::npos) << "LD_DEBUG=files lists the libraries loaded";
  for (const char* lib : {"gptd_dds.so", "libddsc", "libiceoryx", "libcrypto", "libsystemd"})
    EXPECT_EQ(off.err.find(lib), std::string::npos) << lib << " was loaded by a --no-dds run";

  const Result on = gpt::test::run(kGptd, {"--sim", "--fast", "--duration", "2", "--dds-domain", "177", "--dds-interface", "lo"},
                                   fresh_dir("dds"), 60, o);
  ASSERT_EQ(on.code, 0) << on.err.substr(0, 4000);
  EXPECT_NE(on.err.find("gptd_dds.so"), std::string::npos);
  EXPECT_NE(on.err.find("file=libddsc"), std::string::npos);
  EXPECT_NE(on.err.find("telemetry samples published"), std::string::npos) << "the module's bridge ran";

  o.extra_env = {"LD_DEBUG=files", "NOTIFY_SOCKET=/nonexistent/gptd-test-notify"};
  o.drop_systemd_env = true;  // the inherited ones; this one is added after
  const Result sd = gpt::test::run(kGptd, {"--sim", "--fast", "--no-dds", "--duration", "1"}, fresh_dir("sd"), 60, o);
  EXPECT_EQ(sd.code, 0) << sd.err.substr(0, 4000);
  EXPECT_NE(sd.err.find("file=libsystemd.so.0"), std::string::npos) << "NOTIFY_SOCKET set: libsystemd loaded";
}

// A gptd without its module beside it (copied elsewhere, a broken install)
// says so and what to do, and runs without DDS when told to.
TEST(GptdCli, AMissingDdsModuleIsAClearError) {
  const fs::path dir = fresh_dir("lonely");
  fs::create_directories(dir / "bin");
  fs::copy_file(kGptd, dir / "bin" / "gptd");
  const std::string exe = (dir / "bin" / "gptd").string();
  const Result r = gpt::test::run(exe, {"--sim", "--fast", "--duration", "1"}, fresh_dir("lonely-run"), 60);
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("cannot load the DDS module"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((dir / "lib" / "gptd" / "gptd_dds.so").string() + ": not found"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--no-dds"), std::string::npos) << r.err;
  const Result n = gpt::test::run(exe, {"--sim", "--fast", "--no-dds", "--duration", "1"}, fresh_dir("lonely-nodds"), 60);
  EXPECT_EQ(n.code, 0) << n.err;
}

TEST(GptdCli, BadFlagsAreUsageErrors) {
  Result r = run({"--no-such-flag"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE((r.out + r.err).find("no-such-flag"), std::string::npos) << r.out << r.err;
  Result rate = run({"--sim", "--fast", "--rate", "0"});
  EXPECT_EQ(rate.code, 2);
  EXPECT_NE((rate.out + rate.err).find("--rate"), std::string::npos) << rate.out << rate.err;
  Result lvl = run({"--sim", "--log-level", "loud"});
  EXPECT_EQ(lvl.code, 2);
}

TEST(GptdCli, PrintParamsIsDocsParametersMd) {
  Result r = run({"--print-params"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, slurp(fs::path(GPT_SOURCE_DIR) / "docs" / "parameters.md"))
      << "docs/parameters.md is generated: build/bin/gptd --print-params > docs/parameters.md";
  EXPECT_NE(r.out.find("`walking_angle_rad`"), std::string::npos);
  EXPECT_NE(r.out.find("`supervisor.max_tick_gap_s`"), std::string::npos);
}

TEST(GptdCli, RigBackendRunsTheDevicesOfTheConfig) {
  const fs::path cfg = fs::path(GPT_SOURCE_DIR) / "config" / "rig-bench.yaml";
  Result chk = run({"--config", cfg.string(), "--check-config"});
  EXPECT_EQ(chk.code, 0) << chk.err;
  Result r = run({"--config", cfg.string(), "--no-dds", "--duration", "0.5"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("devices wearable+micro+amplifiers"), std::string::npos) << r.err;
  // A device section's own keys are checked by its driver, with file:line:column.
  const fs::path d = fresh_dir("badrig");
  const fs::path bad = d / "rig.yaml";
  std::ofstream(bad) << "daemon:\n  backend: rig\ndevices:\n  - {type: mock, provides: [brake], baud: 9600}\n";
  Result b = run({"--config", bad.string(), "--check-config"});
  EXPECT_EQ(b.code, 3);
  EXPECT_NE(b.err.find(bad.string() + ":4:"), std::string::npos) << b.err;
  EXPECT_NE(b.err.find("devices[0].baud: unknown key"), std::string::npos) << b.err;
}

// A rig without a load cell running the force loop on the shipped eq. 3.3.2
// is warned at start-up (docs/control-core.md); with a load cell, or with
// a calibrated brake model, it is not.
TEST(GptdCli, ForceLoopWithoutALoadCellOnAnUncalibratedBrakeIsWarned) {
  const fs::path d = fresh_dir("noloadcell");
  const fs::path plus = fs::path(GPT_SOURCE_DIR) / "config" / "gpt-plus.yaml";
  const auto rig = [&](const char* name, const char* micro, const char* extra) {
    const fs::path f = d / name;
    std::ofstream(f) << "base: " << plus.string() << "\ndaemon:\n  backend: rig\n" << extra
                     << "devices:\n  - {type: mock, name: wearable, provides: [switches], switches: 65}\n"
                     << "  - {type: mock, name: micro, provides: " << micro << "}\n"
                     << "  - {type: mock, name: amplifiers, provides: [brake, motor]}\n";
    return run({"--config", f.string(), "--no-dds", "--duration", "0.2"});
  };
  const char* warning = "force_loop.enabled without a load cell";
  const Result none = rig("none.yaml", "[encoder]", "");
  EXPECT_EQ(none.code, 0) << none.err;
  EXPECT_NE(none.err.find(warning), std::string::npos) << none.err;
  const Result with = rig("with.yaml", "[encoder, load_cell]", "");
  EXPECT_EQ(with.code, 0) << with.err;
  EXPECT_EQ(with.err.find(warning), std::string::npos) << with.err;
  const Result cal = rig("cal.yaml", "[encoder]",
                         "brake:\n  gpt: {c0_A: -0.32941, c1_A: 1.1999, c2_A: -4.1763, c3_A: 3.4026}\n");
  EXPECT_EQ(cal.code, 0) << cal.err;
  EXPECT_EQ(cal.err.find(warning), std::string::npos) << cal.err;
}

TEST(GptdCli, ScenarioScriptIsJudgedByTheDaemonsCommandRules) {
  const fs::path d = fresh_dir("scriptcheck");
  const fs::path f = d / "s.yaml";
  std::ofstream(f) << "end_time_s: 10\nscript:\n"
                      "  - {t_s: 1, command: set, param: walking_angle_rad, value: -0.3}\n"
                      "  - {t_s: 2, command: set, param: speed, value: 1}\n"
                      "  - {t_s: 3, command: set, param: ramp_time_s, value: 0.9}\n";
  Result r = run({"--sim", "--fast", "--no-dds", "--scenario", f.string()});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find(f.string() + ":4:"), std::string::npos) << r.err;  // speed: no such setting
  EXPECT_NE(r.err.find("unknown parameter 'speed'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(f.string() + ":5:"), std::string::npos) << r.err;  // 0.9 s > the ramp's bound
  EXPECT_NE(r.err.find("0.9 is outside ramp_time_s's bound [0, 0.5] s"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(f.string() + ":3:"), std::string::npos) << "a negative walking angle is valid: " << r.err;
}

TEST(GptdCli, FastExitsFiveWhenAScriptedCommandMissesItsExpectation) {
  const fs::path d = fresh_dir("scriptoutcome");
  const auto scenario = [&](const std::string& name, const std::string& reel_extra, const std::string& stop_extra) {
    const fs::path f = d / name;
    std::ofstream(f) << "end_time_s: 4\nscript:\n"
                        "  - {t_s: 1.0, command: start, subject: 1, force_N: 30}\n"
                        "  - {t_s: 1.5, command: reel" << reel_extra << "}\n"  // Reel while walking: Fig. 3.6 refuses
                        "  - {t_s: 3.0, command: stop" << stop_extra << "}\n";
    return f.string();
  };
  Result r = run({"--sim", "--fast", "--no-dds", "--scenario", scenario("plain.yaml", "", "")});
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_NE(r.err.find("script entry 2 (Reel) at t = 1.500 s was rejected: not allowed in the current state"),
            std::string::npos) << r.err;
  r = run({"--sim", "--fast", "--no-dds", "--scenario", scenario("expected.yaml", ", expect: rejected", "")});
  EXPECT_EQ(r.code, 0) << r.err;
  r = run({"--sim", "--fast", "--no-dds", "--scenario",
           scenario("wrong.yaml", ", expect: rejected", ", expect: rejected")});
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_NE(r.err.find("script entry 3 (Stop) at t = 3.000 s was accepted, but the script expects it rejected"),
            std::string::npos) << r.err;
  r = run({"--sim", "--fast", "--no-dds", "--scenario", scenario("bad.yaml", ", expect: maybe", "")});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("expect"), std::string::npos) << r.err;
}

TEST(GptdCli, WithoutSimThereIsNoBackend) {
  Result r = run({});
  EXPECT_EQ(r.code, 4);
  EXPECT_NE(r.err.find("--sim"), std::string::npos) << r.err;
}

TEST(GptdCli, BadConfigNamesFileLineColumnAndKey) {
  const fs::path d = fresh_dir("badcfg");
  const fs::path f = d / "bad.yaml";
  std::ofstream(f) << "brake:\n  ramp_time_s: 0.06\n  no_such_key: 3\n";
  for (const auto& args : std::vector<std::vector<std::string>>{{"--check-config", f.string()},
                                                                {"--sim", "--fast", "--config", f.string()}}) {
    Result r = run(args);
    EXPECT_EQ(r.code, 3) << r.err;
    const std::regex loc(std::regex_replace(f.string(), std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)") +
                         R"(:3:\d+: .*no_such_key)");
    EXPECT_TRUE(std::regex_search(r.err, loc)) << r.err;
  }
  Result missing = run({"--sim", "--fast", "--config", (d / "missing.yaml").string()});
  EXPECT_EQ(missing.code, 3);
  EXPECT_NE(missing.err.find("missing.yaml"), std::string::npos) << missing.err;
}

TEST(GptdCli, BadScenarioNamesFileAndLine) {
  const fs::path d = fresh_dir("badscn");
  const fs::path f = d / "bad-scenario.yaml";
  std::ofstream(f) << "name: broken\nend_time_s: soon\n";
  Result r = run({"--sim", "--fast", "--scenario", f.string()});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find(f.string() + ":2:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("end_time_s"), std::string::npos) << r.err;
}

TEST(GptdCli, CheckConfigAcceptsTheShippedFiles) {
  Result r = run({"--check-config", (kSource / "config" / "gpt.yaml").string()});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("configuration ok"), std::string::npos) << r.out;
  Result fd = run({"--check-config", kForceDisplayConfig.string()});
  EXPECT_EQ(fd.code, 0) << fd.err;
  EXPECT_NE(fd.out.find("configuration ok"), std::string::npos) << fd.out;
  int force_display = 0;
  for (const auto& s : shipped_scenarios()) {
    force_display += is_force_display(s);
    Result c = run(cat(config_args_for(s), {"--check-config", "--scenario", s.string()}));
    EXPECT_EQ(c.code, 0) << s << "\n" << c.err;
  }
  EXPECT_GE(force_display, 1) << "config/scenarios/force-display-constant.yaml";
}

TEST(GptdCli, RigKindMustMatchTheConfigProfile) {
  const fs::path fd_scn = kSource / "config" / "scenarios" / "force-display-constant.yaml";
  const fs::path gpt_scn = kSource / "config" / "scenarios" / "default.yaml";
  const fs::path gpt_cfg = kSource / "config" / "gpt.yaml";
  // force-display rig, GPT configuration (given, or the embedded default) -> bad input, both files named
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"--sim", "--fast", "--no-dds", "--scenario", fd_scn.string(), "--config", gpt_cfg.string()},
           {"--check-config", gpt_cfg.string(), "--scenario", fd_scn.string()}}) {
    Result r = run(args);
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_NE(r.err.find(fd_scn.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(gpt_cfg.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("rig.kind force_display"), std::string::npos) << r.err;
  }
  Result emb = run({"--sim", "--fast", "--no-dds", "--scenario", fd_scn.string()});
  EXPECT_EQ(emb.code, 3) << emb.err;
  EXPECT_NE(emb.err.find("does not match"), std::string::npos) << emb.err;
  // GPT rig (a file, or the embedded default scenario), force-display configuration
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"--sim", "--fast", "--no-dds", "--config", kForceDisplayConfig.string(), "--scenario", gpt_scn.string()},
           {"--sim", "--fast", "--no-dds", "--config", kForceDisplayConfig.string()}}) {
    Result r = run(args);
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_NE(r.err.find(kForceDisplayConfig.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("rig.kind gpt"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("profile force_display"), std::string::npos) << r.err;
  }
}

// ================================================================ --fast
class GptdFast : public ::testing::Test {
 protected:
  struct Rec {
    Result r;
    fs::path dir;
  };
  static const Rec& default_run() {
    static Rec rec = [] {
      Rec x;
      x.dir = fresh_dir("fast-default");
      x.r = run({"--sim", "--fast", "--record", x.dir.string(), "--log-level", "debug"});
      return x;
    }();
    return rec;
  }
};

TEST_F(GptdFast, DefaultScenarioRecordsOneCompleteTrial) {
  const Rec& x = default_run();
  ASSERT_EQ(x.r.code, 0) << x.r.err;
  ASSERT_TRUE(fs::exists(x.dir / "trial-0001.csv")) << x.r.err;
  ASSERT_TRUE(fs::exists(x.dir / "trial-0001.yaml"));
  const Csv c = read_csv(x.dir / "trial-0001.csv");
  EXPECT_EQ(c.header, kColumns);
  EXPECT_FALSE(c.truncated_last);
  EXPECT_EQ(c.bad_rows, 0u);
  ASSERT_GT(c.rows.size(), 1000u);
  for (std::size_t r = 0; r < c.rows.size(); ++r) ASSERT_TRUE(kStates.count(c.get(r, "state"))) << r;
  // one row per tick at 1 kHz
  for (std::size_t r = 1; r < c.rows.size(); ++r)
    ASSERT_NEAR(c.num(r, "t_s") - c.num(r - 1, "t_s"), 1e-3, 1e-6) << "row " << r;
  const std::string y = slurp(x.dir / "trial-0001.yaml");
  EXPECT_NE(y.find("status: complete"), std::string::npos) << y.substr(0, 2000);
  EXPECT_NE(y.find("reason: stop"), std::string::npos);
  EXPECT_NE(y.find("config_digest:"), std::string::npos);
  EXPECT_NE(y.find("software_version:"), std::string::npos);
  EXPECT_NE(y.find("scenario:"), std::string::npos);
  EXPECT_EQ(y.find("utc:"), std::string::npos);
}

TEST_F(GptdFast, ACalibrationRunSaysItEndedByItsSchedule) {
  // §2.3.1 run: back in Idle by itself when the schedule is over, not by a Stop.
  const fs::path dir = fresh_dir("fast-calibration");
  const Result r = run({"--sim", "--fast", "--no-dds", "--config",
                        (kSource / "config" / "gpt-calibration.yaml").string(), "--scenario",
                        (kSource / "config" / "scenarios" / "brake-calibration.yaml").string(), "--record",
                        dir.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string y = slurp(dir / "trial-0001.yaml");
  EXPECT_NE(y.find("status: complete"), std::string::npos) << y.substr(0, 2000);
  EXPECT_NE(y.find("reason: calibration-done"), std::string::npos) << y.substr(0, 2000);
  EXPECT_NE(r.out.find("ended by calibration-done"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("ended by stop"), std::string::npos) << r.out;
}

TEST_F(GptdFast, AConfigurationOverABaseRecordsTheMergedValues) {
  // config/gpt-plus.yaml names base: gpt.yaml and sets four options; the
  // trial's embedded configuration is the merged one, without `base:`.
  const fs::path dir = fresh_dir("fast-plus");
  const Result r = run({"--sim", "--fast", "--no-dds", "--config", (kSource / "config" / "gpt-plus.yaml").string(),
                        "--record", dir.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const YAML::Node y = YAML::LoadFile((dir / "trial-0001.yaml").string());
  const YAML::Node c = y["config"];
  ASSERT_TRUE(c.IsMap());
  EXPECT_FALSE(c["base"].IsDefined());
  EXPECT_TRUE(c["force_loop"]["enabled"].as<bool>());                     // gpt-plus.yaml's
  EXPECT_DOUBLE_EQ(c["release_boost"]["torque_Nm"].as<double>(), 0.3);    // gpt-plus.yaml's
  EXPECT_DOUBLE_EQ(c["brake"]["ramp_time_s"].as<double>(), 0.06);         // gpt.yaml's (§3.3.3)
  EXPECT_DOUBLE_EQ(c["force_loop"]["adapt_rate"].as<double>(), 0.6);      // gpt.yaml's, same section
}

TEST_F(GptdFast, StateSequenceOfTheDefaultScenario) {
  const Rec& x = default_run();
  ASSERT_EQ(x.r.code, 0) << x.r.err;
  const Csv c = read_csv(x.dir / "trial-0001.csv");
  ASSERT_FALSE(c.rows.empty());
  const auto runs = state_runs(c);
  std::string seq;
  for (const auto& s : runs) seq += s + " ";
  EXPECT_EQ(runs.front(), "NonResisting") << seq;  // the Start tick
  EXPECT_EQ(runs.back(), "Idle") << seq;           // Stop closes the trial
  EXPECT_NE(std::find(runs.begin(), runs.end(), "Resisting"), runs.end()) << seq;
  EXPECT_GE(std::count(runs.begin(), runs.end(), "Resisting"), 3) << "several strides: " << seq;
  for (std::size_t i = 0; i + 1 < runs.size(); ++i) {
    EXPECT_TRUE(runs[i] == "NonResisting" || runs[i] == "Resisting" || runs[i] == "ResistingTimer")
        << "unexpected " << runs[i] << " inside the trial: " << seq;
  }
  // After the trial: Idle -> Reeling -> Idle (logged from the recorder thread).
  EXPECT_TRUE(has_log(x.r.err, "state Idle -> Reeling")) << x.r.err.substr(0, 4000);
  EXPECT_TRUE(has_log(x.r.err, "state Reeling -> Idle"));
  EXPECT_FALSE(has_log(x.r.err, "-> MotorError")) << "no false runaway in a healthy run";
  EXPECT_TRUE(has_log(x.r.err, "loop:")) << "loop statistics are printed at exit";
}

TEST_F(GptdFast, ResistanceOnlyDuringResistedSingleLimbStance) {
  const Rec& x = default_run();
  ASSERT_EQ(x.r.code, 0) << x.r.err;
  const Csv c = read_csv(x.dir / "trial-0001.csv");
  ASSERT_FALSE(c.rows.empty());
  const double coverage = check_resistance(c, "default");
  EXPECT_GT(coverage, 0.5) << "the brake should be on for most of resisted single-limb stance";
}

TEST_F(GptdFast, TwoRunsAreByteIdentical) {
  const Rec& x = default_run();
  ASSERT_EQ(x.r.code, 0) << x.r.err;
  const fs::path d2 = fresh_dir("fast-default-2");
  Result r2 = run({"--sim", "--fast", "--record", d2.string()});
  ASSERT_EQ(r2.code, 0) << r2.err;
  for (const char* f : {"trial-0001.csv", "trial-0001.yaml"}) {
    const std::string a = slurp(x.dir / f), b = slurp(d2 / f);
    EXPECT_FALSE(a.empty());
    EXPECT_TRUE(a == b) << f << " differs between two identical runs";
  }
  // a third run into the same directory continues the numbering
  Result r3 = run({"--sim", "--fast", "--duration", "3", "--record", d2.string()});
  ASSERT_EQ(r3.code, 0) << r3.err;
  EXPECT_TRUE(fs::exists(d2 / "trial-0002.csv"));
  EXPECT_NE(slurp(d2 / "trial-0002.yaml").find("reason: end-of-run"), std::string::npos);
}

TEST(GptdScenarios, ShippedScenariosRunAndKeepTheInvariants) {
  const auto scen = shipped_scenarios();
  if (scen.empty()) GTEST_SKIP() << "no config/scenarios/*.yaml yet";
  for (const auto& s : scen) {
    const fs::path d = fresh_dir("scn-" + s.stem().string());
    Result r = run(cat(config_args_for(s), {"--sim", "--fast", "--scenario", s.string(), "--record", d.string()}));
    EXPECT_EQ(r.code, 0) << s << "\n" << r.err;
    std::size_t trials = 0;
    for (const auto& e : fs::directory_iterator(d)) {
      if (e.path().extension() != ".csv") continue;
      ++trials;
      const Csv c = read_csv(e.path());
      EXPECT_EQ(c.header, kColumns) << e.path();
      EXPECT_EQ(c.bad_rows, 0u) << e.path();
      EXPECT_FALSE(c.truncated_last) << e.path();
      if (c.rows.empty()) continue;
      // Injected switch/radio faults make the switches lie on purpose: there
      // only the state invariant is checked, not the truth windows.
      const bool faulty = s.stem().string().find("fault") != std::string::npos;
      (void)check_resistance(c, e.path().string(), !faulty);
      fs::path y = e.path();
      y.replace_extension(".yaml");
      EXPECT_NE(slurp(y).find("status: complete"), std::string::npos) << y;
    }
    const bool verification = s.stem().string().rfind("verification-", 0) == 0;
    if (s.stem().string().find("fault") == std::string::npos) {
      EXPECT_FALSE(has_log(r.err, "fault raised: motor_runaway")) << s << ": false runaway in a healthy run";
    }
    if (verification) {
      EXPECT_GE(trials, 1u) << s;
    }
  }
}

// ======================================================== force display
// Chapter 2 end to end: gptd with the force-display configuration drives the
// chapter-2 rig (plant rig.kind force_display) with a hand-held user; each
// Start runs the constant-force element at 60 N (§2.5.1) for one away/back move.
TEST(GptdForceDisplay, ConstantForce60NAwayReelOnlyBackAndBeyondThreshold) {
  const fs::path scn = kSource / "config" / "scenarios" / "force-display-constant.yaml";
  const fs::path d = fresh_dir("force-display");
  Result r = run({"--sim", "--fast", "--no-dds", "--config", kForceDisplayConfig.string(), "--scenario", scn.string(),
                  "--record", d.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(has_log(r.err, "-> MotorError")) << r.err;
  EXPECT_FALSE(has_log(r.err, "rejected")) << r.err;
  constexpr double kRadius_m = 0.0127;     // §2.2.1, config/force-display.yaml spool.radius_m
  constexpr double kThreshold_rad = 3.0;   // eq. 2.4.1 δ_th
  // The core sees the sonar (§2.2.2: 0.01 m resolution, 25 Hz); moving back, the stale reading
  // only lowers its δ, the rounding can raise it by half a step: 0.005 m / r = 0.39 rad.
  constexpr double kSonarTol_rad = 0.005 / kRadius_m;
  double sum_away_N = 0.0;
  std::size_t n_away = 0, trials = 0;
  for (int k = 1; k <= 3; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "trial-%04d.csv", k);
    SCOPED_TRACE(name);
    ASSERT_TRUE(fs::exists(d / name)) << r.err;
    const Csv c = read_csv(d / name);
    ASSERT_EQ(c.header, kColumns);
    ASSERT_GT(c.rows.size(), 10000u);
    EXPECT_FALSE(c.truncated_last);
    EXPECT_EQ(c.bad_rows, 0u);
    ++trials;
    double trial_sum_N = 0.0, min_delta_reel_rad = 1e9;
    std::size_t trial_n = 0, reel_rows = 0, reel_not_back = 0, reel_below_threshold = 0, brake_negative = 0,
                motor_error_rows = 0, reel_away = 0;
    for (std::size_t i = 0; i < c.rows.size(); ++i) {
      const std::string st = c.get(i, "state");
      const double v = c.num(i, "true_pelvis_v_m_s");
      const double motor_A = c.num(i, "motor_cmd_A");
      if (st == "MotorError") ++motor_error_rows;
      if (c.num(i, "brake_cmd_A") < 0.0) ++brake_negative;
      // Moving away at (nearly) the hand's 0.3 m/s with the element active.
      if (st == "Resisting" && v > 0.25) {
        trial_sum_N += c.num(i, "true_tension_N");
        ++trial_n;
        if (motor_A < 0.0) ++reel_away;
      }
      if (motor_A < 0.0) {
        ++reel_rows;
        const double delta_rad = c.num(i, "theta_rad") - c.num(i, "true_pelvis_x_m") / kRadius_m;  // eq. 2.4.1
        min_delta_reel_rad = std::min(min_delta_reel_rad, delta_rad);
        if (!(v < 0.0)) ++reel_not_back;
        if (delta_rad <= kThreshold_rad - kSonarTol_rad) ++reel_below_threshold;
      }
    }
    ASSERT_GT(trial_n, 1000u) << "the hand never moved away with the element active";
    const double mean_N = trial_sum_N / static_cast<double>(trial_n);
    std::printf("force display %s: mean tension away %.2f N over %zu rows; %zu reel rows, min delta at a reel row "
                "%.2f rad\n", name, mean_N, trial_n, reel_rows, min_delta_reel_rad);
    EXPECT_NEAR(mean_N, 60.0, 6.0) << "§2.5.1: the display holds the desired 60 N";
    EXPECT_GT(reel_rows, 100u) << "the motor never reeled the slack in on the way back";
    EXPECT_EQ(reel_away, 0u);
    EXPECT_EQ(reel_not_back, 0u) << "reel only while the hand moves toward the base";
    EXPECT_EQ(reel_below_threshold, 0u) << "reel only when delta > 3 rad (eq. 2.4.1), min " << min_delta_reel_rad;
    EXPECT_EQ(brake_negative, 0u);
    EXPECT_EQ(motor_error_rows, 0u);
    sum_away_N += trial_sum_N;
    n_away += trial_n;
  }
  EXPECT_EQ(trials, 3u);
  EXPECT_FALSE(fs::exists(d / "trial-0004.csv"));
  ASSERT_GT(n_away, 0u);
  EXPECT_NEAR(sum_away_N / static_cast<double>(n_away), 60.0, 6.0);
}

// ============================================================ real time
namespace {

/// Waits until the daemon logged its loop t0; returns it (CLOCK_MONOTONIC s) or -1.
double wait_t0(const Proc& p, double timeout_s) {
  const double until = mono_s() + timeout_s;
  const std::regex re(R"(control loop t0: CLOCK_MONOTONIC ([0-9.]+) s)");
  while (mono_s() < until) {
    std::smatch m;
    const std::string err = slurp(p.err);
    if (std::regex_search(err, m, re)) return std::stod(m[1].str());
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return -1.0;
}

/// Waits until the CSV holds a row with t_s >= t; true on success.
bool wait_rows_until(const fs::path& csv, double t, double timeout_s) {
  const double until = mono_s() + timeout_s;
  while (mono_s() < until) {
    if (fs::exists(csv)) {
      const Csv c = read_csv(csv);
      if (!c.rows.empty() && c.num(c.rows.size() - 1, "t_s") >= t) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

}  // namespace

TEST(GptdRealTime, KillDashNineLeavesAParseableCsvUpTo100msBeforeTheKill) {
  const fs::path d = fresh_dir("kill9");
  Proc p = spawn({"--sim", "--record", d.string()});
  ASSERT_GT(p.pid, 0);
  const double t0 = wait_t0(p, 20.0);
  ASSERT_GT(t0, 0.0) << slurp(p.err);
  const fs::path csv = d / "trial-0001.csv";
  ASSERT_TRUE(wait_rows_until(csv, 2.0, 20.0)) << slurp(p.err);  // the default Start is at 1.0 s
  std::this_thread::sleep_for(std::chrono::milliseconds(333));
  const double t_kill = mono_s() - t0;  // daemon time at the kill
  kill(p.pid, SIGKILL);
  EXPECT_EQ(wait_for(p.pid, 10.0), 128 + SIGKILL);
  const Csv c = read_csv(csv);
  EXPECT_EQ(c.header, kColumns);
  EXPECT_EQ(c.bad_rows, 0u) << "only the last line may be truncated";
  ASSERT_FALSE(c.rows.empty());
  for (std::size_t r = 1; r < c.rows.size(); ++r) ASSERT_GT(c.num(r, "t_s"), c.num(r - 1, "t_s"));
  const double last = c.num(c.rows.size() - 1, "t_s");
  std::printf("kill -9 at daemon t=%.3f s; last complete row on disk t_s=%.3f s (%.0f ms before)\n", t_kill, last,
              (t_kill - last) * 1e3);
  EXPECT_GE(last, t_kill - 0.100) << "last row on disk t_s=" << last << ", kill at daemon t=" << t_kill;
  EXPECT_NE(slurp(d / "trial-0001.yaml").find("status: recording"), std::string::npos);
}

TEST(GptdRealTime, SigtermDuringATrialExitsZeroSafeAndComplete) {
  const fs::path d = fresh_dir("sigterm");
  Proc p = spawn({"--sim", "--record", d.string()});
  ASSERT_GT(p.pid, 0);
  const fs::path csv = d / "trial-0001.csv";
  ASSERT_TRUE(wait_rows_until(csv, 2.2, 20.0)) << slurp(p.err);
  kill(p.pid, SIGTERM);
  const int code = wait_for(p.pid, 20.0);
  const std::string err = slurp(p.err);
  EXPECT_EQ(code, 0) << err;
  EXPECT_NE(err.find("SIGTERM received"), std::string::npos) << err;
  EXPECT_NE(err.find("loop:"), std::string::npos) << "statistics at exit";
  const Csv c = read_csv(csv);
  EXPECT_FALSE(c.truncated_last);
  EXPECT_EQ(c.bad_rows, 0u);
  ASSERT_FALSE(c.rows.empty());
  const std::size_t n = c.rows.size() - 1;
  EXPECT_EQ(c.num(n, "brake_cmd_A"), 0.0) << "last row must show safe off";
  EXPECT_EQ(c.num(n, "motor_cmd_A"), 0.0);
  const std::string y = slurp(d / "trial-0001.yaml");
  EXPECT_NE(y.find("status: complete"), std::string::npos) << y.substr(0, 1500);
  EXPECT_NE(y.find("reason: shutdown"), std::string::npos);
  EXPECT_NE(y.find("utc:"), std::string::npos);
  EXPECT_NE(y.find("latency:"), std::string::npos) << "real-time loop statistics in the yaml";
}

// ============================================================== systemd
TEST(GptdSystemd, UnitVerifiesWithoutWarnings) {
  if (std::system("command -v systemd-analyze >/dev/null 2>&1") != 0) GTEST_SKIP() << "systemd-analyze not installed";
  // systemd-analyze verify checks that ExecStart's binary exists: verify a
  // copy whose ExecStart points at the built binary.
  const fs::path d = fresh_dir("unit");
  std::string unit = slurp(kSource / "systemd" / "gptd.service");
  ASSERT_FALSE(unit.empty());
  const std::string from = "/usr/local/bin/gptd";
  const auto at = unit.find(from);
  ASSERT_NE(at, std::string::npos) << "ExecStart should name /usr/local/bin/gptd";
  unit.replace(at, from.size(), kGptd);
  std::ofstream(d / "gptd.service") << unit;
  const std::string cmd = "systemd-analyze verify " + (d / "gptd.service").string() + " >" + (d / "out").string() +
                          " 2>" + (d / "err").string();
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(slurp(d / "err"), "") << "systemd-analyze verify printed warnings";
  // the unit keeps its required properties
  for (const char* k : {"Type=notify", "WatchdogSec=", "Restart=on-failure", "ProtectSystem=strict", "ProtectHome=yes",
                        "NoNewPrivileges=yes", "PrivateTmp=yes", "DevicePolicy=closed", "DeviceAllow=char-ttyUSB",
                        "DeviceAllow=char-ttyACM", "StateDirectory=gptd", "AF_CAN", "AF_NETLINK", "CAP_SYS_NICE",
                        "CAP_IPC_LOCK"}) {
    EXPECT_NE(unit.find(k), std::string::npos) << k;
  }
  std::stringstream lines(unit);
  for (std::string l; std::getline(lines, l);) {
    if (!l.empty() && l[0] != '#') {
      EXPECT_EQ(l.find("CPUSchedulingPolicy"), std::string::npos) << l;
    }
  }
  // The backend comes from GPTD_BACKEND (--sim by default); the site's
  // gptd.env, read after the defaults, can clear it on a rig.
  const auto def = unit.find("Environment=\"GPTD_BACKEND=--sim\"");
  const auto env = unit.find("EnvironmentFile=-/usr/local/etc/gptd/gptd.env");
  const auto exec = unit.find("ExecStart=" + kGptd + " $GPTD_BACKEND --config ");
  ASSERT_NE(def, std::string::npos);
  ASSERT_NE(env, std::string::npos);
  EXPECT_LT(def, env) << "gptd.env must come after the defaults to override them";
  EXPECT_NE(exec, std::string::npos) << "ExecStart takes the backend from $GPTD_BACKEND";
}

TEST(GptdSystemd, NotifyReadyWatchdogAndStallStopsThePings) {
  const fs::path d = fresh_dir("notify");
  const fs::path sock = d / "notify.sock";
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  ASSERT_LT(sock.string().size(), sizeof(addr.sun_path));
  std::strcpy(addr.sun_path, sock.c_str());
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0) << std::strerror(errno);
  timeval tv{0, 50000};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);

  // WATCHDOG_USEC 200 ms: the supervisor checks (and pings) every 100 ms.
  constexpr double kStall_s = 2.0;
  Proc p = spawn({"--sim", "--test-stall-after", std::to_string(kStall_s)},
                 {"NOTIFY_SOCKET=" + sock.string(), "WATCHDOG_USEC=200000"});
  ASSERT_GT(p.pid, 0);
  struct Msg {
    double t;
    std::string text;
  };
  std::vector<Msg> msgs;
  double t_ready = -1, t_stop = -1;
  const double start = mono_s();
  bool sent_term = false;
  while (mono_s() - start < 30.0) {
    char buf[4096];
    const ssize_t n = recv(fd, buf, sizeof buf - 1, 0);
    const double now = mono_s();
    if (n > 0) {
      buf[n] = '\0';
      msgs.push_back({now, buf});
      if (t_ready < 0 && std::strstr(buf, "READY=1")) t_ready = now;
      if (std::strstr(buf, "STOPPING=1")) t_stop = now;
    }
    if (t_ready > 0 && !sent_term && now - t_ready > kStall_s + 1.5) {
      kill(p.pid, SIGTERM);
      sent_term = true;
    }
    if (t_stop > 0) break;
  }
  const int code = wait_for(p.pid, 20.0);
  close(fd);
  ASSERT_GT(t_ready, 0.0) << "no READY=1; stderr:\n" << slurp(p.err);
  std::size_t before = 0, after = 0;
  for (const auto& m : msgs) {
    if (m.text.find("WATCHDOG=1") == std::string::npos) continue;
    const double rel = m.t - t_ready;
    if (rel < kStall_s - 0.3) ++before;
    if (rel > kStall_s + 0.5) ++after;
  }
  EXPECT_GE(before, 5u) << "periodic WATCHDOG=1 while the loop runs";
  EXPECT_EQ(after, 0u) << "WATCHDOG=1 must stop once the control thread stalls";
  EXPECT_GT(t_stop, 0.0) << "STOPPING=1 on SIGTERM";
  EXPECT_EQ(code, 0) << slurp(p.err);
}
