#include "gpt/runtime/notify.hpp"

#include <systemd/sd-daemon.h>

#include <chrono>

namespace gpt::runtime {

void notify_ready(const std::string& status) {
  const std::string msg = "READY=1\nSTATUS=" + status;
  (void)sd_notify(0, msg.c_str());
}

void notify_stopping() { (void)sd_notify(0, "STOPPING=1\nSTATUS=stopping"); }

void notify_status(const std::string& status) { (void)sd_notify(0, ("STATUS=" + status).c_str()); }

std::uint64_t watchdog_usec() {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) return usec;
  return 0;
}

WatchdogSupervisor::WatchdogSupervisor(std::function<std::uint64_t()> progress, std::uint64_t watchdog_usec)
    : progress_(std::move(progress)), interval_us_(watchdog_usec / 2) {
  if (interval_us_ == 0) return;  // watchdog off
  th_ = std::thread([this] { run(); });
}

WatchdogSupervisor::~WatchdogSupervisor() { stop(); }

void WatchdogSupervisor::stop() {
  {
    std::lock_guard<std::mutex> lk(m_);
    stop_ = true;
  }
  cv_.notify_all();
  if (th_.joinable()) th_.join();
}

void WatchdogSupervisor::run() {
  std::uint64_t last = progress_();
  std::unique_lock<std::mutex> lk(m_);
  for (;;) {
    if (cv_.wait_for(lk, std::chrono::microseconds(interval_us_), [this] { return stop_; })) return;
    const std::uint64_t now = progress_();
    if (now != last) {
      (void)sd_notify(0, "WATCHDOG=1");
      pings_.fetch_add(1);
    } else {
      withheld_.fetch_add(1);  // control loop made no progress: let systemd act
    }
    last = now;
  }
}

}  // namespace gpt::runtime
