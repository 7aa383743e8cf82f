// Text rule and emitter helpers (see gpt/yamlcheck/emit.hpp).
#include "gpt/yamlcheck/emit.hpp"

#include <cstdint>
#include <cstdio>

namespace gpt::yamlcheck {

namespace {

std::string at(const char* what, unsigned byte, std::size_t offset) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s (byte 0x%02X at offset %zu)", what, byte, offset);
  return buf;
}

}  // namespace

std::string text_problem(std::string_view s) {
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  const std::size_t n = s.size();
  std::size_t i = 0;
  while (i < n) {
    const unsigned b = p[i];
    if (b < 0x80) {
      ++i;
      continue;
    }
    int len = 0;
    std::uint32_t cp = 0;
    if (b >= 0xC2 && b <= 0xDF) len = 2, cp = b & 0x1F;
    else if (b >= 0xE0 && b <= 0xEF) len = 3, cp = b & 0x0F;
    else if (b >= 0xF0 && b <= 0xF4) len = 4, cp = b & 0x07;
    else return at("is not valid UTF-8", b, i);  // continuation byte, C0/C1 (overlong) or F5..FF
    if (i + static_cast<std::size_t>(len) > n) return at("is not valid UTF-8: truncated sequence", b, i);
    for (int k = 1; k < len; ++k) {
      const unsigned c = p[i + static_cast<std::size_t>(k)];
      if ((c & 0xC0) != 0x80) return at("is not valid UTF-8", c, i + static_cast<std::size_t>(k));
      cp = (cp << 6) | (c & 0x3F);
    }
    const bool overlong = (len == 3 && cp < 0x800) || (len == 4 && cp < 0x10000);
    if (overlong) return at("is not valid UTF-8: overlong sequence", b, i);
    if (cp > 0x10FFFF) return at("is not valid UTF-8: beyond U+10FFFF", b, i);
    if (cp >= 0xD800 && cp <= 0xDFFF) return at("is not valid UTF-8: a UTF-16 surrogate", b, i);
    if ((cp >= 0xFDD0 && cp <= 0xFDEF) || (cp & 0xFFFE) == 0xFFFE) {
      char buf[48];
      std::snprintf(buf, sizeof buf, "holds the noncharacter U+%04X", static_cast<unsigned>(cp));
      return at(buf, b, i);
    }
    i += static_cast<std::size_t>(len);
  }
  return {};
}

namespace {
/// yaml-cpp writes DEL, U+2028 and U+2029 raw inside double quotes unless it
/// escapes everything beyond ASCII; read back, such a scalar would then be
/// written with escapes. A plain scalar with a control character (a lone
/// carriage return, which yaml-cpp's scanner does not take for a line break)
/// is written plain and read back as a different text. These texts always go
/// out quoted, with escapes.
bool needs_escapes(const std::string& s) {
  for (const char c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || c == '\x7f') return true;
  }
  return s.find("\xe2\x80\xa8") != std::string::npos || s.find("\xe2\x80\xa9") != std::string::npos;
}
}  // namespace

void emit_text(YAML::Emitter& e, const std::string& s) {
  e << YAML::DoubleQuoted;
  if (needs_escapes(s)) e << YAML::EscapeNonAscii;
  e << s;
}

void emit_node(YAML::Emitter& e, const YAML::Node& n) {
  // An explicit tag of the source (e.g. !!str) goes out as it came in.
  const std::string& tag = n.Tag();
  if (!tag.empty() && tag != "?" && tag != "!") e << YAML::VerbatimTag(tag);
  switch (n.Type()) {
    case YAML::NodeType::Map:
      if (n.Style() == YAML::EmitterStyle::Flow) e << YAML::Flow;
      e << YAML::BeginMap;
      for (const auto& kv : n) {
        e << YAML::Key;
        emit_node(e, kv.first);
        e << YAML::Value;
        emit_node(e, kv.second);
      }
      e << YAML::EndMap;
      break;
    case YAML::NodeType::Sequence:
      if (n.Style() == YAML::EmitterStyle::Flow) e << YAML::Flow;
      e << YAML::BeginSeq;
      for (const auto& v : n) emit_node(e, v);
      e << YAML::EndSeq;
      break;
    case YAML::NodeType::Scalar:
      // A quoted scalar of the source (tag "!"), and a plain one that must be
      // quoted with escapes, take the same path: the canonical YAML of the
      // canonical YAML is the same text.
      if (tag == "!" || needs_escapes(n.Scalar())) emit_text(e, n.Scalar());
      else e << n.Scalar();
      break;
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      e << YAML::Null;
      break;
  }
}

}  // namespace gpt::yamlcheck
