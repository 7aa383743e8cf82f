// gpt/rt/spsc_ring.hpp — lock-free single-producer/single-consumer ring.
//
// The only way data leaves or enters the control thread (DESIGN §3).
//   * capacity: a power of two, fixed at construction; storage is allocated
//     once in the constructor (never on push/pop);
//   * one producer thread calls try_push/push_or_drop, one consumer thread
//     calls try_pop; indices are published with release stores and read
//     with acquire loads, so a popped element is fully written;
//   * a full ring never blocks the producer: push_or_drop() drops the new
//     element and counts it (realtime_tools' try_publish stance, STYLE.md).
// T must be trivially copyable (plain records, no owning members).
#pragma once

#include <sys/mman.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <stdexcept>
#include <type_traits>

namespace gpt::rt {

template <typename T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "SpscRing holds plain records only");

 public:
  /// Where the storage lives: small pages, or — for a block of kHugeMin
  /// bytes or more — a transparent huge page where the kernel offers one.
  enum class Pages { kSmall, kHugeWhenLarge };

  /// capacity must be a power of two >= 2. Throws std::invalid_argument
  /// otherwise (construction happens outside the control thread).
  explicit SpscRing(std::size_t capacity, Pages pages = Pages::kSmall)
      : capacity_(capacity), mask_(capacity - 1) {
    if (capacity < 2 || (capacity & (capacity - 1)) != 0) {
      throw std::invalid_argument("SpscRing capacity must be a power of two >= 2");
    }
    buf_.reset(allocate(capacity, pages == Pages::kHugeWhenLarge));
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  std::size_t capacity() const noexcept { return capacity_; }

  /// [control thread] (producer) Copy `v` in; false if full (not counted).
  bool try_push(const T& v) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    const std::size_t tail = tail_.load(std::memory_order_acquire);
    if (head - tail >= capacity_) return false;
    buf_.get()[head & mask_] = v;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// [control thread] (producer) As try_push, but a full ring drops `v` and
  /// counts the drop.
  bool push_or_drop(const T& v) noexcept {
    if (try_push(v)) return true;
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  /// (consumer) Copy the oldest element out; false if empty.
  bool try_pop(T& out) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    const std::size_t head = head_.load(std::memory_order_acquire);
    if (tail == head) return false;
    out = buf_.get()[tail & mask_];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Approximate fill level (exact when both sides are quiescent).
  std::size_t size() const noexcept {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  bool empty() const noexcept { return size() == 0; }
  /// Elements dropped by push_or_drop because the ring was full.
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  /// Total elements ever pushed successfully.
  std::uint64_t pushed() const noexcept { return head_.load(std::memory_order_acquire); }

 private:
  static constexpr std::size_t kLine = 64;  // keep producer and consumer indices on separate cache lines
  const std::size_t capacity_;
  const std::size_t mask_;
  struct Free {
    void operator()(T* p) const noexcept { std::free(p); }
  };
  std::unique_ptr<T, Free> buf_;

  // The storage: one block, allocated and written here, so the producer never
  // page-faults on it. With Pages::kHugeWhenLarge a block of kHugeMin bytes or
  // more is aligned to and rounded up to kHuge and offered to the kernel's
  // transparent huge pages (madvise; without THP it stays on small pages): it
  // then faults in as one 2 MiB page instead of hundreds of 4 KiB ones (a
  // fault costs ~10 µs on the VM of docs/performance.md). Small pages are the
  // default: a real-time process keeps out of the kernel's huge-page
  // compaction, whose latency it cannot bound.
  static constexpr std::size_t kHuge = std::size_t{2} << 20;
  static constexpr std::size_t kHugeMin = kHuge / 4;
  static T* allocate(std::size_t n, bool huge_when_large) {
    const std::size_t bytes = n * sizeof(T);
    const bool huge = huge_when_large && bytes >= kHugeMin;
    constexpr std::size_t kSmallAlign = alignof(T) < alignof(std::max_align_t) ? alignof(std::max_align_t) : alignof(T);
    const std::size_t align = huge ? kHuge : kSmallAlign;
    const std::size_t size = (bytes + align - 1) / align * align;
    void* p = std::aligned_alloc(align, size);
    if (p == nullptr) throw std::bad_alloc();
    if (huge) (void)madvise(p, size, MADV_HUGEPAGE);
    T* b = static_cast<T*>(p);
    for (std::size_t i = 0; i < n; ++i) ::new (static_cast<void*>(b + i)) T();
    return b;
  }
  alignas(kLine) std::atomic<std::size_t> head_{0};  // written by the producer only
  alignas(kLine) std::atomic<std::size_t> tail_{0};  // written by the consumer only
  alignas(kLine) std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace gpt::rt
