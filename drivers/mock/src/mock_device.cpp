#include "gpt/drivers/mock_device.hpp"

#include <string>
#include <vector>

namespace gpt::drivers {

namespace {
struct ProvideName {
  const char* name;
  std::uint32_t bit;
};
constexpr ProvideName kProvideNames[] = {
    {"switches", kProvidesSwitches}, {"encoder", kProvidesEncoder}, {"sonar", kProvidesSonar},
    {"load_cell", kProvidesLoadCell}, {"brake", kProvidesBrake},    {"motor", kProvidesMotor},
};
}  // namespace

MockConfig read_mock(yamlcheck::Reader& r) {
  MockConfig c;
  r.opt("name", c.name);
  if (c.name.empty() || c.name.size() > 32) r.error("must be 1..32 characters", "name");
  std::vector<std::string> allowed;
  for (const auto& p : kProvideNames) allowed.emplace_back(p.name);
  std::vector<std::string> names;
  if (!r.has("provides")) r.error("provides: a non-empty list of what this device delivers is required");
  if (r.opt_names("provides", names, allowed) && names.empty()) r.error("must not be empty", "provides");
  for (const auto& n : names)
    for (const auto& p : kProvideNames)
      if (n == p.name) c.provides |= p.bit;
  int mask = 0;
  r.opt("switches", mask, yamlcheck::between(0, 0x0FFF));
  c.switches = static_cast<std::uint16_t>(mask);
  return c;
}

// [control thread]
BackendStatus MockDevice::do_read(double now_s, SensorFrame& out) noexcept {
  if ((c_.provides & kProvidesSwitches) != 0) {
    out.switches = c_.switches;
    out.switches_stamp_s = now_s;
    out.radio_frames = ++frames_;
  }
  if ((c_.provides & kProvidesEncoder) != 0) {
    out.encoder_counts = 0;
    out.encoder_stamp_s = now_s;
  }
  if ((c_.provides & kProvidesSonar) != 0) {
    out.sonar_m = 0.0;
    out.sonar_stamp_s = now_s;
  }
  if ((c_.provides & kProvidesLoadCell) != 0) {
    out.load_cell_N = 0.0;
    out.load_cell_stamp_s = now_s;
  }
  return BackendStatus::kOk;
}

}  // namespace gpt::drivers
