// Strict input shared by every loader (gpt/yamlcheck): repeated keys, files
// that are not regular files, unreadable files, deep nesting, a second
// document.
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "gpt/config/config.hpp"
#include "gpt/yamlcheck/reader.hpp"

namespace fs = std::filesystem;
using gpt::yamlcheck::ErrorList;
using gpt::yamlcheck::LoadError;

namespace {

std::string config_errors(const std::string& text) {
  try {
    (void)gpt::config::load_string(text, "site.yaml");
  } catch (const LoadError& e) {
    return e.what();
  }
  return "";
}

std::string parse_errors(const std::string& path) {
  ErrorList errs;
  (void)gpt::yamlcheck::parse_file(path, errs);
  return errs.str();
}

}  // namespace

TEST(StrictInput, ARepeatedSectionIsAnErrorNamingBothLines) {
  // A site appends a section that is already there: the later value must
  // not be silently dropped (the first 140 N limit would stay in force).
  const std::string text = "supervisor:\n  max_force_N: 140\ndaemon:\n  cpu: -1\nsupervisor: {max_force_N: 70}\n";
  const std::string e = config_errors(text);
  EXPECT_NE(e.find("site.yaml:5:1: supervisor: duplicate key (first at line 1, column 1)"), std::string::npos) << e;
}

TEST(StrictInput, ARepeatedKeyInsideASectionIsAnError) {
  const std::string e = config_errors("supervisor:\n  max_force_N: 140\n  max_force_N: 70\n");
  EXPECT_NE(e.find("site.yaml:3:3: supervisor.max_force_N: duplicate key (first at line 2, column 3)"),
            std::string::npos)
      << e;
}

TEST(StrictInput, RepeatedKeysInsideSequencesAreFound) {
  ErrorList errs;
  (void)gpt::yamlcheck::parse_string("script:\n  - {at_s: 1, command: start}\n  - {at_s: 2, at_s: 3}\n", "s.yaml",
                                     errs);
  EXPECT_NE(errs.str().find("s.yaml:3:15: script[1].at_s: duplicate key (first at line 3, column 6)"),
            std::string::npos)
      << errs.str();
}

// YAML::Load reads a file's first document and drops the rest: a site that
// appended a second document got "configuration ok" and the limit of the
// first. Every loader reads one document; a second one with content is an
// error at its first key. Document markers alone are fine.
TEST(StrictInput, ASecondYamlDocumentIsAnError) {
  for (const char* marker : {"---", "..."}) {
    const std::string e =
        config_errors(std::string("brake:\n  ramp_time_s: 0.06\n") + marker + "\nsupervisor:\n  max_force_N: 70\n");
    EXPECT_NE(e.find("site.yaml:4:1: a second YAML document (after '---' or '...'): a file holds one document, and "
                     "this one would be ignored"),
              std::string::npos)
        << marker << ": " << e;
  }
  EXPECT_NE(config_errors("---\n---\nbrake:\n  ramp_time_s: 0.07\n").find("site.yaml:3:1: a second YAML document"),
            std::string::npos)
      << "an empty first document does not hide the second";
  EXPECT_EQ(config_errors("---\nbrake:\n  ramp_time_s: 0.06\n...\n"), "");
  EXPECT_EQ(config_errors("brake:\n  ramp_time_s: 0.06\n---\n"), "");
  ErrorList errs;
  (void)gpt::yamlcheck::parse_string("name: a\nend_time_s: 5\n---\nend_time_s: 9\n", "s.yaml", errs);
  EXPECT_NE(errs.str().find("s.yaml:4:1: a second YAML document"), std::string::npos) << errs.str();
}

// A stray flow indicator after a document marker: yaml-cpp's parser returns
// empty documents without end, and reading them all grew without bound
// (fuzz_config and fuzz_scenario: out of memory on ",", "!.r_0,"). The walk
// stops after a bounded number of documents, with an error.
TEST(StrictInput, AStrayCommaAfterADocumentMarkerEndsInAnError) {
  for (const char* text : {",\n---\n", "brake:\n  ramp_time_s: 0.06\n---\n,\n", "!.r_0,\n...\n"}) {
    const std::string e = config_errors(text);
    EXPECT_NE(e.find("site.yaml: more than 64 YAML documents, or a stray ','"), std::string::npos) << text << ": " << e;
  }
}

// An alias repeats its anchor's node: aliases of aliases expand a short text
// exponentially, an alias inside its own anchor is a cycle; the walk that
// checks the keys went on until memory ran out (fuzz_config: 1.6 GB from 98
// bytes). The walk is bounded by the text's size, with one message.
TEST(StrictInput, AliasesThatExpandBeyondTheTextAreRefused) {
  ErrorList laughs;
  (void)gpt::yamlcheck::parse_string(
      "a: &a [x, x]\nb: &b [*a, *a]\nc: &c [*b, *b]\nd: &d [*c, *c]\ne: &e [*d, *d]\nf: &f [*e, *e]\n", "s.yaml",
      laughs);
  EXPECT_NE(laughs.str().find("the document expands to more nodes than its text has bytes"), std::string::npos)
      << laughs.str();
  ErrorList cycle;
  (void)gpt::yamlcheck::parse_string("a: &a {b: *a, c: *a, d: [*a, *a]}\n", "s.yaml", cycle);
  EXPECT_FALSE(cycle.empty());
  EXPECT_LE(cycle.issues().size(), 2u) << cycle.str();
  ErrorList plain;
  (void)gpt::yamlcheck::parse_string("a: &x [1, 2]\nb: *x\n", "s.yaml", plain);
  EXPECT_TRUE(plain.empty()) << plain.str();
}

TEST(StrictInput, DistinctKeysStillLoad) { EXPECT_EQ(config_errors("supervisor:\n  max_force_N: 100\n"), ""); }

TEST(StrictInput, ADirectoryIsNotReadAsAFile) {
  const std::string e = parse_errors(fs::temp_directory_path().string());
  EXPECT_NE(e.find("is a directory"), std::string::npos) << e;
}

TEST(StrictInput, AFifoIsRefusedInsteadOfBlocking) {
  const fs::path p = fs::temp_directory_path() / ("gpt-fifo-" + std::to_string(::getpid()));
  fs::remove(p);
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0) << std::strerror(errno);
  const std::string e = parse_errors(p.string());  // would block forever on open() without the check
  fs::remove(p);
  EXPECT_NE(e.find("not a regular file"), std::string::npos) << e;
}

TEST(StrictInput, AMissingFileSaysWhy) {
  const std::string e = parse_errors("/nonexistent/gpt.yaml");
  EXPECT_NE(e.find(std::string("cannot open file: ") + std::strerror(ENOENT)), std::string::npos) << e;
}

TEST(StrictInput, DeepNestingIsNamed) {
  std::string text = "a: ";
  for (int i = 0; i < 100; ++i) text += "[";
  for (int i = 0; i < 100; ++i) text += "]";
  text += "\n";
  ErrorList errs;
  (void)gpt::yamlcheck::parse_string(text, "deep.yaml", errs);
  EXPECT_NE(errs.str().find("nested deeper than"), std::string::npos) << errs.str();
}

TEST(StrictInput, GainsHaveUpperBounds) {
  // eqs. 2.3.4 and 2.3.5: a finite configuration must not overflow the laws.
  for (const char* key :
       {"force_display:\n  reel_kp_1_s2: 1e308\n", "force_display:\n  reel_kd_1_s: 1e308\n", "ident:\n  kp_1_s2: 1e308\n",
        "ident:\n  kd_1_s: 1e308\n", "ident:\n  gamma_J: 1e308\n", "ident:\n  gamma_b: 1e308\n"}) {
    const std::string e = config_errors(key);
    EXPECT_NE(e.find("site.yaml:2:"), std::string::npos) << key << ": " << e;
  }
  EXPECT_EQ(config_errors("force_display:\n  reel_kp_1_s2: 400\n  reel_kd_1_s: 40\n"), "");
}
