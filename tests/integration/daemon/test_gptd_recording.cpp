// gptd's recording integrity end to end (build/bin/gptd as a subprocess):
//   * a recording directory that is not writable, or has no room for
//     daemon.record_min_free_min minutes of recording, fails at start-up
//     with exit code 3;
//   * a disk that fills up during a real-time trial ends that trial with
//     `status: failed` (reason, rows on file), a RecordingFailed event and
//     no TrialSaved over DDS, an error in the log, and exit code 1.
// The disks are small tmpfs mounted in a private mount namespace
// (unshare -m; "/" made private first, so nothing reaches the host). That
// needs root or CAP_SYS_ADMIN; without it those tests skip, saying so.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "subprocess.hpp"
#include "test_files.hpp"

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace fs = std::filesystem;

namespace {

const std::string kGptd = GPTD_BIN;
const std::string kGptctl = GPTCTL_BIN;
constexpr int kDomain = 229;  // this file's DDS domain

fs::path fresh_dir(const std::string& name) { return gpt::test::fresh_dir("gptd-rec-it", name); }

using gpt::test::slurp;

using gpt::test::Result;

/// Runs argv (args[0] the program) with stdout/stderr captured; the exit
/// code, 128+signal, or -1 on timeout (the child is killed).
Result run(std::vector<std::string> args, double timeout_s) {
  const fs::path d = fresh_dir("proc" + std::to_string(std::rand()));
  gpt::test::SpawnOptions o;
  o.drop_systemd_env = false;
  const std::string exe = args.front();
  args.erase(args.begin());
  Result r = gpt::test::run(exe, args, d, timeout_s, o);
  fs::remove_all(d);
  return r;
}

/// "" if `unshare -m` may mount here, else why not.
std::string private_mounts_unavailable() {
  const Result r = run({"/usr/bin/unshare", "-m", "/bin/sh", "-c",
                        "mount --make-rprivate / && d=$(mktemp -d) && mount -t tmpfs -o size=64k tmpfs \"$d\" && "
                        "umount \"$d\" && rmdir \"$d\""},
                       20.0);
  if (r.code == 0) return "";
  return "unshare -m / mount tmpfs not permitted here (needs root or CAP_SYS_ADMIN): exit " +
         std::to_string(r.code) + " " + r.err;
}

/// Runs `body` (sh) in a private mount namespace where $REC is a tmpfs with
/// `mount_opts`; afterwards the recording is copied to OUT/rec.
Result in_private_tmpfs(const fs::path& out, const std::string& mount_opts, const std::string& body, double timeout_s) {
  fs::create_directories(out / "rec");
  const std::string script = "set -u\nREC=$(mktemp -d)\nmount --make-rprivate / || exit 97\n"
                             "mount -t tmpfs -o " + mount_opts + " tmpfs \"$REC\" || exit 97\n" + body +
                             "\nrc=$?\ncp -a \"$REC\"/. '" + (out / "rec").string() +
                             "'/ 2>/dev/null\numount \"$REC\"; rmdir \"$REC\"\nexit $rc\n";
  return run({"/usr/bin/unshare", "-m", "/bin/sh", "-c", script}, timeout_s);
}

std::string write_config(const fs::path& dir, double min_free_min) {
  const fs::path c = dir / "gpt.yaml";
  std::ofstream(c) << "daemon:\n  record_min_free_min: " << min_free_min << "\n";
  return c.string();
}

std::size_t count_lines(const std::string& s) {
  std::size_t n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace

TEST(GptdRecordingStartUp, ADirectoryNoOneCanWriteIsExit3BeforeAnyTrial) {
  if (const std::string why = private_mounts_unavailable(); !why.empty()) {
    if (::geteuid() == 0) GTEST_SKIP() << why;
    // Without root, permission bits are enough.
    const fs::path d = fresh_dir("ro");
    fs::permissions(d, fs::perms::owner_read | fs::perms::owner_exec);
    const Result r = run({kGptd, "--sim", "--fast", "--no-dds", "--record", d.string()}, 60.0);
    fs::permissions(d, fs::perms::owner_all);
    fs::remove_all(d);
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_NE(r.err.find("not writable"), std::string::npos) << r.err;
    return;
  }
  const fs::path out = fresh_dir("ro-ns");
  const Result r = in_private_tmpfs(out, "ro,size=64k",
                                    "'" + kGptd + "' --sim --fast --no-dds --record \"$REC\"", 60.0);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("not writable"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(std::strerror(EROFS)), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("trial 1 started"), std::string::npos) << "no trial may run unrecorded: " << r.err;
  fs::remove_all(out);
}

TEST(GptdRecordingStartUp, NoRoomForTheStatedMinutesIsExit3) {
  if (const std::string why = private_mounts_unavailable(); !why.empty()) GTEST_SKIP() << why;
  const fs::path out = fresh_dir("space");
  // 1 MiB holds about 2.5 s at 1 kHz; the default asks for 10 minutes.
  const Result r = in_private_tmpfs(out, "size=1m", "'" + kGptd + "' --sim --fast --no-dds --record \"$REC\"", 60.0);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("MiB free"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("record_min_free_min"), std::string::npos) << r.err;
  fs::remove_all(out);
}

TEST(GptdRecordingFullDisk, ARealTimeTrialOnAFillingDiskFailsVisiblyAndExitsNonZero) {
  if (const std::string why = private_mounts_unavailable(); !why.empty()) GTEST_SKIP() << why;
  const fs::path out = fresh_dir("full");
  const std::string cfg = write_config(out, 0.0);
  // The default scenario starts a trial at 1.0 s; 512 KiB, less the final
  // yaml's 64 KiB reservation, is full about 2.5 s later at 1 kHz. gptctl
  // follows the events meanwhile (DDS does not care about mount namespaces).
  const std::string body =
      "'" + kGptctl + "' --domain " + std::to_string(kDomain) + " events --follow --duration 9 > '" +
      (out / "events").string() + "' 2>&1 &\nev=$!\nsleep 1\n'" + kGptd + "' --sim --dds-domain " +
      std::to_string(kDomain) + " --duration 6 --status --config '" + cfg + "' --record \"$REC\"\nrc=$?\nwait $ev\n(exit $rc)";
  const Result r = in_private_tmpfs(out, "size=512k", body, 90.0);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("RECORDING FAILED"), std::string::npos) << r.err;
  // The status line (--status, one plain line per second off a terminal) says so too.
  EXPECT_NE(r.err.find("| RECORDING FAILED: trial 1: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("0 trials completed, 1 failed"), std::string::npos) << r.err;

  const std::string y = slurp(out / "rec" / "trial-0001.yaml");
  EXPECT_NE(y.find("status: failed"), std::string::npos) << y.substr(0, 800);
  EXPECT_NE(y.find(std::strerror(ENOSPC)), std::string::npos) << y.substr(0, 800);
  const std::string csv = slurp(out / "rec" / "trial-0001.csv");
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(csv.back(), '\n') << "the CSV ends on a complete row";
  std::smatch m;
  ASSERT_TRUE(std::regex_search(y, m, std::regex(R"(\n  rows: (\d+)\n)"))) << y.substr(0, 1200);
  EXPECT_EQ(std::stoull(m[1]), count_lines(csv) - 1) << "rows: what is actually in the CSV";
  ASSERT_TRUE(std::regex_search(y, m, std::regex(R"(\n  rows_lost: (\d+)\n)")));
  EXPECT_GT(std::stoull(m[1]), 1000u) << "seconds of the trial did not fit";
  EXPECT_FALSE(fs::exists(out / "rec" / "trial-0001.yaml.tmp"));

  const std::string ev = slurp(out / "events");
  EXPECT_NE(ev.find("TrialStarted"), std::string::npos) << ev;
  EXPECT_NE(ev.find("RecordingFailed"), std::string::npos) << ev;
  EXPECT_EQ(ev.find("TrialSaved"), std::string::npos) << "a failed trial is never announced as saved:\n" << ev;
  fs::remove_all(out);
}
