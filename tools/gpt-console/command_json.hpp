// command_json.hpp — the browser's command JSON → one gpt_dds_Command.
//
// parse_command() is the console's single pre-check of everything that
// arrives on POST /api/command (docs/console.md). It answers only what the
// console itself must know before anything is written to DDS: the body is
// one JSON object of bounded size, every field is known for its kind, has
// the right type and every number is finite and representable. The ranges
// are then judged by the core's own command check for the daemon's profile
// and limits (gpt::dds::precheck_command in Hub::command); the state is the
// daemon's to judge: its CommandAccepted / CommandRejected event is the
// answer relayed to the browser.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "gpt.h"  // gpt_dds_Command, generated from daemon/dds/idl/gpt.idl

namespace gpt::console {

/// Largest body POST /api/command accepts (bytes); larger ones are refused
/// with 413 before parsing.
inline constexpr std::size_t kMaxCommandBody = 4096;

struct CommandParse {
  bool ok = false;
  int http_status = 400;     ///< when !ok: 400 (malformed/invalid) or 413 (too large)
  std::string reason;        ///< when !ok: what is wrong, naming the field
  gpt_dds_Command command{}; ///< when ok: kind and its fields set; sender and seq left for the DDS client
};

/// Strict parse of one command body. Field names and meanings are listed in
/// docs/console.md; e.g. {"kind":"start","subject":3,"percent_bl":40,"baseline_N":140}.
CommandParse parse_command(std::string_view body);

}  // namespace gpt::console
