#include "gpt/rt/rt.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

#if defined(__x86_64__) || defined(__i386__)
#include <pmmintrin.h>
#include <xmmintrin.h>
#endif

namespace gpt::rt {

namespace {
std::atomic<int> g_io_priority{0};
std::atomic<unsigned> g_io_raised{0};
std::atomic<unsigned> g_io_refused{0};
}  // namespace

void set_io_thread_priority(int priority) noexcept {
  g_io_priority.store(priority < 0 ? 0 : (priority > 99 ? 99 : priority), std::memory_order_release);
}

int io_thread_priority() noexcept { return g_io_priority.load(std::memory_order_acquire); }

bool enter_io_thread() noexcept {
  const int prio = io_thread_priority();
  if (prio <= 0) return true;
  sched_param sp{};
  sp.sched_priority = prio;
  if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0) {
    g_io_raised.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  g_io_refused.fetch_add(1, std::memory_order_relaxed);
  return false;
}

unsigned io_threads_raised() noexcept { return g_io_raised.load(std::memory_order_relaxed); }
unsigned io_threads_refused() noexcept { return g_io_refused.load(std::memory_order_relaxed); }

// [control thread]
void prefault_stack(std::uint32_t bytes) noexcept {
  constexpr std::uint32_t kChunk = 16 * 1024;
  volatile unsigned char buf[kChunk];
  for (std::uint32_t i = 0; i < kChunk; i += 4096) buf[i] = 0;
  if (bytes > kChunk) prefault_stack(bytes - kChunk);  // recursion walks the stack down
  buf[0] = buf[0];
}

// [control thread]
RtResult setup_control_thread_rt(const RtRequest& req) noexcept {
  RtResult r;
  r.ftz_ok = flush_denormals();  // also in fast mode: the same arithmetic in every run
  if (!req.enable) return r;
  r.requested = true;
  if (req.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      r.mlock_ok = true;
    } else {
      r.mlock_errno = errno;
    }
  } else {
    r.mlock_ok = true;  // not asked for
  }
  sched_param sp{};
  sp.sched_priority = req.priority;
  const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  r.sched_ok = (e == 0);
  r.sched_errno = e;
  if (req.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(req.cpu), &set);
    const int ce = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    r.cpu_ok = (ce == 0);
    r.cpu_errno = ce;
  }
  prefault_stack(req.prefault_stack_bytes);
  return r;
}

// [control thread]
bool flush_denormals() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);          // results that would be subnormal become 0
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);  // subnormal inputs read as 0
  return true;
#elif defined(__aarch64__)
  std::uint64_t fpcr = 0;
  __asm__ volatile("mrs %0, fpcr" : "=r"(fpcr));
  fpcr |= (1ull << 24);  // FZ
  __asm__ volatile("msr fpcr, %0" : : "r"(fpcr));
  return true;
#else
  return false;
#endif
}

std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

// [control thread]
void sleep_until_ns(std::int64_t t_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1000000000LL);
  ts.tv_nsec = static_cast<long>(t_ns % 1000000000LL);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

void describe(const RtResult& r, const RtRequest& req, char* buf, unsigned len) noexcept {
  if (!r.requested) {
    std::snprintf(buf, len, "real-time setup not requested (virtual time or disabled)");
    return;
  }
  char s[96], m[96], c[96];
  if (r.sched_ok) std::snprintf(s, sizeof s, "SCHED_FIFO priority %d", req.priority);
  else std::snprintf(s, sizeof s, "SCHED_FIFO %d refused (%s)", req.priority, std::strerror(r.sched_errno));
  if (!req.lock_memory) std::snprintf(m, sizeof m, "memory locking off");
  else if (r.mlock_ok) std::snprintf(m, sizeof m, "memory locked");
  else std::snprintf(m, sizeof m, "mlockall refused (%s)", std::strerror(r.mlock_errno));
  if (req.cpu < 0) std::snprintf(c, sizeof c, "not pinned");
  else if (r.cpu_ok) std::snprintf(c, sizeof c, "pinned to CPU %d", req.cpu);
  else std::snprintf(c, sizeof c, "pinning to CPU %d refused (%s)", req.cpu, std::strerror(r.cpu_errno));
  std::snprintf(buf, len, "%s, %s, %s%s", s, m, c, r.degraded() ? " — DEGRADED" : "");
}

}  // namespace gpt::rt
