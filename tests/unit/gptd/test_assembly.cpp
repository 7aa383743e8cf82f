// The gptd assembly: scenario scripts as operator commands (every setting of
// the operator table, checked by the core's rules) and the device factory
// (sim | rig, each `devices:` entry validated by its own driver).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "gpt/config/config.hpp"
#include "gpt/gptd/devices.hpp"
#include "gpt/gptd/script.hpp"
#include "gpt/yamlcheck/reader.hpp"

using gpt::gptd::translate_script;
namespace {
std::vector<gpt::runtime::ScriptEntry> translate_script(const std::vector<gpt::plant::ScriptCommand>& in) {
  return gpt::gptd::translate_script(in, gpt::core::Params{});
}
}  // namespace

TEST(Script, TranslatesPlantCommandsSortedWithSequenceNumbers) {
  using gpt::plant::ScriptCommand;
  using gpt::plant::ScriptKind;
  std::vector<ScriptCommand> in(4);
  in[0].t_s = 5.0; in[0].kind = ScriptKind::kStop;
  in[1].t_s = 1.0; in[1].kind = ScriptKind::kStart; in[1].subject = 3; in[1].force_N = 56.0;
  in[2].t_s = 9.0; in[2].kind = ScriptKind::kSet; in[2].param = "ramp_time_s"; in[2].value = 0.08;
  in[3].t_s = 7.0; in[3].kind = ScriptKind::kReel;
  const auto out = translate_script(in);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0].cmd.kind, gpt::core::CommandKind::kStart);
  EXPECT_EQ(out[0].cmd.subject, 3);
  EXPECT_DOUBLE_EQ(out[0].cmd.force_N, 56.0);
  EXPECT_EQ(out[0].cmd.seq, 2u);
  EXPECT_EQ(out[1].cmd.kind, gpt::core::CommandKind::kStop);
  EXPECT_EQ(out[2].cmd.kind, gpt::core::CommandKind::kReel);
  EXPECT_EQ(out[3].cmd.kind, gpt::core::CommandKind::kSetParam);
  EXPECT_EQ(out[3].cmd.param, gpt::core::ParamId::kRampTime_s);
  EXPECT_DOUBLE_EQ(out[3].cmd.value, 0.08);
  in[2].param = "bogus";
  EXPECT_THROW(translate_script(in), std::invalid_argument);
}

TEST(Script, TranslatesForceDisplayHapticElement) {
  using gpt::plant::ScriptCommand;
  using gpt::plant::ScriptKind;
  std::vector<ScriptCommand> in(4);
  in[0].t_s = 1.0; in[0].kind = ScriptKind::kStart; in[0].force_N = 60.0; in[0].haptic = 1;  // constant force
  in[1].t_s = 2.0; in[1].kind = ScriptKind::kStart; in[1].haptic = 2; in[1].stiffness_N_m = 200.0;   // spring
  in[2].t_s = 3.0; in[2].kind = ScriptKind::kStart; in[2].haptic = 3; in[2].damping_Ns_m = 40.0;     // damper
  in[3].t_s = 4.0; in[3].kind = ScriptKind::kStart; in[3].force_N = 56.0;                              // GPT start
  const auto out = translate_script(in);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0].cmd.haptic, gpt::core::HapticKind::kConstantForce);
  EXPECT_DOUBLE_EQ(out[0].cmd.force_N, 60.0);
  EXPECT_EQ(out[1].cmd.haptic, gpt::core::HapticKind::kSpring);
  EXPECT_DOUBLE_EQ(out[1].cmd.stiffness_N_m, 200.0);
  EXPECT_DOUBLE_EQ(out[1].cmd.damping_Ns_m, 0.0);
  EXPECT_EQ(out[2].cmd.haptic, gpt::core::HapticKind::kDamper);
  EXPECT_DOUBLE_EQ(out[2].cmd.damping_Ns_m, 40.0);
  EXPECT_EQ(out[3].cmd.haptic, gpt::core::HapticKind::kFreeSpace);
  EXPECT_DOUBLE_EQ(out[3].cmd.stiffness_N_m, 0.0);
  in[0].haptic = 4;  // beyond kDamper: the loader never produces it
  EXPECT_THROW(translate_script(in), std::invalid_argument);
}

TEST(Script, EveryOperatorSettingCanBeSetIncludingTheWalkingAngle) {
  using gpt::plant::ScriptCommand;
  using gpt::plant::ScriptKind;
  std::vector<ScriptCommand> in(1);
  in[0].kind = ScriptKind::kSet;
  for (const auto& p : gpt::core::kOperatorParams) {
    in[0].param = p.name;
    in[0].value = p.bound.lo_open ? 0.5 * (p.bound.lo + p.bound.hi) : p.bound.lo;
    const auto out = translate_script(in);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].cmd.param, p.id) << p.name;
  }
  in[0].param = "walking_angle_rad";
  in[0].value = -0.35;  // negative angles are angles too (§3.7)
  EXPECT_NO_THROW(translate_script(in));
  in[0].value = 1.3;  // beyond the table's bound: the daemon would reject it
  try {
    (void)translate_script(in);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("script[0]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("outside walking_angle_rad's bound (-1.2, 1.2) rad"), std::string::npos) << e.what();
  }
}

namespace {
gpt::config::Config rig_config(const std::string& devices) {
  return gpt::config::load_string("daemon:\n  backend: rig\ndevices:\n" + devices, "rig.yaml");
}
std::string issues(const gpt::config::Config& c) {
  try {
    gpt::gptd::check_devices(c);
  } catch (const gpt::yamlcheck::LoadError& e) {
    return e.errors().str();
  } catch (const std::exception& e) {
    return std::string("other: ") + e.what();
  }
  return "";
}
}  // namespace

TEST(DeviceFactory, RigDevicesFromTheConfigEachValidatedByItsDriver) {
  const auto ok = rig_config("  - {type: mock, name: wearable, provides: [switches]}\n"
                             "  - {type: mock, name: amps, provides: [brake, motor, encoder]}\n");
  EXPECT_EQ(issues(ok), "");
  gpt::gptd::Rig rig = gpt::gptd::make_hardware_rig(ok);
  ASSERT_EQ(rig.devices->size(), 2u);
  EXPECT_STREQ(rig.devices->name(), "wearable+amps");
  EXPECT_EQ(rig.sim, nullptr) << "a rig has no simulation side channel";
  ASSERT_EQ(rig.devices->start(), gpt::BackendStatus::kOk);
  gpt::SensorFrame f;
  EXPECT_EQ(rig.devices->read(1.0, f), gpt::BackendStatus::kOk);
  EXPECT_EQ(f.switches_stamp_s, 1.0);
  EXPECT_LT(f.load_cell_stamp_s, 0.0) << "no device provides a load cell";

  // An unknown key of a device's own section names file:line:column and the key.
  const std::string bad = issues(rig_config("  - {type: mock, provides: [brake], baud: 9600}\n"));
  EXPECT_NE(bad.find("rig.yaml:4:"), std::string::npos) << bad;
  EXPECT_NE(bad.find("devices[0].baud: unknown key"), std::string::npos) << bad;
  EXPECT_NE(issues(rig_config("  - {type: teleporter}\n")).find("devices[0].type"), std::string::npos);
  EXPECT_NE(issues(rig_config("  - {type: mock, provides: [brake, brakes]}\n")).find("must be one of"),
            std::string::npos);
  // Two devices cannot drive the same actuator; something must drive the brake.
  EXPECT_NE(issues(rig_config("  - {type: mock, name: a, provides: [brake]}\n"
                              "  - {type: mock, name: b, provides: [brake]}\n"))
                .find("other: "),
            std::string::npos);
  EXPECT_NE(issues(rig_config("  - {type: mock, provides: [switches]}\n")).find("brake"), std::string::npos);
}

TEST(DeviceFactory, RigWithoutDevicesIsAConfigError) {
  try {
    (void)gpt::config::load_string("daemon:\n  backend: rig\n", "norig.yaml");
    FAIL() << "accepted";
  } catch (const gpt::yamlcheck::LoadError& e) {
    EXPECT_NE(e.errors().str().find("devices"), std::string::npos) << e.errors().str();
  }
}

TEST(DeviceFactory, SimIsTheVirtualPlantWithItsSideChannel) {
  gpt::gptd::Rig rig = gpt::gptd::make_sim_rig(gpt::plant::default_scenario(), 1e-3);
  ASSERT_NE(rig.plant, nullptr);
  EXPECT_EQ(rig.sim, static_cast<gpt::SimLink*>(rig.plant));
  EXPECT_STREQ(rig.devices->name(), "sim");
}
