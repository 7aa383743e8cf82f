// gpt/panel/live_panel.hpp — puts the panel of panel.hpp on a file
// descriptor: redrawn in place on a terminal, one plain line per interval
// otherwise.
//
// On a terminal (isatty): the width is queried (TIOCGWINSZ) at every frame
// and SIGWINCH marks a resize so the caller can redraw at once; the panel is
// redrawn over itself (cursor up, erase to end of screen), so it never
// scrolls; log_line() prints a line above the panel and redraws the panel
// below it. Colour only on a terminal, never when NO_COLOR is set (to any
// non-empty value, no-color.org) or TERM is "dumb". Block characters only
// in a UTF-8 locale (LC_ALL, LC_CTYPE or LANG).
// Otherwise (a pipe, a file, CI, journald): render_plain() at most once per
// plain_interval_s, plus a last line from finish(); log lines pass through;
// no escape sequence and no carriage return is ever written.
// Thread-safe: show(), log_line() and finish() may come from different
// threads. Not for the control thread (it formats and writes).
#pragma once

#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "gpt/panel/panel.hpp"

namespace gpt::panel {

/// Whether colour may be used on a stream that is (or is not) a terminal.
bool color_allowed(bool is_tty);
/// Whether the locale's character set is UTF-8.
bool utf8_locale();
/// Columns of the terminal on fd; $COLUMNS or 80 when it cannot be queried.
int terminal_width(int fd);

class LivePanel {
 public:
  struct Options {
    int fd = 2;                     ///< where the panel goes (stderr for gptd, stdout for gptctl)
    double plain_interval_s = 1.0;  ///< without a terminal: one line per this many seconds
    int force_width = 0;            ///< > 0: use this width instead of querying (tests)
  };
  explicit LivePanel(Options o);
  ~LivePanel();
  LivePanel(const LivePanel&) = delete;
  LivePanel& operator=(const LivePanel&) = delete;

  bool interactive() const noexcept { return tty_; }
  bool color() const noexcept { return color_; }

  /// One frame. Terminal: redraw now. Otherwise: a plain line if
  /// plain_interval_s has passed since the last one (`now_s`: the caller's
  /// monotonic clock).
  void show(const PanelValues& v, double now_s);
  /// A log line (no trailing newline needed): above the panel on a terminal.
  void log_line(std::string_view text);
  /// The last frame: the panel stays on screen and the cursor goes below it;
  /// without a terminal the last plain line. Further show() calls do nothing.
  void finish(const PanelValues& v);
  /// True once after a SIGWINCH (terminal resized) since the last call.
  static bool take_resize() noexcept;

 private:
  void erase_locked(std::string& out, int width) const;
  void draw_locked(std::string& out, const std::vector<std::string>& lines);
  void write_all(const std::string& s) const;

  Options opt_;
  bool tty_ = false, color_ = false, unicode_ = false;
  mutable std::mutex mu_;
  std::vector<std::string> lines_;  ///< the panel on screen now
  std::vector<int> line_widths_;
  double last_plain_s_ = -1e300;
  bool finished_ = false;
};

}  // namespace gpt::panel
