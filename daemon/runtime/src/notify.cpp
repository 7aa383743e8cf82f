#include "gpt/runtime/notify.hpp"

#include <dlfcn.h>
#include <systemd/sd-daemon.h>

#include <chrono>
#include <cstdlib>

namespace gpt::runtime {
namespace {

// libsystemd is loaded only under a service manager ($NOTIFY_SOCKET or
// $WATCHDOG_USEC set): without either, sd_notify(3) and
// sd_watchdog_enabled(3) do nothing, and a run from a shell or a test
// should not pay for mapping libsystemd and the seven libraries it pulls in
// (docs/performance.md, figure 2).
struct Systemd {
  decltype(&sd_notify) notify = nullptr;
  decltype(&sd_watchdog_enabled) watchdog_enabled = nullptr;
  std::string error;
};

const Systemd& systemd() {
  static const Systemd s = [] {
    Systemd r;
    if (std::getenv("NOTIFY_SOCKET") == nullptr && std::getenv("WATCHDOG_USEC") == nullptr) return r;
    void* h = dlopen("libsystemd.so.0", RTLD_NOW | RTLD_LOCAL);
    if (h == nullptr) {
      const char* why = dlerror();
      r.error = why != nullptr ? why : "libsystemd.so.0: dlopen failed";
      return r;
    }
    r.notify = reinterpret_cast<decltype(&sd_notify)>(dlsym(h, "sd_notify"));
    r.watchdog_enabled = reinterpret_cast<decltype(&sd_watchdog_enabled)>(dlsym(h, "sd_watchdog_enabled"));
    if (r.notify == nullptr || r.watchdog_enabled == nullptr) {
      r.notify = nullptr;
      r.watchdog_enabled = nullptr;
      r.error = "libsystemd.so.0 lacks sd_notify or sd_watchdog_enabled";
    }
    return r;
  }();
  return s;
}

void notify(const char* msg) {
  if (systemd().notify != nullptr) (void)systemd().notify(0, msg);
}

}  // namespace

std::string notify_unavailable() { return systemd().error; }

void notify_ready(const std::string& status) {
  const std::string msg = "READY=1\nSTATUS=" + status;
  notify(msg.c_str());
}

void notify_stopping() { notify("STOPPING=1\nSTATUS=stopping"); }

void notify_status(const std::string& status) { notify(("STATUS=" + status).c_str()); }

std::uint64_t watchdog_usec() {
  std::uint64_t usec = 0;
  if (systemd().watchdog_enabled != nullptr && systemd().watchdog_enabled(0, &usec) > 0) return usec;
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
      notify("WATCHDOG=1");
      pings_.fetch_add(1);
    } else {
      withheld_.fetch_add(1);  // control loop made no progress: let systemd act
    }
    last = now;
  }
}

}  // namespace gpt::runtime
