#include "gpt/gptd/devices.hpp"

#include <stdexcept>
#include <string>
#include <vector>

#include "gpt/canopen/canopen_device.hpp"
#include "gpt/daq/comedi_device.hpp"
#include "gpt/drivers/mock_device.hpp"
#include "gpt/mcu/mcu_device.hpp"
#include "gpt/xbee/xbee_device.hpp"
#include "gpt/yamlcheck/reader.hpp"

namespace gpt::gptd {

namespace {

const std::vector<std::string> kTypes{"mock", "xbee", "mcu", "canopen", "comedi"};

std::vector<std::unique_ptr<Device>> load(const config::Config& cfg) {
  yamlcheck::ErrorList errs;
  std::vector<std::unique_ptr<Device>> out;
  for (std::size_t i = 0; i < cfg.devices.size(); ++i) {
    yamlcheck::Reader r(cfg.devices[i], cfg.source, "devices[" + std::to_string(i) + "]", errs);
    int type = 0;
    if (!r.get_enum("type", type, kTypes)) continue;
    switch (type) {
      case 0: out.push_back(std::make_unique<drivers::MockDevice>(drivers::read_mock(r))); break;
      case 1:
        out.push_back(std::make_unique<xbee::XbeeDevice>(xbee::read_xbee(r, cfg.params.gait.link_timeout_s)));
        break;
      case 2: out.push_back(std::make_unique<mcu::McuDevice>(mcu::read_mcu(r, cfg.params.gait.link_timeout_s))); break;
      case 3: out.push_back(std::make_unique<canopen::CanopenDevice>(canopen::read_canopen(r))); break;
      case 4: out.push_back(std::make_unique<daq::ComediDevice>(daq::read_comedi(r))); break;
      default: break;
    }
    r.finish();
  }
  if (!errs.empty()) throw yamlcheck::LoadError(std::move(errs));
  return out;
}

}  // namespace

const char* device_types() noexcept { return "mock, xbee, mcu, canopen, comedi"; }

Rig make_sim_rig(const plant::Scenario& scenario, double period_s, double rtol) {
  auto plant = std::make_unique<plant::VirtualPlant>(scenario, period_s, rtol);
  Rig rig;
  rig.plant = plant.get();
  rig.sim = plant.get();
  std::vector<std::unique_ptr<Device>> v;
  v.push_back(std::move(plant));
  rig.devices = std::make_unique<DeviceSet>(std::move(v));
  return rig;
}

Rig make_hardware_rig(const config::Config& cfg) {
  Rig rig;
  rig.devices = std::make_unique<DeviceSet>(load(cfg));
  return rig;
}

void check_devices(const config::Config& cfg) {
  std::vector<std::unique_ptr<Device>> v = load(cfg);
  if (!v.empty()) DeviceSet set(std::move(v));  // the same composition rules as at start-up
}

}  // namespace gpt::gptd
