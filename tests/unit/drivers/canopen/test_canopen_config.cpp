// The strict `devices:` loader of type canopen, through the factory.
#include <gtest/gtest.h>

#include <string>

#include "gpt/config/config.hpp"
#include "gpt/gptd/devices.hpp"
#include "gpt/yamlcheck/reader.hpp"

namespace {
std::string issues(const std::string& devices) {
  try {
    const auto c = gpt::config::load_string("daemon:\n  backend: rig\ndevices:\n" + devices, "rig.yaml");
    gpt::gptd::check_devices(c);
  } catch (const gpt::yamlcheck::LoadError& e) {
    return e.errors().str();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}
const std::string kBrake = "  - {type: mock, name: amps, provides: [brake]}\n";
}  // namespace

TEST(CanopenConfig, AcceptsAFullSlcanEntry) {
  EXPECT_EQ(issues(kBrake +
                   "  - type: canopen\n"
                   "    name: drive\n"
                   "    transport: slcan\n"
                   "    port: /dev/ttyACM0\n"
                   "    baud: 115200\n"
                   "    bitrate: 1000000\n"
                   "    node: 5\n"
                   "    sync_period_s: 0.001\n"
                   "    heartbeat_period_s: 0.05\n"
                   "    heartbeat_timeout_s: 0.15\n"
                   "    rpdo_deadline_s: 0.02\n"
                   "    sdo_timeout_s: 0.2\n"
                   "    bringup_timeout_s: 2\n"
                   "    rated_current_A: 3.94\n"
                   "    max_current_A: 6\n"
                   "    direction: -1\n"
                   "    encoder: true\n"
                   "    drive_counts_per_rev: 8192\n"
                   "    encoder_counts_per_rev: 4000\n"),
            "");
  EXPECT_EQ(issues(kBrake + "  - {type: canopen, transport: socketcan, interface: can0}\n"), "");
}

TEST(CanopenConfig, RejectsBadEntriesWithTheirPlace) {
  auto has = [](const std::string& text, const std::string& what) {
    return text.find(what) != std::string::npos;
  };
  std::string e = issues(kBrake + "  - {type: canopen, port: /dev/x}\n");
  EXPECT_TRUE(has(e, "rig.yaml:")) << e;
  EXPECT_TRUE(has(e, "transport")) << e;
  e = issues(kBrake + "  - {type: canopen, transport: slcan}\n");
  EXPECT_TRUE(has(e, "port")) << e;
  e = issues(kBrake + "  - {type: canopen, transport: socketcan}\n");
  EXPECT_TRUE(has(e, "interface")) << e;
  e = issues(kBrake + "  - {type: canopen, transport: socketcan, interface: can0, bitrate: 500000}\n");
  EXPECT_TRUE(has(e, "devices[1].bitrate")) << e;
  e = issues(kBrake + "  - {type: canopen, transport: slcan, port: /dev/x, interface: can0}\n");
  EXPECT_TRUE(has(e, "devices[1].interface")) << e;
  e = issues(kBrake + "  - {type: canopen, transport: slcan, port: /dev/x, bitrate: 33333}\n");
  EXPECT_TRUE(has(e, "devices[1].bitrate")) << e;
  e = issues(kBrake + "  - {type: canopen, transport: slcan, port: /dev/x, baud: 12345}\n");
  EXPECT_TRUE(has(e, "devices[1].baud")) << e;
  e = issues(kBrake + "  - {type: canopen, transport: slcan, port: /dev/x, node: 128}\n");
  EXPECT_TRUE(has(e, "devices[1].node")) << e;
  e = issues(kBrake + "  - {type: canopen, transport: slcan, port: /dev/x, direction: 0}\n");
  EXPECT_TRUE(has(e, "devices[1].direction")) << e;
  e = issues(kBrake + "  - {type: canopen, transport: slcan, port: /dev/x, heartbeat_timeout_s: 0.06}\n");
  EXPECT_TRUE(has(e, "twice heartbeat_period_s")) << e;
  e = issues(kBrake + "  - {type: canopen, transport: slcan, port: /dev/x, rpdo_deadline_s: 0.003}\n");
  EXPECT_TRUE(has(e, "twice sync_period_s")) << e;
  e = issues(kBrake + "  - {type: canopen, transport: slcan, port: /dev/x, rated_current_A: 0}\n");
  EXPECT_TRUE(has(e, "devices[1].rated_current_A")) << e;
  e = issues(kBrake + "  - {type: canopen, transport: slcan, port: /dev/x, speed: 3}\n");
  EXPECT_TRUE(has(e, "devices[1].speed: unknown key")) << e;
  // It drives the motor: a second motor is a composition error.
  e = issues("  - {type: mock, name: amps, provides: [brake, motor]}\n"
             "  - {type: canopen, transport: slcan, port: /dev/x}\n");
  EXPECT_TRUE(has(e, "provides a sensor or actuator another device already provides")) << e;
}
