// Unit tests: scenario loader (errors name file:line:col: key.path), shipped
// scenarios, default.yaml == default_scenario(), canonical YAML round trip.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include "gpt/plant/scenario.hpp"
#include "gpt/yamlcheck/reader.hpp"

namespace gp = gpt::plant;
namespace yc = gpt::yamlcheck;

namespace {

const std::string kScenarioDir = std::string(GPT_SOURCE_DIR) + "/config/scenarios";

/// Load from text; return the issues (empty when it loaded).
std::vector<yc::Issue> issues_of(const std::string& text, const std::string& name = "bad.yaml",
                                 const gp::ScriptCheck& check = {}) {
  try {
    gp::load_scenario_string(text, name, check);
  } catch (const yc::LoadError& e) {
    return e.errors().issues();
  }
  return {};
}

/// The issue at `path`, or fails.
::testing::AssertionResult has_issue(const std::vector<yc::Issue>& is, const std::string& path, int line, int col,
                                     const std::string& fragment) {
  std::string all;
  for (const auto& i : is) {
    all += i.str() + "\n";
    if (i.path == path && i.line == line && i.column == col && i.message.find(fragment) != std::string::npos &&
        i.str().rfind("bad.yaml:" + std::to_string(line) + ":" + std::to_string(col) + ": " + path + ": ", 0) == 0)
      return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "no issue " << path << " at " << line << ":" << col << " containing '"
                                       << fragment << "'; got:\n" << all;
}

}  // namespace

TEST(ScenarioLoader, MinimalFileGetsDefaults) {
  const gp::Scenario s = gp::load_scenario_string("end_time_s: 12\n", "dir/minimal.yaml");
  EXPECT_EQ(s.name, "minimal");  // file stem when no name is given
  EXPECT_EQ(s.source, "dir/minimal.yaml");
  EXPECT_EQ(s.end_time_s, 12.0);
  EXPECT_EQ(s.rig.spool_radius_m, gp::RigParams{}.spool_radius_m);
  EXPECT_TRUE(s.script.empty());
  EXPECT_TRUE(s.faults.empty());
}

TEST(ScenarioLoader, UnknownKeyNamesFileLineColumnAndPath) {
  const auto is = issues_of("end_time_s: 10\nrig:\n  spool_radius: 0.02\n");
  ASSERT_EQ(is.size(), 1u);
  EXPECT_TRUE(has_issue(is, "rig.spool_radius", 3, 3, "unknown key"));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nwalkk: {}\n"), "walkk", 2, 1, "unknown key"));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nscript:\n  - {t_s: 1, command: stop, forse_N: 3}\n"),
                        "script[0].forse_N", 3, 29, "unknown key"));
}

TEST(ScenarioLoader, WrongTypeNamesKey) {
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nsubject:\n  mass_kg: heavy\n"), "subject.mass_kg", 3, 12,
                        "expected a number"));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nrig:\n  encoder_counts_per_rev: 40.5\n"),
                        "rig.encoder_counts_per_rev", 3, 27, "expected an integer"));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nsubject:\n  paretic_is_resisted: maybe\n"),
                        "subject.paretic_is_resisted", 3, 24, "expected true or false"));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nseed: -3\n"), "seed", 2, 7, "unsigned 64-bit"));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nsensors: 5\n"), "sensors", 2, 10, "mapping"));
}

TEST(ScenarioLoader, OutOfRangeNamesKey) {
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nsensors:\n  radio_loss_rate: 1.5\n"), "sensors.radio_loss_rate",
                        3, 20, "out of range"));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: -1\n"), "end_time_s", 1, 13, "out of range"));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nfaults:\n  - {t_s: 1, duration_s: -0.5, kind: radio_burst}\n"),
                        "faults[0].duration_s", 3, 26, "out of range"));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nfaults:\n  - {t_s: 1, kind: switch_dead, mask: 0x1000}\n"),
                        "faults[0].mask", 3, 39, "beyond the 12 switches"));
}

TEST(ScenarioLoader, MissingRequiredNamesKey) {
  EXPECT_TRUE(has_issue(issues_of("name: x\n"), "end_time_s", 1, 1, "required key is missing"));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nscript:\n  - {command: stop}\n"), "script[0].t_s", 3, 5,
                        "required key is missing"));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nfaults:\n  - {t_s: 2}\n"), "faults[0].kind", 3, 5,
                        "required key is missing"));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nfaults:\n  - {t_s: 2, kind: radio_loss}\n"), "faults[0].value", 3,
                        5, "required key is missing"));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nscript:\n  - {t_s: 1, command: set, param: force_N}\n"),
                        "script[0].value", 3, 5, "required key is missing"));
}

TEST(ScenarioLoader, UnsortedScriptAndScriptBeyondEnd) {
  const auto is = issues_of(
      "end_time_s: 10\nscript:\n  - {t_s: 5, command: stop}\n  - {t_s: 2, command: reel}\n"
      "  - {t_s: 11, command: reel}\n");
  EXPECT_TRUE(has_issue(is, "script[1].t_s", 4, 11, "not sorted"));
  EXPECT_TRUE(has_issue(is, "script[2].t_s", 5, 11, "after end_time_s"));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nfaults:\n  - {t_s: 12, kind: radio_burst}\n"), "faults[0].t_s",
                        3, 11, "after end_time_s"));
}

TEST(ScenarioLoader, BadEnumsNameKey) {
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nfaults:\n  - {t_s: 1, kind: gremlins}\n"), "faults[0].kind", 3,
                        20, "'gremlins' is not one of"));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nscript:\n  - {t_s: 1, command: jump}\n"), "script[0].command", 3,
                        23, "is not one of"));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nrig: {kind: treadmill}\n"), "rig.kind", 2, 13, "is not one of"));
  // Parameter names belong to the daemon's operator table: the loader reports
  // the daemon's verdict (ScriptCheck) at the command's line.
  const gp::ScriptCheck check = [](const gp::ScriptCommand& c) -> std::string {
    return c.param == "speed" ? "unknown parameter 'speed'" : "";
  };
  const std::string set_speed = "end_time_s: 10\nscript:\n  - {t_s: 1, command: set, param: speed, value: 1}\n";
  EXPECT_TRUE(has_issue(issues_of(set_speed, "bad.yaml", check), "script[0].param", 3, 35, "unknown parameter"));
  EXPECT_TRUE(issues_of(set_speed).empty()) << "without the daemon's check the loader takes any name";
}

TEST(ScenarioLoader, StartForceForms) {
  // Both forms.
  EXPECT_TRUE(has_issue(
      issues_of("end_time_s: 10\nscript:\n  - {t_s: 1, command: start, force_N: 5, percent_bl: 20, baseline_N: 140}\n"),
      "script[0].percent_bl", 3, 54, "not both"));
  // percent_bl without baseline_N.
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nscript:\n  - {t_s: 1, command: start, percent_bl: 20}\n"),
                        "script[0].percent_bl", 3, 42, "needs baseline_N"));
  // Neither.
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nscript:\n  - {t_s: 1, command: start}\n"), "script[0]", 3, 5,
                        "start needs force_N"));
  // Force on a non-start command.
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nscript:\n  - {t_s: 1, command: stop, force_N: 3}\n"),
                        "script[0].force_N", 3, 38, "does not apply"));
  // Resolution: 30 % of 140 N = 42 N exactly, 20 % = 28 N.
  const auto s = gp::load_scenario_string(
      "end_time_s: 10\nscript:\n  - {t_s: 1, command: start, subject: 3, percent_bl: 30, baseline_N: 140}\n"
      "  - {t_s: 2, command: start, force_N: 28}\n",
      "ok.yaml");
  ASSERT_EQ(s.script.size(), 2u);
  EXPECT_EQ(s.script[0].force_N, 42.0);
  EXPECT_EQ(s.script[0].subject, 3);
  EXPECT_EQ(s.script[1].force_N, 28.0);
}

TEST(ScenarioLoader, StartHapticElement) {
  // Good: every element name, numbered like core::HapticKind; absent = free space, 0, 0.
  const auto s = gp::load_scenario_string(
      "end_time_s: 10\nscript:\n"
      "  - {t_s: 1, command: start, force_N: 60, haptic: constant_force}\n"
      "  - {t_s: 2, command: start, force_N: 0, haptic: spring, stiffness_N_m: 200}\n"
      "  - {t_s: 3, command: start, force_N: 0, haptic: damper, damping_Ns_m: 40.5}\n"
      "  - {t_s: 4, command: start, force_N: 0, haptic: free_space}\n"
      "  - {t_s: 5, command: start, force_N: 56}\n"
      "  - {t_s: 6, command: start, force_N: 0, haptic: spring, stiffness_N_m: 100000, damping_Ns_m: 10000}\n",
      "ok.yaml");
  ASSERT_EQ(s.script.size(), 6u);
  EXPECT_EQ(s.script[0].haptic, 1);
  EXPECT_EQ(s.script[0].force_N, 60.0);
  EXPECT_EQ(s.script[1].haptic, 2);
  EXPECT_EQ(s.script[1].stiffness_N_m, 200.0);
  EXPECT_EQ(s.script[1].damping_Ns_m, 0.0);
  EXPECT_EQ(s.script[2].haptic, 3);
  EXPECT_EQ(s.script[2].damping_Ns_m, 40.5);
  EXPECT_EQ(s.script[3].haptic, 0);
  EXPECT_EQ(s.script[4].haptic, 0);
  EXPECT_EQ(s.script[4].stiffness_N_m, 0.0);
  EXPECT_EQ(s.script[5].stiffness_N_m, 1e5);  // bounds inclusive (core::ParamBounds)
  EXPECT_EQ(s.script[5].damping_Ns_m, 1e4);
  // Canonical YAML keeps them.
  const std::string y = gp::to_yaml(s);
  const gp::Scenario back = gp::load_scenario_string(y, "rt.yaml");
  EXPECT_EQ(gp::to_yaml(back), y);
  EXPECT_EQ(back.script[1].haptic, 2);
  EXPECT_EQ(back.script[1].stiffness_N_m, 200.0);
  EXPECT_EQ(back.script[2].damping_Ns_m, 40.5);
  const std::size_t gpt_line = y.find("{t_s: 5, command: start");
  ASSERT_NE(gpt_line, std::string::npos);
  EXPECT_EQ(y.substr(gpt_line, y.find('\n', gpt_line) - gpt_line).find("haptic"), std::string::npos)
      << "a GPT start writes no haptic keys:\n" << y;

  // Bad: unknown element, out of range, wrong type, on a non-start command.
  EXPECT_TRUE(has_issue(
      issues_of("end_time_s: 10\nscript:\n  - {t_s: 1, command: start, force_N: 1, haptic: wall}\n"),
      "script[0].haptic", 3, 50, "'wall' is not one of"));
  EXPECT_TRUE(has_issue(
      issues_of("end_time_s: 10\nscript:\n  - {t_s: 1, command: start, force_N: 1, stiffness_N_m: 100001}\n"),
      "script[0].stiffness_N_m", 3, 57, "out of range"));
  EXPECT_TRUE(has_issue(
      issues_of("end_time_s: 10\nscript:\n  - {t_s: 1, command: start, force_N: 1, stiffness_N_m: -1}\n"),
      "script[0].stiffness_N_m", 3, 57, "out of range"));
  EXPECT_TRUE(has_issue(
      issues_of("end_time_s: 10\nscript:\n  - {t_s: 1, command: start, force_N: 1, damping_Ns_m: 10001}\n"),
      "script[0].damping_Ns_m", 3, 56, "out of range"));
  EXPECT_TRUE(has_issue(
      issues_of("end_time_s: 10\nscript:\n  - {t_s: 1, command: start, force_N: 1, damping_Ns_m: soft}\n"),
      "script[0].damping_Ns_m", 3, 56, ""));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nscript:\n  - {t_s: 1, command: stop, haptic: spring}\n"),
                        "script[0].haptic", 3, 37, "does not apply"));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nscript:\n  - {t_s: 1, command: reel, stiffness_N_m: 5}\n"),
                        "script[0].stiffness_N_m", 3, 44, "does not apply"));
  EXPECT_TRUE(has_issue(
      issues_of("end_time_s: 10\nscript:\n  - {t_s: 1, command: set, param: force_N, value: 1, damping_Ns_m: 5}\n"),
      "script[0].damping_Ns_m", 3, 68, "does not apply"));
}

TEST(ScenarioLoader, FaultKindSpecificChecks) {
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nfaults:\n  - {t_s: 1, kind: radio_burst, mask: 3}\n"),
                        "faults[0].mask", 3, 39, "applies only to switch"));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nfaults:\n  - {t_s: 1, kind: switch_dead, mask: 0}\n"),
                        "faults[0].mask", 3, 39, "non-zero"));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nfaults:\n  - {t_s: 1, kind: motor_runaway, value: 2}\n"),
                        "faults[0].value", 3, 42, "out of range"));
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nfaults:\n  - {t_s: 1, duration_s: 2, kind: cable_snap}\n"),
                        "faults[0].duration_s", 3, 26, "permanent"));
  const auto s = gp::load_scenario_string(
      "end_time_s: 10\nfaults:\n  - {t_s: 5, kind: switch_stuck_on, mask: 0b101}\n"
      "  - {t_s: 1, duration_s: 2, kind: radio_loss, value: 0.5}\n  - {t_s: 3, kind: switch_dead, mask: 3072}\n",
      "ok.yaml");
  ASSERT_EQ(s.faults.size(), 3u);  // sorted by t_s on load
  EXPECT_EQ(s.faults[0].kind, gp::FaultKind::kRadioLoss);
  EXPECT_EQ(s.faults[1].mask, 0x0C00);
  EXPECT_EQ(s.faults[2].mask, 0x005);
}

TEST(ScenarioLoader, CanUnplugIsAWindowWithoutValue) {
  // gpt-plant's CAN link fault: a window like serial_unplug, no value, and it
  // round-trips through the canonical YAML by name.
  const auto s = gp::load_scenario_string("end_time_s: 10\nfaults:\n  - {t_s: 2, duration_s: 0.5, kind: can_unplug}\n",
                                          "can.yaml");
  ASSERT_EQ(s.faults.size(), 1u);
  EXPECT_EQ(s.faults[0].kind, gp::FaultKind::kCanUnplug);
  EXPECT_DOUBLE_EQ(s.faults[0].duration_s, 0.5);
  EXPECT_STREQ(gp::to_string(gp::FaultKind::kCanUnplug), "can_unplug");
  EXPECT_NE(gp::to_yaml(s).find("can_unplug"), std::string::npos);
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nfaults:\n  - {t_s: 1, kind: can_unplug, value: 1}\n"),
                        "faults[0].value", 3, 39, "does not apply"));
}

TEST(ScenarioLoader, SyntaxErrorNamesLine) {
  const auto is = issues_of("end_time_s: 10\nrig:\n  kind: [gpt\n");
  ASSERT_EQ(is.size(), 1u);
  EXPECT_EQ(is[0].file, "bad.yaml");
  EXPECT_GE(is[0].line, 3);
  EXPECT_NE(is[0].message.find("YAML syntax error"), std::string::npos);
}

TEST(ScenarioLoader, CollectsEveryProblemAndNeverHalfApplies) {
  const std::string text =
      "name: half\nend_time_s: 10\nrig:\n  spool_radius_m: 0.02\n  bogus: 1\nsubject:\n  mass_kg: -5\n"
      "script:\n  - {t_s: 1, command: start, force_N: 50}\n  - {t_s: 0.5, command: stop}\n";
  const auto is = issues_of(text);
  EXPECT_EQ(is.size(), 3u);
  EXPECT_TRUE(has_issue(is, "rig.bogus", 5, 3, "unknown key"));
  EXPECT_TRUE(has_issue(is, "subject.mass_kg", 7, 12, "out of range"));
  EXPECT_TRUE(has_issue(is, "script[1].t_s", 10, 11, "not sorted"));
  // The exception's what() carries all of them, one per line.
  try {
    gp::load_scenario_string(text, "bad.yaml");
    FAIL() << "expected LoadError";
  } catch (const yc::LoadError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("bad.yaml:5:3: rig.bogus: unknown key"), std::string::npos) << w;
    EXPECT_NE(w.find("bad.yaml:7:12: subject.mass_kg:"), std::string::npos) << w;
  }
  // A caller's scenario is left untouched when loading fails (nothing is half-applied).
  gp::Scenario keep = gp::default_scenario();
  const std::string before = gp::to_yaml(keep);
  EXPECT_THROW(keep = gp::load_scenario_string(text, "bad.yaml"), yc::LoadError);
  EXPECT_EQ(gp::to_yaml(keep), before);
}

TEST(ScenarioLoader, MissingFileIsAnError) {
  try {
    gp::load_scenario("/nonexistent/dir/none.yaml");
    FAIL() << "expected LoadError";
  } catch (const yc::LoadError& e) {
    ASSERT_EQ(e.errors().issues().size(), 1u);
    EXPECT_EQ(e.errors().issues()[0].file, "/nonexistent/dir/none.yaml");
  }
}

TEST(ScenarioLoader, SeedIsFull64Bit) {
  const auto s = gp::load_scenario_string("end_time_s: 1\nseed: 18446744073709551615\n", "s.yaml");
  EXPECT_EQ(s.seed, 18446744073709551615ull);
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 1\nseed: 18446744073709551616\n"), "seed", 2, 7, "unsigned 64-bit"));
}

TEST(ScenarioNames, ToString) {
  EXPECT_STREQ(gp::to_string(gp::ScriptKind::kManualReelStart), "manual_reel_start");
  EXPECT_STREQ(gp::to_string(gp::ScriptKind::kSet), "set");
  EXPECT_STREQ(gp::to_string(gp::FaultKind::kSerialUnplug), "serial_unplug");
  EXPECT_STREQ(gp::to_string(gp::FaultKind::kSwitchStuckOn), "switch_stuck_on");
}

TEST(ScenarioYaml, RoundTripsEveryValue) {
  gp::Scenario s = gp::default_scenario();
  s.name = "quote \"me\"\nplease";
  s.seed = 0xFFFFFFFFFFFFFFFFull;
  s.rig.kind = gp::RigKind::kForceDisplay;
  s.rig.inertia_kgm2 = 3.84e-6;
  s.walk.kind = gp::SubjectKind::kHand;
  s.subject.walking_angle_rad = 0.1 + 0.2;  // not a short decimal: needs the shortest round-trip form
  s.faults = {{1.0, 0.5, gp::FaultKind::kSwitchDead, 0.0, 0x0C3},
              {2.0, 0.0, gp::FaultKind::kEncoderGlitch, -1000000.0, 0},
              {3.0, 1.0, gp::FaultKind::kRadioLoss, 0.25, 0}};
  gp::ScriptCommand set;
  set.t_s = 2.0;
  set.kind = gp::ScriptKind::kSet;
  set.param = "ramp_time_s";
  set.value = 0.08;
  s.script.insert(s.script.begin() + 1, set);
  const std::string y = gp::to_yaml(s);
  const gp::Scenario back = gp::load_scenario_string(y, "roundtrip.yaml");
  EXPECT_EQ(gp::to_yaml(back), y);
  EXPECT_EQ(back.name, s.name);
  EXPECT_EQ(back.subject.walking_angle_rad, 0.1 + 0.2);
  EXPECT_EQ(back.faults[1].value, -1000000.0);
  EXPECT_EQ(back.faults[0].mask, 0x0C3);
}

// ---- shipped scenarios -------------------------------------------------------

TEST(ShippedScenarios, AllLoadAndRoundTrip) {
  std::set<std::string> found;
  for (const auto& e : std::filesystem::directory_iterator(kScenarioDir)) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    gp::Scenario s;
    ASSERT_NO_THROW(s = gp::load_scenario(e.path().string()));
    found.insert(e.path().filename().string());
    EXPECT_EQ(s.name, e.path().stem().string());
    EXPECT_FALSE(s.description.empty());
    EXPECT_FALSE(s.script.empty());
    const std::string y = gp::to_yaml(s);
    EXPECT_EQ(gp::to_yaml(gp::load_scenario_string(y, "rt.yaml")), y);
  }
  for (const char* want : {"default.yaml", "verification-0bl.yaml", "verification-20bl.yaml", "verification-30bl.yaml",
                           "verification-40bl.yaml", "verification-50bl.yaml", "verification-60bl.yaml",
                           "hemiparetic-example.yaml", "fault-example.yaml",
                           "force-display-constant.yaml", "force-display-spring.yaml"})
    EXPECT_TRUE(found.count(want)) << want << " not shipped";
}

TEST(ShippedScenarios, DefaultYamlEqualsDefaultScenario) {
  const gp::Scenario file = gp::load_scenario(kScenarioDir + "/default.yaml");
  EXPECT_EQ(gp::to_yaml(file), gp::to_yaml(gp::default_scenario()));
}

TEST(ShippedScenarios, DefaultScenarioShape) {
  const gp::Scenario s = gp::default_scenario();
  ASSERT_EQ(s.script.size(), 3u);
  EXPECT_EQ(s.script[0].kind, gp::ScriptKind::kStart);
  EXPECT_LE(s.script[0].t_s, 2.0);  // the daemon starts its first trial within 2 s
  EXPECT_EQ(s.script[0].force_N, 56.0);
  EXPECT_EQ(s.script[1].kind, gp::ScriptKind::kStop);
  EXPECT_EQ(s.script[2].kind, gp::ScriptKind::kReel);
}

namespace {
/// Reel speed of eq. 3.3.1's v_des = 25.13 s⁻¹ on the spool, m/s.
double reel_speed_m_s(const gp::Scenario& s) { return 25.13 * s.rig.spool_radius_m; }
}  // namespace

// Timing plausibility of every shipped trial: Stop after the walk (allowing twice the nominal
// walking time: the plant's walker was measured at up to 1.8× (60 % BL) and 1.9× (hemiparetic)),
// Reel after detaching, next Start after the cable is in and the walker is back,
// end after the last reel finished. Fault scenarios whose reel is meant to be rejected are exempt
// from the reel-finished check.
TEST(ShippedScenarios, TrialTimingLeavesRoomForWalkDetachReelAndReturn) {
  for (const auto& e : std::filesystem::directory_iterator(kScenarioDir)) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    const gp::Scenario s = gp::load_scenario(e.path().string());
    if (s.walk.kind != gp::SubjectKind::kWalker) continue;
    bool runaway = false;
    for (const auto& f : s.faults) runaway |= f.kind == gp::FaultKind::kMotorRunaway;
    // A Stop during the walk is itself the fault under test there (DESIGN §9.8).
    const bool stop_mid_walk = s.name == "fault-stop-at-peak";
    // A Reel before the harness is off is the fault under test there (DESIGN §9.10);
    // its Stop and first Reel follow the walk as the plant measured it (13.5 s).
    const bool reel_attached = s.name == "fault-reel-attached";
    const double walk_s = s.subject.reaction_time_s + 2.0 * s.walk.distance_m / s.subject.speed_m_s;
    const double reel_s = 1.2 * s.walk.distance_m / reel_speed_m_s(s);  // +20 %: spin-up, slow end
    const double back_s = s.walk.distance_m / s.walk.return_speed_m_s;
    double start = -1, stop = -1, reel = -1;
    int starts = 0;
    for (const auto& c : s.script) {
      if (c.kind == gp::ScriptKind::kStart) {
        if (stop >= 0) {
          EXPECT_GE(c.t_s, stop + s.walk.detach_delay_s + back_s) << "walker not back at t " << c.t_s;
          ASSERT_GE(reel, 0.0);
          EXPECT_GE(c.t_s, reel + reel_s) << "cable not in at t " << c.t_s;
        }
        start = c.t_s;
        stop = reel = -1;
        ++starts;
      } else if (c.kind == gp::ScriptKind::kStop) {
        ASSERT_GE(start, 0.0);
        if (!stop_mid_walk && !reel_attached) {
          EXPECT_GE(c.t_s, start + walk_s) << "stop before the walk ends";
        }
        stop = c.t_s;
      } else if (c.kind == gp::ScriptKind::kReel) {
        ASSERT_GE(stop, 0.0);
        if (!reel_attached) {
          EXPECT_GE(c.t_s, stop + 0.5);
          EXPECT_GE(c.t_s, start + walk_s + s.walk.detach_delay_s) << "reel before detaching";
        }
        reel = c.t_s;
      }
    }
    EXPECT_GE(starts, 1);
    if (!runaway) {
      ASSERT_GE(reel, 0.0);
      EXPECT_GE(s.end_time_s, reel + reel_s) << "ends before the cable is in";
    }
  }
}

TEST(ShippedScenarios, VerificationFiveTrialsAt140NBaseline) {
  for (int pct : {0, 20, 30, 40, 50, 60}) {
    const std::string file = kScenarioDir + "/verification-" + std::to_string(pct) + "bl.yaml";
    SCOPED_TRACE(file);
    const gp::Scenario s = gp::load_scenario(file);
    int starts = 0, stops = 0, reels = 0;
    for (const auto& c : s.script) {
      if (c.kind == gp::ScriptKind::kStart) {
        ++starts;
        EXPECT_DOUBLE_EQ(c.force_N, pct * 1.40);  // §3.4.1, Table 3.3: 0/28/42/56/70/84 N
      }
      stops += c.kind == gp::ScriptKind::kStop;
      reels += c.kind == gp::ScriptKind::kReel;
    }
    EXPECT_EQ(starts, 5);
    EXPECT_EQ(stops, 5);
    EXPECT_EQ(reels, 5);
    EXPECT_EQ(s.walk.distance_m, 10.0);
    EXPECT_EQ(s.subject.paretic_propulsion_share, 0.5);
    EXPECT_TRUE(s.faults.empty());
  }
}

TEST(ShippedScenarios, HemipareticAndFaultExamples) {
  const gp::Scenario h = gp::load_scenario(kScenarioDir + "/hemiparetic-example.yaml");
  EXPECT_EQ(h.subject.paretic_propulsion_share, 0.36);  // Bowden 2006 moderate
  EXPECT_EQ(h.subject.speed_m_s, 0.5);
  EXPECT_TRUE(h.subject.paretic_is_resisted);
  const gp::Scenario f = gp::load_scenario(kScenarioDir + "/fault-example.yaml");
  std::set<gp::FaultKind> kinds;
  for (const auto& e : f.faults) kinds.insert(e.kind);
  for (auto k : {gp::FaultKind::kRadioBurst, gp::FaultKind::kSwitchStuckOn, gp::FaultKind::kSwitchDead,
                 gp::FaultKind::kEncoderGlitch, gp::FaultKind::kMotorRunaway})
    EXPECT_TRUE(kinds.count(k)) << gp::to_string(k);
  for (const auto& e : f.faults)
    if (e.kind == gp::FaultKind::kMotorRunaway) {
      EXPECT_LT(e.value, 0.0);          // reel direction
      EXPECT_EQ(e.duration_s, 0.0);     // until the end: Motor Error is latched
    }
}

// ---- the script loaded one command at a time --------------------------------
// load_scenario_string parses a block-sequence script element by element (a
// long script never becomes one yaml-cpp tree); an anchor anywhere makes it
// parse the whole tree instead. Both must give the same values and the same
// messages at the same lines and columns.

namespace {

const char* kSplitBody =
    "end_time_s: 30\n"
    "rig: {kind: gpt}\n"
    "script:   # block sequence, mixed styles\n"
    "  - {t_s: 1, command: start, subject: 2, percent_bl: 40, baseline_N: 140}\n"
    "  # a comment between commands\n"
    "  - t_s: 5\n"
    "    command: set\n"
    "    param: ramp_time_s\n"
    "    value: 0.06\n"
    "\n"
    "  - {t_s: 18, command: stop}\n"
    "faults:\n"
    "  - {t_s: 3, kind: radio_burst, duration_s: 0.2}\n";

const char* kSplitBad =
    "end_time_s: 30\n"
    "script:\n"
    "  - {t_s: 1, command: start, subject: 2, force_N: 50, colour: red}\n"
    "  - t_s: 5\n"
    "    command: sing\n"
    "  - {t_s: 0.5, command: stop}\n"
    "  - {t_s: 40, command: reel, mask: 3}\n"
    "unknown_top: 1\n";

/// The same text with an anchored (and unknown) key after it.
std::string with_anchor(const std::string& text) { return text + "anchored: &a 1\n"; }

std::string issues_text(const std::vector<yc::Issue>& is) {
  std::string s;
  for (const auto& i : is) s += i.str() + "\n";
  return s;
}

}  // namespace

TEST(ScenarioScript, ElementByElementGivesTheTreesValues) {
  const gp::Scenario a = gp::load_scenario_string(kSplitBody, "split.yaml");
  ASSERT_EQ(a.script.size(), 3u);
  EXPECT_EQ(a.script[0].kind, gp::ScriptKind::kStart);
  EXPECT_EQ(a.script[0].subject, 2);
  EXPECT_DOUBLE_EQ(a.script[0].force_N, 56.0);
  EXPECT_EQ(a.script[1].kind, gp::ScriptKind::kSet);
  EXPECT_EQ(a.script[1].param, "ramp_time_s");
  EXPECT_DOUBLE_EQ(a.script[1].value, 0.06);
  EXPECT_DOUBLE_EQ(a.script[2].t_s, 18.0);
  ASSERT_EQ(a.faults.size(), 1u);
  // The tree (forced by an anchor, which then is an unknown key) reads the
  // same script.
  const std::string tree_text = std::string(kSplitBody) + "x: &a 1\n";
  const auto tree_issues = issues_of(tree_text);
  ASSERT_EQ(tree_issues.size(), 1u) << issues_text(tree_issues);
  EXPECT_EQ(tree_issues[0].path, "x");
  const gp::Scenario round = gp::load_scenario_string(gp::to_yaml(a), "canonical.yaml");
  EXPECT_EQ(gp::to_yaml(round), gp::to_yaml(a));
}

TEST(ScenarioScript, ElementByElementGivesTheTreesMessages) {
  const auto split = issues_of(kSplitBad);
  const auto tree = issues_of(with_anchor(kSplitBad));
  ASSERT_FALSE(split.empty());
  // The anchored text has one more (unknown) key at its end; everything
  // before it is the same issue for issue.
  ASSERT_EQ(tree.size(), split.size() + 1) << "split:\n" << issues_text(split) << "tree:\n" << issues_text(tree);
  for (std::size_t i = 0; i < split.size(); ++i) EXPECT_EQ(split[i].str(), tree[i].str());
  EXPECT_TRUE(has_issue(split, "script[0].colour", 3, 55, "unknown key"));
  EXPECT_TRUE(has_issue(split, "script[1].command", 5, 14, ""));
  EXPECT_TRUE(has_issue(split, "script[2].t_s", 6, 11, "not sorted"));
  EXPECT_TRUE(has_issue(split, "script[3].mask", 7, 30, "unknown key"));
  EXPECT_TRUE(has_issue(split, "unknown_top", 8, 1, "unknown key"));
  // A repeated key inside one command: the whole tree reports it.
  const auto dup = issues_of("end_time_s: 30\nscript:\n  - {t_s: 1, command: reel, t_s: 2}\n");
  EXPECT_TRUE(has_issue(dup, "script[0].t_s", 3, 29, "duplicate key"));
}

TEST(ScenarioScript, UnusualLayoutsStillLoad) {
  // A flow sequence and an indentless sequence take the whole-tree path; a
  // last command without a line break the element path.
  const char* flow = "end_time_s: 30\nscript: [{t_s: 1, command: stop}, {t_s: 2, command: reel}]\n";
  const char* indentless = "end_time_s: 30\nscript:\n- {t_s: 1, command: stop}\n- {t_s: 2, command: reel}\n";
  const char* last = "end_time_s: 30\nscript:\n  - {t_s: 1, command: stop}\n  - {t_s: 2, command: reel}";
  for (const char* t : {flow, indentless, last}) {
    SCOPED_TRACE(t);
    const gp::Scenario s = gp::load_scenario_string(t, "x.yaml");
    ASSERT_EQ(s.script.size(), 2u);
    EXPECT_EQ(s.script[0].kind, gp::ScriptKind::kStop);
    EXPECT_EQ(s.script[1].kind, gp::ScriptKind::kReel);
  }
}

TEST(ScenarioScript, ASecondDocumentIsRefusedNotIgnored) {
  // The whole-tree path reads every document: the second one's keys would
  // not apply, so the file is refused at them.
  const auto two_docs =
      issues_of("end_time_s: 30\nscript:\n  - {t_s: 1, command: stop}\n  - {t_s: 2, command: reel}\n---\na: 1\n");
  ASSERT_EQ(two_docs.size(), 1u) << issues_text(two_docs);
  EXPECT_EQ(two_docs[0].line, 6);
  EXPECT_NE(two_docs[0].message.find("a second YAML document"), std::string::npos) << issues_text(two_docs);
}

TEST(ScenarioScript, ANestedValueGivesTheTreesMessage) {
  // A command with a nested value is left to the whole tree: the same
  // message as with an anchor elsewhere in the file.
  const std::string text = "end_time_s: 30\nscript:\n  - {t_s: 1, command: stop}\n  - {t_s: [2], command: reel}\n";
  const auto split = issues_of(text);
  const auto tree = issues_of(with_anchor(text));
  ASSERT_EQ(split.size(), 1u) << issues_text(split);
  ASSERT_EQ(tree.size(), 2u) << issues_text(tree);
  EXPECT_EQ(split[0].str(), tree[0].str());
  EXPECT_EQ(split[0].path, "script[1].t_s");
  EXPECT_EQ(split[0].line, 4);
}

// The gait as a whole: both stances must outlast half a stride (no flight
// phase while walking) and leave a swing; the paretic stance may be longer
// than the other leg's (scale up to 1.5).
TEST(ScenarioLoader, GaitWithAFlightPhaseOrNoSwingIsAnError) {
  const std::string head = "end_time_s: 10\nsubject:\n  stance_fraction: 0.6\n";
  // 0.6 × 0.8 = 0.48 of the stride: both feet off the ground 2 % of it.
  EXPECT_TRUE(has_issue(issues_of(head + "  paretic_stance_scale: 0.8\n"), "subject.paretic_stance_scale", 4, 25,
                        "flight phase"));
  // 0.65 × 1.4 = 0.91: no swing worth the name.
  EXPECT_TRUE(has_issue(issues_of("end_time_s: 10\nsubject:\n  stance_fraction: 0.65\n  paretic_stance_scale: 1.4\n"),
                        "subject.paretic_stance_scale", 4, 25, "swing"));
  EXPECT_TRUE(has_issue(issues_of(head + "  paretic_stance_scale: 1.6\n"), "subject.paretic_stance_scale", 4, 25,
                        "out of range"));
  // A longer paretic stance (0.6 × 1.3 = 0.78) loads.
  const gp::Scenario s = gp::load_scenario_string(head + "  paretic_stance_scale: 1.3\n", "ok.yaml");
  EXPECT_DOUBLE_EQ(s.subject.paretic_stance_scale, 1.3);
  EXPECT_TRUE(issues_of(head + "  paretic_stance_scale: 0.85\n").empty()) << "0.6 × 0.85 = 0.51: short double support, no flight";
}
