// The `devices:` loaders of the xbee and mcu drivers through the device
// factory: what they accept, and file:line:column errors for what they do not.
#include <gtest/gtest.h>

#include <string>

#include "gpt/config/config.hpp"
#include "gpt/gptd/devices.hpp"
#include "gpt/mcu/mcu_device.hpp"
#include "gpt/xbee/xbee_device.hpp"
#include "gpt/yamlcheck/reader.hpp"

namespace {

gpt::config::Config rig(const std::string& devices) {
  return gpt::config::load_string("daemon:\n  backend: rig\ndevices:\n" + devices, "rig.yaml");
}
std::string issues(const std::string& devices) {
  try {
    gpt::gptd::check_devices(rig(devices));
  } catch (const gpt::yamlcheck::LoadError& e) {
    return e.errors().str();
  } catch (const std::exception& e) {
    return std::string("other: ") + e.what();
  }
  return "";
}

const char* kGood =
    "  - type: xbee\n"
    "    name: wearable\n"
    "    path: /dev/ttyUSB0\n"
    "    baud: 115200\n"
    "    api_mode: 1\n"
    "    resisted_side: right\n"
    "    source: \"0013A20040522BAA\"\n"
    "    io_lines: [0, 1, 2, 3, 4, 5, 6, 7, 8, 10, 11, 12]\n"
    "    io_active_low: false\n"
    "  - type: mcu\n"
    "    name: micro\n"
    "    path: /dev/ttyACM0\n"
    "    baud: 921600\n"
    "    provides: [encoder, load_cell, brake, motor]\n"
    "    handshake_timeout_s: 0.5\n"
    "    command_period_s: 0.004\n";

}  // namespace

TEST(DriverConfig, FullEntriesAreAccepted) {
  EXPECT_EQ(issues(kGood), "");
  const gpt::gptd::Rig r = gpt::gptd::make_hardware_rig(rig(kGood));
  ASSERT_EQ(r.devices->size(), 2u);
  EXPECT_STREQ(r.devices->name(), "wearable+micro");
  EXPECT_EQ(r.devices->device(0).provides(), gpt::kProvidesSwitches);
  EXPECT_EQ(r.devices->device(1).provides(),
            gpt::kProvidesEncoder | gpt::kProvidesLoadCell | gpt::kProvidesBrake | gpt::kProvidesMotor);
}

TEST(DriverConfig, ErrorsNameFileLineAndField) {
  auto has = [](const std::string& text, const std::string& what) {
    return text.find(what) != std::string::npos;
  };
  std::string e = issues("  - {type: xbee}\n  - {type: mcu, path: /dev/x, provides: [brake]}\n");
  EXPECT_TRUE(has(e, "rig.yaml:4:")) << e;
  EXPECT_TRUE(has(e, "devices[0].path")) << e;
  e = issues("  - {type: xbee, path: /dev/x, baud: 12345}\n  - {type: mcu, path: /dev/y, provides: [brake]}\n");
  EXPECT_TRUE(has(e, "devices[0].baud")) << e;
  EXPECT_TRUE(has(e, "921600")) << e;
  e = issues("  - {type: xbee, path: /dev/x, api_mode: 3}\n  - {type: mcu, path: /dev/y, provides: [brake]}\n");
  EXPECT_TRUE(has(e, "devices[0].api_mode")) << e;
  e = issues("  - {type: xbee, path: /dev/x, resisted_side: middle}\n  - {type: mcu, path: /dev/y, provides: [brake]}\n");
  EXPECT_TRUE(has(e, "devices[0].resisted_side")) << e;
  e = issues("  - {type: xbee, path: /dev/x, source: 12G4}\n  - {type: mcu, path: /dev/y, provides: [brake]}\n");
  EXPECT_TRUE(has(e, "devices[0].source")) << e;
  e = issues("  - {type: xbee, path: /dev/x, io_lines: [1, 2]}\n  - {type: mcu, path: /dev/y, provides: [brake]}\n");
  EXPECT_TRUE(has(e, "12 DIO line")) << e;
  e = issues("  - {type: xbee, path: /dev/x, io_lines: [1, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11]}\n"
             "  - {type: mcu, path: /dev/y, provides: [brake]}\n");
  EXPECT_TRUE(has(e, "given twice")) << e;
  e = issues("  - {type: xbee, path: /dev/x, speed: 9600}\n  - {type: mcu, path: /dev/y, provides: [brake]}\n");
  EXPECT_TRUE(has(e, "devices[0].speed: unknown key")) << e;
  e = issues("  - {type: mcu, path: /dev/y, provides: [switches]}\n");
  EXPECT_TRUE(has(e, "devices[0].provides")) << e;
  e = issues("  - {type: mcu, path: /dev/y, provides: [brake], command_period_s: 0.2}\n");
  EXPECT_TRUE(has(e, "devices[0].command_period_s")) << e;
  e = issues("  - {type: mcu, path: \"\", provides: [brake]}\n");
  EXPECT_TRUE(has(e, "devices[0].path")) << e;
  // A rig whose mcu drives no brake has nothing driving it.
  e = issues("  - {type: mcu, path: /dev/y}\n");
  EXPECT_TRUE(has(e, "brake")) << e;
}

TEST(DriverConfig, LinkTimeoutComesFromTheProfile) {
  const auto c = gpt::config::load_string(
      "daemon:\n  backend: rig\ngait:\n  link_timeout_s: 0.25\ndevices:\n"
      "  - {type: xbee, path: /dev/x}\n  - {type: mcu, path: /dev/y, provides: [brake]}\n",
      "rig.yaml");
  EXPECT_DOUBLE_EQ(c.params.gait.link_timeout_s, 0.25);
  gpt::yamlcheck::ErrorList errs;
  gpt::yamlcheck::Reader r(c.devices[0], c.source, "devices[0]", errs);
  int type = 0;
  ASSERT_TRUE(r.get_enum("type", type, {"xbee"}));
  const gpt::xbee::XbeeConfig x = gpt::xbee::read_xbee(r, c.params.gait.link_timeout_s);
  EXPECT_DOUBLE_EQ(x.link_timeout_s, 0.25);
  EXPECT_EQ(x.port.baud, 115200);
  EXPECT_EQ(x.mode, gpt::xbee::ApiMode::kEscaped);
}
