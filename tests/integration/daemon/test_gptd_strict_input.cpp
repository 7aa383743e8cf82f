// Strict input end to end: gptd and gptctl refuse what is wrong and point at
// it (exit 2 for a bad command line, 3 for a bad file), instead of ignoring
// it. No daemon and no DDS traffic: every case fails before either starts.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "subprocess.hpp"
#include "test_files.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace fs = std::filesystem;

namespace {

const std::string kGptd = GPTD_BIN;
const std::string kGptctl = GPTCTL_BIN;
const fs::path kSource = GPT_SOURCE_DIR;

using gpt::test::slurp;

using gpt::test::Result;

/// Exit code (128+signal; -1 after `timeout_s`, the child killed) and stderr;
/// args[0] is the program.
Result run(std::vector<std::string> args, double timeout_s = 30.0) {
  gpt::test::SpawnOptions o;
  o.stdout_path = "/dev/null";
  o.drop_systemd_env = false;
  o.extra_env = {"GPT_DDS_DOMAIN=230"};  // no daemon may be reached by accident: an isolated DDS domain
  const std::string exe = args.front();
  args.erase(args.begin());
  const fs::path d = gpt::test::fresh_dir("gpt-strict", "proc");
  Result r = gpt::test::run(exe, args, d, timeout_s, o);
  fs::remove_all(d);
  return r;
}

}  // namespace

TEST(GptdStrictCli, NonFiniteAndUnboundedNumbersAreUsageErrors) {
  for (const std::vector<std::string>& bad :
       {std::vector<std::string>{"--duration", "nan"}, {"--duration", "inf"}, {"--duration", "1e308"},
        {"--rate", "nan"}, {"--rate", "1e400"}, {"--test-pause-at", "nan"}}) {
    std::vector<std::string> args{kGptd, "--sim", "--fast", "--no-dds"};
    args.insert(args.end(), bad.begin(), bad.end());
    const Result r = run(args);
    EXPECT_EQ(r.code, 2) << bad[0] << " " << bad[1] << ": " << r.err;
    const bool finite = bad[1] == "1e308";
    EXPECT_NE(r.err.find(finite ? "not in range" : "must be a finite number"), std::string::npos) << r.err;
    if (bad[0].rfind("--test-", 0) != 0) {  // CLI11 does not name hidden options
      EXPECT_NE(r.err.find(bad[0]), std::string::npos) << "the message names the option: " << r.err;
    }
  }
}

TEST(GptctlStrictCli, NonFiniteNumbersAndUnknownSubcommandsAreUsageErrors) {
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  for (const Case& c : std::vector<Case>{
           {{"start", "--subject", "1", "--force-N", "nan"}, "finite"},
           {{"start", "--subject", "1", "--percent-bl", "40", "--baseline-N", "inf"}, "finite"},
           {{"set", "force_N", "nan"}, "finite"},
           {{"set", "force_N", "-inf"}, "not a finite number"},
           {{"--timeout", "nan", "status"}, "finite"},
           {{"events", "--duration", "nan"}, "finite"},
           {{"frobnicate"}, "unknown subcommand 'frobnicate'"},
       }) {
    std::vector<std::string> args{kGptctl};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const Result r = run(args);
    std::string what;
    for (const auto& a : c.args) what += a + " ";
    EXPECT_EQ(r.code, 2) << what << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << what << ": " << r.err;
  }
}

TEST(GptdStrictFiles, ARepeatedSectionInASiteConfigIsExit3NamingBothLines) {
  // A site appends a section that its gpt.yaml already has.
  const fs::path d = fs::temp_directory_path() / ("gpt-strict-dup-" + std::to_string(::getpid()));
  fs::create_directories(d);
  std::string text = slurp(kSource / "config" / "gpt.yaml");
  const std::size_t at = text.find("\nsupervisor:");
  ASSERT_NE(at, std::string::npos) << "config/gpt.yaml has a supervisor: section";
  const auto newlines = [&](std::size_t end) { return static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(end), '\n')); };
  const std::size_t first_line = newlines(at) + 2;  // the line after the '\n' found
  if (text.back() != '\n') text += '\n';
  const std::size_t lines = newlines(text.size());
  text += "supervisor: {max_force_N: 70}\n";
  std::ofstream(d / "gpt.yaml") << text;
  const Result r = run({kGptd, "--check-config", (d / "gpt.yaml").string()});
  fs::remove_all(d);
  EXPECT_EQ(r.code, 3) << r.err;
  const std::string expect = ":" + std::to_string(lines + 1) + ":1: supervisor: duplicate key (first at line " +
                             std::to_string(first_line) + ", column 1)";
  EXPECT_NE(r.err.find(expect), std::string::npos) << "expected '" << expect << "' in: " << r.err;
  EXPECT_EQ(r.err.find("configuration ok"), std::string::npos);
}

TEST(GptdStrictFiles, AFifoOrADirectoryAsConfigIsRefusedAtOnce) {
  const fs::path fifo = fs::temp_directory_path() / ("gpt-strict-fifo-" + std::to_string(::getpid()));
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const Result r = run({kGptd, "--check-config", fifo.string()}, 20.0);
  fs::remove(fifo);
  EXPECT_EQ(r.code, 3) << "a FIFO must not block the loader: " << r.err;
  EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;

  const Result d = run({kGptd, "--check-config", fs::temp_directory_path().string()});
  EXPECT_EQ(d.code, 3) << d.err;
  EXPECT_NE(d.err.find("is a directory"), std::string::npos) << d.err;
}
