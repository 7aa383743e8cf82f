// gpt/serial/latest.hpp — the newest value from one producer thread to any
// reader, lock-free (a sequence lock).
//
// A driver's I/O thread publishes every complete sample; the control thread
// takes the newest one and never waits. A ring (gpt/rt/spsc_ring.hpp) would
// hand over every sample in order; the control loop wants only the newest,
// and a seqlock gives it without the reader draining a queue and without
// the writer ever finding it full.
//
// Writer: seq odd while writing, even when done (release). Reader: reads
// seq, the words, seq again; equal and even = a consistent copy. The value
// is stored as relaxed atomic words, so a torn read is a retry, never a
// data race. read() tries a bounded number of times and returns false if
// the writer kept it busy (the reader keeps its previous copy).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace gpt::serial {

template <typename T>
class Latest {
  static_assert(std::is_trivially_copyable_v<T>, "Latest holds plain records only");
  static constexpr std::size_t kWords = (sizeof(T) + sizeof(std::uint64_t) - 1) / sizeof(std::uint64_t);

 public:
  /// (the one producer) Publish v.
  void write(const T& v) noexcept {
    std::array<std::uint64_t, kWords> w{};
    std::memcpy(w.data(), static_cast<const void*>(&v), sizeof(T));
    const std::uint32_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(w[i], std::memory_order_relaxed);
    seq_.store(s + 2, std::memory_order_release);
  }

  /// [control thread] (any reader) Copy the newest value into out; false if
  /// nothing was ever written or no consistent copy was had in `tries`.
  bool read(T& out, int tries = 8) const noexcept {
    for (int k = 0; k < tries; ++k) {
      const std::uint32_t s1 = seq_.load(std::memory_order_acquire);
      if (s1 == 0) return false;
      if ((s1 & 1u) != 0) continue;
      std::array<std::uint64_t, kWords> w{};
      for (std::size_t i = 0; i < kWords; ++i) w[i] = words_[i].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == s1) {
        std::memcpy(static_cast<void*>(&out), w.data(), sizeof(T));
        return true;
      }
    }
    return false;
  }

  /// Number of values written so far.
  std::uint32_t versions() const noexcept { return seq_.load(std::memory_order_acquire) / 2; }

  /// (producer, while no reader runs) Forget the value.
  void reset() noexcept { seq_.store(0, std::memory_order_release); }

 private:
  std::atomic<std::uint32_t> seq_{0};
  std::array<std::atomic<std::uint64_t>, kWords> words_{};
};

}  // namespace gpt::serial
