// A configuration file over a base (`base: FILE`, relative to the file): the
// base's values with the file's keys over them, errors at the file that holds
// the bad key, loops and long chains refused naming the chain.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "gpt/config/config.hpp"
#include "gpt/yamlcheck/reader.hpp"
#include "test_files.hpp"

namespace {

namespace fs = std::filesystem;
using gpt::config::Config;
using gpt::yamlcheck::LoadError;

fs::path write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
  return p;
}

/// The error text of loading `p` ("" when it loaded).
std::string errors_of(const fs::path& p) {
  try {
    (void)gpt::config::load_file(p.string());
  } catch (const LoadError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigBase, TheFilesKeysOverrideTheBasesAndTheRestIsTheBases) {
  const fs::path d = gpt::test::fresh_dir("cfgbase", "override");
  write(d / "base.yaml", "brake:\n  ramp_time_s: 0.08\n  release_time_s: 0.3\nmotor:\n  friction_comp_Nm: 0.05\n");
  const fs::path top = write(d / "top.yaml", "base: base.yaml\nbrake:\n  ramp_time_s: 0.07\n");
  const Config c = gpt::config::load_file(top.string());
  EXPECT_DOUBLE_EQ(c.params.brake.ramp_time_s, 0.07);      // the file's
  EXPECT_DOUBLE_EQ(c.params.brake.release_time_s, 0.3);    // the base's, same section
  EXPECT_DOUBLE_EQ(c.params.motor.friction_comp_Nm, 0.05); // the base's, another section
  EXPECT_EQ(c.source, top.string());
  // The canonical YAML is the merged result and loads back without the base.
  const std::string y = gpt::config::to_yaml(c);
  EXPECT_EQ(y.find("base"), std::string::npos) << y;
  EXPECT_EQ(gpt::config::to_yaml(gpt::config::load_string(y, "canonical.yaml")), y);
}

TEST(ConfigBase, TheBaseIsFoundRelativeToTheFileAndChainsWork) {
  const fs::path d = gpt::test::fresh_dir("cfgbase", "chain");
  write(d / "shared" / "a.yaml", "brake: {ramp_time_s: 0.08}\ndaemon: {rt_priority: 70}\n");
  write(d / "shared" / "b.yaml", "base: a.yaml\ndaemon: {rt_priority: 60}\n");
  const fs::path top = write(d / "site" / "c.yaml", "base: ../shared/b.yaml\ndaemon: {cpu: 1}\n");
  const Config c = gpt::config::load_file(top.string());
  EXPECT_DOUBLE_EQ(c.params.brake.ramp_time_s, 0.08);
  EXPECT_EQ(c.daemon.rt_priority, 60);
  EXPECT_EQ(c.daemon.cpu, 1);
}

TEST(ConfigBase, AnErrorNamesTheFileThatHoldsTheBadKey) {
  const fs::path d = gpt::test::fresh_dir("cfgbase", "where");
  write(d / "base.yaml", "# the base\nbrake:\n  ramp_time_s: 9.0\n");
  const fs::path top = write(d / "top.yaml", "base: base.yaml\nmotor: {friction_comp_Nm: 0.05}\n");
  const std::string e = errors_of(top);
  EXPECT_NE(e.find((d / "base.yaml").string() + ":3:16: brake.ramp_time_s"), std::string::npos) << e;
  EXPECT_NE(e.find(top.string() + ":1:7: base: the base " + (d / "base.yaml").string() + " did not load"),
            std::string::npos)
      << e;
  // The file's own keys are still checked when its base fails.
  write(top, "base: base.yaml\nmotor: {nope: 1}\n");
  const std::string both = errors_of(top);
  EXPECT_NE(both.find((d / "base.yaml").string() + ":3:16: brake.ramp_time_s"), std::string::npos) << both;
  EXPECT_NE(both.find(top.string() + ":2:9: motor.nope"), std::string::npos) << both;
  // ... and a bad key of the file itself is at the file.
  write(d / "base.yaml", "brake:\n  ramp_time_s: 0.08\n");
  write(top, "base: base.yaml\nbrake:\n  ramp_tme_s: 0.07\n");
  const std::string e2 = errors_of(top);
  EXPECT_NE(e2.find(top.string() + ":3:3: brake.ramp_tme_s"), std::string::npos) << e2;
  EXPECT_EQ(e2.find("base.yaml:"), std::string::npos) << e2;
}

TEST(ConfigBase, DuplicateKeysAreStillErrors) {
  const fs::path d = gpt::test::fresh_dir("cfgbase", "dup");
  write(d / "base.yaml", "brake: {ramp_time_s: 0.08}\n");
  const fs::path top = write(d / "top.yaml", "base: base.yaml\nbrake: {ramp_time_s: 0.07}\nbrake: {ramp_time_s: 0.05}\n");
  const std::string e = errors_of(top);
  EXPECT_NE(e.find(top.string() + ":3:"), std::string::npos) << e;
  EXPECT_NE(e.find("brake"), std::string::npos) << e;
  const fs::path twice = write(d / "twice.yaml", "base: base.yaml\nbase: base.yaml\n");
  EXPECT_NE(errors_of(twice).find(twice.string() + ":2:"), std::string::npos) << errors_of(twice);
}

TEST(ConfigBase, ABaseNamingItselfOrALoopIsRefusedWithTheChain) {
  const fs::path d = gpt::test::fresh_dir("cfgbase", "loop");
  const fs::path self = write(d / "self.yaml", "base: self.yaml\nbrake: {nope: 1}\n");
  const std::string e = errors_of(self);
  EXPECT_NE(e.find(self.string() + ":1:7: base: a loop of bases: " + self.string() + " -> " + self.string()),
            std::string::npos)
      << e;
  EXPECT_NE(e.find(self.string() + ":2:9: brake.nope"), std::string::npos) << "the file's own keys: " << e;
  write(d / "a.yaml", "base: b.yaml\n");
  write(d / "b.yaml", "base: ./a.yaml\n");
  const std::string l = errors_of(d / "a.yaml");
  const std::string a = (d / "a.yaml").string(), b = (d / "b.yaml").string();
  EXPECT_NE(l.find(b + ":1:7: base: a loop of bases: " + a + " -> " + b + " -> " + a), std::string::npos) << l;
}

TEST(ConfigBase, AChainLongerThanEightFilesIsRefused) {
  const fs::path d = gpt::test::fresh_dir("cfgbase", "long");
  for (int i = 0; i < 9; ++i) write(d / ("c" + std::to_string(i) + ".yaml"), "base: c" + std::to_string(i + 1) + ".yaml\n");
  write(d / "c9.yaml", "");
  const std::string e = errors_of(d / "c0.yaml");
  EXPECT_NE(e.find("more than 8 files in the chain of bases"), std::string::npos) << e;
  // Eight files load.
  EXPECT_EQ(errors_of(d / "c2.yaml"), "");
}

TEST(ConfigBase, AMissingBaseIsNamedAtTheBaseKey) {
  const fs::path d = gpt::test::fresh_dir("cfgbase", "missing");
  const fs::path top = write(d / "top.yaml", "brake: {ramp_time_s: 0.07}\nbase: nowhere.yaml\n");
  const std::string e = errors_of(top);
  EXPECT_NE(e.find((d / "nowhere.yaml").string() + ": cannot open file"), std::string::npos) << e;
  EXPECT_NE(e.find(top.string() + ":2:7: base:"), std::string::npos) << e;
  const fs::path empty = write(d / "empty.yaml", "base: \"\"\n");
  EXPECT_NE(errors_of(empty).find("base: must name a configuration file"), std::string::npos) << errors_of(empty);
}

TEST(ConfigBase, TheProfileCannotChangeOverABase) {
  const fs::path d = gpt::test::fresh_dir("cfgbase", "profile");
  write(d / "base.yaml", "profile: gpt\n");
  const fs::path same = write(d / "same.yaml", "base: base.yaml\nprofile: gpt\n");
  EXPECT_EQ(errors_of(same), "");
  const fs::path other = write(d / "other.yaml", "base: base.yaml\nprofile: force_display\n");
  const std::string e = errors_of(other);
  EXPECT_NE(e.find(other.string() + ":2:10: profile: must be the base's profile (gpt in base.yaml)"), std::string::npos)
      << e;
  // A force-display base keeps its own defaults below the file's keys.
  write(d / "fd.yaml", "profile: force_display\n");
  const fs::path fd_top = write(d / "fd-top.yaml", "base: fd.yaml\nbrake: {ramp_time_s: 0.01}\n");
  const Config c = gpt::config::load_file(fd_top.string());
  EXPECT_EQ(c.params.profile, gpt::core::DeviceProfile::kForceDisplay);
  EXPECT_DOUBLE_EQ(c.params.spool.radius_m, 0.0127);  // §2.2.1
}

TEST(ConfigBase, DevicesOfTheFileReplaceTheBasesList) {
  const fs::path d = gpt::test::fresh_dir("cfgbase", "devices");
  write(d / "base.yaml", "daemon: {backend: rig}\ndevices:\n  - {type: mock, name: a}\n  - {type: mock, name: b}\n");
  const Config kept = gpt::config::load_file(write(d / "keep.yaml", "base: base.yaml\n").string());
  EXPECT_EQ(kept.devices.size(), 2u);
  const Config replaced =
      gpt::config::load_file(write(d / "repl.yaml", "base: base.yaml\ndevices:\n  - {type: mock, name: c}\n").string());
  ASSERT_EQ(replaced.devices.size(), 1u);
  EXPECT_EQ(replaced.devices[0]["name"].as<std::string>(), "c");
}

TEST(ConfigBase, ATextCannotNameABase) {
  try {
    (void)gpt::config::load_string("base: gpt.yaml\n", "text.yaml");
    FAIL() << "loaded";
  } catch (const LoadError& e) {
    EXPECT_NE(std::string(e.what()).find("text.yaml:1:7: base: only a configuration file can name a base"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
