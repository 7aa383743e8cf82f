// gpt/gptd/script.hpp — a scenario's operator script (plant terms,
// gpt::plant::ScriptCommand) as OperatorCommands for the one tick
// (gpt/runtime/session.hpp). Setup time only (allocates, throws).
#pragma once

#include <vector>

#include "gpt/plant/scenario.hpp"
#include "gpt/runtime/session.hpp"

namespace gpt::gptd {

/// Sorted by t_s (stable). Sequence numbers are 1, 2, 3, ... in script
/// order. Every operator setting of the table (gpt/core/operator_params.hpp)
/// can be set; every command is checked with core::check_command_fields, so a
/// command the daemon would refuse for its fields is an error naming the
/// script entry. Throws std::invalid_argument.
std::vector<runtime::ScriptEntry> translate_script(const std::vector<plant::ScriptCommand>& script,
                                                   const core::Params& params);

/// The daemon's verdict on one scenario script command, for the scenario
/// loader (gpt::plant::load_scenario): "" or why translate_script refuses it,
/// without the "script[i]" prefix (the loader names the line).
plant::ScriptCheck script_check(const core::Params& params);

}  // namespace gpt::gptd
