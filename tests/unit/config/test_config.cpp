// Device profile / controller parameter loading (gpt/config).
#include <gtest/gtest.h>

#include <string>

#include "gpt/config/config.hpp"
#include "gpt/yamlcheck/reader.hpp"

namespace {

using gpt::config::Config;
using gpt::yamlcheck::LoadError;

// Load `text` and return the error text, or "" when it loaded.
std::string errors_of(const std::string& text) {
  try {
    (void)gpt::config::load_string(text, "test.yaml");
  } catch (const LoadError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, ShippedFileEqualsEmbeddedDefaults) {
  const Config file = gpt::config::load_file(std::string(GPT_SOURCE_DIR) + "/config/gpt.yaml");
  EXPECT_EQ(gpt::config::to_yaml(file), gpt::config::to_yaml(gpt::config::defaults()));
  EXPECT_EQ(gpt::config::digest(file), gpt::config::digest(gpt::config::defaults()));
}

TEST(Config, ShippedForceDisplayFileIsTheDefaultsPlusTheReelOverspeed) {
  const Config file = gpt::config::load_file(std::string(GPT_SOURCE_DIR) + "/config/force-display.yaml");
  // The shipped file differs from force_display_defaults() only in the reel overspeed limit.
  const Config minimal = gpt::config::load_string(
      "profile: force_display\nsupervisor: {reel_overspeed_rad_s: 100.0}\n", "minimal.yaml");
  EXPECT_EQ(file.params.profile, gpt::core::DeviceProfile::kForceDisplay);
  EXPECT_EQ(file.params.supervisor.reel_overspeed_rad_s, 100.0);
  EXPECT_EQ(file.params.supervisor.max_force_N, 130.0);  // §2.4.1
  EXPECT_EQ(file.params.spool.radius_m, 0.0127);         // §2.2.1
  EXPECT_EQ(gpt::config::to_yaml(file), gpt::config::to_yaml(minimal));
  EXPECT_EQ(gpt::config::digest(file), gpt::config::digest(minimal));
  EXPECT_NE(gpt::config::digest(file), gpt::config::digest(gpt::config::defaults()));
}

TEST(Config, EmptyDocumentGivesDefaults) {
  const Config c = gpt::config::load_string("", "empty.yaml");
  EXPECT_EQ(gpt::config::to_yaml(c), gpt::config::to_yaml(gpt::config::defaults()));
  EXPECT_EQ(c.source, "empty.yaml");
}

TEST(Config, SeedValuesAreTheDefaults) {
  const auto p = gpt::config::defaults().params;
  EXPECT_DOUBLE_EQ(p.spool.radius_m, 0.0159);        // §3.3.2
  EXPECT_DOUBLE_EQ(p.brake.ramp_time_s, 0.060);      // §3.3.3
  EXPECT_DOUBLE_EQ(p.brake.gpt.c0_A, -0.05951);      // eq. 3.3.2
  EXPECT_DOUBLE_EQ(p.brake.gpt.c3_A, -0.09759);      // eq. 3.3.2
  EXPECT_DOUBLE_EQ(p.brake.rising.c2_A, -10.48);     // eq. 2.3.1
  EXPECT_DOUBLE_EQ(p.brake.falling.c3_A, 5.458);     // eq. 2.3.2
  EXPECT_DOUBLE_EQ(p.motor.friction_comp_Nm, 0.06);  // §3.3.3
  EXPECT_DOUBLE_EQ(p.motor.reel_gain_Nms, 1.27e-4);  // eq. 3.3.1
  EXPECT_DOUBLE_EQ(p.motor.reel_speed_rad_s, 25.13); // eq. 3.3.1
  EXPECT_DOUBLE_EQ(p.motor.kt_Nm_A, 0.08);           // eq. 3.3.1
  EXPECT_DOUBLE_EQ(p.motor.max_current_A, 3.94);     // §2.5.1
  EXPECT_DOUBLE_EQ(p.force_display.reel_threshold_rad, 3.0);  // eq. 2.4.1
}

TEST(Config, OverridesApply) {
  const Config c = gpt::config::load_string("brake:\n  ramp_time_s: 0.08\nmotor:\n  reel_tau0_Nm: 0.12\n", "o.yaml");
  EXPECT_DOUBLE_EQ(c.params.brake.ramp_time_s, 0.08);
  EXPECT_DOUBLE_EQ(c.params.motor.reel_tau0_Nm, 0.12);
  EXPECT_NE(gpt::config::digest(c), gpt::config::digest(gpt::config::defaults()));
}

TEST(Config, UnknownKeyNamesFileLineColumnAndPath) {
  const std::string e = errors_of("brake:\n  ramp_time_s: 0.06\n  ramp_tim_s: 0.07\n");
  EXPECT_NE(e.find("test.yaml:3:3: brake.ramp_tim_s: unknown key"), std::string::npos) << e;
}

// A device entry is kept as a YAML node for its driver; its text must be
// text the canonical YAML writes back unchanged (a fuzzer found a type with
// invalid UTF-8 whose canonical YAML changed on a second round trip).
TEST(Config, DeviceEntriesRefuseTextTheCanonicalYamlCannotKeep) {
  const std::string base = "daemon:\n  backend: rig\ndevices:\n  - type: mock\n    name: wearable\n";
  EXPECT_EQ(errors_of(base), "");
  std::string e = errors_of(base + "    note: \"ok \\x7f \\u2028\"\n    provides: [m\xfe\xff" "ck]\n");
  EXPECT_NE(e.find("test.yaml:7:16: devices[0].provides[0]: text is not valid UTF-8 (byte 0xFE at offset 1)"),
            std::string::npos) << e;
  EXPECT_EQ(e.find("note"), std::string::npos) << "DEL and U+2028 written as escapes are fine: " << e;
  e = errors_of(base + "    k\xc0\xaf" "ey: 1\n");
  EXPECT_NE(e.find("test.yaml:6:5: devices[0]: key is not valid UTF-8"), std::string::npos) << e;
}

// A key in a device entry is a name. A list or mapping as a key (YAML's
// complex keys) was kept, and yaml-cpp could not read back the `[]: ~` its
// emitter wrote for it: the canonical YAML failed to load (fuzz_config,
// regression-device-complex-key.yaml). An empty key has no name either.
TEST(Config, DeviceEntryKeysMustBeNames) {
  const std::string base = "daemon:\n  backend: rig\ndevices:\n  - type: mock\n    name: wearable\n";
  std::string e = errors_of(base + "    opts:\n      - {a: 1, [x, y]: 2}\n");
  EXPECT_NE(e.find("test.yaml:7:16: devices[0].opts[0]: key must be a name (text), not a list or mapping"),
            std::string::npos) << e;
  e = errors_of(base + "    ? {k: v}\n    : 3\n");
  EXPECT_NE(e.find("devices[0]: key must be a name (text), not a list or mapping"), std::string::npos) << e;
  e = errors_of(base + "    ~: 3\n");
  EXPECT_NE(e.find("test.yaml:6:5: devices[0]: key is empty: a key must be a name (text)"), std::string::npos) << e;
  // The fuzzer's input: a flow sequence left as a key after a comment line.
  const std::string found =
      "#ig\n\ndevices:\n- t(\xc2\xa7" "66 .,\xc2\xa7" "3.4.1):\n  - t$$$&$$(\xc2\xa7" "3.3, =.8.1):\n# codnievice s:\n  []";
  e = errors_of(found);
  EXPECT_NE(e.find("key must be a name (text), not a list or mapping"), std::string::npos) << e;
}

// The same in the sections the loader reads key by key: named as such, at
// the key, not as an "unknown key" without a name.
TEST(Config, SectionKeysMustBeNames) {
  const std::string e = errors_of("brake:\n  ramp_time_s: 0.06\n  [a]: 1\n  ~: 2\n");
  EXPECT_NE(e.find("test.yaml:3:3: brake: key must be a name (text), not a list or mapping"), std::string::npos) << e;
  EXPECT_NE(e.find("test.yaml:4:3: brake: key is empty: a key must be a name (text)"), std::string::npos) << e;
  EXPECT_EQ(e.find("unknown key"), std::string::npos) << e;
}

TEST(Config, DeviceTextWithControlCharactersKeepsItsCanonicalYaml) {
  // A lone carriage return does not end a line for yaml-cpp's scanner, so it
  // stays inside the plain scalar; written plain it would be read back as
  // another text. Text with a control character goes out quoted with escapes,
  // and the canonical YAML of the canonical YAML is the same text.
  for (const char* value : {"wearable  \r\r\r  # c", "wearable\r\r", "wear\table \x01 x"}) {
    const std::string text = std::string("daemon:\n  backend: rig\ndevices:\n  - type: mock\n    name: ") + value + "\n";
    const gpt::config::Config c = gpt::config::load_string(text, "site.yaml");
    ASSERT_EQ(c.devices.size(), 1u);
    const std::string name = c.devices[0]["name"].Scalar();
    const std::string y = gpt::config::to_yaml(c);
    const gpt::config::Config back = gpt::config::load_string(y, "canonical.yaml");
    ASSERT_EQ(back.devices.size(), 1u);
    EXPECT_EQ(back.devices[0]["name"].Scalar(), name) << value;
    EXPECT_EQ(gpt::config::to_yaml(back), y) << value;
    EXPECT_EQ(gpt::config::digest(back), gpt::config::digest(c)) << value;
  }
}

TEST(Config, UnknownTopLevelKey) {
  const std::string e = errors_of("motorr:\n  kt_Nm_A: 0.08\n");
  EXPECT_NE(e.find("test.yaml:1:1: motorr: unknown key"), std::string::npos) << e;
}

TEST(Config, WrongTypeIsNamed) {
  const std::string e = errors_of("motor:\n  friction_comp_Nm: lots\n");
  EXPECT_NE(e.find("test.yaml:2:21: motor.friction_comp_Nm: expected a number, got 'lots'"), std::string::npos) << e;
}

TEST(Config, SectionMustBeAMapping) {
  const std::string e = errors_of("motor: 3\n");
  EXPECT_NE(e.find("motor: must be a mapping"), std::string::npos) << e;
}

TEST(Config, OutOfRangeIsNamed) {
  const std::string e = errors_of("brake:\n  ramp_time_s: 2.0\n");
  EXPECT_NE(e.find("test.yaml:2:16: brake.ramp_time_s: value 2 is out of range [0, 0.5]"), std::string::npos) << e;
}

TEST(Config, NonFiniteIsRejected) {
  EXPECT_NE(errors_of("spool:\n  radius_m: .nan\n").find("spool.radius_m"), std::string::npos);
  EXPECT_NE(errors_of("spool:\n  radius_m: .inf\n").find("spool.radius_m"), std::string::npos);
}

TEST(Config, BadEnumListsChoices) {
  const std::string e = errors_of("profile: treadmill\n");
  EXPECT_NE(e.find("profile: 'treadmill' is not one of: gpt, force_display"), std::string::npos) << e;
}

TEST(Config, IntegerFieldRejectsFraction) {
  const std::string e = errors_of("spool:\n  encoder_counts_per_rev: 4000.5\n");
  EXPECT_NE(e.find("spool.encoder_counts_per_rev: expected an integer"), std::string::npos) << e;
}

TEST(Config, EveryErrorIsReportedAtOnce) {
  const std::string e = errors_of("brake:\n  ramp_time_s: -1\nmotor:\n  kt_Nm_A: x\nbogus: 1\n");
  EXPECT_NE(e.find("brake.ramp_time_s"), std::string::npos) << e;
  EXPECT_NE(e.find("motor.kt_Nm_A"), std::string::npos) << e;
  EXPECT_NE(e.find("bogus: unknown key"), std::string::npos) << e;
}

TEST(Config, CrossFieldChecks) {
  EXPECT_NE(errors_of("brake:\n  lock_torque_Nm: 7.0\n").find("brake.lock_torque_Nm: must not exceed"),
            std::string::npos);
  EXPECT_NE(errors_of("supervisor:\n  reel_overspeed_rad_s: 20\n").find("supervisor.reel_overspeed_rad_s"),
            std::string::npos);
  EXPECT_NE(errors_of("supervisor:\n  max_force_N: 500\n").find("supervisor.max_force_N"), std::string::npos);
  EXPECT_NE(errors_of("daemon:\n  telemetry_rate_Hz: 2000\n").find("daemon.telemetry_rate_Hz"), std::string::npos);
}

TEST(Config, SyntaxErrorNamesLine) {
  const std::string e = errors_of("brake:\n  ramp_time_s: [0.06\n");
  EXPECT_NE(e.find("test.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
}

TEST(Config, MissingFileIsNamed) {
  try {
    (void)gpt::config::load_file("/nonexistent/gpt.yaml");
    FAIL() << "expected LoadError";
  } catch (const LoadError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/gpt.yaml: cannot open file"), std::string::npos) << e.what();
  }
}

TEST(Config, FailedLoadLeavesNothingHalfApplied) {
  Config c = gpt::config::defaults();
  const std::string before = gpt::config::to_yaml(c);
  try {
    c = gpt::config::load_string("brake:\n  ramp_time_s: 0.09\nmotor:\n  kt_Nm_A: -1\n", "bad.yaml");
  } catch (const LoadError&) {
  }
  EXPECT_EQ(gpt::config::to_yaml(c), before);
}

TEST(Config, ForceDisplayProfileStartsFromItsOwnDefaults) {
  const Config c = gpt::config::load_string("profile: force_display\n", "fd.yaml");
  EXPECT_EQ(c.params.profile, gpt::core::DeviceProfile::kForceDisplay);
  EXPECT_DOUBLE_EQ(c.params.spool.radius_m, 0.0127);  // §2.2.1
  EXPECT_EQ(c.params.brake.model, gpt::core::BrakeModel::kForceDisplayHysteresis);
}

TEST(Config, RoundTripThroughCanonicalYaml) {
  const Config c = gpt::config::load_string("brake:\n  ramp_time_s: 0.075\nprofile: gpt\n", "r.yaml");
  const Config again = gpt::config::load_string(gpt::config::to_yaml(c), "again.yaml");
  EXPECT_EQ(gpt::config::to_yaml(again), gpt::config::to_yaml(c));
}

}  // namespace

// config/gpt-seed.yaml: the shipped defaults with the safety additions of
// DESIGN §9.7–§9.10 set to the seed's Fig. 3.6 (docs/control-core.md).
TEST(Config, SeedFileIsTheDefaultsWithTheSeedsBehaviour) {
  const Config file = gpt::config::load_file(std::string(GPT_SOURCE_DIR) + "/config/gpt-seed.yaml");
  const Config minimal = gpt::config::load_string(
      "brake: {release_time_s: 0.0}\n"
      "gait: {check_plausibility: false}\n"
      "supervisor: {gentle_start_steps: 1, single_stance_cap_s: 3600.0, double_support_min_s: 3600.0, "
      "double_support_cap_s: 3600.0, tether_check: false, free_pull_N: 0.0, recoil_drop_N: 0.0}\n",
      "minimal.yaml");
  EXPECT_EQ(gpt::config::to_yaml(file), gpt::config::to_yaml(minimal));
  EXPECT_NE(gpt::config::digest(file), gpt::config::digest(gpt::config::defaults()));
}
