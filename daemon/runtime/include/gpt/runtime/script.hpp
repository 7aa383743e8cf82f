// gpt/runtime/script.hpp — the scenario's operator script (plant terms,
// gpt::plant::ScriptCommand) translated into OperatorCommands for the
// control thread. Setup time only (allocates, throws).
#pragma once

#include <vector>

#include "gpt/plant/scenario.hpp"
#include "gpt/runtime/control_loop.hpp"

namespace gpt::runtime {

/// Sorted by t_s (stable). Sequence numbers are 1, 2, 3, ... in script order.
/// Throws std::invalid_argument for a `set` command whose param is unknown
/// or for a haptic element beyond 3 (the scenario loader should already have
/// rejected both). Start: haptic, stiffness_N_m, damping_Ns_m are copied.
std::vector<ScriptEntry> translate_script(const std::vector<plant::ScriptCommand>& script);

}  // namespace gpt::runtime
