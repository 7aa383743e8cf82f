// gpt/config/config.hpp — the device profile, controller parameters and
// daemon settings loaded from YAML (yaml-cpp), validated strictly. The
// parameters are read and written through the core's field list
// (gpt/core/params_fields.hpp): one key, bound and unit per field.
//
// Every key is optional and defaults to the embedded seed values
// (gpt::core::Params{} and DaemonConfig{}); config/gpt.yaml ships the same
// values explicitly. Unknown keys, wrong types, out-of-range values and
// inconsistent combinations are errors naming file, line, column and key
// path; load_* throws yamlcheck::LoadError carrying all of them, and never
// returns a partially applied Config.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "gpt/core/params.hpp"

namespace gpt::config {

/// Runtime settings of the daemon itself (not the control law).
struct DaemonConfig {
  int rt_priority = 80;            ///< SCHED_FIFO priority of the control thread (1..99)
  bool lock_memory = true;         ///< mlockall(MCL_CURRENT|MCL_FUTURE)
  int cpu = -1;                    ///< pin the control thread to this CPU; -1: no pinning
  double telemetry_rate_Hz = 100;  ///< telemetry decimation (DDS, status line)
  double stats_window_s = 1.0;     ///< loop statistics window
  std::string backend = "sim";     ///< sim (the virtual plant) or rig (the `devices:` section)
  std::string record_dir;          ///< default recording directory ("" = no recording)
  double record_min_free_min = 10; ///< minutes of recording the directory must have room for at start-up (0 = no check)
};

struct Config {
  core::Params params;
  DaemonConfig daemon;
  /// `devices:` — one mapping per device component, validated by that
  /// device's own loader (gptd's device factory), which reports file:line:col.
  std::vector<YAML::Node> devices;
  std::string source = "<embedded defaults>";  ///< file it came from
};

/// The embedded defaults (seed values).
Config defaults();
/// Load and validate. Throws yamlcheck::LoadError listing every problem.
/// A file may name `base: FILE` (relative to itself): FILE is loaded first
/// and the file's keys apply over it (a `devices:` list replaces the
/// base's); chains up to 8 files; a loop is an error naming the chain; each
/// error names the file that holds the bad key (docs/daemon.md
/// "Configuration files").
Config load_file(const std::string& path);
/// As load_file, for text; text cannot name a base.
Config load_string(const std::string& text, const std::string& display_name);
/// Canonical YAML of every value (for recordings and the digest), written by
/// yaml-cpp's emitter: record_dir double-quoted with escapes, devices as
/// loaded (yamlcheck::emit_node). load_string(to_yaml(c)) gives c's values
/// back and the same bytes again.
std::string to_yaml(const Config& c);
/// FNV-1a 64-bit of to_yaml(c), as 16 hex digits (configuration digest).
std::string digest(const Config& c);

}  // namespace gpt::config
