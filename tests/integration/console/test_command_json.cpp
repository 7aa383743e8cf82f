// The console's command pre-check (tools/gpt-console/command_json.hpp):
// every field known, typed and finite, or a 4xx reason naming the field.
#include <gtest/gtest.h>

#include <string>

#include "command_json.hpp"
#include "gpt/core/types.hpp"
#include "gpt/dds/names.hpp"

using gpt::console::parse_command;

namespace {

void expect_refused(const std::string& body, const std::string& reason_part, int status = 400) {
  const auto r = parse_command(body);
  EXPECT_FALSE(r.ok) << body;
  EXPECT_EQ(r.http_status, status) << body;
  EXPECT_NE(r.reason.find(reason_part), std::string::npos) << body << " -> " << r.reason;
}

}  // namespace

TEST(ConsoleCommandJson, StartWithPercentOfBaselineGivesTheForce) {
  const auto r = parse_command(R"({"kind":"start","subject":3,"percent_bl":40,"baseline_N":140})");
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.command.kind, static_cast<std::uint8_t>(gpt::core::CommandKind::kStart));
  EXPECT_EQ(r.command.subject, 3);
  EXPECT_DOUBLE_EQ(r.command.force_N, 56.0);  // Table 3.1: 40 % of 140 N
  EXPECT_EQ(r.command.seq, 0u);               // the DDS client numbers it
}

TEST(ConsoleCommandJson, EveryKindMapsToItsCommandNumber) {
  const std::pair<const char*, gpt::core::CommandKind> cases[] = {
      {R"({"kind":"stop"})", gpt::core::CommandKind::kStop},
      {R"({"kind":"reel"})", gpt::core::CommandKind::kReel},
      {R"({"kind":"manual_reel_start"})", gpt::core::CommandKind::kManualReelStart},
      {R"({"kind":"manual_reel_stop"})", gpt::core::CommandKind::kManualReelStop},
      {R"({"kind":"set","param":"reel_speed_rad_s","value":25.13})", gpt::core::CommandKind::kSetParam},
      {R"({"kind":"start","subject":0,"force_N":28})", gpt::core::CommandKind::kStart},
  };
  for (const auto& [body, kind] : cases) {
    const auto r = parse_command(body);
    ASSERT_TRUE(r.ok) << body << ": " << r.reason;
    EXPECT_EQ(r.command.kind, static_cast<std::uint8_t>(kind)) << body;
  }
  const auto s = parse_command(R"({"kind":"set","param":"telemetry_rate_Hz","value":50})");
  ASSERT_TRUE(s.ok);
  EXPECT_EQ(s.command.param, gpt::dds::kParamTelemetryRate_Hz);
  EXPECT_DOUBLE_EQ(s.command.value, 50.0);
}

TEST(ConsoleCommandJson, RangesAreLeftToTheDaemon) {
  // Out-of-range but representable values go out; the daemon's rejection is the answer.
  EXPECT_TRUE(parse_command(R"({"kind":"start","subject":-1,"force_N":1000})").ok);
  EXPECT_TRUE(parse_command(R"({"kind":"set","param":"ramp_time_s","value":-5})").ok);
}

TEST(ConsoleCommandJson, HapticElementOfTheForceDisplay) {
  const auto r = parse_command(R"({"kind":"start","subject":1,"force_N":0,"haptic":"spring","stiffness_N_m":200})");
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.command.haptic, static_cast<std::uint8_t>(gpt::core::HapticKind::kSpring));
  EXPECT_DOUBLE_EQ(r.command.stiffness_N_m, 200.0);
  expect_refused(R"({"kind":"start","subject":1,"force_N":0,"haptic":"laser"})", "unknown haptic 'laser'");
}

TEST(ConsoleCommandJson, MalformedBodiesAreRefusedWithTheReason) {
  expect_refused("", "empty body");
  expect_refused("stop", "malformed JSON");
  expect_refused(R"({"kind":"stop"} x)", "malformed JSON");
  expect_refused("[]", "must be a JSON object");
  expect_refused("{}", "'kind' is missing");
  expect_refused(R"({"kind":5})", "'kind' must be a string");
  expect_refused(R"({"kind":"fly"})", "unknown kind 'fly'");
  expect_refused(R"({"kind":"stop","force_N":1})", "unknown field 'force_N' for kind 'stop'");
  expect_refused(R"({"kind":"stop","kind":"reel"})", "'kind' appears twice");
  expect_refused(R"({"kind":"start","subject":1,"force_N":NaN})", "malformed JSON");
  expect_refused(R"({"kind":"start","subject":1,"force_N":"NaN"})", "'force_N' must be a number, not string");
  expect_refused(R"({"kind":"start","subject":1,"force_N":1e999})", "malformed JSON");
  expect_refused(R"({"kind":"start","subject":1,"force_N":null})", "'force_N' must be a number, not null");
  expect_refused(R"({"kind":"start","subject":1.5,"force_N":1})", "'subject' must be an integer");
  expect_refused(R"({"kind":"start","subject":"1","force_N":1})", "'subject' must be an integer");
  expect_refused(R"({"kind":"start","subject":4294967296,"force_N":1})", "32-bit");
  expect_refused(R"({"kind":"start","force_N":1})", "'subject' is missing");
  expect_refused(R"({"kind":"start","subject":1})", "needs 'force_N'");
  expect_refused(R"({"kind":"start","subject":1,"percent_bl":40})", "'baseline_N' is missing");
  expect_refused(R"({"kind":"start","subject":1,"force_N":1,"percent_bl":40,"baseline_N":140})", "not both");
  expect_refused(R"({"kind":"start","subject":1,"percent_bl":1e300,"baseline_N":1e300})", "not a finite number");
  expect_refused(R"({"kind":"set","param":"warp","value":1})", "unknown param 'warp' (one of ramp_time_s");
  expect_refused(R"({"kind":"set","param":"ramp_time_s","value":true})", "'value' must be a number, not boolean");
  expect_refused(R"({"kind":"set","param":"ramp_time_s"})", "'value' is missing");
  expect_refused("{\"kind\":\"st\xff\"}", "malformed JSON");  // not UTF-8
  expect_refused(std::string(5000, ' '), "larger than 4096", 413);
}
