// gpt/runtime/notify.hpp — systemd readiness, watchdog and stopping notices.
//
// sd_notify(3) over $NOTIFY_SOCKET (a no-op when the variable is unset;
// libsystemd is loaded only when it or $WATCHDOG_USEC is set).
// The watchdog supervisor is its own (non-real-time) thread: every half of
// $WATCHDOG_USEC it sends WATCHDOG=1 only if the control loop's tick counter
// advanced since the previous check, so a stuck control thread stops the
// pings and systemd restarts the daemon into Idle (DESIGN §9.6).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace gpt::runtime {

/// "" when notices can be sent, or when no service manager asked for them;
/// otherwise why libsystemd could not be loaded although $NOTIFY_SOCKET or
/// $WATCHDOG_USEC is set (readiness and watchdog pings would then be lost).
std::string notify_unavailable();

void notify_ready(const std::string& status);
void notify_stopping();
void notify_status(const std::string& status);

/// WATCHDOG_USEC from the environment (sd_watchdog_enabled); 0 when off.
std::uint64_t watchdog_usec();

class WatchdogSupervisor {
 public:
  /// progress(): the control loop's tick counter.
  WatchdogSupervisor(std::function<std::uint64_t()> progress, std::uint64_t watchdog_usec);
  ~WatchdogSupervisor();  // stops and joins
  void stop();
  std::uint64_t pings() const noexcept { return pings_.load(); }
  std::uint64_t withheld() const noexcept { return withheld_.load(); }

 private:
  void run();
  std::function<std::uint64_t()> progress_;
  std::uint64_t interval_us_;
  std::mutex m_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::atomic<std::uint64_t> pings_{0};
  std::atomic<std::uint64_t> withheld_{0};
  std::thread th_;
};

}  // namespace gpt::runtime
