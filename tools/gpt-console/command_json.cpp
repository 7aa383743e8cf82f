// command_json.cpp — gpt::console::parse_command (see command_json.hpp).
#include "command_json.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <set>
#include <vector>

#include <nlohmann/json.hpp>

#include "gpt/core/types.hpp"
#include "gpt/dds/names.hpp"

namespace gpt::console {

namespace {

using nlohmann::json;

/// A field name as it may be echoed in an error (bounded, printable).
std::string shown(std::string_view name) {
  std::string s;
  for (const char c : name.substr(0, 40)) s += (c >= 0x20 && c < 0x7f) ? c : '?';
  if (name.size() > 40) s += "...";
  return s;
}

CommandParse fail(std::string reason, int status = 400) {
  CommandParse r;
  r.ok = false;
  r.http_status = status;
  r.reason = std::move(reason);
  return r;
}

struct KindInfo {
  const char* name;
  core::CommandKind kind;
  std::vector<std::string_view> fields;  ///< allowed besides "kind"
};

const std::vector<KindInfo>& kinds() {
  static const std::vector<KindInfo> k = {
      {"start", core::CommandKind::kStart,
       {"subject", "force_N", "percent_bl", "baseline_N", "haptic", "stiffness_N_m", "damping_Ns_m"}},
      {"stop", core::CommandKind::kStop, {}},
      {"reel", core::CommandKind::kReel, {}},
      {"manual_reel_start", core::CommandKind::kManualReelStart, {}},
      {"manual_reel_stop", core::CommandKind::kManualReelStop, {}},
      {"set", core::CommandKind::kSetParam, {"param", "value"}},
  };
  return k;
}

std::string kind_list() {
  std::string s;
  for (const auto& k : kinds()) s += (s.empty() ? "" : ", ") + std::string(k.name);
  return s;
}

/// A finite JSON number (integer or real) as double, or an error.
std::optional<double> number(const json& o, const char* field, std::string& err) {
  const json& v = o.at(field);
  if (!v.is_number()) {
    err = std::string("field '") + field + "' must be a number, not " + v.type_name();
    return std::nullopt;
  }
  const double d = v.get<double>();
  if (!std::isfinite(d)) {
    err = std::string("field '") + field + "' must be a finite number";
    return std::nullopt;
  }
  return d;
}

}  // namespace

CommandParse parse_command(std::string_view body) {
  if (body.size() > kMaxCommandBody)
    return fail("body of " + std::to_string(body.size()) + " bytes is larger than " + std::to_string(kMaxCommandBody),
                413);
  if (body.empty()) return fail("empty body: expected one JSON object such as {\"kind\":\"stop\"}");

  // Duplicate keys are an error (nlohmann keeps the last one silently).
  std::vector<std::set<std::string>> keys;
  std::string dup;
  const json::parser_callback_t cb = [&](int, json::parse_event_t ev, json& parsed) {
    if (ev == json::parse_event_t::object_start) keys.emplace_back();
    if (ev == json::parse_event_t::object_end && !keys.empty()) keys.pop_back();
    if (ev == json::parse_event_t::key && !keys.empty() && dup.empty()) {
      const auto& k = parsed.get_ref<const std::string&>();
      if (!keys.back().insert(k).second) dup = k;
    }
    return true;
  };
  json o;
  try {
    o = json::parse(body.begin(), body.end(), cb, /*allow_exceptions=*/true, /*ignore_comments=*/false);
  } catch (const json::exception& e) {
    // e.what() names the position ("parse error at line 1, column 6: ..."),
    // or "number overflow" for a number beyond double (1e999).
    std::string w = e.what();
    if (const auto p = w.find("] "); p != std::string::npos) w = w.substr(p + 2);
    std::string printable;  // the message quotes the input: keep it ASCII
    for (const char ch : w) printable += (ch >= 0x20 && ch < 0x7f) ? ch : '?';
    return fail("malformed JSON: " + printable);
  }
  if (!dup.empty()) return fail("field '" + shown(dup) + "' appears twice");
  if (!o.is_object()) return fail(std::string("body must be a JSON object, not ") + o.type_name());
  if (!o.contains("kind")) return fail("field 'kind' is missing (one of " + kind_list() + ")");
  if (!o["kind"].is_string()) return fail(std::string("field 'kind' must be a string, not ") + o["kind"].type_name());

  const auto& kind_s = o["kind"].get_ref<const std::string&>();
  const KindInfo* info = nullptr;
  for (const auto& k : kinds())
    if (kind_s == k.name) info = &k;
  if (info == nullptr) return fail("unknown kind '" + shown(kind_s) + "' (one of " + kind_list() + ")");

  for (const auto& [name, value] : o.items()) {
    if (name == "kind") continue;
    bool known = false;
    for (const auto f : info->fields) known |= name == f;
    if (!known) return fail("unknown field '" + shown(name) + "' for kind '" + info->name + "'");
  }

  CommandParse r;
  gpt_dds_Command& c = r.command;
  c = gpt_dds_Command{};
  c.kind = static_cast<std::uint8_t>(info->kind);
  std::string err;

  if (info->kind == core::CommandKind::kStart) {
    if (!o.contains("subject")) return fail("field 'subject' is missing (kind 'start')");
    const json& s = o["subject"];
    if (!s.is_number_integer()) return fail(std::string("field 'subject' must be an integer, not ") +
                                            (s.is_number() ? "a number with a fraction or exponent" : s.type_name()));
    if (s.is_number_unsigned() ? s.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max())
                               : (s.get<std::int64_t>() < std::numeric_limits<std::int32_t>::min() ||
                                  s.get<std::int64_t>() > std::numeric_limits<std::int32_t>::max()))
      return fail("field 'subject' does not fit a 32-bit integer");
    c.subject = static_cast<std::int32_t>(s.get<std::int64_t>());

    const bool has_f = o.contains("force_N"), has_p = o.contains("percent_bl"), has_b = o.contains("baseline_N");
    if (has_f && (has_p || has_b)) return fail("give either 'force_N' or 'percent_bl' with 'baseline_N', not both");
    if (has_f) {
      const auto f = number(o, "force_N", err);
      if (!f) return fail(err);
      c.force_N = *f;
    } else if (has_p && has_b) {
      const auto p = number(o, "percent_bl", err);
      if (!p) return fail(err);
      const auto b = number(o, "baseline_N", err);
      if (!b) return fail(err);
      // Table 3.1: resistance force = % of the baseline force × baseline.
      c.force_N = *p / 100.0 * *b;
      if (!std::isfinite(c.force_N)) return fail("percent_bl × baseline_N / 100 is not a finite number");
    } else if (has_p || has_b) {
      return fail(has_p ? "field 'baseline_N' is missing (needed with 'percent_bl')"
                        : "field 'percent_bl' is missing (needed with 'baseline_N')");
    } else {
      return fail("kind 'start' needs 'force_N', or 'percent_bl' with 'baseline_N'");
    }

    // Force-display profile (thesis §2.5): haptic element of the Start;
    // numbering of core::HapticKind / gpt.idl Command.haptic.
    if (o.contains("haptic")) {
      const json& h = o["haptic"];
      if (!h.is_string()) return fail(std::string("field 'haptic' must be a string, not ") + h.type_name());
      const auto& hs = h.get_ref<const std::string&>();
      if (hs == "free_space") c.haptic = static_cast<std::uint8_t>(core::HapticKind::kFreeSpace);
      else if (hs == "constant_force") c.haptic = static_cast<std::uint8_t>(core::HapticKind::kConstantForce);
      else if (hs == "spring") c.haptic = static_cast<std::uint8_t>(core::HapticKind::kSpring);
      else if (hs == "damper") c.haptic = static_cast<std::uint8_t>(core::HapticKind::kDamper);
      else return fail("unknown haptic '" + shown(hs) + "' (one of free_space, constant_force, spring, damper)");
    }
    if (o.contains("stiffness_N_m")) {
      const auto k = number(o, "stiffness_N_m", err);
      if (!k) return fail(err);
      c.stiffness_N_m = *k;
    }
    if (o.contains("damping_Ns_m")) {
      const auto d = number(o, "damping_Ns_m", err);
      if (!d) return fail(err);
      c.damping_Ns_m = *d;
    }
  } else if (info->kind == core::CommandKind::kSetParam) {
    if (!o.contains("param")) return fail("field 'param' is missing (kind 'set')");
    if (!o["param"].is_string()) return fail(std::string("field 'param' must be a string, not ") + o["param"].type_name());
    const auto& key = o["param"].get_ref<const std::string&>();
    const auto id = gpt::dds::param_from_key(key);
    if (!id) {
      std::string keys_s;  // the keys of gpt::dds::param_from_key, in number order
      for (unsigned p = 1; p < 256; ++p)
        if (const char* n = gpt::dds::param_name(static_cast<std::uint8_t>(p)); std::strcmp(n, "?") != 0)
          keys_s += (keys_s.empty() ? "" : ", ") + std::string(n);
      return fail("unknown param '" + shown(key) + "' (one of " + keys_s + ")");
    }
    c.param = *id;
    if (!o.contains("value")) return fail("field 'value' is missing (kind 'set')");
    const auto v = number(o, "value", err);
    if (!v) return fail(err);
    c.value = *v;
  }
  r.ok = true;
  r.http_status = 200;
  return r;
}

}  // namespace gpt::console
