// The hardware-in-the-loop configurations (config/hil.yaml, config/hil-can.yaml)
// are config/gpt.yaml's GPT profile on a rig: every parameter equal, only the
// devices and the daemon keys a rig must set differ. Two checks, each naming
// the first key that breaks it:
//   * loaded, every value of the canonical YAML equals config/gpt.yaml's
//     (a value written into a HIL file that went stale when gpt.yaml moved);
//   * every key config/gpt.yaml writes is written by the HIL file or a file of
//     its base chain (`base:`), so nothing falls back to a built-in default
//     without the file saying so.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "gpt/config/config.hpp"

namespace {

namespace fs = std::filesystem;

/// Keys that differ on a rig by design: its devices, and the backend that selects them.
bool rig_only(const std::string& key) {
  return key == "devices" || key.rfind("devices.", 0) == 0 || key.rfind("devices[", 0) == 0 ||
         key == "daemon.backend";
}

/// Every scalar of a YAML tree as "a.b.c" → text, in document order (lists as a whole).
void flatten(const YAML::Node& n, const std::string& prefix, std::vector<std::pair<std::string, std::string>>& out) {
  if (n.IsMap()) {
    for (const auto& kv : n) {
      const std::string k = kv.first.as<std::string>();
      flatten(kv.second, prefix.empty() ? k : prefix + "." + k, out);
    }
  } else if (n.IsSequence()) {
    YAML::Emitter e;
    e << YAML::Flow << n;
    out.emplace_back(prefix, e.c_str());
  } else {
    out.emplace_back(prefix, n.IsNull() ? std::string("~") : n.Scalar());
  }
}

std::vector<std::pair<std::string, std::string>> flat(const YAML::Node& n) {
  std::vector<std::pair<std::string, std::string>> v;
  flatten(n, "", v);
  return v;
}

/// The keys the file and its base chain write (their text, not the loaded values).
std::set<std::string> written_keys(const fs::path& file) {
  std::set<std::string> keys;
  fs::path f = file;
  for (int depth = 0; depth < 8 && !f.empty(); ++depth) {
    const YAML::Node doc = YAML::LoadFile(f.string());
    for (const auto& [k, v] : flat(doc)) keys.insert(k);
    f = doc["base"] ? f.parent_path() / doc["base"].as<std::string>() : fs::path();
  }
  return keys;
}

const std::string kSource = GPT_SOURCE_DIR;

class ShippedHilConfig : public ::testing::TestWithParam<const char*> {};

TEST_P(ShippedHilConfig, EveryParameterIsGptYamlsButTheRigOnes) {
  const std::string path = kSource + "/config/" + GetParam();
  const auto gpt = flat(YAML::Load(gpt::config::to_yaml(gpt::config::load_file(kSource + "/config/gpt.yaml"))));
  const auto hil = flat(YAML::Load(gpt::config::to_yaml(gpt::config::load_file(path))));
  std::map<std::string, std::string> h(hil.begin(), hil.end());
  for (const auto& [key, value] : gpt) {
    if (rig_only(key)) continue;
    const auto it = h.find(key);
    ASSERT_NE(it, h.end()) << path << ": " << key << " missing from the loaded configuration";
    ASSERT_EQ(it->second, value) << path << ": " << key << " is " << it->second << ", config/gpt.yaml has " << value;
  }
  std::map<std::string, std::string> g(gpt.begin(), gpt.end());
  for (const auto& [key, value] : hil) {
    if (!rig_only(key)) {
      ASSERT_TRUE(g.count(key)) << path << ": " << key << " is not a key of config/gpt.yaml";
    }
  }
  const gpt::config::Config c = gpt::config::load_file(path);
  EXPECT_EQ(c.daemon.backend, "rig") << path;
  EXPECT_FALSE(c.devices.empty()) << path;
}

TEST_P(ShippedHilConfig, WritesEveryKeyGptYamlWrites) {
  const fs::path path = fs::path(kSource) / "config" / GetParam();
  const std::set<std::string> written = written_keys(path);
  for (const auto& [key, value] : flat(YAML::LoadFile(kSource + "/config/gpt.yaml"))) {
    if (rig_only(key)) continue;
    ASSERT_TRUE(written.count(key)) << path.string() << ": " << key
                                    << " is written by config/gpt.yaml but neither by this file nor by a base it "
                                       "names: it takes the built-in default without saying so";
  }
}

INSTANTIATE_TEST_SUITE_P(Config, ShippedHilConfig, ::testing::Values("hil.yaml", "hil-can.yaml"),
                         [](const ::testing::TestParamInfo<const char*>& i) {
                           std::string s = i.param;
                           for (char& ch : s)
                             if (ch == '.' || ch == '-') ch = '_';
                           return s;
                         });

}  // namespace
