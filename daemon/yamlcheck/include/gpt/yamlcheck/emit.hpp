// gpt/yamlcheck/emit.hpp — writing YAML through yaml-cpp's emitter, never by
// joining strings, and the one rule for the text it can carry.
//
// Canonical YAML (config::to_yaml, plant::to_yaml) and the trial YAML of the
// recorder write every value through YAML::Emitter. Text from people (names,
// descriptions, directories, parameter names) goes out as a double-quoted
// scalar with escapes, so no character in it can end the scalar, start a key,
// a comment or a document, and every YAML reader (yaml-cpp here, PyYAML in
// tools/analysis) reads the same string back.
//
// yaml-cpp's emitter replaces what is not Unicode text (invalid or overlong
// UTF-8, surrogates, the noncharacters U+FDD0..U+FDEF and U+xxFFFE/U+xxFFFF)
// by U+FFFD, which would change the value on the way out; text_problem()
// names such text so that the loaders refuse it (Reader::get on a string).
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <string_view>

namespace gpt::yamlcheck {

/// Empty when `s` is text the emitter writes back unchanged (valid UTF-8
/// without noncharacters); otherwise why not, with the byte offset, e.g.
/// "is not valid UTF-8 (byte 0xFF at offset 3)".
std::string text_problem(std::string_view s);

/// Writes `s` as a double-quoted scalar. Control characters are escaped by
/// yaml-cpp; when `s` holds DEL (U+007F) or a Unicode line or paragraph
/// separator (U+2028/U+2029), which YAML readers do not all take as plain
/// characters, every non-ASCII character is escaped too (\x.., \u....), so
/// the output is printable ASCII. Precondition: text_problem(s) is empty.
void emit_text(YAML::Emitter& e, const std::string& s);

/// Writes a parsed node back, keeping what its source said: scalars that were
/// quoted there (tag "!") stay double-quoted (emit_text), plain ones are
/// written plain where yaml-cpp can, and flow collections stay flow. (Emitting
/// a YAML::Node directly would unquote "123" or "true" into a number or a
/// boolean for PyYAML.)
void emit_node(YAML::Emitter& e, const YAML::Node& n);

}  // namespace gpt::yamlcheck
