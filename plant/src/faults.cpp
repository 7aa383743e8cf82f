// plant/src/faults.cpp — FaultTimeline: the scenario's fault windows, sorted.
//
// Inputs: FaultEvent list (scenario.hpp). Output: active(kind, t), the first
// event of that kind whose window [t_s, t_s + duration_s) contains t
// (duration_s = 0: open-ended from t_s on). Used by the sensor models
// (radio, switches, encoder, serial) and by the dynamics (motor runaway,
// cable snap).
#include <algorithm>

#include "gpt/plant/sensors.hpp"

namespace gpt::plant {

FaultTimeline::FaultTimeline(std::vector<FaultEvent> events) : events_(std::move(events)) {
  std::stable_sort(events_.begin(), events_.end(),
                   [](const FaultEvent& a, const FaultEvent& b) { return a.t_s < b.t_s; });
}

// [control thread] Linear scan over a handful of events; no allocation.
const FaultEvent* FaultTimeline::active(FaultKind kind, double t_s) const noexcept {
  for (const FaultEvent& e : events_) {
    if (e.t_s > t_s) break;  // sorted: nothing later can contain t
    if (e.kind != kind) continue;
    if (e.duration_s <= 0.0 || t_s < e.t_s + e.duration_s) return &e;
  }
  return nullptr;
}

}  // namespace gpt::plant
