// Fuzz target: the scenario loader (gpt::plant::load_scenario_string) with
// the daemon's own script check (gpt::gptd::script_check), as gptd loads a
// scenario. Any input must end in a Scenario or a yamlcheck::LoadError; a
// loaded scenario's script must translate (the check said so) and its
// canonical YAML must load again and give the same canonical YAML byte for
// byte.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "gpt/core/params.hpp"
#include "gpt/gptd/script.hpp"
#include "gpt/plant/scenario.hpp"
#include "gpt/yamlcheck/reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const gpt::core::Params params{};
  static const gpt::plant::ScriptCheck check = gpt::gptd::script_check(params);
  const std::string text(reinterpret_cast<const char*>(data), size);
  gpt::plant::Scenario sc;
  try {
    sc = gpt::plant::load_scenario_string(text, "fuzz.yaml", check);
  } catch (const gpt::yamlcheck::LoadError&) {
    return 0;
  }
  (void)gpt::gptd::translate_script(sc.script, params);  // must not throw: the check passed
  const std::string canonical = gpt::plant::to_yaml(sc);
  const gpt::plant::Scenario again = gpt::plant::load_scenario_string(canonical, "canonical.yaml", check);
  if (gpt::plant::to_yaml(again) != canonical) std::abort();
  return 0;
}
