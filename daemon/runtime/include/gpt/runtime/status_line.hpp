// gpt/runtime/status_line.hpp — `gptd --status`: the live panel on stderr.
//
// A non-real-time thread drains the (decimated, drop-if-full) status ring
// about 10 times a second and shows the newest sample with gpt::panel: on a
// terminal a panel of a few lines redrawn in place, fitted to the terminal's
// width (followed on resize); otherwise one plain line per second with no
// control characters (gpt/panel/live_panel.hpp). Steps resisted and the last
// fault or rejection come from the RunSummary (it sees every sample; the
// status ring only every n-th). On a terminal, spdlog's default logger
// writes through the panel while it is shown, so log lines appear above it
// instead of breaking it, and after stop() they still go through it (broken
// at spaces to the terminal's width); the destructor restores the logger's
// sinks.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "gpt/panel/panel.hpp"
#include "gpt/runtime/run_summary.hpp"
#include "gpt/runtime/telemetry.hpp"

namespace gpt::panel {
class LivePanel;
}

namespace gpt::runtime {

/// Panel values of one sample. `live` (may be null) adds steps resisted,
/// the trial's start and the last fault or rejection; without ground truth
/// the walking speed is ω·r when spool_radius_m > 0.
panel::PanelValues panel_values(const TelemetrySample& s, const RunSummary::Live* live, double spool_radius_m);

/// The one-line (no terminal) form of a sample (no '\r', no newline).
std::string format_status_line(const TelemetrySample& s);

class StatusLine {
 public:
  struct Options {
    const RunSummary* summary = nullptr;  ///< live counts; may be null
    double spool_radius_m = 0.0;          ///< speed from the encoder without ground truth
    bool route_logs = true;               ///< on a terminal, print spdlog lines above the panel
  };
  /// Must be constructed before other threads log (it may swap the default
  /// logger's sinks) and destroyed after they have finished. On a terminal it
  /// blocks SIGWINCH in the calling thread (so threads started afterwards,
  /// the control thread among them, never take it); its own thread takes it.
  StatusLine(TelemetryRing& ring, bool enabled);
  StatusLine(TelemetryRing& ring, bool enabled, Options o);
  ~StatusLine();  // stop(), then gives the default logger its sinks back
  void stop();    // joins the thread; the last frame stays on screen

 private:
  void run();
  panel::PanelValues values(const TelemetrySample& s);
  TelemetryRing& ring_;
  bool enabled_;
  Options opt_;
  std::unique_ptr<panel::LivePanel> panel_;
  std::vector<float> trace_;
  std::vector<std::shared_ptr<void>> saved_sinks_;  // spdlog sink_ptrs, type-erased
  bool sinks_swapped_ = false;
  std::atomic<bool> stop_{false};
  std::thread th_;
};

}  // namespace gpt::runtime
