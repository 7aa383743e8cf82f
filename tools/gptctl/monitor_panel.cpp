#include "monitor_panel.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "gpt/dds/names.hpp"
#include "gpt/panel/live_panel.hpp"

namespace gptctl {

namespace {
constexpr std::uint32_t kFlagInTrial = 1u << 1;   // gpt::runtime::kSampleInTrial
constexpr std::uint32_t kFlagFastMode = 1u << 5;  // gpt::runtime::kSampleFastMode
constexpr std::uint32_t kFlagCalibrating = 1u << 9;  // gpt::runtime::kSampleCalibrating
constexpr std::uint8_t kStateIdle = 0, kStateNonResisting = 1, kStateResisting = 2, kStateResistingTimer = 3;

double mono_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

void MonitorState::on_event(const gpt_dds_Event& e) {
  using gpt::dds::EventKind;
  switch (static_cast<EventKind>(e.kind)) {
    case EventKind::kStateChanged:
      if (e.a == kStateIdle && e.b == kStateNonResisting) {  // Start (Fig. 3.6): a trial begins
        trial_ = e.trial;
        trial_start_t_s_ = e.t_s;
        steps_ = 0;
      } else if (e.b == kStateResisting && e.a != kStateResistingTimer && steps_ >= 0 && e.trial == trial_) {
        // A resisted step begins on entering Resisting from anything but the
        // Resisting Timer (which returns to Resisting within the same step).
        ++steps_;
      }
      break;
    case EventKind::kCommandRejected:
      notice_ = gpt::panel::rejection_notice(e.a, e.b);
      notice_t_s_ = e.t_s;
      notice_fault_ = false;
      break;
    case EventKind::kFaultRaised:
      notice_ = gpt::panel::fault_notice(e.bits);
      notice_t_s_ = e.t_s;
      notice_fault_ = true;
      break;
    default:
      break;
  }
}

gpt::panel::PanelValues MonitorState::values(const gpt_dds_Telemetry& t) {
  gpt::panel::PanelValues v;
  v.source = "gptctl monitor";
  v.have_sample = true;
  v.t_s = t.t_s;
  v.state = t.state;
  v.calibrating = (t.flags & kFlagCalibrating) != 0;
  v.r_stance = t.r_stance;
  v.ur_stance = t.ur_stance;
  v.link_ok = t.link_ok || t.state == kStateIdle;
  v.sim = t.truth_valid;
  v.fast = (t.flags & kFlagFastMode) != 0;
  v.trial = t.trial;
  v.in_trial = (t.flags & kFlagInTrial) != 0;
  if (v.in_trial && trial_ == t.trial && trial_start_t_s_ >= 0) v.trial_elapsed_s = t.t_s - trial_start_t_s_;
  if (trial_ == t.trial) v.steps_resisted = steps_;
  v.force_set_N = t.trial_force_N;
  v.force_asked_N = t.force_des_N;
  v.force_made_valid = t.truth_valid;
  v.force_made_N = t.true_tension_N;
  v.speed_valid = t.truth_valid;
  v.speed_m_s = t.true_pelvis_v_m_s;
  v.brake_A = t.brake_cmd_A;
  v.motor_A = t.motor_cmd_A;
  v.latency_p99_s = t.latency_p99_s;
  v.overruns = t.overruns;
  v.degraded = t.degraded;
  v.faults = t.faults;
  v.last_notice = notice_;
  v.last_notice_t_s = notice_t_s_;
  v.last_notice_is_fault = notice_fault_;
  if (t.truth_valid) gpt::panel::push_trace(trace_, t.true_tension_N);
  v.trace_N = trace_;
  return v;
}

bool monitor_panel(gpt::dds::Client& cl, double timeout_s, long count, double duration_s,
                   const std::atomic<bool>& stop) {
  gpt::panel::LivePanel::Options po;
  po.fd = 1;
  po.plain_interval_s = 1.0;
  gpt::panel::LivePanel panel(po);
  MonitorState ms;
  gpt::panel::PanelValues last;
  last.source = "gptctl monitor";
  const double t0 = mono_s();
  double last_rx = t0;
  long seen = 0;
  bool ok = true;
  constexpr double kFrame_s = 0.1;  // about 10 frames a second, as gptd --status
  double next_frame = t0;
  while (!stop.load()) {
    // Wait for the next frame (a resize redraws at once), then show the newest sample.
    while (!stop.load() && mono_s() < next_frame) {
      if (gpt::panel::LivePanel::take_resize() && last.have_sample) panel.show(last, mono_s());
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    for (const auto& e : cl.take_events(0.0)) ms.on_event(e);
    const auto v = cl.take_telemetry(4096, kFrame_s);
    for (const auto& e : cl.take_events(0.0)) ms.on_event(e);
    const double now = mono_s();
    next_frame = std::max(next_frame + kFrame_s, now);
    if (!v.empty()) {
      last_rx = now;
      seen += static_cast<long>(v.size());
      last = ms.values(v.back());
      panel.show(last, now);
    } else if (now - last_rx > timeout_s) {
      ok = false;
      break;
    }
    if (count > 0 && seen >= count) break;
    if (duration_s > 0 && now - t0 >= duration_s) break;
  }
  if (last.have_sample) panel.finish(last);
  return ok;
}

}  // namespace gptctl
