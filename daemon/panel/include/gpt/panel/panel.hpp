// gpt/panel/panel.hpp — the live status panel of `gptd --status` and
// `gptctl monitor`, as pure functions from a plain struct of values to lines
// of text (no I/O, no clock, no terminal queries: see live_panel.hpp for
// those).
//
// What the panel shows (a few lines, each at most Layout::width columns):
//   1  the state in words (Fig. 3.6, §3.3.4; "Calibrating" while a brake
//      calibration run, §2.3.1, holds Resisting), the trial number and time into
//      the trial, resisted steps so far, the daemon's time, sim/real time
//   2  which foot is down (Ron/URon, §3.3.4: "R stance / UR swing"), the
//      force asked (desired cable force after the t_r ramp, §3.3.3), the
//      force made (true cable tension in simulation, the load cell on a rig)
//      and the force set by the operator (Fig. 3.5)
//   3  walking speed, loop health (wake-up latency p99 of the last window,
//      overruns, DEGRADED when real-time scheduling was refused)
//   4  the last fault or command rejection in words, with its time
//   5  (wide terminals, >= kTraceMinWidth columns) a trace of the force made
// Narrow terminals drop the least important fields first; nothing wraps.
//
// render_plain() is the one-line form for a pipe, CI or systemd: the same
// fields and words, ASCII only, no control characters.
//
// State, fault, command and reason numbers are the daemon's stable numbers
// (gpt/core/types.hpp, daemon/dds/idl/gpt.idl); this library does not
// depend on the core.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace gpt::panel {

/// Terminals at least this wide also get the force trace line.
inline constexpr int kTraceMinWidth = 100;
/// Force samples the trace keeps (at 10 Hz: the last 18 s).
inline constexpr int kTraceCapacity = 180;

/// The values one panel frame shows. Every field is a plain value, so the
/// daemon (TelemetrySample) and gptctl (DDS Telemetry) fill it alike.
struct PanelValues {
  std::string source = "gptd";  ///< first word of the panel ("gptd", or "gptctl" for the monitor)
  bool have_sample = false;     ///< false: nothing received yet ("waiting for telemetry")
  double t_s = 0.0;             ///< daemon time (virtual or monotonic since start)
  int state = 0;                ///< stable state number: 0 Idle .. 6 MotorError
  bool calibrating = false;     ///< a brake calibration run (§2.3.1): its Resisting reads "Calibrating"
  bool r_stance = false;        ///< Ron
  bool ur_stance = false;       ///< URon
  bool link_ok = true;          ///< foot-switch radio data fresh
  bool sim = false;             ///< simulated backend
  bool fast = false;            ///< virtual time (--fast)

  std::uint32_t trial = 0;      ///< trials started so far (0: none)
  bool in_trial = false;        ///< trial `trial` is running
  double trial_elapsed_s = -1;  ///< time into the running trial; < 0: unknown
  int steps_resisted = -1;      ///< resisted steps of the current/last trial; < 0: unknown

  double force_set_N = 0.0;     ///< operator setting (force_N)
  double force_asked_N = 0.0;   ///< desired cable force after the ramp
  bool force_made_valid = false;
  double force_made_N = 0.0;    ///< measured/true cable tension
  const char* force_made_source = "true";  ///< "true" (simulation) or "load cell"

  bool speed_valid = false;
  double speed_m_s = 0.0;       ///< walking speed, + away from the device

  double brake_A = 0.0, motor_A = 0.0;  ///< commands written (wide panels only)

  double latency_p99_s = 0.0;   ///< wake-up latency p99 of the last window
  std::uint64_t overruns = 0;
  bool degraded = false;        ///< real-time scheduling or memory locking refused

  std::uint32_t faults = 0;     ///< FaultBit mask in force now
  std::string last_notice;      ///< last fault or rejection in words ("" = none yet)
  double last_notice_t_s = -1;  ///< its daemon time
  bool last_notice_is_fault = false;
  std::string recording_error;  ///< "" = recording fine (or none); else why the trial's files failed

  /// Recent force-made samples, oldest first (at most kTraceCapacity).
  std::vector<float> trace_N;
  double trace_period_s = 0.1;  ///< time between trace samples
};

struct Layout {
  int width = 80;       ///< terminal columns; every line is at most width - 1 wide
  bool color = false;   ///< ANSI SGR colours (only on a terminal, never with NO_COLOR)
  bool unicode = true;  ///< block characters for the trace (UTF-8 locale)
};

/// The panel: a few lines, each at most layout.width - 1 display columns
/// (the last column stays free so no terminal auto-wraps). At least one line.
std::vector<std::string> render(const PanelValues& v, const Layout& layout);

/// The same fields on one line: ASCII, no control characters, no colour.
std::string render_plain(const PanelValues& v);

/// Display columns of `s`: ANSI escape sequences count 0, a UTF-8 sequence 1.
int display_width(std::string_view s);
/// `s` cut to at most `cols` display columns (escape sequences kept, a reset
/// appended if any were cut).
std::string truncate_to_width(std::string_view s, int cols);
/// `s` broken at spaces into lines of at most `cols` display columns; the
/// continuation lines start with `indent` spaces; a word longer than a line
/// is cut. No line is empty unless `s` is.
std::vector<std::string> wrap_to_width(std::string_view s, int cols, int indent = 2);
/// Any control character (and DEL) replaced by '?', so outside text (event
/// texts over DDS) cannot move the cursor.
std::string sanitize(std::string_view s);

// Words for the daemon's stable numbers.
const char* state_words(int state);           ///< "Idle", "Not resisting", "Resisting", ...
/// state_words, but "Calibrating" for Resisting during a calibration run.
const char* state_words(int state, bool calibrating);
std::string feet_words(bool r_stance, bool ur_stance);  ///< "R stance / UR swing", ...
std::string fault_words(std::uint32_t mask);  ///< "foot-switch radio stale, ..." ("" when 0)
const char* command_words(int kind);          ///< "Start", "Stop", "Reel", "Manual reel start", ...
const char* reason_words(int reason);         ///< "not allowed in the current state", ...

/// "Reel rejected: not allowed in the current state"
std::string rejection_notice(int command_kind, int reason);
/// "fault: foot-switch radio stale"
std::string fault_notice(std::uint32_t raised_bits);

/// Adds one force sample to a trace (drops the oldest beyond kTraceCapacity).
void push_trace(std::vector<float>& trace, double force_N);

}  // namespace gpt::panel
