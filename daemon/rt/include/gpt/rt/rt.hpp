// gpt/rt/rt.hpp — real-time setup of the control thread and its clock.
//
// Only the control thread and the drivers' I/O threads are raised to
// SCHED_FIFO (pthread_setschedparam on each itself), never the process: DDS
// and logging threads must stay SCHED_OTHER (NOTES "systemd 252"). The I/O
// threads (serial radio, microcontroller link, CAN drive, DAQ) sit below the
// control thread: a rig's other processes must not make them miss the
// drive's RPDO deadline or the radio's frames, and they must never delay a
// tick. Memory is locked (mlockall MCL_CURRENT|MCL_FUTURE)
// and the stack prefaulted so the loop never page-faults. When the kernel
// refuses (no CAP_SYS_NICE/LimitRTPRIO, no CAP_IPC_LOCK/LimitMEMLOCK), the
// daemon runs anyway, flagged `degraded` (LinuxCNC's stance, STYLE.md).
// Subnormal floating-point numbers are flushed to zero on the thread
// (FTZ/DAZ): a decaying filter must not slow the loop down by 100×.
#pragma once

#include <cstdint>
#include <ctime>

namespace gpt::rt {

struct RtRequest {
  bool enable = true;      ///< false: skip everything (fast mode, tests)
  int priority = 80;       ///< SCHED_FIFO priority 1..99 (DaemonConfig::rt_priority)
  bool lock_memory = true; ///< mlockall
  int cpu = -1;            ///< pin to this CPU; -1: no pinning
  std::uint32_t prefault_stack_bytes = 256 * 1024;
};

struct RtResult {
  bool requested = false;
  bool sched_ok = false;
  int sched_errno = 0;
  bool mlock_ok = false;
  int mlock_errno = 0;
  bool cpu_ok = true;  ///< true when no pinning was requested
  int cpu_errno = 0;
  bool ftz_ok = false; ///< subnormals flushed to zero on this thread
  /// Requested but refused in part: run anyway, flag every sample.
  bool degraded() const noexcept { return requested && (!sched_ok || !mlock_ok || !cpu_ok); }
};

/// [control thread] Call from the control thread itself, before its loop.
/// Never throws; reports what the kernel refused.
RtResult setup_control_thread_rt(const RtRequest& req) noexcept;

/// SCHED_FIFO priority for the drivers' I/O threads (1..99), set by the
/// daemon before its devices start; 0 (the default, also in tests and in
/// virtual time): they stay SCHED_OTHER. Thread-safe.
void set_io_thread_priority(int priority) noexcept;
int io_thread_priority() noexcept;

/// [driver I/O thread] First thing on a driver's I/O thread: raise it to
/// io_thread_priority(), if any. False when the kernel refused (counted in
/// io_threads_refused(); the thread then runs on at SCHED_OTHER).
bool enter_io_thread() noexcept;
/// I/O threads raised / refused since the start.
unsigned io_threads_raised() noexcept;
unsigned io_threads_refused() noexcept;

/// [control thread] Touch `bytes` of stack so later use never faults.
void prefault_stack(std::uint32_t bytes) noexcept;

/// [control thread] Flush subnormal results and inputs to zero on the
/// calling thread (x86 MXCSR FTZ|DAZ, AArch64 FPCR.FZ). False where unsupported.
bool flush_denormals() noexcept;

/// CLOCK_MONOTONIC in nanoseconds.
std::int64_t monotonic_ns() noexcept;

/// [control thread] Sleep until the absolute CLOCK_MONOTONIC time t_ns
/// (clock_nanosleep TIMER_ABSTIME, restarted on EINTR).
void sleep_until_ns(std::int64_t t_ns) noexcept;

/// One-line human description ("SCHED_FIFO 80, memory locked" or what failed).
/// Not for the control thread (formats a string).
void describe(const RtResult& r, const RtRequest& req, char* buf, unsigned len) noexcept;

}  // namespace gpt::rt
