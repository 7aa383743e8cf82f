// The recorder never claims what it did not do: every write, flush, sync and
// close is checked; a trial whose CSV is incomplete is saved as
// `status: failed` with the reason and the rows that reached the file, and
// is never announced as saved; a recording directory that cannot take the
// trials fails at start-up.
//
// Full disks are real ones: a small tmpfs mounted in this test process's own
// mount namespace (unshare(CLONE_NEWNS) + a private "/" first, so the host
// never sees it; it disappears with the process). That needs root or
// CAP_SYS_ADMIN; without it those tests skip, saying so. /dev/full serves
// for single writes.
#include <sched.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "test_files.hpp"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "gpt/recording/schema.hpp"
#include "gpt/runtime/durable_file.hpp"
#include "gpt/runtime/recorder.hpp"
#include "gpt/runtime/telemetry.hpp"

namespace fs = std::filesystem;
using namespace gpt::runtime;

namespace {

fs::path fresh_dir(const std::string& name) { return gpt::test::fresh_dir("gptd-integrity", name); }

using gpt::test::slurp;

/// A tmpfs of `size` (mount(8) syntax, e.g. "256k") at `d`, visible only to
/// this process. Returns "" or why it cannot be done here.
std::string private_tmpfs(const fs::path& d, const std::string& size, unsigned long flags = 0) {
  static bool unshared = false;
  if (!unshared) {
    if (::unshare(CLONE_NEWNS) != 0) return std::string("unshare(CLONE_NEWNS): ") + std::strerror(errno);
    if (::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0)
      return std::string("making / private: ") + std::strerror(errno);
    unshared = true;
  }
  const std::string opts = "size=" + size + ",mode=0755";
  if (::mount("tmpfs", d.c_str(), "tmpfs", flags, opts.c_str()) != 0)
    return std::string("mount tmpfs: ") + std::strerror(errno);
  return "";
}

void unmount(const fs::path& d) {
  ::umount2(d.c_str(), MNT_DETACH);
  std::error_code ec;
  fs::remove_all(d, ec);
}

TelemetrySample sample_at(std::uint64_t tick, gpt::core::State st, std::uint32_t flags) {
  TelemetrySample s;
  s.tick = tick;
  s.t_s = static_cast<double>(tick) * 1e-3;
  s.state = st;
  s.flags = flags;
  s.trial = 1;
  s.op.subject = 3;
  s.op.force_N = 56.0;
  s.truth.valid = true;
  s.truth.pelvis_x_m = 1.234567;
  s.theta_rad = 12.345678;
  return s;
}

/// Pushes one trial of n ticks (closed by a return to Idle).
void feed_trial(TelemetryRing& ring, std::uint64_t t0, int n) {
  using gpt::core::State;
  for (int i = 0; i < n; ++i) {
    std::uint32_t f = kSampleInTrial;
    if (i == 0) f |= kSampleTrialBegin;
    State st = State::kNonResisting;
    if (i == n - 1) {
      f |= kSampleTrialEnd;
      st = State::kIdle;
    }
    ASSERT_TRUE(ring.try_push(sample_at(t0 + static_cast<std::uint64_t>(i), st, f)));
  }
}

struct Calls {
  int started = 0, saved = 0, failed = 0;
  std::string reason;
};

RecorderMeta meta_for(const fs::path& d, Calls& calls) {
  RecorderMeta m;
  m.dir = d.string();
  m.fast = true;
  m.sim = true;
  m.software_version = "test";
  m.backend = "fake";
  m.config_source = "<test>";
  m.config_digest = "0123456789abcdef";
  m.config_yaml = "brake:\n  ramp_time_s: 0.06\n";
  m.min_free_s = 0.0;
  m.on_trial = [&calls](bool saved, std::uint32_t, const std::string&, double) {
    if (saved) ++calls.saved;
    else ++calls.started;
  };
  m.on_trial_failed = [&calls](std::uint32_t, const std::string&, const std::string& reason, double) {
    ++calls.failed;
    calls.reason = reason;
  };
  return m;
}

std::uint64_t yaml_uint(const std::string& y, const std::string& key) {
  const std::size_t p = y.find("\n" + key + ": ");
  if (p == std::string::npos) {
    const std::size_t q = y.find(" " + key + ": ");
    if (q == std::string::npos) return ~0ull;
    return std::stoull(y.substr(q + key.size() + 3));
  }
  return std::stoull(y.substr(p + key.size() + 3));
}

}  // namespace

// ---------------------------------------------------------------- LineFile
TEST(LineFile, AFullDeviceFailsTheFlushNamingFileAndErrno) {
  LineFile f;
  ASSERT_TRUE(f.open_existing("/dev/full")) << f.error();
  const std::string row = "1.000000,Idle\n";
  EXPECT_TRUE(f.append(row.data(), row.size()));  // buffered
  EXPECT_FALSE(f.flush());
  EXPECT_TRUE(f.failed());
  EXPECT_NE(f.error().find("/dev/full"), std::string::npos) << f.error();
  EXPECT_NE(f.error().find(std::strerror(ENOSPC)), std::string::npos) << f.error();
  EXPECT_EQ(f.lines_written(), 0u);
  EXPECT_FALSE(f.append(row.data(), row.size())) << "a failed file takes nothing more";
  EXPECT_FALSE(f.close());
}

TEST(LineFile, CreateNeverReplacesAnExistingFile) {
  const fs::path d = fresh_dir("excl");
  std::ofstream(d / "a.csv") << "old\n";
  LineFile f;
  EXPECT_FALSE(f.create((d / "a.csv").string()));
  EXPECT_NE(f.error().find(std::strerror(EEXIST)), std::string::npos) << f.error();
  EXPECT_EQ(slurp(d / "a.csv"), "old\n");
  fs::remove_all(d);
}

TEST(LineFile, AFullFilesystemLeavesOnlyCompleteLines) {
  const fs::path d = fresh_dir("linefull");
  if (const std::string why = private_tmpfs(d, "16k"); !why.empty()) {
    fs::remove_all(d);
    GTEST_SKIP() << "needs a private tmpfs (root or CAP_SYS_ADMIN): " << why;
  }
  LineFile f;
  ASSERT_TRUE(f.create((d / "x.csv").string())) << f.error();
  const std::string line = "0123456789,abcdefghijklmnopqrstuvwxyz,0.000001\n";  // 48 bytes: lines straddle pages
  std::uint64_t appended = 0;
  while (f.append(line.data(), line.size()) && appended < 100000) ++appended;
  EXPECT_TRUE(f.failed());
  EXPECT_FALSE(f.flush());
  EXPECT_FALSE(f.close());
  EXPECT_NE(f.error().find(std::strerror(ENOSPC)), std::string::npos) << f.error();
  const std::string text = slurp(d / "x.csv");
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n') << "the partial line must be cut off";
  EXPECT_EQ(text.size() % line.size(), 0u);
  EXPECT_EQ(f.lines_written(), text.size() / line.size());
  EXPECT_EQ(f.bytes_written(), text.size());
  unmount(d);
}

// ---------------------------------------------------------------- ReplaceFile
TEST(ReplaceFile, AReservationLetsTheFinalVersionBeWrittenOnAFullDisk) {
  const fs::path d = fresh_dir("replace");
  if (const std::string why = private_tmpfs(d, "64k"); !why.empty()) {
    fs::remove_all(d);
    GTEST_SKIP() << "needs a private tmpfs (root or CAP_SYS_ADMIN): " << why;
  }
  ReplaceFile y((d / "t.yaml").string());
  ASSERT_TRUE(y.commit("status: recording\n")) << y.error();
  ASSERT_TRUE(y.reserve(16 << 10)) << y.error();
  {  // fill the disk
    std::ofstream fill(d / "filler", std::ios::binary);
    const std::string chunk(4096, 'x');
    for (int i = 0; i < 64 && fill; ++i) fill << chunk;
  }
  ReplaceFile other((d / "u.yaml").string());
  EXPECT_FALSE(other.commit(std::string(8192, 'u'))) << "the disk is full";
  EXPECT_FALSE(fs::exists(d / "u.yaml.tmp")) << "a failed write leaves no temporary";
  ASSERT_TRUE(y.commit("status: failed\n")) << y.error();
  EXPECT_EQ(slurp(d / "t.yaml"), "status: failed\n");
  EXPECT_FALSE(fs::exists(d / "t.yaml.tmp"));
  unmount(d);
}

// ---------------------------------------------------------------- Recorder
TEST(RecorderIntegrity, AFullDiskFailsTheTrialAndItsYamlSaysSo) {
  const fs::path d = fresh_dir("recfull");
  if (const std::string why = private_tmpfs(d, "256k"); !why.empty()) {
    fs::remove_all(d);
    GTEST_SKIP() << "needs a private tmpfs (root or CAP_SYS_ADMIN): " << why;
  }
  Calls calls;
  TelemetryRing ring(1u << 14);
  feed_trial(ring, 100, 4000);  // ~1 MB of rows into 256 KiB
  std::atomic<bool> done{true};
  {
    Recorder rec(ring, meta_for(d, calls));
    rec.run(done);
    EXPECT_EQ(rec.trials_completed(), 0u);
    EXPECT_EQ(rec.trials_failed(), 1u);
    EXPECT_NE(rec.error().find(std::strerror(ENOSPC)), std::string::npos) << rec.error();
  }
  EXPECT_EQ(calls.started, 1);
  EXPECT_EQ(calls.saved, 0) << "a failed trial is never announced as saved";
  EXPECT_EQ(calls.failed, 1);
  EXPECT_NE(calls.reason.find("trial-0001.csv"), std::string::npos) << calls.reason;

  const std::string y = slurp(d / "trial-0001.yaml");
  EXPECT_NE(y.find("status: failed"), std::string::npos) << y.substr(0, 600);
  EXPECT_NE(y.find(std::strerror(ENOSPC)), std::string::npos) << y.substr(0, 800);
  const gpt::recording::Table t = gpt::recording::read_csv((d / "trial-0001.csv").string());  // parses
  ASSERT_GT(t.rows.size(), 100u);
  ASSERT_LT(t.rows.size(), 4000u);
  EXPECT_EQ(yaml_uint(y, "rows"), t.rows.size()) << "rows: the rows actually on file";
  EXPECT_EQ(yaml_uint(y, "rows_on_file"), t.rows.size());
  EXPECT_EQ(yaml_uint(y, "rows_lost"), 4000u - t.rows.size());
  for (std::size_t i = 0; i < t.rows.size(); ++i) ASSERT_DOUBLE_EQ(t.rows[i].t_s, static_cast<double>(100 + i) * 1e-3);
  EXPECT_FALSE(fs::exists(d / "trial-0001.yaml.tmp"));
  unmount(d);
}

TEST(RecorderIntegrity, AWorkingDiskStillSavesAndAnnouncesTheTrial) {
  const fs::path d = fresh_dir("recok");
  Calls calls;
  TelemetryRing ring(1u << 14);
  feed_trial(ring, 100, 4000);
  std::atomic<bool> done{true};
  Recorder rec(ring, meta_for(d, calls));
  rec.run(done);
  EXPECT_TRUE(rec.error().empty()) << rec.error();
  EXPECT_EQ(rec.trials_completed(), 1u);
  EXPECT_EQ(calls.saved, 1);
  EXPECT_EQ(calls.failed, 0);
  const std::string y = slurp(d / "trial-0001.yaml");
  EXPECT_NE(y.find("status: complete"), std::string::npos);
  EXPECT_EQ(yaml_uint(y, "rows"), 4000u);
  EXPECT_EQ(yaml_uint(y, "rows_lost"), 0u);
  EXPECT_EQ(gpt::recording::read_csv((d / "trial-0001.csv").string()).rows.size(), 4000u);
  EXPECT_FALSE(fs::exists(d / "trial-0001.yaml.tmp"));
  fs::remove_all(d);
}

TEST(RecorderIntegrity, AReadOnlyDirectoryFailsAtConstruction) {
  const fs::path d = fresh_dir("recro");
  Calls calls;
  TelemetryRing ring(16);
  if (::geteuid() == 0) {
    // Root writes through permission bits: make the filesystem read-only.
    if (const std::string why = private_tmpfs(d, "64k", MS_RDONLY); !why.empty()) {
      fs::remove_all(d);
      GTEST_SKIP() << "root without a private tmpfs cannot make a directory unwritable: " << why;
    }
  } else {
    fs::permissions(d, fs::perms::owner_read | fs::perms::owner_exec);
  }
  try {
    Recorder rec(ring, meta_for(d, calls));
    ADD_FAILURE() << "a directory nobody can write passed the start-up check";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not writable"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(d.string()), std::string::npos) << e.what();
  }
  if (::geteuid() == 0) unmount(d);
  else {
    fs::permissions(d, fs::perms::owner_all);
    fs::remove_all(d);
  }
}

TEST(RecorderIntegrity, TooLittleFreeSpaceForTheStatedTimeFailsAtConstruction) {
  const fs::path d = fresh_dir("recspace");
  Calls calls;
  TelemetryRing ring(16);
  RecorderMeta m = meta_for(d, calls);
  // 1e9 s at 1 kHz: about 4e14 bytes, more than any disk here has free.
  m.min_free_s = 1e9;
  try {
    Recorder rec(ring, m);
    ADD_FAILURE() << "no free-space check";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("MiB free"), std::string::npos) << e.what();
  }
  m.min_free_s = 1.0;  // 1 s: about 0.4 MB
  EXPECT_NO_THROW(Recorder(ring, m));
  fs::remove_all(d);
}

TEST(RecorderIntegrity, AReservationLeftByAKilledRunIsRemovedAtStartUp) {
  const fs::path d = fresh_dir("recstale");
  std::ofstream(d / "trial-0007.yaml.tmp") << std::string(100, '\0');
  std::ofstream(d / "notes.yaml.tmp") << "not ours";
  Calls calls;
  TelemetryRing ring(16);
  Recorder rec(ring, meta_for(d, calls));
  EXPECT_FALSE(fs::exists(d / "trial-0007.yaml.tmp"));
  EXPECT_TRUE(fs::exists(d / "notes.yaml.tmp"));
  fs::remove_all(d);
}
