// gpt/serial/link_counters.hpp — the link counters a serial driver's I/O
// thread keeps (good frames, bad frames, sequence gaps), readable from any
// thread as a Device's generic counters.
//
// The I/O thread stores each total (relaxed: the counters are statistics,
// read approximately while the link runs); snapshot() copies them into the
// DeviceCounters of the device seam (gpt/backend/device.hpp). Reconnects
// are kept by Device itself and stay 0 here.
#pragma once

#include <atomic>
#include <cstdint>

#include "gpt/backend/device.hpp"

namespace gpt::serial {

struct LinkCounters {
  std::atomic<std::uint32_t> frames{0};      ///< good frames received
  std::atomic<std::uint32_t> bad_frames{0};  ///< frames rejected (framing, checksum, payload)
  std::atomic<std::uint32_t> gaps{0};        ///< frames missing by the sender's sequence numbers

  /// Any thread: the current totals.
  DeviceCounters snapshot() const noexcept {
    DeviceCounters c;
    c.frames = frames.load(std::memory_order_relaxed);
    c.bad_frames = bad_frames.load(std::memory_order_relaxed);
    c.gaps = gaps.load(std::memory_order_relaxed);
    return c;
  }
};

}  // namespace gpt::serial
