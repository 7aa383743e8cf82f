// gpt/drivers/mock_device.hpp — a device component without hardware, for
// bringing up a rig's configuration and for tests (ros2_control's
// mock_components::GenericSystem).
//
// `devices:` entry:  { type: mock, name: bench, provides: [brake, motor, ...],
//                      switches: 0 }
// It reports the sensors it provides as fresh every read (foot switches: the
// fixed `switches` mask; encoder 0 counts; sonar 0 m; load cell 0 N) and
// accepts every command, keeping the last one (outputs go nowhere).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "gpt/backend/device.hpp"
#include "gpt/yamlcheck/reader.hpp"

namespace gpt::drivers {

struct MockConfig {
  std::string name = "mock";
  std::uint32_t provides = 0;   ///< gpt::Provides bits
  std::uint16_t switches = 0;   ///< 12-bit mask reported when it provides switches
};

/// Reads one `devices:` entry of type mock (the `type` key already taken).
/// Problems go to r's ErrorList with file:line:column.
MockConfig read_mock(yamlcheck::Reader& r);

class MockDevice : public Device {
 public:
  explicit MockDevice(MockConfig c) : c_(std::move(c)) {}
  const char* name() const noexcept override { return c_.name.c_str(); }
  std::uint32_t provides() const noexcept override { return c_.provides; }
  ActuatorCommand last_command() const noexcept { return last_; }

 protected:
  BackendStatus do_configure() override { return BackendStatus::kOk; }
  BackendStatus do_activate() override { return BackendStatus::kOk; }
  BackendStatus do_deactivate() override {
    last_ = ActuatorCommand{};
    return BackendStatus::kOk;
  }
  BackendStatus do_read(double now_s, SensorFrame& out) noexcept override;
  BackendStatus do_write(const ActuatorCommand& cmd) noexcept override {
    last_ = cmd;
    return BackendStatus::kOk;
  }

 private:
  MockConfig c_;
  ActuatorCommand last_{};
  std::uint32_t frames_ = 0;
};

}  // namespace gpt::drivers
