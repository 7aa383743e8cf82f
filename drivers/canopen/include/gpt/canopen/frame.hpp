// gpt/canopen/frame.hpp — one classical CAN frame and a fixed-capacity queue
// of them (no allocation: the drive's I/O thread and the emulator use it).
//
// A frame has an 11-bit identifier (CANopen uses only these, CiA 301 §7.2)
// or, for the transports, a 29-bit extended one; 0..8 data bytes (DLC);
// a remote-transmission-request flag. `valid(f)` checks the ranges.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace gpt::canopen {

inline constexpr std::uint32_t kMaxStdId = 0x7FF;
inline constexpr std::uint32_t kMaxExtId = 0x1FFFFFFF;

struct CanFrame {
  std::uint32_t id = 0;        ///< 11-bit (or 29-bit when extended)
  std::uint8_t dlc = 0;        ///< 0..8
  bool extended = false;       ///< 29-bit identifier
  bool remote = false;         ///< RTR: no data bytes, dlc is the requested length
  std::array<std::uint8_t, 8> data{};

  friend bool operator==(const CanFrame& a, const CanFrame& b) noexcept {
    if (a.id != b.id || a.dlc != b.dlc || a.extended != b.extended || a.remote != b.remote) return false;
    if (a.remote) return true;
    for (std::size_t i = 0; i < a.dlc && i < 8; ++i)
      if (a.data[i] != b.data[i]) return false;
    return true;
  }
};

/// Identifier within its range, DLC ≤ 8.
constexpr bool valid(const CanFrame& f) noexcept {
  return f.dlc <= 8 && f.id <= (f.extended ? kMaxExtId : kMaxStdId);
}

/// A bounded FIFO of frames; push() on a full queue drops the frame and
/// counts it.
template <std::size_t N>
class FrameQueue {
 public:
  bool push(const CanFrame& f) noexcept {
    if (size_ == N) {
      ++dropped_;
      return false;
    }
    buf_[(head_ + size_) % N] = f;
    ++size_;
    return true;
  }
  bool pop(CanFrame& out) noexcept {
    if (size_ == 0) return false;
    out = buf_[head_];
    head_ = (head_ + 1) % N;
    --size_;
    return true;
  }
  std::size_t size() const noexcept { return size_; }
  bool empty() const noexcept { return size_ == 0; }
  void clear() noexcept { head_ = size_ = 0; }
  std::uint32_t dropped() const noexcept { return dropped_; }

 private:
  std::array<CanFrame, N> buf_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
  std::uint32_t dropped_ = 0;
};

/// The queue the master and the emulator write their outgoing frames to.
using Outbox = FrameQueue<32>;

}  // namespace gpt::canopen
