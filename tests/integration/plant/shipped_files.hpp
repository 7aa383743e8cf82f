// shipped_files.hpp — the tree's shipped configurations and scenarios, by
// name, for the closed-loop tests (the test target defines GPT_SOURCE_DIR).
#pragma once

#include <string>

#include "gpt/config/config.hpp"
#include "gpt/core/params.hpp"
#include "gpt/plant/scenario.hpp"

namespace gpt::plant::test {

/// A path inside the source tree.
inline std::string source_path(const std::string& rel) { return std::string(GPT_SOURCE_DIR) + "/" + rel; }
/// The parameters of config/<file>, loaded as gptd loads them (base: chains included).
inline core::Params config_params(const char* file) {
  return config::load_file(source_path(std::string("config/") + file)).params;
}
/// config/scenarios/<file>.
inline Scenario shipped_scenario(const char* file) {
  return load_scenario(source_path(std::string("config/scenarios/") + file));
}

}  // namespace gpt::plant::test
