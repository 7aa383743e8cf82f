// The live panel as a user sees it: `gptd --sim --status` and `gptctl
// monitor` inside tmux at 80x24 and 200x50 (no line wider than the
// terminal, the time field once on screen, Idle then Resisting), the same
// programs without a terminal (one plain line per second, no carriage
// return, no escape sequence), and the end-of-run summary of a --fast
// verification run checked against its recorded CSV files.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "subprocess.hpp"
#include "test_files.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace fs = std::filesystem;

namespace {

const std::string kGptd = GPTD_BIN;
const std::string kGptctl = GPTCTL_BIN;
const fs::path kSource = GPT_SOURCE_DIR;
const std::string kDdsUri = "file://" + (kSource / "config/dds/loopback.xml").string();

double mono_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

fs::path fresh_dir(const std::string& name) { return gpt::test::fresh_dir("gpt-panel-it", name); }

using gpt::test::slurp;

std::string quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

/// Runs a shell command, returns its stdout (and the exit code in rc).
std::string sh(const std::string& cmd, int* rc = nullptr) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return out;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int st = pclose(p);
  if (rc) *rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
}

bool have_tmux() { return std::system("command -v tmux >/dev/null 2>&1") == 0; }

/// Display columns of UTF-8 text without escape sequences.
int columns(const std::string& s) {
  int w = 0;
  for (unsigned char c : s) w += (c & 0xC0) != 0x80 ? 1 : 0;
  return w;
}

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> v;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

using gpt::test::Proc;
using gpt::test::wait_for;

Proc spawn(const std::string& exe, const std::vector<std::string>& args, const fs::path& dir) {
  gpt::test::SpawnOptions o;
  o.extra_env = {"CYCLONEDDS_URI=" + kDdsUri};
  return gpt::test::spawn(exe, args, dir, o);
}

/// A scenario like the default one with Start at 6 s (a clear Idle phase for
/// a monitor that first has to discover the daemon, on a loaded machine too).
fs::path late_start_scenario(const fs::path& dir) {
  const fs::path p = dir / "late-start.yaml";
  std::ofstream f(p);
  f << "name: late-start\n"
       "description: \"The default trial with Start at 6 s\"\n"
       "seed: 1\n"
       "end_time_s: 60\n"
       "script:\n"
       "  - {t_s: 6.0,  command: start, subject: 0, percent_bl: 40, baseline_N: 140}\n"
       "  - {t_s: 21.0, command: stop}\n"
       "  - {t_s: 24.0, command: reel}\n";
  return p;
}

/// A private tmux server (own socket, no user configuration).
class Tmux {
 public:
  Tmux() : sock_("gpt-panel-" + std::to_string(getpid())) {}
  ~Tmux() { sh(base() + " kill-server >/dev/null 2>&1"); }
  std::string base() const { return "tmux -L " + sock_ + " -f /dev/null"; }
  bool start(int w, int h, const std::string& command) {
    int rc = 0;
    // `sleep` first: the program starts once the pane has its final size.
    sh(base() + " new-session -d -s t -x " + std::to_string(w) + " -y " + std::to_string(h) + " " +
           quote("sleep 0.3; " + command + "; sleep 120") + " 2>&1",
       &rc);
    return rc == 0;
  }
  /// The visible screen, wrapped lines joined (-J), so a too-long line shows as one.
  std::string capture(bool escapes = false) const {
    return sh(base() + " capture-pane -p -J " + (escapes ? "-e " : "") + "-t t 2>/dev/null");
  }

 private:
  std::string sock_;
};

struct Watch {
  bool saw_idle = false, saw_resisting_after_idle = false;
  double resisting_t_s = -1;
  int captures = 0;
  std::string last_screen;
};

/// Polls the pane for `wall_s` after the panel first appears (at most 15 s
/// before that) and checks every screen on the way; with `panel_only` only
/// the panel's own lines must fit (text above it may predate a resize).
Watch watch_panel(const Tmux& tm, int width, double wall_s, bool panel_only = false) {
  Watch w;
  const std::regex time_re("time ([0-9]+\\.[0-9]) s");
  const std::regex state_re("^(Idle|Not resisting|Resisting \\(hold\\)|Resisting|Reeling in|Manual reel|MOTOR ERROR) ");
  double until = mono_s() + 15.0;
  while (mono_s() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const std::string screen = tm.capture();
    w.last_screen = screen;
    int times = 0;
    double t_s = -1;
    std::string state;
    bool in_panel = !panel_only;
    for (const auto& l : lines_of(screen)) {
      in_panel = in_panel || std::regex_search(l, time_re);
      if (in_panel) {
        EXPECT_LE(columns(l), width) << "a line wider than the terminal:\n" << l << "\nscreen:\n" << screen;
      }
      std::smatch m;
      for (auto it = std::sregex_iterator(l.begin(), l.end(), time_re); it != std::sregex_iterator(); ++it) {
        ++times;
        t_s = std::stod((*it)[1]);
        if (std::regex_search(l, m, state_re)) state = m[1];
      }
    }
    if (times == 0) continue;  // not drawn yet
    if (w.captures++ == 0) until = mono_s() + wall_s;
    EXPECT_EQ(times, 1) << "the panel's time field must appear once (redrawn, not scrolled):\n" << screen;
    if (state == "Idle" && !w.saw_resisting_after_idle) w.saw_idle = true;
    if (state == "Resisting" && w.saw_idle && !w.saw_resisting_after_idle) {
      w.saw_resisting_after_idle = true;
      w.resisting_t_s = t_s;
    }
    if (::testing::Test::HasFailure()) break;
  }
  return w;
}

struct TermSize {
  int w, h;
};

class PanelInTmux : public ::testing::TestWithParam<TermSize> {
 protected:
  void SetUp() override {
    if (!have_tmux()) GTEST_SKIP() << "tmux is not installed (./tools/setup installs it)";
  }
};

std::string size_name(const ::testing::TestParamInfo<TermSize>& i) {
  return std::to_string(i.param.w) + "x" + std::to_string(i.param.h);
}

}  // namespace

TEST_P(PanelInTmux, GptdSimStatusFitsRedrawsInPlaceAndShowsIdleThenResisting) {
  const auto [w, h] = GetParam();
  const fs::path dir = fresh_dir("gptd-" + std::to_string(w));
  Tmux tm;
  // 200x50 runs with NO_COLOR set: no colour anywhere on that screen.
  const bool no_color = w >= 200;
  ASSERT_TRUE(tm.start(w, h,
                       "exec env LANG=C.UTF-8 LC_ALL=C.UTF-8 " + std::string(no_color ? "NO_COLOR=1 " : "") +
                           "CYCLONEDDS_URI=" + quote(kDdsUri) + " " + quote(kGptd) +
                           " --sim --status --no-dds --duration 30 --record " + quote((dir / "rec").string()) +
                           " --scenario " + quote(late_start_scenario(dir).string())));
  // The default trial with Start at 6 s (Idle long enough to be seen on a
  // loaded machine); the walker's first resisted step follows within ~1 s.
  const Watch wt = watch_panel(tm, w, 12.0);
  EXPECT_GE(wt.captures, 8) << "several frames seen\n" << wt.last_screen;
  EXPECT_TRUE(wt.saw_idle) << wt.last_screen;
  EXPECT_TRUE(wt.saw_resisting_after_idle) << wt.last_screen;
  EXPECT_GT(wt.resisting_t_s, 6.0) << "Resisting only after Start (6 s)";
  EXPECT_LT(wt.resisting_t_s, 11.0) << "the first resisted step within the trial's first seconds";
  // Log lines (trial started) went above the panel, not through it.
  EXPECT_NE(wt.last_screen.find("trial 1 started"), std::string::npos) << wt.last_screen;
  const bool trace = wt.last_screen.find("force made, last") != std::string::npos;
  EXPECT_EQ(trace, w >= 100) << "the force trace only on wide terminals\n" << wt.last_screen;
  const std::string raw = tm.capture(true);
  if (no_color) {
    EXPECT_EQ(raw.find("\x1b["), std::string::npos) << "NO_COLOR: no colour\n" << raw;
  } else {
    EXPECT_NE(raw.find("\x1b["), std::string::npos) << "a terminal without NO_COLOR gets colour\n" << raw;
  }
  fs::remove_all(dir);
}

TEST_P(PanelInTmux, GptctlMonitorUsesTheSamePanel) {
  const auto [w, h] = GetParam();
  const unsigned domain = w >= 200 ? 212 : 211;
  const fs::path dir = fresh_dir("monitor-" + std::to_string(w));
  Tmux tm;
  ASSERT_TRUE(tm.start(w, h,
                       "exec env LANG=C.UTF-8 LC_ALL=C.UTF-8 CYCLONEDDS_URI=" + quote(kDdsUri) + " " + quote(kGptctl) +
                           " --domain " + std::to_string(domain) + " --timeout 20 monitor --duration 40"));
  std::this_thread::sleep_for(std::chrono::milliseconds(800));  // the monitor waits for a daemon
  Proc d = spawn(kGptd,
                 {"--sim", "--dds-domain", std::to_string(domain), "--duration", "30", "--scenario",
                  late_start_scenario(dir).string()},
                 dir);
  ASSERT_GT(d.pid, 0);
  const Watch wt = watch_panel(tm, w, 14.0);
  kill(d.pid, SIGTERM);
  EXPECT_EQ(wait_for(d.pid, 20.0), 0) << slurp(d.err);
  EXPECT_GE(wt.captures, 8) << "several frames seen\n" << wt.last_screen;
  EXPECT_TRUE(wt.saw_idle) << wt.last_screen;
  EXPECT_TRUE(wt.saw_resisting_after_idle) << wt.last_screen;
  EXPECT_GT(wt.resisting_t_s, 6.0) << "Resisting only after Start (6 s)";
  EXPECT_LT(wt.resisting_t_s, 11.0) << "the first resisted step within the scenario's first seconds";
  EXPECT_NE(wt.last_screen.find("steps resisted"), std::string::npos) << wt.last_screen;
  fs::remove_all(dir);
}

TEST(PanelResize, GptdFollowsTheTerminalWhenItShrinks) {
  if (!have_tmux()) GTEST_SKIP() << "tmux is not installed (./tools/setup installs it)";
  Tmux tm;
  ASSERT_TRUE(tm.start(120, 30,
                       "exec env LANG=C.UTF-8 LC_ALL=C.UTF-8 " + quote(kGptd) +
                           " --sim --status --no-dds --duration 30"));
  Watch before = watch_panel(tm, 120, 3.0);
  EXPECT_GE(before.captures, 3) << before.last_screen;
  EXPECT_NE(before.last_screen.find("force made, last"), std::string::npos) << "trace at 120 columns";
  sh(tm.base() + " resize-window -t t -x 64 -y 20 2>&1");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const Watch after = watch_panel(tm, 64, 3.0, true);  // the panel's lines <= 64, the time field once
  EXPECT_GE(after.captures, 3) << after.last_screen;
  EXPECT_EQ(after.last_screen.find("force made, last"), std::string::npos) << "no trace at 64 columns\n"
                                                                          << after.last_screen;
}

INSTANTIATE_TEST_SUITE_P(Terminals, PanelInTmux, ::testing::Values(TermSize{80, 24}, TermSize{200, 50}), size_name);

namespace {

void expect_plain(const std::string& text, const char* what) {
  EXPECT_EQ(text.find('\r'), std::string::npos) << what << ": no carriage return";
  EXPECT_EQ(text.find('\x1b'), std::string::npos) << what << ": no escape sequence";
  for (unsigned char c : text) {
    if (c == '\n') continue;
    if (c < 0x20 || c == 0x7f) {
      ADD_FAILURE() << what << ": control character " << static_cast<int>(c);
      break;
    }
  }
}

/// Daemon times of the plain panel lines ("time 12.3 s | ...").
std::vector<double> plain_times(const std::string& text) {
  std::vector<double> v;
  for (const auto& l : lines_of(text))
    if (l.rfind("time ", 0) == 0) v.push_back(std::stod(l.substr(5)));
  return v;
}

}  // namespace

TEST(PanelWithoutTerminal, GptdStatusWritesOnePlainLinePerSecond) {
  const fs::path dir = fresh_dir("plain-gptd");
  Proc d = spawn(kGptd, {"--sim", "--status", "--no-dds", "--duration", "6"}, dir);
  ASSERT_GT(d.pid, 0);
  ASSERT_EQ(wait_for(d.pid, 60.0), 0) << slurp(d.err);
  const std::string err = slurp(d.err), out = slurp(d.out);
  expect_plain(err, "stderr");
  expect_plain(out, "stdout");
  const auto t = plain_times(err);
  // 6 s of real time: a line at ~0, 1, ..., 5 s and the final one at 6 s.
  EXPECT_GE(t.size(), 5u) << err;
  EXPECT_LE(t.size(), 8u) << err;
  for (std::size_t i = 1; i + 1 < t.size(); ++i) EXPECT_GE(t[i] - t[i - 1], 0.8) << "one line per second\n" << err;
  EXPECT_NE(out.find("Run summary: 1 trial"), std::string::npos) << out;
  fs::remove_all(dir);
}

TEST(PanelWithoutTerminal, GptctlMonitorWritesOnePlainLinePerSecond) {
  const fs::path dir = fresh_dir("plain-monitor");
  const fs::path ddir = dir / "daemon", mdir = dir / "monitor";
  fs::create_directories(ddir);
  fs::create_directories(mdir);
  Proc d = spawn(kGptd, {"--sim", "--dds-domain", "213", "--duration", "20"}, ddir);
  ASSERT_GT(d.pid, 0);
  Proc m = spawn(kGptctl, {"--domain", "213", "--timeout", "10", "monitor", "--duration", "5"}, mdir);
  ASSERT_GT(m.pid, 0);
  EXPECT_EQ(wait_for(m.pid, 30.0), 0) << slurp(m.err);
  kill(d.pid, SIGTERM);
  EXPECT_EQ(wait_for(d.pid, 20.0), 0) << slurp(d.err);
  const std::string out = slurp(m.out);
  expect_plain(out, "gptctl monitor stdout");
  const auto t = plain_times(out);
  EXPECT_GE(t.size(), 4u) << out;
  EXPECT_LE(t.size(), 7u) << out;
  for (std::size_t i = 1; i + 1 < t.size(); ++i) EXPECT_GE(t[i] - t[i - 1], 0.8) << "one line per second\n" << out;
  // --json stays one JSON object per line.
  Proc d2 = spawn(kGptd, {"--sim", "--dds-domain", "214", "--duration", "20"}, ddir);
  ASSERT_GT(d2.pid, 0);
  Proc j = spawn(kGptctl, {"--domain", "214", "--timeout", "10", "--json", "monitor", "--count", "5"}, mdir);
  EXPECT_EQ(wait_for(j.pid, 30.0), 0) << slurp(j.err);
  kill(d2.pid, SIGTERM);
  EXPECT_EQ(wait_for(d2.pid, 20.0), 0);
  const auto jl = lines_of(slurp(j.out));
  EXPECT_EQ(jl.size(), 5u);
  for (const auto& l : jl) EXPECT_EQ(l.rfind("{\"tick\":", 0), 0u) << l;
  fs::remove_all(dir);
}

// ------------------------------------------------------ summary vs recording
namespace {

struct CsvTrial {
  int steps = 0;
  double force_sum = 0;
  long force_n = 0;
  double onset_sum = 0, term_sum = 0;
  long onset_n = 0, term_n = 0;
};

/// Recomputes the summary's numbers from one trial CSV (docs/recording.md,
/// "End-of-run summary"), independently of gpt::runtime::RunSummary: find
/// the steps first, then each step's force window and delays.
CsvTrial from_csv(const fs::path& csv) {
  std::ifstream f(csv);
  std::string line;
  std::getline(f, line);
  std::map<std::string, int> col;
  {
    std::stringstream h(line);
    int i = 0;
    for (std::string c; std::getline(h, c, ',');) col[c] = i++;
  }
  std::vector<double> t, tension;
  std::vector<int> res, r_c, ur_c;
  while (std::getline(f, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
    t.push_back(std::stod(c[col.at("t_s")]));
    const std::string& st = c[col.at("state")];
    res.push_back(st == "Resisting" || st == "ResistingTimer");
    tension.push_back(std::stod(c[col.at("true_tension_N")]));
    r_c.push_back(std::stoi(c[col.at("true_r_contact")]));
    ur_c.push_back(std::stoi(c[col.at("true_ur_contact")]));
  }
  const std::size_t n = t.size();
  std::vector<std::pair<std::size_t, std::size_t>> steps;  // [first row, first row after)
  for (std::size_t i = 0; i < n; ++i) {
    if (res[i] && (i == 0 || !res[i - 1])) {
      std::size_t e = i;
      while (e < n && res[e]) ++e;
      steps.push_back({i, e});
    }
  }
  auto latest_toe_off = [&](const std::vector<int>& contact, std::size_t at) {
    for (std::size_t j = at; j >= 1; --j) {
      if (t[at] - t[j] > 0.3) break;
      if (contact[j - 1] == 1 && contact[j] == 0) return static_cast<long>(j);
    }
    return -1L;
  };
  CsvTrial r;
  r.steps = static_cast<int>(steps.size());
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const auto [a, e] = steps[k];
    const std::size_t next = k + 1 < steps.size() ? steps[k + 1].first : n;
    std::size_t on = a;
    while (on < e && tension[on] <= 4.5) ++on;
    if (on == e) continue;  // the force never rose above the residual level
    std::size_t off = e;
    while (off < next && tension[off] >= 4.5) ++off;
    for (std::size_t j = on; j < off; ++j) {
      r.force_sum += tension[j];
      ++r.force_n;
    }
    if (const long u = latest_toe_off(ur_c, a); u >= 0) {
      r.onset_sum += t[on] - t[static_cast<std::size_t>(u)];
      ++r.onset_n;
    }
    if (off < next && e < n) {
      if (const long q = latest_toe_off(r_c, e); q >= 0) {
        r.term_sum += t[off] - t[static_cast<std::size_t>(q)];
        ++r.term_n;
      }
    }
  }
  return r;
}

struct PrintedTrial {
  int steps = -1;
  double force_N = NAN, onset_s = NAN, term_s = NAN;
  std::string csv;
};

std::vector<PrintedTrial> parse_summary(const std::string& out) {
  std::vector<PrintedTrial> v;
  const std::regex trial_re("^Trial [0-9]+: ");
  const std::regex steps_re("^  steps resisted +([0-9]+)$");
  const std::regex force_re("^  mean force resisting +([0-9.]+) N made");
  const std::regex onset_re("^  onset delay +([0-9.]+) s");
  const std::regex term_re("^  termination delay +([0-9.]+) s");
  const std::regex files_re("^  files +(\\S+\\.csv)$");
  std::smatch m;
  for (const auto& l : lines_of(out)) {
    if (std::regex_search(l, m, trial_re)) v.emplace_back();
    if (v.empty()) continue;
    if (std::regex_search(l, m, steps_re)) v.back().steps = std::stoi(m[1]);
    if (std::regex_search(l, m, force_re)) v.back().force_N = std::stod(m[1]);
    if (std::regex_search(l, m, onset_re)) v.back().onset_s = std::stod(m[1]);
    if (std::regex_search(l, m, term_re)) v.back().term_s = std::stod(m[1]);
    if (std::regex_search(l, m, files_re)) v.back().csv = m[1];
  }
  return v;
}

}  // namespace

TEST(RunSummaryAgainstRecording, VerificationScenario40BLAgreesWithTheCsv) {
  const fs::path dir = fresh_dir("summary");
  const fs::path rec = dir / "rec";
  Proc d = spawn(kGptd,
                 {"--sim", "--fast", "--no-dds", "--scenario",
                  (kSource / "config/scenarios/verification-40bl.yaml").string(), "--record", rec.string()},
                 dir);
  ASSERT_GT(d.pid, 0);
  ASSERT_EQ(wait_for(d.pid, 240.0), 0) << slurp(d.err);
  const std::string out = slurp(d.out);
  const auto printed = parse_summary(out);
  ASSERT_EQ(printed.size(), 5u) << "five trials (§3.4.1)\n" << out;
  // README's Quick start excerpt of the summary uses the words printed here.
  {
    std::ifstream f(kSource / "README.md");
    bool in = false;
    int checked = 0;
    for (std::string l; std::getline(f, l);) {
      if (l.rfind("Run summary:", 0) == 0) in = true;
      if (!in) continue;
      if (l.empty() || l == "```") break;
      // The label: up to the first number or path, at most the 24-column label field.
      const std::string label = l.substr(0, std::min<std::size_t>(24, l.find_first_of("0123456789/")));
      EXPECT_NE(("\n" + out).find("\n" + label), std::string::npos) << "README.md summary line '" << l << "'\n" << out;
      ++checked;
    }
    EXPECT_GE(checked, 10) << "README.md: the summary excerpt";
  }
  for (std::size_t i = 0; i < printed.size(); ++i) {
    const PrintedTrial& p = printed[i];
    SCOPED_TRACE("trial " + std::to_string(i + 1) + ": " + p.csv);
    ASSERT_TRUE(fs::exists(p.csv)) << out;
    EXPECT_TRUE(fs::exists(fs::path(p.csv).replace_extension(".yaml")));
    const CsvTrial c = from_csv(p.csv);
    EXPECT_GT(c.steps, 5) << "a 10 m walk has more than five resisted steps";
    EXPECT_EQ(p.steps, c.steps);
    ASSERT_GT(c.force_n, 0);
    EXPECT_NEAR(p.force_N, c.force_sum / static_cast<double>(c.force_n), 0.05 + 1e-9) << "printed to 0.1 N";
    ASSERT_GT(c.onset_n, 0);
    ASSERT_GT(c.term_n, 0);
    EXPECT_NEAR(p.onset_s, c.onset_sum / static_cast<double>(c.onset_n), 0.0005 + 1e-9) << "printed to 1 ms";
    EXPECT_NEAR(p.term_s, c.term_sum / static_cast<double>(c.term_n), 0.0005 + 1e-9) << "printed to 1 ms";
  }
  fs::remove_all(dir);
}
