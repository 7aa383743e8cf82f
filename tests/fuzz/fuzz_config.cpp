// Fuzz target: the configuration loader (gpt::config::load_string) and its
// canonical YAML. Any input must end in a Config or a yamlcheck::LoadError;
// every other exception, crash, leak or undefined behaviour is a finding.
// A loaded Config must survive its own canonical YAML (to_yaml → load_string
// gives the same canonical YAML byte for byte, hence the same digest).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "gpt/config/config.hpp"
#include "gpt/yamlcheck/reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  gpt::config::Config cfg;
  try {
    cfg = gpt::config::load_string(text, "fuzz.yaml");
  } catch (const gpt::yamlcheck::LoadError&) {
    return 0;
  }
  const std::string canonical = gpt::config::to_yaml(cfg);
  const gpt::config::Config again = gpt::config::load_string(canonical, "canonical.yaml");
  if (gpt::config::to_yaml(again) != canonical) std::abort();
  if (gpt::config::digest(again) != gpt::config::digest(cfg)) std::abort();
  return 0;
}
