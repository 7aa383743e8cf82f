// The strict YAML reader shared by every loader.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "gpt/yamlcheck/reader.hpp"

namespace {

using namespace gpt::yamlcheck;

TEST(YamlCheck, RequiredKeyMissingNamesParentLocation) {
  ErrorList errs;
  YAML::Node n = parse_string("a:\n  b: 1\n", "f.yaml", errs);
  Reader top(n, "f.yaml", "", errs);
  Reader a = top.child("a");
  double x = 0;
  EXPECT_FALSE(a.get("c", x));
  ASSERT_EQ(errs.issues().size(), 1u);
  EXPECT_EQ(errs.issues()[0].path, "a.c");
  EXPECT_EQ(errs.issues()[0].message, "required key is missing");
  EXPECT_EQ(errs.issues()[0].line, 2);
}

TEST(YamlCheck, SequenceElementsHaveIndexedPaths) {
  ErrorList errs;
  YAML::Node n = parse_string("s:\n  - {t_s: 1}\n  - {t_s: x}\n", "f.yaml", errs);
  Reader top(n, "f.yaml", "", errs);
  auto items = top.sequence("s");
  ASSERT_EQ(items.size(), 2u);
  double t = 0;
  EXPECT_TRUE(items[0].get("t_s", t));
  EXPECT_FALSE(items[1].get("t_s", t));
  ASSERT_EQ(errs.issues().size(), 1u);
  EXPECT_EQ(errs.issues()[0].path, "s[1].t_s");
  EXPECT_EQ(errs.issues()[0].line, 3);
}

TEST(YamlCheck, OpenAndClosedRanges) {
  ErrorList errs;
  YAML::Node n = parse_string("a: 0\nb: 0\n", "f.yaml", errs);
  Reader top(n, "f.yaml", "", errs);
  double a = 5, b = 5;
  EXPECT_TRUE(top.get("a", a, at_least(0)));
  EXPECT_FALSE(top.get("b", b, above(0)));
  EXPECT_DOUBLE_EQ(a, 0);
  EXPECT_DOUBLE_EQ(b, 5);  // untouched on error
}

TEST(YamlCheck, BoolsAndStrings) {
  ErrorList errs;
  YAML::Node n = parse_string("a: true\nb: maybe\nc: [1]\n", "f.yaml", errs);
  Reader top(n, "f.yaml", "", errs);
  bool a = false, b = false;
  std::string c;
  EXPECT_TRUE(top.get("a", a));
  EXPECT_TRUE(a);
  EXPECT_FALSE(top.get("b", b));
  EXPECT_FALSE(top.get("c", c));
  EXPECT_EQ(errs.issues().size(), 2u);
}

TEST(YamlCheck, TopLevelMustBeMapping) {
  ErrorList errs;
  (void)parse_string("- 1\n- 2\n", "f.yaml", errs);
  ASSERT_EQ(errs.issues().size(), 1u);
  EXPECT_NE(errs.str().find("f.yaml:1:1: top level must be a mapping"), std::string::npos) << errs.str();
}

}  // namespace

namespace {

// read_file returns the file's bytes exactly (NUL bytes, no final newline,
// sizes around stream buffer boundaries), an empty file as "", and a
// missing one as an error naming it.
TEST(YamlCheck, ReadFileReturnsExactlyTheFilesBytes) {
  const std::string dir = ::testing::TempDir();
  for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{4095}, std::size_t{4096}, std::size_t{70001}}) {
    std::string bytes(n, 'x');
    for (std::size_t i = 0; i < n; ++i) bytes[i] = static_cast<char>((i * 131 + 7) % 256);
    const std::string path = dir + "/gpt-read-file-" + std::to_string(n);
    {
      std::FILE* f = std::fopen(path.c_str(), "wb");
      ASSERT_NE(f, nullptr);
      ASSERT_EQ(std::fwrite(bytes.data(), 1, n, f), n);
      std::fclose(f);
    }
    ErrorList errs;
    std::string got = "left over";
    EXPECT_TRUE(read_file(path, got, errs)) << n;
    EXPECT_TRUE(errs.empty()) << n;
    EXPECT_EQ(got.size(), n);
    EXPECT_TRUE(got == bytes) << "size " << n;
    std::remove(path.c_str());
  }
  ErrorList errs;
  std::string got;
  EXPECT_FALSE(read_file(dir + "/gpt-read-file-missing", got, errs));
  ASSERT_FALSE(errs.empty());
  EXPECT_NE(errs.issues()[0].file.find("gpt-read-file-missing"), std::string::npos);
}

}  // namespace
