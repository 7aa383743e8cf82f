#include "gpt/backend/backend.hpp"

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

BackendStatus Backend::configure() {
  if (state_ != LifecycleState::kUnconfigured) return BackendStatus::kInvalidArgument;
  const BackendStatus s = do_configure();
  state_ = (s == BackendStatus::kOk) ? LifecycleState::kInactive : LifecycleState::kError;
  return s;
}

BackendStatus Backend::activate() {
  if (state_ != LifecycleState::kInactive) return BackendStatus::kInvalidArgument;
  const BackendStatus s = do_activate();
  state_ = (s == BackendStatus::kOk) ? LifecycleState::kActive : LifecycleState::kError;
  if (s != BackendStatus::kOk) (void)do_write(ActuatorCommand{});
  return s;
}

BackendStatus Backend::deactivate() {
  if (state_ != LifecycleState::kActive) return BackendStatus::kInvalidArgument;
  (void)do_write(ActuatorCommand{});  // outputs off first, whatever follows
  const BackendStatus s = do_deactivate();
  state_ = (s == BackendStatus::kOk) ? LifecycleState::kInactive : LifecycleState::kError;
  return s;
}

BackendStatus Backend::read(double now_s, SensorFrame& out) noexcept {
  if (state_ != LifecycleState::kActive && state_ != LifecycleState::kInactive) {
    return BackendStatus::kNotActive;
  }
  return do_read(now_s, out);
}

BackendStatus Backend::write(const ActuatorCommand& cmd) noexcept {
  if (state_ != LifecycleState::kActive) {
    if (state_ == LifecycleState::kInactive || state_ == LifecycleState::kError) (void)do_write(ActuatorCommand{});
    return BackendStatus::kNotActive;
  }
  return do_write(cmd);
}

}  // namespace gpt
