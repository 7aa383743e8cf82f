// The device seam; see gpt/backend/device.hpp.
#include "gpt/backend/device.hpp"

#include <algorithm>
#include <stdexcept>

namespace gpt {

const char* to_string(BackendStatus s) noexcept {
  switch (s) {
    case BackendStatus::kOk: return "ok";
    case BackendStatus::kNotActive: return "not-active";
    case BackendStatus::kError: return "error";
    case BackendStatus::kTimeout: return "timeout";
    case BackendStatus::kDisconnected: return "disconnected";
    case BackendStatus::kInvalidArgument: return "invalid-argument";
  }
  return "unknown";
}

const char* to_string(LifecycleState s) noexcept {
  switch (s) {
    case LifecycleState::kUnconfigured: return "unconfigured";
    case LifecycleState::kInactive: return "inactive";
    case LifecycleState::kActive: return "active";
    case LifecycleState::kError: return "error";
  }
  return "unknown";
}

// ------------------------------------------------------------------ Device

BackendStatus Device::configure() {
  if (state() != LifecycleState::kUnconfigured) return BackendStatus::kInvalidArgument;
  const BackendStatus s = do_configure();
  if (s != BackendStatus::kOk) last_error_.store(s, std::memory_order_release);
  state_.store(s == BackendStatus::kOk ? LifecycleState::kInactive : LifecycleState::kError,
               std::memory_order_release);
  return s;
}

DeviceCounters Device::counters() const noexcept {
  DeviceCounters c = do_counters();
  c.reconnects = reconnects_.load(std::memory_order_acquire);
  return c;
}

BackendStatus Device::activate() {
  if (state() != LifecycleState::kInactive) return BackendStatus::kInvalidArgument;
  const BackendStatus s = do_activate();
  if (s == BackendStatus::kOk && recovered_.exchange(false, std::memory_order_acq_rel))
    reconnects_.fetch_add(1, std::memory_order_acq_rel);
  if (s != BackendStatus::kOk) {
    (void)do_deactivate();  // outputs off, whatever failed
    last_error_.store(s, std::memory_order_release);
    failures_.fetch_add(1, std::memory_order_acq_rel);
  }
  state_.store(s == BackendStatus::kOk ? LifecycleState::kActive : LifecycleState::kError, std::memory_order_release);
  return s;
}

BackendStatus Device::deactivate() {
  const LifecycleState st = state();
  if (st != LifecycleState::kActive && st != LifecycleState::kError) return BackendStatus::kInvalidArgument;
  // Take the device away from the control thread first, then switch it off.
  state_.store(LifecycleState::kInactive, std::memory_order_release);
  return do_deactivate();
}

BackendStatus Device::recover() {
  if (state() != LifecycleState::kError) return BackendStatus::kInvalidArgument;
  const BackendStatus s = do_recover();
  if (s == BackendStatus::kOk) {
    recovered_.store(true, std::memory_order_release);
    state_.store(LifecycleState::kInactive, std::memory_order_release);
  } else {
    last_error_.store(s, std::memory_order_release);
  }
  return s;
}

BackendStatus Device::do_recover() {
  (void)do_deactivate();
  return do_configure();
}

// [control thread]
void Device::fail(BackendStatus why) noexcept {
  last_error_.store(why, std::memory_order_release);
  failures_.fetch_add(1, std::memory_order_acq_rel);
  state_.store(LifecycleState::kError, std::memory_order_release);
}

// [control thread]
BackendStatus Device::read(double now_s, SensorFrame& out) noexcept {
  if (state() != LifecycleState::kActive) return BackendStatus::kNotActive;
  const BackendStatus s = do_read(now_s, out);
  if (s != BackendStatus::kOk) fail(s);
  return s;
}

// [control thread]
BackendStatus Device::write(const ActuatorCommand& cmd) noexcept {
  if (state() != LifecycleState::kActive) return BackendStatus::kNotActive;
  const BackendStatus s = do_write(cmd);
  if (s != BackendStatus::kOk) fail(s);
  return s;
}

// --------------------------------------------------------------- DeviceSet

DeviceSet::DeviceSet(std::vector<std::unique_ptr<Device>> devices) : devices_(std::move(devices)) {
  if (devices_.empty()) throw std::invalid_argument("no devices");
  std::uint32_t seen = 0;
  for (const auto& d : devices_) {
    if (!d) throw std::invalid_argument("null device");
    const std::uint32_t p = d->provides();
    if ((seen & p) != 0)
      throw std::invalid_argument(std::string("device '") + d->name() +
                                  "' provides a sensor or actuator another device already provides");
    seen |= p;
    if (!name_.empty()) name_ += "+";
    name_ += d->name();
  }
  if ((seen & kProvidesBrake) == 0) throw std::invalid_argument("no device drives the brake");
  slots_.resize(devices_.size());
}

BackendStatus DeviceSet::start(std::size_t* which) {
  for (std::size_t i = 0; i < devices_.size(); ++i) {
    BackendStatus s = devices_[i]->configure();
    if (s == BackendStatus::kOk) s = devices_[i]->activate();
    if (s != BackendStatus::kOk) {
      if (which != nullptr) *which = i;
      stop();
      return s;
    }
  }
  return BackendStatus::kOk;
}

void DeviceSet::stop() {
  for (auto& d : devices_) (void)d->deactivate();
}

// [control thread]
BackendStatus DeviceSet::read(double now_s, SensorFrame& out) noexcept {
  BackendStatus first = BackendStatus::kOk;
  out.t_s = now_s;
  out.backend_flags &= ~static_cast<std::uint32_t>(kBackendDeviceFault);
  for (auto& d : devices_) {
    const BackendStatus s = d->read(now_s, out);
    if (s != BackendStatus::kOk) {
      out.backend_flags |= kBackendDeviceFault;
      if (first == BackendStatus::kOk) first = s;
    }
  }
  return first;
}

// [control thread]
BackendStatus DeviceSet::write(const ActuatorCommand& cmd) noexcept {
  BackendStatus first = BackendStatus::kOk;
  for (auto& d : devices_) {
    if ((d->provides() & (kProvidesBrake | kProvidesMotor)) == 0) continue;
    const BackendStatus s = d->write(cmd);
    if (s != BackendStatus::kOk && first == BackendStatus::kOk) first = s;
  }
  return first;
}

DeviceCounters DeviceSet::counters() const noexcept {
  DeviceCounters t;
  for (const auto& d : devices_) {
    const DeviceCounters c = d->counters();
    t.frames += c.frames;
    t.bad_frames += c.bad_frames;
    t.gaps += c.gaps;
    t.reconnects += c.reconnects;
  }
  return t;
}

std::size_t DeviceSet::service(double now_s) {
  std::size_t down = 0;
  const bool consent = consent_.load(std::memory_order_acquire);
  for (std::size_t i = 0; i < devices_.size(); ++i) {
    Device& d = *devices_[i];
    Slot& sl = slots_[i];
    LifecycleState st = d.state();
    if (st == LifecycleState::kActive) {
      sl.backoff_s = 0.0;
      continue;
    }
    if (st == LifecycleState::kError && now_s >= sl.next_try_s) {
      if (d.recover() != BackendStatus::kOk) {
        sl.backoff_s = sl.backoff_s <= 0.0 ? min_backoff_s : std::min(2.0 * sl.backoff_s, max_backoff_s);
        sl.next_try_s = now_s + sl.backoff_s;
      }
      st = d.state();
    }
    // Outputs come back only when the core has them off (its consent).
    if (st == LifecycleState::kInactive && consent) {
      if (d.activate() != BackendStatus::kOk) {
        sl.backoff_s = sl.backoff_s <= 0.0 ? min_backoff_s : std::min(2.0 * sl.backoff_s, max_backoff_s);
        sl.next_try_s = now_s + sl.backoff_s;
      }
    }
    if (d.state() != LifecycleState::kActive) ++down;
  }
  return down;
}

}  // namespace gpt
