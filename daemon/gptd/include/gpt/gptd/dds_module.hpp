// gpt/gptd/dds_module.hpp — finding and loading gptd's DDS module
// (gpt/dds/daemon_module.hpp) when DDS is on.
#pragma once

#include <string>
#include <vector>

#include "gpt/dds/daemon_module.hpp"

namespace gpt::gptd {

/// Where the module is looked for, in order: beside the installed layout
/// (GPT_DDS_MODULE_FROM_BIN relative to the gptd binary's directory), then
/// the build tree's (../lib/gptd). `exe_dir`: the directory of gptd.
std::vector<std::string> dds_module_candidates(const std::string& exe_dir);

/// The directory of the running binary (/proc/self/exe), "" if unknown.
std::string exe_directory();

/// Loads the module (once; it stays loaded until the process exits, as its
/// code runs the DDS threads) and returns its entry point, or null with
/// `error` saying which files were tried and why each failed.
gpt::dds::DaemonModuleOpen load_dds_module(std::string& error, std::string* loaded_from = nullptr);

}  // namespace gpt::gptd
