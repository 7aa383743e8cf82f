// Hostile text for the canonical-YAML round-trip tests: a fixed list of text
// meant to break YAML (quotes, breaks, document markers, flow syntax, tags,
// controls, Unicode line separators, scalars that read as other types, a very
// long line) and a rapidcheck generator of random text built from it.
//
// A test adds the injections aimed at its own file (text that, emitted
// naively, would forge keys of that file) with hostile_yaml_texts(extra),
// and checks with yaml_top_keys that the emitted file has no forged key.
#pragma once

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <set>
#include <string>
#include <vector>

namespace gpt::test {

/// Text a person might type into a name or a path, and text meant to break
/// YAML, followed by `extra` (the caller's file-specific injections).
inline std::vector<std::string> hostile_yaml_texts(const std::vector<std::string>& extra = {}) {
  std::vector<std::string> v{
      "plain",
      "with \"double\" and 'single' quotes",
      "back\\slash\\",
      "line\nbreak\n",
      "cr\r\nlf",
      "key: value",
      "# not a comment",
      "tail # comment?",
      "---",
      "...",
      "--- !!str\n...",
      "\ttab\tinside",
      "  leading spaces",
      "  leading and trailing spaces  ",
      std::string("nul\0inside", 10),
      "\x01\x02\x1b[31mred\x1b[0m\x7f",
      "caf\xc3\xa9 \xe2\x88\x86 \xf0\x9f\x98\x80",
      "line\xe2\x80\xa8separator\xe2\x80\xa9para",
      "\xc2\x85\xc2\xa0\xef\xbb\xbf",
      "\xc2\x85 next line, \xc2\xa0 nbsp, \xef\xbb\xbf bom",
      "&anchor *alias !tag %directive @at `tick`",
      "[flow, seq]",
      "{flow: map}",
      "- item",
      "? complex key",
      "|\n  literal",
      "> folded",
      "123",
      "0x1F",
      "true",
      "null",
      "~",
      "",
      std::string(100000, 'x') + "\n" + std::string(1000, '"'),
      std::string(100000, 'y') + "\n" + std::string(1000, '\\'),
  };
  v.insert(v.end(), extra.begin(), extra.end());
  return v;
}

/// One Unicode scalar value (no surrogate, no noncharacter) as UTF-8.
inline rc::Gen<std::string> unicode_char() {
  return rc::gen::map(rc::gen::inRange<std::uint32_t>(0, 0x110000), [](std::uint32_t cp) {
    if ((cp >= 0xD800 && cp <= 0xDFFF) || (cp >= 0xFDD0 && cp <= 0xFDEF) || (cp & 0xFFFE) == 0xFFFE) cp = 0xFFFD;
    std::string u;
    if (cp < 0x80) {
      u += static_cast<char>(cp);
    } else if (cp < 0x800) {
      u += static_cast<char>(0xC0 | (cp >> 6));
      u += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      u += static_cast<char>(0xE0 | (cp >> 12));
      u += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      u += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      u += static_cast<char>(0xF0 | (cp >> 18));
      u += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      u += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      u += static_cast<char>(0x80 | (cp & 0x3F));
    }
    return u;
  });
}

/// Random text: pieces of `fragments` (each cut to 300 bytes), YAML's
/// syntax characters, ASCII (controls included), any Unicode character, and
/// now and then arbitrary bytes (mostly not UTF-8).
inline rc::Gen<std::string> hostile_text(const std::vector<std::string>& fragments) {
  return rc::gen::map(
      rc::gen::container<std::vector<std::string>>(rc::gen::oneOf(
          rc::gen::elementOf(fragments),
          rc::gen::elementOf(std::vector<std::string>{": ", "#", "\n", "\"", "\\", "'", " ", "\t", "-", "---\n",
                                                      "...\n", "{", "}", "[", "]", ",", "\xc3\xa9", "\xe2\x80\xa8",
                                                      "\xe2\x80\xa9", "\x7f", std::string(1, '\0')}),
          rc::gen::container<std::string>(rc::gen::inRange<char>(0, 127)), unicode_char(), unicode_char(),
          unicode_char(),
          rc::gen::weightedOneOf<std::string>(
              {{9, rc::gen::just(std::string())}, {1, rc::gen::container<std::string>(rc::gen::arbitrary<char>())}}))),
      [](const std::vector<std::string>& parts) {
        std::string s;
        for (const auto& p : parts) s += p.substr(0, 300);
        return s;
      });
}

/// The top-level keys of a YAML document (a failure if it is not a map).
inline std::set<std::string> yaml_top_keys(const std::string& yaml) {
  std::set<std::string> keys;
  const YAML::Node n = YAML::Load(yaml);
  EXPECT_TRUE(n.IsMap());
  for (const auto& kv : n) keys.insert(kv.first.as<std::string>());
  return keys;
}

}  // namespace gpt::test
