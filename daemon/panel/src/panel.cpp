#include "gpt/panel/panel.hpp"

#include "gpt/core/types.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace gpt::panel {

namespace {

// ANSI SGR colours (ECMA-48).
constexpr const char* kReset = "\x1b[0m";
constexpr const char* kBold = "\x1b[1m";
constexpr const char* kRed = "\x1b[1;31m";
constexpr const char* kGreen = "\x1b[32m";
constexpr const char* kYellow = "\x1b[1;33m";
constexpr const char* kCyan = "\x1b[36m";
constexpr const char* kDim = "\x1b[2m";

std::string f(const char* fmt, double v) {
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

std::string paint(const std::string& s, const char* sgr, bool color) {
  if (!color || sgr == nullptr) return s;
  return std::string(sgr) + s + kReset;
}

const char* state_color(int state) {
  switch (state) {
    case 1: return kGreen;   // Not resisting
    case 2: return kYellow;  // Resisting
    case 3: return kYellow;  // Resisting (hold)
    case 4: return kCyan;    // Reeling in
    case 5: return kCyan;    // Manual reel
    case 6: return kRed;     // MOTOR ERROR
    default: return kBold;   // Idle
  }
}

std::string pad(std::string s, std::size_t n) {
  while (s.size() < n) s += ' ';
  return s;
}

/// One field of a line: its texts from the fullest to the shortest. When a
/// line is too wide, the field with the lowest `keep` gets its next shorter
/// text, or is dropped once it has none.
struct Seg {
  std::vector<std::string> texts;
  int keep;
  Seg(std::string t, int k) : texts{std::move(t)}, keep(k) {}
  Seg(std::vector<std::string> t, int k) : texts(std::move(t)), keep(k) {}
};

std::string join(const std::vector<Seg>& segs, const char* sep) {
  std::string o;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    if (i) o += sep;
    o += segs[i].texts.front();
  }
  return o;
}

/// Shortens or drops the least important fields until the line fits, then cuts it.
std::string fit(std::vector<Seg> segs, int cols, const char* sep = "   ") {
  while (segs.size() > 1 && display_width(join(segs, sep)) > cols) {
    std::size_t k = 0;
    for (std::size_t i = 1; i < segs.size(); ++i)
      if (segs[i].keep <= segs[k].keep) k = i;  // the last of the least important
    if (segs[k].texts.size() > 1) segs[k].texts.erase(segs[k].texts.begin());
    else segs.erase(segs.begin() + static_cast<long>(k));
  }
  return truncate_to_width(join(segs, sep), cols);
}

std::string time_field(const PanelValues& v) { return "time " + f("%.1f", v.t_s) + " s"; }

std::string trial_field(const PanelValues& v) {
  if (v.trial == 0) return "no trial yet";
  std::string s = "trial " + std::to_string(v.trial);
  if (v.in_trial) {
    if (v.trial_elapsed_s >= 0) s += " +" + f("%.1f", v.trial_elapsed_s) + " s";
  } else {
    s += " ended";
  }
  return s;
}

std::string made_field(const PanelValues& v) {
  if (!v.force_made_valid) return "made n/a";
  return "made " + f("%.1f", v.force_made_N) + " N";
}

std::string speed_field(const PanelValues& v) {
  if (!v.speed_valid) return "speed n/a";
  return "speed " + f("%.2f", v.speed_m_s) + " m/s";
}

std::string loop_field(const PanelValues& v) {
  if (v.fast) return "loop virtual time";
  return "loop p99 " + f("%.0f", v.latency_p99_s * 1e6) + " us";
}

std::string last_field(const PanelValues& v) {
  if (v.last_notice.empty()) return "last: no fault or rejection";
  std::string s = "last:";
  if (v.last_notice_t_s >= 0) s += " " + f("%.1f", v.last_notice_t_s) + " s";
  return s + " " + sanitize(v.last_notice);
}

std::string mode_field(const PanelValues& v) {
  if (!v.sim) return v.fast ? "virtual time" : "real time";
  return v.fast ? "sim, virtual time" : "sim, real time";
}

std::string trace_line(const PanelValues& v, const Layout& l, int cols) {
  static const char* const kBlocks[] = {" ", "\u2581", "\u2582", "\u2583", "\u2584",
                                        "\u2585", "\u2586", "\u2587", "\u2588"};
  static const char* const kAscii[] = {" ", "_", "_", ".", "-", "-", "=", "+", "#"};
  double top = std::max(10.0, v.force_set_N * 1.25);
  for (float x : v.trace_N) top = std::max(top, static_cast<double>(x));
  top = std::ceil(top / 10.0) * 10.0;
  const int room = cols - 32;  // the label below is at most 32 columns
  const int n = std::min<int>(static_cast<int>(v.trace_N.size()), room);
  const std::string label = "force made, last " + f("%.0f", std::max(0, n) * v.trace_period_s) + " s, 0-" +
                            f("%.0f", top) + " N ";
  if (n <= 0) return truncate_to_width(label, cols);
  std::string s;
  for (int i = static_cast<int>(v.trace_N.size()) - n; i < static_cast<int>(v.trace_N.size()); ++i) {
    const double x = std::clamp(static_cast<double>(v.trace_N[static_cast<std::size_t>(i)]) / top, 0.0, 1.0);
    const int k = static_cast<int>(std::lround(x * 8.0));
    s += (l.unicode ? kBlocks : kAscii)[k];
  }
  return label + paint(s, kYellow, l.color);
}

}  // namespace

const char* state_words(int state) {
  switch (state) {
    case 0: return "Idle";
    case 1: return "Not resisting";
    case 2: return "Resisting";
    case 3: return "Resisting (hold)";
    case 4: return "Reeling in";
    case 5: return "Manual reel";
    case 6: return "MOTOR ERROR";
    default: return "unknown state";
  }
}

const char* state_words(int state, bool calibrating) {
  return calibrating && state == 2 ? "Calibrating" : state_words(state);
}

std::string feet_words(bool r_stance, bool ur_stance) {
  return std::string(r_stance ? "R stance" : "R swing") + " / " + (ur_stance ? "UR stance" : "UR swing");
}

std::string fault_words(std::uint32_t mask) {
  // The core's fault table (gpt/core/types.hpp), its words for a panel.
  std::string s;
  std::uint32_t known = 0;
  for (const core::FaultInfo& f : core::kFaults) {
    known |= f.bit;
    if ((mask & f.bit) == 0) continue;
    if (!s.empty()) s += ", ";
    s += f.brief;
  }
  if ((mask & ~known) != 0) s += s.empty() ? "unknown fault" : ", unknown fault";
  return s;
}

const char* command_words(int kind) {
  switch (kind) {
    case 1: return "Start";
    case 2: return "Stop";
    case 3: return "Reel";
    case 4: return "Manual reel start";
    case 5: return "Manual reel stop";
    case 6: return "Set parameter";
    default: return "Command";
  }
}

const char* reason_words(int reason) {
  return reason > 0 && reason < 256 ? core::reject_words(static_cast<std::uint8_t>(reason)) : "rejected";
}

std::string rejection_notice(int command_kind, int reason) {
  return std::string(command_words(command_kind)) + " rejected: " + reason_words(reason);
}

std::string fault_notice(std::uint32_t raised_bits) { return "fault: " + fault_words(raised_bits); }

void push_trace(std::vector<float>& trace, double force_N) {
  if (static_cast<int>(trace.size()) >= kTraceCapacity) trace.erase(trace.begin());
  trace.push_back(static_cast<float>(std::isfinite(force_N) ? force_N : 0.0));
}

int display_width(std::string_view s) {
  int w = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == 0x1b) {  // ESC [ params final-byte
      ++i;
      if (i < s.size() && s[i] == '[') {
        ++i;
        while (i < s.size() && !(s[i] >= 0x40 && s[i] <= 0x7e)) ++i;
      }
      continue;
    }
    if ((c & 0xC0) == 0x80) continue;  // UTF-8 continuation byte
    ++w;
  }
  return w;
}

std::string truncate_to_width(std::string_view s, int cols) {
  if (display_width(s) <= cols) return std::string(s);
  std::string o;
  int w = 0;
  bool escapes = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == 0x1b) {
      const std::size_t b = i;
      ++i;
      if (i < s.size() && s[i] == '[') {
        ++i;
        while (i < s.size() && !(s[i] >= 0x40 && s[i] <= 0x7e)) ++i;
      }
      o.append(s.substr(b, i - b + 1));
      escapes = true;
      continue;
    }
    if ((c & 0xC0) != 0x80) {
      if (w == cols) break;
      ++w;
    }
    o += static_cast<char>(c);
  }
  if (escapes) o += kReset;
  return o;
}

namespace {
/// Byte offset in `s` after `cols` display columns (escape sequences skipped).
std::size_t byte_at_width(std::string_view s, int cols) {
  int w = 0;
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == 0x1b) {
      ++i;
      if (i < s.size() && s[i] == '[') {
        ++i;
        while (i < s.size() && !(s[i] >= 0x40 && s[i] <= 0x7e)) ++i;
      }
      ++i;
      continue;
    }
    if ((c & 0xC0) != 0x80) {
      if (w == cols) return i;
      ++w;
    }
    ++i;
  }
  return s.size();
}
}  // namespace

std::vector<std::string> wrap_to_width(std::string_view s, int cols, int indent) {
  cols = std::max(1, cols);
  indent = std::clamp(indent, 0, cols / 2);
  std::vector<std::string> out;
  std::string cur;
  int cur_w = 0;
  auto line_start = [&] { return cur_w == (out.empty() ? 0 : indent); };
  auto flush = [&] {
    out.push_back(cur);
    cur.assign(static_cast<std::size_t>(indent), ' ');
    cur_w = indent;
  };
  std::size_t i = 0;
  while (i <= s.size()) {
    const std::size_t j = std::min(s.find(' ', i), s.size());
    std::string_view word = s.substr(i, j - i);
    i = j + 1;
    int w = display_width(word);
    if (!line_start() && cur_w + 1 + w > cols) flush();
    if (!line_start()) {
      cur += ' ';
      ++cur_w;
    }
    while (cur_w + w > cols) {  // longer than a whole line: cut it
      const std::size_t cut = byte_at_width(word, cols - cur_w);
      cur.append(word.substr(0, cut));
      word.remove_prefix(cut);
      w = display_width(word);
      flush();
    }
    cur.append(word);
    cur_w += w;
  }
  out.push_back(cur);
  return out;
}

std::string sanitize(std::string_view s) {
  std::string o(s);
  for (char& c : o) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) c = '?';
  }
  return o;
}

std::vector<std::string> render(const PanelValues& v, const Layout& l) {
  const int cols = std::max(1, l.width - 1);
  const bool c = l.color;
  std::vector<std::string> out;
  if (!v.have_sample) {
    out.push_back(fit({{v.source + ": waiting for telemetry", 1}}, cols));
    return out;
  }
  const bool wide = l.width >= 120;

  // 1: state, trial, steps, time, mode
  std::vector<Seg> l1;
  l1.push_back({paint(pad(state_words(v.state, v.calibrating), 16), state_color(v.state), c), 10});
  l1.push_back({trial_field(v), 8});
  if (v.steps_resisted >= 0) l1.push_back({"steps resisted " + std::to_string(v.steps_resisted), 6});
  l1.push_back({time_field(v), 9});
  l1.push_back({mode_field(v), 2});
  out.push_back(fit(l1, cols));

  // 2: feet, forces
  std::vector<Seg> l2;
  const std::string feet = feet_words(v.r_stance, v.ur_stance);
  if (v.link_ok) l2.push_back({std::vector<std::string>{pad(feet, 20), feet}, 7});
  else l2.push_back({paint("feet: radio stale", kRed, c), 7});
  const std::string asked = f("%.1f", v.force_asked_N) + " N";
  l2.push_back({std::vector<std::string>{"force asked " + asked, "asked " + asked}, 8});
  l2.push_back({made_field(v) + (wide && v.force_made_valid ? std::string(" (") + v.force_made_source + ")" : ""), 8});
  l2.push_back({"set " + f("%.1f", v.force_set_N) + " N", 5});
  out.push_back(fit(l2, cols, "  "));

  // 3: speed, loop health
  std::vector<Seg> l3;
  l3.push_back({speed_field(v), 7});
  l3.push_back({loop_field(v), 6});
  if (!v.fast) l3.push_back({"overruns " + std::to_string(v.overruns), 5});
  if (v.degraded) l3.push_back({paint("DEGRADED: no real-time guarantees", kRed, c), 7});
  if (wide) l3.push_back({"brake " + f("%.3f", v.brake_A) + " A  motor " + f("%+.3f", v.motor_A) + " A", 1});
  out.push_back(fit(l3, cols));

  // 4: faults now, last fault or rejection
  std::vector<Seg> l4;
  if (!v.recording_error.empty())
    l4.push_back({paint("RECORDING FAILED: " + sanitize(v.recording_error), kRed, c), 10});
  if (v.faults != 0) l4.push_back({paint("FAULT " + fault_words(v.faults), kRed, c), 9});
  const std::string last = last_field(v);
  l4.push_back({v.last_notice.empty() ? paint(last, kDim, c)
                                      : paint(last, v.last_notice_is_fault ? kRed : kYellow, c),
                8});
  out.push_back(fit(l4, cols));

  // 5: force trace on wide terminals
  if (l.width >= kTraceMinWidth && !v.trace_N.empty()) out.push_back(trace_line(v, l, cols));
  return out;
}

std::string render_plain(const PanelValues& v) {
  if (!v.have_sample) return v.source + ": waiting for telemetry";
  std::string s = time_field(v);
  s += " | ";
  s += state_words(v.state, v.calibrating);
  s += " | " + trial_field(v);
  if (v.steps_resisted >= 0) s += " | steps resisted " + std::to_string(v.steps_resisted);
  s += " | " + (v.link_ok ? feet_words(v.r_stance, v.ur_stance) : std::string("feet: radio stale"));
  s += " | force asked " + f("%.1f", v.force_asked_N) + " N " + made_field(v) + " set " + f("%.1f", v.force_set_N) +
       " N";
  s += " | " + speed_field(v);
  s += " | " + loop_field(v);
  if (!v.fast) s += " overruns " + std::to_string(v.overruns);
  if (v.degraded) s += " | DEGRADED";
  if (!v.recording_error.empty()) s += " | RECORDING FAILED: " + v.recording_error;
  if (v.faults != 0) s += " | FAULT " + fault_words(v.faults);
  s += " | " + last_field(v);
  return sanitize(s);
}

}  // namespace gpt::panel
