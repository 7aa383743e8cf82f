// gpt/core/event_sink.hpp — bounded event buffer of one control step.
//
// Writes into ControlOutput::events (capacity kMaxEventsPerStep); events that
// do not fit are counted in ControlOutput::events_dropped (per step).
#pragma once

#include "gpt/core/types.hpp"

namespace gpt::core {

class EventSink {
 public:
  explicit EventSink(ControlOutput& out) noexcept : out_(out) {}
  /// [control thread]
  void push(const Event& e) noexcept {
    if (out_.n_events < kMaxEventsPerStep) {
      out_.events[out_.n_events++] = e;
    } else {
      ++out_.events_dropped;
    }
  }

 private:
  ControlOutput& out_;
};

}  // namespace gpt::core
