// DAQ conversions (through comedilib's own converters) and the comedi
// device's loader; the board test needs a comedi device and skips without.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "gpt/config/config.hpp"
#include "gpt/daq/comedi_device.hpp"
#include "gpt/daq/conversion.hpp"
#include "gpt/gptd/devices.hpp"
#include "gpt/yamlcheck/reader.hpp"

using namespace gpt::daq;

TEST(DaqConversion, LinearRangeLikeComediFromPhys) {
  const Converter c = Converter::linear(-10.0, 10.0, 65535);
  EXPECT_FALSE(c.is_calibrated());
  // (v − min)/(max − min)·maxdata rounded: 0 V → 32767.5 → 32768.
  EXPECT_EQ(c.to_code(0.0), 32768u);
  EXPECT_EQ(c.to_code(10.0), 65535u);
  EXPECT_EQ(c.to_code(-10.0), 0u);
  EXPECT_EQ(c.to_code(5.0), 49151u);  // 49151.25
  EXPECT_EQ(c.to_code(12.0), 65535u);  // clamped
  EXPECT_EQ(c.to_code(-12.0), 0u);
  EXPECT_EQ(c.to_code(std::numeric_limits<double>::quiet_NaN(), 0.0), 32768u);  // the safe value
  EXPECT_EQ(c.to_code(std::numeric_limits<double>::infinity(), -10.0), 0u);
  EXPECT_NEAR(c.to_volts(32768), 20.0 * 32768 / 65535 - 10.0, 1e-12);
  EXPECT_EQ(c.to_volts(0), -10.0);  // comedi_to_phys says NaN (out of range): the edge instead
  EXPECT_EQ(c.to_volts(65535), 10.0);
  EXPECT_EQ(c.to_volts(70000), 10.0);
  const Converter u = Converter::linear(0.0, 5.0, 4095);  // a 12-bit unipolar output
  EXPECT_EQ(u.to_code(2.5), 2048u);  // 2047.5 → 2048
  EXPECT_EQ(u.to_code(-1.0), 0u);
}

TEST(DaqConversion, CalibratedPolynomialLikeComediFromPhysical) {
  // A board's calibration: code = 32768 + 3276.8·(V − 0.01) − 2·(V − 0.01)²; volts back by its inverse.
  Polynomial from;
  from.c[0] = 32768.0;
  from.c[1] = 3276.8;
  from.c[2] = -2.0;
  from.origin = 0.01;
  from.order = 2;
  Polynomial to;
  to.c[0] = 0.01;
  to.c[1] = 1.0 / 3276.8;
  to.origin = 32768.0;
  to.order = 1;
  const Converter c = Converter::calibrated(from, to, -10.0, 10.0, 65535);
  EXPECT_TRUE(c.is_calibrated());
  // 1.01 V: 32768 + 3276.8 − 2 = 36042.8 → 36043.
  EXPECT_EQ(c.to_code(1.01), 36043u);
  EXPECT_EQ(c.to_code(0.01), 32768u);
  EXPECT_EQ(c.to_code(10.0), 65304u);  // 32768 + 32735.232 − 199.6002 = 65303.63
  EXPECT_NEAR(c.to_volts(36044), 0.01 + 3276.0 / 3276.8, 1e-12);
  // Beyond the code range the polynomial is clamped, never wrapped.
  Polynomial steep = from;
  steep.c[1] = 10000.0;
  const Converter s = Converter::calibrated(steep, to, -10.0, 10.0, 65535);
  EXPECT_EQ(s.to_code(9.0), 65535u);
  EXPECT_EQ(s.to_code(-9.0), 0u);
}

TEST(DaqConversion, AmplifierAndLoadCellScales) {
  AmpScale brake;  // 0.1 A/V, zero current at 0 V, never below 0 V
  brake.amps_per_volt = 0.1;
  brake.min_V = 0.0;
  brake.max_V = 10.0;
  EXPECT_DOUBLE_EQ(brake.volts_for(0.5), 5.0);
  EXPECT_DOUBLE_EQ(brake.volts_for(2.0), 10.0);  // clamped to the window
  EXPECT_DOUBLE_EQ(brake.volts_for(-0.2), 0.0);
  EXPECT_DOUBLE_EQ(brake.volts_for(std::nan("")), 0.0);
  EXPECT_DOUBLE_EQ(brake.current_for(5.0), 0.5);
  AmpScale motor;  // 0.4 A/V with a 0.05 V offset, bipolar
  motor.amps_per_volt = 0.4;
  motor.offset_V = 0.05;
  EXPECT_DOUBLE_EQ(motor.volts_for(-1.0), 0.05 - 2.5);
  EXPECT_DOUBLE_EQ(motor.volts_for(0.0), 0.05);
  EXPECT_NEAR(motor.current_for(motor.volts_for(1.3)), 1.3, 1e-12);
  LoadScale cell;  // 222.41 N over 10 V (§2.2.2)
  EXPECT_NEAR(cell.newtons_for(10.0), 222.41, 1e-9);
  // End to end: 0.5 A on the brake through a 16-bit ±10 V output.
  const Converter c = Converter::linear(-10.0, 10.0, 65535);
  EXPECT_EQ(c.to_code(brake.volts_for(0.5)), 49151u);
}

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
}  // namespace

TEST(ComediConfig, StrictLoader) {
  EXPECT_EQ(issues("  - type: comedi\n"
                   "    device: /dev/comedi0\n"
                   "    calibration: auto\n"
                   "    brake: {channel: 0, amps_per_volt: 0.1, max_V: 5}\n"
                   "    motor: {channel: 1, range: 0, aref: ground, amps_per_volt: 0.4, offset_V: 0.0}\n"
                   "    load_cell: {subdevice: 0, channel: 0, newtons_per_volt: 22.241}\n"),
            "");
  auto has = [](const std::string& t, const char* what) { return t.find(what) != std::string::npos; };
  std::string e = issues("  - {type: comedi}\n");
  EXPECT_TRUE(has(e, "at least one of brake, motor, load_cell")) << e;
  e = issues("  - {type: comedi, brake: {channel: 0}}\n");
  EXPECT_TRUE(has(e, "amps_per_volt")) << e;
  e = issues("  - {type: comedi, brake: {channel: 0, amps_per_volt: 0.1, min_V: 5, max_V: 1}}\n");
  EXPECT_TRUE(has(e, "devices[0].brake.min_V")) << e;
  e = issues("  - {type: comedi, brake: {channel: 0, amps_per_volt: 0.1, aref: floating}}\n");
  EXPECT_TRUE(has(e, "devices[0].brake.aref")) << e;
  e = issues("  - {type: comedi, brake: {channel: 0, amps_per_volt: 0.1, gain: 3}}\n");
  EXPECT_TRUE(has(e, "devices[0].brake.gain: unknown key")) << e;
  e = issues("  - {type: comedi, brake: {channel: 0, amps_per_volt: 0.1}, load_cell: {channel: 0}}\n");
  EXPECT_TRUE(has(e, "newtons_per_volt")) << e;
  e = issues("  - {type: comedi, brake: {channel: 0, amps_per_volt: 0.1}, period_s: 1}\n");
  EXPECT_TRUE(has(e, "devices[0].period_s")) << e;
}

TEST(ComediDevice, MissingBoardIsADisconnectedDeviceNamingThePath) {
  ComediConfig c;
  c.device = "/dev/comedi-does-not-exist";
  c.brake.enabled = true;
  ComediDevice d(c);
  EXPECT_EQ(d.provides(), static_cast<std::uint32_t>(gpt::kProvidesBrake));
  EXPECT_EQ(d.configure(), gpt::BackendStatus::kDisconnected);
  EXPECT_NE(d.last_error_text().find("/dev/comedi-does-not-exist"), std::string::npos) << d.last_error_text();
}

TEST(ComediDevice, DrivesARealBoard) {
  if (!std::filesystem::exists("/dev/comedi0"))
    GTEST_SKIP() << "no comedi device here: /dev/comedi0 does not exist (this machine has no DAQ board or comedi "
                    "kernel driver); the test writes zero current to AO 0/1 of a real board";
  ComediConfig c;
  c.brake.enabled = true;
  c.brake.channel = 0;
  c.brake_scale.min_V = 0.0;
  c.brake_scale.max_V = 1.0;
  c.motor.enabled = true;
  c.motor.channel = 1;
  c.motor_scale.min_V = -1.0;
  c.motor_scale.max_V = 1.0;
  ComediDevice d(c);
  ASSERT_EQ(d.configure(), gpt::BackendStatus::kOk) << d.last_error_text();
  EXPECT_FALSE(d.notes().empty());
  ASSERT_EQ(d.activate(), gpt::BackendStatus::kOk);
  gpt::ActuatorCommand cmd;  // zero current: safe on any wiring
  EXPECT_EQ(d.write(cmd), gpt::BackendStatus::kOk);
  gpt::SensorFrame f;
  EXPECT_EQ(d.read(0.0, f), gpt::BackendStatus::kOk);
  EXPECT_EQ(d.deactivate(), gpt::BackendStatus::kOk);
}
