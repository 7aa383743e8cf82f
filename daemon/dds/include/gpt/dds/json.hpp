// gpt/dds/json.hpp — the daemon's DDS samples as JSON (nlohmann-json), for
// the clients: gptctl --json prints them, gpt-console serves them. One
// place names the fields; a non-finite number becomes null (JSON has no NaN).
#pragma once

#include <nlohmann/json.hpp>

#include "gpt.h"

namespace gpt::dds {

// Each is instantiated for nlohmann::json (keys sorted) and
// nlohmann::ordered_json (keys in the order written here, as gptctl prints).

/// Status: daemon identity, state, faults, trial, rates, counters, recording error.
template <class Json = nlohmann::json>
Json status_json(const gpt_dds_Status& s);
/// One event as the daemon published it (kind, command and reason in words).
template <class Json = nlohmann::json>
Json event_json(const gpt_dds_Event& e);
/// Fault bits in words (the core's fault table, gpt/core/types.hpp); [] for 0.
template <class Json = nlohmann::json>
Json fault_words_json(std::uint32_t bits);

}  // namespace gpt::dds
