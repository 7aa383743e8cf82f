// tools/gptctl/monitor_panel.hpp — `gptctl monitor` without --json: the same
// live panel as `gptd --status` (gpt/panel), fed from DDS telemetry and events.
#pragma once

#include <atomic>
#include <cstdint>
#include <vector>

#include "gpt/dds/client.hpp"
#include "gpt/panel/panel.hpp"

namespace gptctl {

/// What the monitor learns from the event topic between telemetry samples:
/// the trial's start (StateChanged Idle -> NonResisting), resisted steps
/// (StateChanged into Resisting, Fig. 3.6; events carry the daemon's trial
/// count), the last fault or rejection. A monitor that joins after the
/// start's event left the history shows no step count.
class MonitorState {
 public:
  void on_event(const gpt_dds_Event& e);
  /// Panel values of the newest sample (adds it to the force trace).
  gpt::panel::PanelValues values(const gpt_dds_Telemetry& t);

 private:
  std::uint32_t trial_ = 0;        ///< trial of the last start seen
  double trial_start_t_s_ = -1.0;  ///< its time; < 0: not seen (joined late)
  int steps_ = -1;                 ///< resisted steps since that event; -1: unknown
  std::string notice_;
  double notice_t_s_ = -1.0;
  bool notice_fault_ = false;
  std::vector<float> trace_;
};

/// Shows telemetry on stdout until `stop`, `count` samples (> 0) or
/// `duration_s` (> 0); false when no telemetry came for timeout_s. The
/// client must read telemetry and events.
bool monitor_panel(gpt::dds::Client& cl, double timeout_s, long count, double duration_s,
                   const std::atomic<bool>& stop);

}  // namespace gptctl
