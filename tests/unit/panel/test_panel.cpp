// The live panel (gpt/panel): layout at several widths, words, colour rules,
// the plain line, and the terminal writer on a pipe and a pseudo-terminal.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <regex>
#include <string>
#include <vector>

#include "gpt/panel/live_panel.hpp"
#include "gpt/panel/panel.hpp"

using namespace gpt::panel;

namespace {

PanelValues walking_sample() {
  PanelValues v;
  v.have_sample = true;
  v.t_s = 13.27;
  v.state = 2;  // Resisting
  v.r_stance = true;
  v.ur_stance = false;
  v.sim = true;
  v.trial = 1;
  v.in_trial = true;
  v.trial_elapsed_s = 12.27;
  v.steps_resisted = 7;
  v.force_set_N = 56.0;
  v.force_asked_N = 56.0;
  v.force_made_valid = true;
  v.force_made_N = 61.4;
  v.speed_valid = true;
  v.speed_m_s = 1.08;
  v.latency_p99_s = 85e-6;
  v.overruns = 3;
  v.last_notice = rejection_notice(3, 1);  // Reel rejected: not allowed in the current state
  v.last_notice_t_s = 9.5;
  for (int i = 0; i < kTraceCapacity; ++i) push_trace(v.trace_N, (i % 11) * 7.0);
  return v;
}

std::string all(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

bool has_control(const std::string& s, bool allow_newline) {
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (allow_newline && c == '\n') continue;
    if (u < 0x20 || u == 0x7f) return true;
  }
  return false;
}

std::string read_all(int fd) {
  std::string out;
  char buf[4096];
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 50) <= 0) break;
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n <= 0) break;
    out.append(buf, static_cast<std::size_t>(n));
  }
  return out;
}

}  // namespace

TEST(PanelWidth, CountsColumnsNotBytesOrEscapes) {
  EXPECT_EQ(display_width("abc"), 3);
  EXPECT_EQ(display_width("\x1b[1;33mabc\x1b[0m"), 3);
  EXPECT_EQ(display_width("\u2581\u2588x"), 3);
  EXPECT_EQ(truncate_to_width("abcdef", 4), "abcd");
  const std::string cut = truncate_to_width("\x1b[31mabcdef\x1b[0m", 2);
  EXPECT_EQ(display_width(cut), 2);
  EXPECT_NE(cut.find("\x1b[0m"), std::string::npos) << "a cut coloured text ends with a reset";
  EXPECT_EQ(display_width(truncate_to_width("\u2581\u2582\u2583\u2584", 2)), 2);
}

class PanelLayout : public ::testing::TestWithParam<int> {};

TEST_P(PanelLayout, NoLineWiderThanTheTerminalAndTheKeyFieldsStay) {
  const int width = GetParam();
  for (bool color : {false, true}) {
    Layout l{width, color, true};
    const auto lines = render(walking_sample(), l);
    ASSERT_GE(lines.size(), 4u);
    for (const auto& line : lines) {
      EXPECT_LT(display_width(line), width) << "width " << width << ": '" << line << "'";
      EXPECT_EQ(line.find('\n'), std::string::npos);
      EXPECT_EQ(line.find('\r'), std::string::npos);
    }
    const std::string s = all(lines);
    EXPECT_EQ(s.find('\x1b') != std::string::npos, color) << s;
    EXPECT_NE(s.find("Resisting"), std::string::npos) << s;
    if (width >= 40) {
      std::smatch m;
      const std::regex time_re("time [0-9]+\\.[0-9] s");
      int n = 0;
      for (auto it = std::sregex_iterator(s.begin(), s.end(), time_re); it != std::sregex_iterator(); ++it) ++n;
      EXPECT_EQ(n, 1) << "the time field once, width " << width << "\n" << s;
      if (width >= 60) {
        EXPECT_NE(s.find("R stance / UR swing"), std::string::npos) << s;
      }
      EXPECT_NE(s.find("asked 56.0 N"), std::string::npos) << s;
      EXPECT_NE(s.find("made 61.4 N"), std::string::npos) << s;
      EXPECT_NE(s.find("speed 1.08 m/s"), std::string::npos) << s;
      EXPECT_NE(s.find("loop p99 85 us"), std::string::npos) << s;
      EXPECT_NE(s.find("last: 9.5 s Reel rejected"), std::string::npos) << s;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Widths, PanelLayout, ::testing::Values(20, 40, 60, 80, 100, 132, 200));

TEST(PanelLayoutAt80, ShowsEveryFieldAndNothingWraps) {
  const auto lines = render(walking_sample(), Layout{80, false, true});
  const std::string s = all(lines);
  for (const char* k : {"Resisting", "trial 1 +12.3 s", "steps resisted 7", "time 13.3 s", "R stance / UR swing",
                        "force asked 56.0 N", "made 61.4 N", "set 56.0 N", "speed 1.08 m/s", "loop p99 85 us",
                        "overruns 3", "last: 9.5 s Reel rejected: not allowed in the current state"}) {
    EXPECT_NE(s.find(k), std::string::npos) << k << "\n" << s;
  }
  EXPECT_EQ(lines.size(), 4u) << "no trace line below kTraceMinWidth\n" << s;
}

TEST(PanelLayoutWide, ShowsMoreAndATrace) {
  const PanelValues v = walking_sample();
  const auto narrow = all(render(v, Layout{80, false, true}));
  const auto wide = render(v, Layout{200, false, true});
  ASSERT_EQ(wide.size(), 5u);
  EXPECT_NE(wide[4].find("force made, last"), std::string::npos) << wide[4];
  EXPECT_NE(wide[4].find("\u2588"), std::string::npos) << "block characters in a UTF-8 locale: " << wide[4];
  EXPECT_EQ(narrow.find("brake "), std::string::npos);
  EXPECT_NE(all(wide).find("brake 0.000 A"), std::string::npos);
  EXPECT_NE(all(wide).find("sim, real time"), std::string::npos);
  const auto ascii = render(v, Layout{200, false, false});
  for (unsigned char c : ascii[4]) EXPECT_LT(c, 0x80) << "no UTF-8 outside a UTF-8 locale: " << ascii[4];
}

TEST(PanelLayoutNarrow, DropsTheLeastImportantFieldsFirst) {
  const std::string s60 = all(render(walking_sample(), Layout{60, false, true}));
  EXPECT_EQ(s60.find("sim, real time"), std::string::npos) << s60;
  EXPECT_NE(s60.find("time 13.3 s"), std::string::npos) << s60;
  EXPECT_NE(s60.find("Resisting"), std::string::npos) << s60;
}

TEST(PanelLayoutStates, FaultsDegradedRadioAndWaiting) {
  PanelValues v = walking_sample();
  v.state = 6;
  v.faults = 1u << 2;
  v.degraded = true;
  v.link_ok = false;
  v.last_notice = fault_notice(1u << 0);
  v.last_notice_is_fault = true;
  const std::string s = all(render(v, Layout{80, false, true}));
  EXPECT_NE(s.find("MOTOR ERROR"), std::string::npos) << s;
  EXPECT_NE(s.find("FAULT foot-switch radio stale"), std::string::npos) << s;
  EXPECT_NE(s.find("DEGRADED"), std::string::npos) << s;
  EXPECT_NE(s.find("feet: radio stale"), std::string::npos) << s;
  EXPECT_NE(s.find("fault: motor runaway"), std::string::npos) << s;
  PanelValues none;
  none.source = "gptctl monitor";
  const auto w = render(none, Layout{80, false, true});
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0], "gptctl monitor: waiting for telemetry");
  v = walking_sample();
  v.fast = true;
  EXPECT_NE(all(render(v, Layout{80, false, true})).find("loop virtual time"), std::string::npos);
}

TEST(PanelWords, StableNumbersInWords) {
  EXPECT_STREQ(state_words(0), "Idle");
  EXPECT_STREQ(state_words(1), "Not resisting");
  EXPECT_STREQ(state_words(2), "Resisting");
  EXPECT_STREQ(state_words(3), "Resisting (hold)");
  EXPECT_STREQ(state_words(4), "Reeling in");
  EXPECT_STREQ(state_words(5), "Manual reel");
  EXPECT_STREQ(state_words(6), "MOTOR ERROR");
  EXPECT_STREQ(state_words(2, true), "Calibrating");
  EXPECT_STREQ(state_words(2, false), "Resisting");
  EXPECT_STREQ(state_words(1, true), "Not resisting") << "the release after a calibration run";
  EXPECT_EQ(feet_words(true, true), "R stance / UR stance");
  EXPECT_EQ(feet_words(false, false), "R swing / UR swing");
  EXPECT_EQ(fault_words(0), "");
  EXPECT_EQ(fault_words((1u << 2) | (1u << 5)), "foot-switch radio stale, reel timeout");
  EXPECT_EQ(rejection_notice(1, 5), "Start rejected: Motor Error latched (restart the daemon)");
  EXPECT_EQ(rejection_notice(6, 19), "Set parameter rejected: busy (command ring full)");
}

TEST(PanelPlain, OneLineSameWordsNoControlCharacters) {
  PanelValues v = walking_sample();
  v.last_notice = "evil\x1b[2J\r\ntext";
  const std::string p = render_plain(v);
  EXPECT_FALSE(has_control(p, false)) << p;
  for (const char* k : {"time 13.3 s", "Resisting", "trial 1 +12.3 s", "steps resisted 7", "R stance / UR swing",
                        "force asked 56.0 N", "made 61.4 N", "set 56.0 N", "speed 1.08 m/s", "loop p99 85 us",
                        "overruns 3", "last: 9.5 s evil?[2J??text"}) {
    EXPECT_NE(p.find(k), std::string::npos) << k << "\n" << p;
  }
}

TEST(PanelState, ACalibrationRunReadsCalibratingInBothForms) {
  PanelValues v = walking_sample();
  v.calibrating = true;
  const std::string p = render_plain(v);
  EXPECT_NE(p.find("| Calibrating |"), std::string::npos) << p;
  EXPECT_EQ(p.find("Resisting"), std::string::npos) << p;
  const std::vector<std::string> lines = render(v, Layout{80, false, true});
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0].rfind("Calibrating", 0), 0u) << lines[0];
}

TEST(PanelRecording, AFailedRecordingIsShownInBothForms) {
  PanelValues v = walking_sample();
  EXPECT_EQ(render_plain(v).find("RECORDING FAILED"), std::string::npos);
  v.recording_error = "trial 1: write failed: No space left on device\n";
  const std::string p = render_plain(v);
  EXPECT_NE(p.find("| RECORDING FAILED: trial 1: write failed: No space left on device"), std::string::npos) << p;
  EXPECT_FALSE(has_control(p, false)) << p;
  Layout l;
  l.width = 100;
  bool shown = false;
  for (const std::string& line : render(v, l)) shown = shown || line.find("RECORDING FAILED: trial 1") != std::string::npos;
  EXPECT_TRUE(shown);
}

TEST(PanelColour, OnlyOnATerminalAndNeverWithNoColor) {
  const char* old_nc = std::getenv("NO_COLOR");
  const char* old_term = std::getenv("TERM");
  const std::string keep_nc = old_nc ? old_nc : "", keep_term = old_term ? old_term : "";
  setenv("TERM", "xterm-256color", 1);
  unsetenv("NO_COLOR");
  EXPECT_TRUE(color_allowed(true));
  EXPECT_FALSE(color_allowed(false));
  setenv("NO_COLOR", "1", 1);
  EXPECT_FALSE(color_allowed(true));
  setenv("NO_COLOR", "", 1);  // no-color.org: an empty value does not count
  EXPECT_TRUE(color_allowed(true));
  unsetenv("NO_COLOR");
  setenv("TERM", "dumb", 1);
  EXPECT_FALSE(color_allowed(true));
  if (old_nc) setenv("NO_COLOR", keep_nc.c_str(), 1); else unsetenv("NO_COLOR");
  if (old_term) setenv("TERM", keep_term.c_str(), 1); else unsetenv("TERM");
}

TEST(LivePanelPlain, OneLinePerIntervalOnAPipe) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  {
    LivePanel::Options o;
    o.fd = fds[1];
    o.plain_interval_s = 1.0;
    LivePanel p(o);
    EXPECT_FALSE(p.interactive());
    EXPECT_FALSE(p.color());
    PanelValues v = walking_sample();
    for (double t : {0.0, 0.1, 0.5, 0.99, 1.0, 1.5, 2.05, 2.5}) {
      v.t_s = t;
      p.show(v, 100.0 + t);
    }
    p.log_line("[info] a log line\r\n");
    p.finish(v);
  }
  close(fds[1]);
  const std::string out = read_all(fds[0]);
  close(fds[0]);
  EXPECT_FALSE(has_control(out, true)) << out;
  int lines = 0, panel_lines = 0;
  for (std::size_t a = 0, b; (b = out.find('\n', a)) != std::string::npos; a = b + 1) {
    ++lines;
    if (out.compare(a, 5, "time ") == 0) ++panel_lines;
  }
  EXPECT_EQ(panel_lines, 4) << "at 0, 1.0, 2.05 s and the final line\n" << out;
  EXPECT_EQ(lines, 5) << out;
}

TEST(LivePanelTerminal, RedrawsInPlaceAndPrintsLogLinesAbove) {
  int master = -1, slave = -1;
  winsize ws{};
  ws.ws_col = 80;
  ws.ws_row = 24;
  ASSERT_EQ(openpty(&master, &slave, nullptr, nullptr, &ws), 0);
  {
    LivePanel::Options o;
    o.fd = slave;
    LivePanel p(o);
    ASSERT_TRUE(p.interactive());
    PanelValues v = walking_sample();
    p.show(v, 0.0);
    p.show(v, 0.1);
    p.log_line("[info] between frames");
    p.finish(v);
  }
  const std::string out = read_all(master);
  close(slave);
  close(master);
  // Four lines: each redraw goes back up three rows and erases to the end.
  int ups = 0;
  for (std::size_t at = 0; (at = out.find("\r\x1b[3A\x1b[J", at)) != std::string::npos; ++at) ++ups;
  EXPECT_EQ(ups, 3) << "second frame, the log line, the final frame";
  const std::size_t log = out.find("[info] between frames");
  ASSERT_NE(log, std::string::npos);
  EXPECT_NE(out.find("Resisting", log), std::string::npos) << "the panel is drawn again below the log line";
  // Every piece between line feeds and carriage returns fits in 80 columns.
  std::string piece;
  for (char ch : out + "\n") {
    if (ch == '\n' || ch == '\r') {
      EXPECT_LT(display_width(piece), 80) << piece;
      piece.clear();
    } else {
      piece += ch;
    }
  }
}

TEST(PanelWrap, LogLinesBreakAtSpacesAndNeverExceedTheWidth) {
  const std::string log =
      "[04:24:40.079] [\x1b[32minfo\x1b[0m] gptd 0.1.0 starting: backend sim, 1000 Hz, real time, scenario "
      "'default' (<embedded default scenario>), config <embedded defaults> (digest c212b5972cd6c19b)";
  for (int cols : {20, 39, 79, 199}) {
    const auto pieces = wrap_to_width(log, cols, 4);
    std::string joined;
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      EXPECT_LE(display_width(pieces[i]), cols) << pieces[i];
      if (i > 0) {
        EXPECT_EQ(pieces[i].rfind("    ", 0), 0u) << "continuation lines are indented: " << pieces[i];
        joined += " " + pieces[i].substr(4);
      } else {
        joined = pieces[i];
      }
    }
    if (cols > 21) {  // no word is cut at these widths
      EXPECT_EQ(joined, log) << "no text lost at width " << cols;
    }
  }
  EXPECT_EQ(wrap_to_width("short", 80, 4), std::vector<std::string>{"short"});
  const auto cut = wrap_to_width("abcdefghij", 4, 0);
  EXPECT_EQ(cut, (std::vector<std::string>{"abcd", "efgh", "ij"}));
}

namespace {

std::vector<std::string> file_lines(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::string> v;
  for (std::string l; std::getline(f, l);) v.push_back(l);
  return v;
}

/// The words of a line: numbers become '#', runs of spaces one space.
std::string shape(const std::string& line) {
  static const std::regex num("[+-]?[0-9]+(\\.[0-9]+)?");
  static const std::regex spaces(" +");
  return std::regex_replace(std::regex_replace(line, num, "#"), spaces, " ");
}

}  // namespace

TEST(PanelReadme, TheQuickStartExcerptUsesTheWordsThePanelPrints) {
  const auto readme = file_lines(std::string(GPT_SOURCE_DIR) + "/README.md");
  std::size_t at = 0;
  while (at < readme.size() && readme[at].rfind("Resisting          trial", 0) != 0) ++at;
  ASSERT_LT(at + 3, readme.size()) << "README.md: the panel excerpt";
  PanelValues v = walking_sample();
  v.last_notice.clear();
  const auto lines = render(v, Layout{80, false, true});
  ASSERT_EQ(lines.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(shape(readme[at + i]), shape(lines[i])) << "README.md line " << at + i + 1;
    EXPECT_LT(display_width(readme[at + i]), 80);
  }
}

TEST(PanelReadme, TheWhatToTryNextExcerptIsWhatToolsSimPrints) {
  const auto readme = file_lines(std::string(GPT_SOURCE_DIR) + "/README.md");
  const auto sim = file_lines(std::string(GPT_SOURCE_DIR) + "/tools/sim");
  std::size_t at = 0;
  while (at < readme.size() && readme[at] != "What to try next:") ++at;
  ASSERT_LT(at, readme.size()) << "README.md: the what-to-try-next excerpt";
  int checked = 0;
  for (std::size_t i = at; i < readme.size() && readme[i] != "  ..." && readme[i] != "```"; ++i) {
    std::string want = readme[i];
    if (want.find("CYCLONEDDS_URI=") != std::string::npos) want = "      export CYCLONEDDS_URI=$CYCLONEDDS_URI";
    for (const char* from : {"build/bin/", "config/"}) {
      const std::size_t p = want.find(from);
      if (p != std::string::npos) want.replace(p, std::string(from).size() - 1, from[0] == 'b' ? "$bin" : "$cfg");
    }
    bool found = false;
    for (const auto& l : sim) found = found || l == want;
    EXPECT_TRUE(found) << "README.md line " << i + 1 << " not printed by tools/sim: '" << want << "'";
    ++checked;
  }
  EXPECT_GE(checked, 6);
}
