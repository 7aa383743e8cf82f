// gpt/gptd/devices.hpp — the device factory: the devices a configuration
// names, composed into the DeviceSet the loop drives (DESIGN §4).
//
//   daemon.backend: sim   the virtual plant (gpt/plant/virtual_plant.hpp),
//                         one component providing every sensor and actuator,
//                         and the simulation side channel;
//   daemon.backend: rig   one component per `devices:` entry, each entry
//                         validated strictly by its own driver's loader
//                         (unknown keys are errors, with file:line:column).
// Device types: mock (gpt/drivers/mock_device.hpp), xbee (gpt/xbee/xbee_device.hpp),
// mcu (gpt/mcu/mcu_device.hpp), canopen (a CiA 402 drive over slcan or
// SocketCAN, gpt/canopen/canopen_device.hpp), comedi (DAQ analog outputs
// and input, gpt/daq/comedi_device.hpp).
// Setup time only: throws yamlcheck::LoadError for a bad `devices:` section,
// std::invalid_argument for a set that cannot work (two devices provide the
// same sensor, nothing drives the brake), std::runtime_error when the plant
// cannot be built.
#pragma once

#include <memory>

#include "gpt/backend/device.hpp"
#include "gpt/backend/sim_link.hpp"
#include "gpt/config/config.hpp"
#include "gpt/plant/scenario.hpp"
#include "gpt/plant/virtual_plant.hpp"

namespace gpt::gptd {

struct Rig {
  std::unique_ptr<DeviceSet> devices;
  plant::VirtualPlant* plant = nullptr;  ///< backend sim: the plant inside `devices`
  SimLink* sim = nullptr;                ///< backend sim: the side channel; rig: null
};

/// Device type names the factory knows (for --help and errors).
const char* device_types() noexcept;

/// backend sim: the virtual plant for `scenario` at `period_s` (CVODE rtol).
Rig make_sim_rig(const plant::Scenario& scenario, double period_s, double rtol = 1e-4);
/// backend rig: every `devices:` entry of `cfg`.
Rig make_hardware_rig(const config::Config& cfg);
/// Validate the `devices:` section without building anything (--check-config).
void check_devices(const config::Config& cfg);

}  // namespace gpt::gptd
