// Canonical configuration YAML (config::to_yaml) written by yaml-cpp's
// emitter: every shipped config survives load(to_yaml(c)) value for value and
// byte for byte, and no text in record_dir (or a device's settings) can break
// the document or forge a key. Also the yamlcheck text rule and emit helpers.
#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "gpt/config/config.hpp"
#include "gpt/core/params_fields.hpp"
#include "gpt/yamlcheck/emit.hpp"
#include "gpt/yamlcheck/reader.hpp"
#include "hostile_text.hpp"

namespace {

using gpt::config::Config;
using gpt::yamlcheck::LoadError;

/// Every field of Params as (key path, value), through the core's field list.
struct Flatten : gpt::core::KeyPath {
  std::vector<std::pair<std::string, double>> out;
  void real(const char* k, double v, const gpt::core::Bound&, const char*, const char*) { out.emplace_back(key(k), v); }
  void integer(const char* k, int v, const gpt::core::Bound&, const char*, const char*) { out.emplace_back(key(k), v); }
  void flag(const char* k, bool v, const char*) { out.emplace_back(key(k), v ? 1.0 : 0.0); }
  template <class E, std::size_t N>
  void choice(const char* k, E v, const std::array<const char*, N>&, const char*) {
    out.emplace_back(key(k), static_cast<double>(v));
  }
};

std::vector<std::pair<std::string, double>> flatten(const gpt::core::Params& p) {
  Flatten f;
  gpt::core::visit_params(p, f);
  f.out.emplace_back("profile", static_cast<double>(p.profile));
  return f.out;
}

void expect_same_values(const Config& a, const Config& b) {
  EXPECT_EQ(flatten(a.params), flatten(b.params));
  EXPECT_EQ(a.daemon.rt_priority, b.daemon.rt_priority);
  EXPECT_EQ(a.daemon.lock_memory, b.daemon.lock_memory);
  EXPECT_EQ(a.daemon.cpu, b.daemon.cpu);
  EXPECT_EQ(a.daemon.telemetry_rate_Hz, b.daemon.telemetry_rate_Hz);
  EXPECT_EQ(a.daemon.stats_window_s, b.daemon.stats_window_s);
  EXPECT_EQ(a.daemon.backend, b.daemon.backend);
  EXPECT_EQ(a.daemon.record_dir, b.daemon.record_dir);
  EXPECT_EQ(a.daemon.record_min_free_min, b.daemon.record_min_free_min);
  ASSERT_EQ(a.devices.size(), b.devices.size());
  for (std::size_t i = 0; i < a.devices.size(); ++i) {
    YAML::Emitter ea, eb;
    gpt::yamlcheck::emit_node(ea, a.devices[i]);
    gpt::yamlcheck::emit_node(eb, b.devices[i]);
    EXPECT_EQ(std::string(ea.c_str()), std::string(eb.c_str())) << "devices[" << i << "]";
  }
}

/// The top-level keys of the field list: its sections and top-level fields.
struct Sections {
  std::set<std::string> s;
  int depth = 0;
  template <class Body>
  void section(const char* k, const Body& body) {
    if (depth == 0) s.insert(k);
    ++depth;
    body();
    --depth;
  }
  void leaf(const char* k) {
    if (depth == 0) s.insert(k);
  }
  void real(const char* k, double, const gpt::core::Bound&, const char*, const char*) { leaf(k); }
  void integer(const char* k, int, const gpt::core::Bound&, const char*, const char*) { leaf(k); }
  void flag(const char* k, bool, const char*) { leaf(k); }
  template <class E, std::size_t N>
  void choice(const char* k, E, const std::array<const char*, N>&, const char*) {
    leaf(k);
  }
};

/// profile, the field list's top level, daemon: the top level of to_yaml without devices.
std::set<std::string> config_top_keys() {
  Sections sec;
  const gpt::core::Params p;
  gpt::core::visit_params(p, sec);
  sec.s.insert("profile");
  sec.s.insert("daemon");
  return sec.s;
}

TEST(ConfigCanonicalYaml, EveryShippedConfigRoundTrips) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(GPT_SOURCE_DIR) + "/config")) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    const Config c = gpt::config::load_file(e.path().string());
    const std::string y = gpt::config::to_yaml(c);
    const Config back = gpt::config::load_string(y, "canonical.yaml");
    expect_same_values(c, back);
    EXPECT_EQ(gpt::config::to_yaml(back), y);
    EXPECT_EQ(gpt::config::digest(back), gpt::config::digest(c));
    ++n;
  }
  EXPECT_GE(n, 4);  // gpt, gpt-seed, force-display, rig-bench
}

TEST(ConfigCanonicalYaml, TopLevelKeysAreTheSections) {
  const std::set<std::string> want = config_top_keys();
  EXPECT_GE(want.size(), 5u);
  EXPECT_EQ(gpt::test::yaml_top_keys(gpt::config::to_yaml(gpt::config::defaults())), want);
}

TEST(ConfigCanonicalYaml, DefaultsLookAsBefore) {
  const std::string y = gpt::config::to_yaml(gpt::config::defaults());
  EXPECT_EQ(y.rfind("profile: gpt\n", 0), 0u) << y;
  EXPECT_NE(y.find("\nbrake:\n  model: gpt_power\n  gpt:\n    c0_A: -0.05951\n"), std::string::npos) << y;
  EXPECT_NE(y.find("\n  ramp_time_s: 0.06\n"), std::string::npos) << y;
  EXPECT_NE(y.find("\n  record_dir: \"\"\n"), std::string::npos) << y;
  EXPECT_NE(y.find("\n  lock_memory: true\n"), std::string::npos) << y;
  EXPECT_NE(y.find("\n  telemetry_rate_Hz: 100.0\n"), std::string::npos) << y;  // a float stays a float
  EXPECT_EQ(y.back(), '\n');
}

// Text meant to break YAML, and text that would forge config keys if emitted
// naively.
const std::vector<std::string> kHostile = gpt::test::hostile_yaml_texts({
    "record_dir: /etc\nprofile: force_display",
    "\nbrake:\n  ramp_time_s: 9",
});

TEST(ConfigCanonicalYaml, HostileRecordDirRoundTrips) {
  for (const std::string& dir : kHostile) {
    SCOPED_TRACE(::testing::PrintToString(dir.substr(0, 60)));
    Config c = gpt::config::defaults();
    c.daemon.record_dir = dir;
    const std::string y = gpt::config::to_yaml(c);
    ASSERT_NO_THROW((void)YAML::Load(y)) << y.substr(0, 400);
    EXPECT_EQ(gpt::test::yaml_top_keys(y), config_top_keys());
    const YAML::Node daemon = YAML::Load(y)["daemon"];
    EXPECT_EQ(daemon.size(), 8u);  // no forged key inside daemon: either
    const Config back = gpt::config::load_string(y, "canonical.yaml");
    EXPECT_EQ(back.daemon.record_dir, dir);
    expect_same_values(c, back);
    EXPECT_EQ(gpt::config::to_yaml(back), y);
  }
}

TEST(ConfigCanonicalYaml, CanonicalTextIsPrintableWhereAReaderNeedsIt) {
  // DEL and U+2028 are written escaped: the output is then printable ASCII.
  Config c = gpt::config::defaults();
  c.daemon.record_dir = "a\x7f" "b \xc3\xa9 \xe2\x80\xa8";
  const std::string y = gpt::config::to_yaml(c);
  for (unsigned char ch : y) EXPECT_TRUE(ch == '\n' || (ch >= 0x20 && ch < 0x7f)) << static_cast<int>(ch);
  EXPECT_EQ(gpt::config::load_string(y, "c.yaml").daemon.record_dir, c.daemon.record_dir);
  // Without them, UTF-8 text is written as it is.
  c.daemon.record_dir = "/data/Gang-Studie \xc3\xa9t\xc3\xa9";
  EXPECT_NE(gpt::config::to_yaml(c).find("record_dir: \"/data/Gang-Studie \xc3\xa9t\xc3\xa9\""), std::string::npos);
}

TEST(ConfigCanonicalYaml, TextThatIsNotUnicodeIsRefusedByTheLoader) {
  const std::pair<std::string, std::string> cases[] = {
      {"\"\xff\"", "byte 0xFF at offset 0"},
      {"\"ab\xc3\"", "truncated sequence (byte 0xC3 at offset 2)"},
      {"\"\xc0\xaf\"", "byte 0xC0 at offset 0"},                        // overlong '/'
      {"\"\xe0\x80\xaf\"", "overlong sequence (byte 0xE0 at offset 0)"},
      {"\"\xed\xa0\x80\"", "surrogate (byte 0xED at offset 0)"},
      {"\"x\xef\xbf\xbe\"", "noncharacter U+FFFE (byte 0xEF at offset 1)"},
      {"\"\\uFDD0\"", "noncharacter U+FDD0"},
      {"\"a\x80z\"", "byte 0x80 at offset 1"},
  };
  for (const auto& [scalar, want] : cases) {
    SCOPED_TRACE(::testing::PrintToString(scalar));
    try {
      (void)gpt::config::load_string("daemon:\n  record_dir: " + scalar + "\n", "bad.yaml");
      ADD_FAILURE() << "loaded";
    } catch (const LoadError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("bad.yaml:2:"), std::string::npos) << what;
      EXPECT_NE(what.find("daemon.record_dir: text "), std::string::npos) << what;
      EXPECT_NE(what.find(want), std::string::npos) << what;
    }
  }
}

TEST(ConfigCanonicalYaml, DeviceTextKeepsItsQuotes) {
  const Config c = gpt::config::load_string(
      "daemon: {backend: rig}\n"
      "devices:\n"
      "  - {kind: \"mock\", port: \"123\", flag: \"true\", note: \"a: b # c\", plain: text, n: 5}\n",
      "dev.yaml");
  const std::string y = gpt::config::to_yaml(c);
  EXPECT_NE(y.find("port: \"123\""), std::string::npos) << y;
  EXPECT_NE(y.find("flag: \"true\""), std::string::npos) << y;
  EXPECT_NE(y.find("note: \"a: b # c\""), std::string::npos) << y;
  EXPECT_NE(y.find("plain: text"), std::string::npos) << y;
  const Config back = gpt::config::load_string(y, "again.yaml");
  expect_same_values(c, back);
  EXPECT_EQ(gpt::config::to_yaml(back), y);
}


// A device entry is kept as YAML nodes (its driver reads it): any Unicode
// text in it survives the canonical YAML, and the canonical YAML of the
// canonical YAML is the same text (fuzz_config found DEL beside non-ASCII
// text written raw the first time and escaped the second).
RC_GTEST_PROP(ConfigCanonicalYaml, AnyDeviceTextRoundTripsOrIsRefused, ()) {
  const std::string text = *gpt::test::hostile_text(kHostile);
  Config c = gpt::config::defaults();
  c.daemon.backend = "rig";
  YAML::Node dev;
  dev["type"] = "mock";
  dev["name"] = text;
  c.devices.push_back(dev);
  const std::string y = gpt::config::to_yaml(c);
  if (!gpt::yamlcheck::text_problem(text).empty()) {
    // Not Unicode text (the emitter would change it): the loader refuses it
    // in a device entry, so such a node never reaches a Config.
    RC_CLASSIFY(true, "not Unicode");
    gpt::yamlcheck::ErrorList errs;
    gpt::yamlcheck::Reader r(dev, "f.yaml", "devices[0]", errs);
    RC_ASSERT(!r.check_texts());
    RC_ASSERT(errs.str().find("devices[0].name: text ") != std::string::npos);
    return;
  }
  const Config back = gpt::config::load_string(y, "canonical.yaml");
  RC_ASSERT(back.devices.size() == 1u);
  RC_ASSERT(back.devices[0]["name"].Scalar() == text);
  RC_ASSERT(gpt::config::to_yaml(back) == y);
}

RC_GTEST_PROP(ConfigCanonicalYaml, AnyRecordDirRoundTripsOrIsRefused, ()) {
  const std::string dir = *gpt::test::hostile_text(kHostile);
  Config c = gpt::config::defaults();
  c.daemon.record_dir = dir;
  if (!gpt::yamlcheck::text_problem(dir).empty()) {
    // Not Unicode text (the emitter would change it): the loader's reader refuses it.
    RC_CLASSIFY(true, "not Unicode");
    YAML::Node daemon;
    daemon["record_dir"] = dir;
    gpt::yamlcheck::ErrorList errs;
    gpt::yamlcheck::Reader r(daemon, "f.yaml", "daemon", errs);
    std::string got = "unchanged";
    RC_ASSERT(!r.opt("record_dir", got));
    RC_ASSERT(got == "unchanged");
    RC_ASSERT(!errs.empty());
    RC_ASSERT(errs.str().find("daemon.record_dir: text ") != std::string::npos);
    return;
  }
  const std::string y = gpt::config::to_yaml(c);
  const Config back = gpt::config::load_string(y, "canonical.yaml");
  RC_ASSERT(back.daemon.record_dir == dir);
  RC_ASSERT(gpt::config::to_yaml(back) == y);
  RC_ASSERT(gpt::test::yaml_top_keys(y) == config_top_keys());
}

TEST(YamlcheckText, ValidTextHasNoProblem) {
  EXPECT_EQ(gpt::yamlcheck::text_problem(""), "");
  EXPECT_EQ(gpt::yamlcheck::text_problem(std::string("a\0b\x7f\n", 5)), "");
  EXPECT_EQ(gpt::yamlcheck::text_problem("\xc2\x80 \xdf\xbf \xe0\xa0\x80 \xef\xbf\xbd \xf0\x90\x80\x80 \xf4\x8f\xbf\xbd"), "");
  EXPECT_NE(gpt::yamlcheck::text_problem("\xf4\x90\x80\x80"), "");  // > U+10FFFF
  EXPECT_NE(gpt::yamlcheck::text_problem("\xf0\x9f\xbf\xbf"), "");  // U+1FFFF, a noncharacter
}

}  // namespace
