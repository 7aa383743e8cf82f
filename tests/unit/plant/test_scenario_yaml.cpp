// Canonical scenario YAML (plant::to_yaml) written by yaml-cpp's emitter:
// every shipped scenario survives load(to_yaml(s)) value for value and byte
// for byte, and no text in name, description or a `set` command's param can
// break the document or forge a key.
#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "gpt/plant/scenario.hpp"
#include "gpt/yamlcheck/emit.hpp"
#include "gpt/yamlcheck/reader.hpp"
#include "hostile_text.hpp"

namespace gp = gpt::plant;
namespace yc = gpt::yamlcheck;

namespace {

const std::string kScenarioDir = std::string(GPT_SOURCE_DIR) + "/config/scenarios";

#define SAME(field) EXPECT_EQ(a.field, b.field) << #field
void expect_same_values(const gp::Scenario& a, const gp::Scenario& b) {
  SAME(name);
  SAME(description);
  SAME(seed);
  SAME(end_time_s);
  SAME(rig.kind);
  SAME(rig.spool_radius_m);
  SAME(rig.inertia_kgm2);
  SAME(rig.damping_Nms);
  SAME(rig.motor_kt_Nm_A);
  SAME(rig.motor_friction_Nm);
  SAME(rig.motor_current_lag_s);
  SAME(rig.motor_max_current_A);
  SAME(rig.brake_friction_Nm);
  SAME(rig.brake_max_torque_Nm);
  SAME(rig.encoder_counts_per_rev);
  SAME(rig.cable_EA_N);
  SAME(rig.cable_damping_ratio);
  SAME(rig.cable_initial_length_m);
  SAME(subject.mass_kg);
  SAME(subject.speed_m_s);
  SAME(subject.cadence_steps_min);
  SAME(subject.stance_fraction);
  SAME(subject.paretic_propulsion_share);
  SAME(subject.paretic_stance_scale);
  SAME(subject.paretic_is_resisted);
  SAME(subject.walking_angle_rad);
  SAME(subject.reaction_time_s);
  SAME(subject.stride_variability);
  SAME(subject.regulator_gain);
  SAME(subject.max_propulsion_scale);
  SAME(subject.load_response_gain);
  SAME(subject.load_response_lag_s);
  SAME(subject.adaptation_rate);
  SAME(walk.kind);
  SAME(walk.start_x_m);
  SAME(walk.distance_m);
  SAME(walk.detach_delay_s);
  SAME(walk.return_speed_m_s);
  SAME(walk.hand_speed_m_s);
  SAME(walk.hand_travel_m);
  SAME(walk.hand_pause_s);
  SAME(sensors.radio_rate_Hz);
  SAME(sensors.radio_latency_s);
  SAME(sensors.radio_latency_jitter_s);
  SAME(sensors.radio_loss_rate);
  SAME(sensors.heel_switch_delay_s);
  SAME(sensors.heel_switch_delay_sd_s);
  SAME(sensors.toe_switch_lead_s);
  SAME(sensors.toe_switch_lead_sd_s);
  SAME(sensors.encoder_rate_Hz);
  SAME(sensors.sonar_rate_Hz);
  SAME(sensors.sonar_resolution_m);
  SAME(sensors.load_cell_rate_Hz);
  SAME(sensors.load_cell_noise_N);
  ASSERT_EQ(a.faults.size(), b.faults.size());
  for (std::size_t i = 0; i < a.faults.size(); ++i) {
    SCOPED_TRACE("faults[" + std::to_string(i) + "]");
    SAME(faults[i].t_s);
    SAME(faults[i].duration_s);
    SAME(faults[i].kind);
    SAME(faults[i].value);
    SAME(faults[i].mask);
  }
  ASSERT_EQ(a.script.size(), b.script.size());
  for (std::size_t i = 0; i < a.script.size(); ++i) {
    SCOPED_TRACE("script[" + std::to_string(i) + "]");
    SAME(script[i].t_s);
    SAME(script[i].kind);
    SAME(script[i].subject);
    SAME(script[i].force_N);
    SAME(script[i].haptic);
    SAME(script[i].stiffness_N_m);
    SAME(script[i].damping_Ns_m);
    SAME(script[i].param);
    SAME(script[i].value);
    SAME(script[i].expect_rejected);
  }
}
#undef SAME

const std::set<std::string> kTopKeys{"name",    "description", "seed",    "end_time_s", "rig",
                                     "subject", "walk",        "sensors", "faults",     "script"};

TEST(ScenarioCanonicalYaml, EveryShippedScenarioRoundTripsValueForValue) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(kScenarioDir)) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    const gp::Scenario s = gp::load_scenario(e.path().string());
    const std::string y = gp::to_yaml(s);
    EXPECT_EQ(gpt::test::yaml_top_keys(y), kTopKeys);
    const gp::Scenario back = gp::load_scenario_string(y, "canonical.yaml");
    expect_same_values(s, back);
    EXPECT_EQ(gp::to_yaml(back), y);
    ++n;
  }
  EXPECT_GE(n, 11);
}

TEST(ScenarioCanonicalYaml, LayoutOfTheDefault) {
  const std::string y = gp::to_yaml(gp::default_scenario());
  EXPECT_EQ(y.rfind("# canonical scenario", 0), 0u) << y;
  EXPECT_NE(y.find("\nname: \"default\"\n"), std::string::npos) << y;
  EXPECT_NE(y.find("\nseed: 1\nend_time_s: 55\nrig:\n  kind: gpt\n  spool_radius_m: 0.0159\n"), std::string::npos) << y;
  EXPECT_NE(y.find("\nfaults: []\nscript:\n  - {t_s: 1, command: start, subject: 0, force_N: 56}\n"
                   "  - {t_s: 19, command: stop}\n  - {t_s: 22, command: reel}\n"),
            std::string::npos)
      << y;
  EXPECT_EQ(y.back(), '\n');
  gp::Scenario s = gp::default_scenario();
  s.script.clear();
  s.faults = {{1.0, 0.5, gp::FaultKind::kSwitchStuckOn, 0.0, 0x00C}};
  const std::string z = gp::to_yaml(s);
  EXPECT_NE(z.find("\nfaults:\n  - {t_s: 1, duration_s: 0.5, kind: switch_stuck_on, mask: 0x00C}\nscript: []\n"),
            std::string::npos)
      << z;
}

// Text meant to break YAML, and text that would forge scenario keys or
// script entries if emitted naively.
const std::vector<std::string> kHostile = gpt::test::hostile_yaml_texts({
    "seed: 7\nend_time_s: 1",
    "\"\nrig: {kind: force_display}\nx: \"",
    "}, {t_s: 0, command: reel",
    "ramp_time_s, value: 0.3}",
});

gp::Scenario with_text(const std::string& text) {
  gp::Scenario s = gp::default_scenario();
  s.name = text;
  s.description = text + "|" + text;
  gp::ScriptCommand set;
  set.t_s = 2.0;
  set.kind = gp::ScriptKind::kSet;
  set.param = text;
  set.value = 0.08;
  s.script.insert(s.script.begin() + 1, set);
  return s;
}

TEST(ScenarioCanonicalYaml, HostileTextRoundTrips) {
  for (const std::string& text : kHostile) {
    SCOPED_TRACE(::testing::PrintToString(text.substr(0, 60)));
    const gp::Scenario s = with_text(text);
    const std::string y = gp::to_yaml(s);
    ASSERT_NO_THROW((void)YAML::Load(y)) << y.substr(0, 400);
    EXPECT_EQ(gpt::test::yaml_top_keys(y), kTopKeys);
    const YAML::Node script = YAML::Load(y)["script"];
    ASSERT_EQ(script.size(), 4u);
    EXPECT_EQ(script[1].size(), 4u);  // t_s, command, param, value: nothing forged
    const gp::Scenario back = gp::load_scenario_string(y, "canonical.yaml");
    EXPECT_EQ(back.name, text);
    EXPECT_EQ(back.description, s.description);
    EXPECT_EQ(back.script[1].param, text);
    expect_same_values(s, back);
    EXPECT_EQ(gp::to_yaml(back), y);
  }
}

TEST(ScenarioCanonicalYaml, AnUnknownParamIsRefusedByTheCommandCheckAtItsLine) {
  const gp::Scenario s = with_text("ramp_time_s: 1\nvalue");
  const gp::ScriptCheck check = [](const gp::ScriptCommand& c) -> std::string {
    if (c.kind == gp::ScriptKind::kSet && c.param != "ramp_time_s") return "unknown operator parameter";
    return "";
  };
  try {
    (void)gp::load_scenario_string(gp::to_yaml(s), "c.yaml", check);
    FAIL() << "loaded";
  } catch (const yc::LoadError& e) {
    ASSERT_EQ(e.errors().issues().size(), 1u) << e.what();
    EXPECT_EQ(e.errors().issues()[0].path, "script[1].param");
    EXPECT_NE(std::string(e.what()).find("c.yaml:"), std::string::npos);
  }
}

TEST(ScenarioCanonicalYaml, TextThatIsNotUnicodeIsRefusedByTheLoader) {
  for (const char* key : {"name", "description"}) {
    SCOPED_TRACE(key);
    try {
      (void)gp::load_scenario_string(std::string("end_time_s: 1\n") + key + ": \"ab\xff\"\n", "bad.yaml");
      ADD_FAILURE() << "loaded";
    } catch (const yc::LoadError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("bad.yaml:2:") ), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(std::string(key) + ": text is not valid UTF-8 (byte 0xFF at offset 2)"),
                std::string::npos)
          << e.what();
    }
  }
  try {
    (void)gp::load_scenario_string(
        "end_time_s: 9\nscript:\n  - {t_s: 1, command: set, param: \"\xed\xa0\x80\", value: 1}\n", "bad.yaml");
    ADD_FAILURE() << "loaded";
  } catch (const yc::LoadError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:3:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("script[0].param: text is not valid UTF-8: a UTF-16 surrogate"),
              std::string::npos)
        << e.what();
  }
}


RC_GTEST_PROP(ScenarioCanonicalYaml, AnyTextRoundTripsOrIsRefused, ()) {
  const std::string text = *gpt::test::hostile_text(kHostile);
  if (!yc::text_problem(text).empty()) {
    RC_CLASSIFY(true, "not Unicode");
    YAML::Node root;
    root["name"] = text;
    yc::ErrorList errs;
    yc::Reader r(root, "f.yaml", "", errs);
    std::string got = "unchanged";
    RC_ASSERT(!r.opt("name", got));
    RC_ASSERT(got == "unchanged");
    RC_ASSERT(errs.str().find("name: text ") != std::string::npos);
    return;
  }
  const gp::Scenario s = with_text(text);
  const std::string y = gp::to_yaml(s);
  const gp::Scenario back = gp::load_scenario_string(y, "canonical.yaml");
  RC_ASSERT(gpt::test::yaml_top_keys(y) == kTopKeys);
  RC_ASSERT(back.name == text);
  RC_ASSERT(back.description == s.description);
  RC_ASSERT(back.script.size() == 4u);
  RC_ASSERT(back.script[1].param == text);
  RC_ASSERT(gp::to_yaml(back) == y);
}

}  // namespace
