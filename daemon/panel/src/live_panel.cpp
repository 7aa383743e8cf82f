#include "gpt/panel/live_panel.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <cctype>

namespace gpt::panel {

namespace {

std::atomic<bool> g_resized{false};
extern "C" void on_winch(int) { g_resized.store(true, std::memory_order_relaxed); }

void install_winch_handler() {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction sa {};
    sa.sa_handler = on_winch;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    sigaction(SIGWINCH, &sa, nullptr);
  });
}

bool has_utf8(const char* v) {
  std::string s(v);
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s.find("utf-8") != std::string::npos || s.find("utf8") != std::string::npos;
}

}  // namespace

bool color_allowed(bool is_tty) {
  if (!is_tty) return false;
  const char* nc = std::getenv("NO_COLOR");
  if (nc != nullptr && nc[0] != '\0') return false;
  const char* term = std::getenv("TERM");
  if (term == nullptr || term[0] == '\0' || std::strcmp(term, "dumb") == 0) return false;
  return true;
}

bool utf8_locale() {
  // POSIX precedence: LC_ALL, then LC_CTYPE, then LANG.
  for (const char* name : {"LC_ALL", "LC_CTYPE", "LANG"}) {
    const char* v = std::getenv(name);
    if (v != nullptr && v[0] != '\0') return has_utf8(v);
  }
  return false;
}

int terminal_width(int fd) {
  winsize ws{};
  if (ioctl(fd, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) return ws.ws_col;
  if (const char* c = std::getenv("COLUMNS")) {
    const long n = std::strtol(c, nullptr, 10);
    if (n > 0 && n < 10000) return static_cast<int>(n);
  }
  return 80;
}

LivePanel::LivePanel(Options o) : opt_(o) {
  tty_ = isatty(opt_.fd) != 0;
  color_ = color_allowed(tty_);
  unicode_ = utf8_locale();
  if (tty_) install_winch_handler();
}

LivePanel::~LivePanel() = default;

bool LivePanel::take_resize() noexcept { return g_resized.exchange(false, std::memory_order_relaxed); }

void LivePanel::write_all(const std::string& s) const {
  const char* p = s.data();
  std::size_t n = s.size();
  while (n > 0) {
    const ssize_t w = ::write(opt_.fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return;  // nowhere to show it (closed pipe): drop
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

// Moves the cursor to the first row of the panel on screen and erases from
// there to the end of the screen. A terminal that shrank may have rewrapped
// the old lines (tmux, VTE do): count the rows they take at the new width.
void LivePanel::erase_locked(std::string& out, int width) const {
  if (lines_.empty()) return;
  int rows = 0;
  for (int w : line_widths_) {
    const int cols = std::max(1, width);
    rows += w <= cols ? 1 : (w + cols - 1) / cols;
  }
  out += '\r';
  if (rows > 1) out += "\x1b[" + std::to_string(rows - 1) + "A";
  out += "\x1b[J";
}

void LivePanel::draw_locked(std::string& out, const std::vector<std::string>& lines) {
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (i) out += "\r\n";
    out += lines[i];
    out += "\x1b[K";
  }
  lines_ = lines;
  line_widths_.clear();
  for (const auto& l : lines) line_widths_.push_back(display_width(l));
}

void LivePanel::show(const PanelValues& v, double now_s) {
  std::lock_guard<std::mutex> lk(mu_);
  if (finished_) return;
  if (!tty_) {
    if (now_s - last_plain_s_ < opt_.plain_interval_s) return;
    last_plain_s_ = now_s;
    write_all(render_plain(v) + "\n");
    return;
  }
  const int width = opt_.force_width > 0 ? opt_.force_width : terminal_width(opt_.fd);
  Layout l;
  l.width = width;
  l.color = color_;
  l.unicode = unicode_;
  std::string out;
  erase_locked(out, width);
  draw_locked(out, render(v, l));
  write_all(out);
}

void LivePanel::log_line(std::string_view text) {
  std::lock_guard<std::mutex> lk(mu_);
  std::string line(text);
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
  if (!tty_) {
    write_all(sanitize(line) + "\n");
    return;
  }
  // On a terminal nothing wraps: long log lines are broken at spaces.
  const int width = opt_.force_width > 0 ? opt_.force_width : terminal_width(opt_.fd);
  std::string out;
  const bool panel_up = !finished_ && !lines_.empty();
  if (panel_up) erase_locked(out, width);
  for (const auto& piece : wrap_to_width(line, std::max(1, width - 1), 4)) {
    out += piece;
    out += "\x1b[K\r\n";
  }
  if (!panel_up) {
    write_all(out);
    return;
  }
  const std::vector<std::string> keep = lines_;
  draw_locked(out, keep);
  write_all(out);
}

void LivePanel::finish(const PanelValues& v) {
  {
    std::lock_guard<std::mutex> lk(mu_);
    if (finished_) return;
    if (!tty_) {
      finished_ = true;
      write_all(render_plain(v) + "\n");
      return;
    }
  }
  show(v, 0.0);
  std::lock_guard<std::mutex> lk(mu_);
  finished_ = true;
  write_all("\r\n");
}

}  // namespace gpt::panel
