// gpt/gptd/dds_module.hpp — finding and loading gptd's DDS module
// (gpt/dds/daemon_module.hpp) when DDS is on.
#pragma once

#include <string>

#include "gpt/dds/daemon_module.hpp"

namespace gpt::gptd {

/// Loads the module and returns its entry point, or null with `error` saying
/// which files were tried and why each failed. It is looked for relative to
/// the directory of the running gptd: first where the install puts it
/// (GPT_DDS_MODULE_FROM_BIN), then in the build tree (../lib/gptd). It stays
/// loaded until the process exits, as its code runs the DDS threads.
gpt::dds::DaemonModuleOpen load_dds_module(std::string& error);

}  // namespace gpt::gptd
