// A secured daemon (DDS Security, identities from tools/dds-security) on DDS
// domain 205: a participant without an identity cannot reach it (no Start
// gets through, not even a status), an operator console identity commands
// it and is named in the acknowledgement, a read-only identity sees the
// status but cannot command, a revoked console is shut out, and the daemon
// keeps loopback and security when CYCLONEDDS_URI says otherwise; and with
// security on (every message encrypted) a 30 000-command flood from one
// console identity delays another console's Stop by less than 100 ms.
#include <gtest/gtest.h>
#include <sys/mman.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>

#include "daemon_proc.hpp"
#include "gpt/core/types.hpp"
#include "gpt/dds/client.hpp"
#include "gpt/dds/names.hpp"

namespace fs = std::filesystem;
using gpt::test::run;
using gpt::test::RunResult;

namespace {

constexpr unsigned kDomain = 205;  // this file's DDS domain (201–204: the console tests)
const std::string kDom = std::to_string(kDomain);
// The start-up decision test runs a daemon too, in parallel with the others: its own domain.
const std::string kDomRig = std::to_string(kDomain + 2);

struct Secured : ::testing::Test {
  static inline fs::path dir;
  static void SetUpTestSuite() {
    dir = fs::temp_directory_path() / ("gpt-sec-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    const RunResult r = run({"/bin/bash", GPT_DDS_SECURITY_TOOL, dir.string(), "--console", "alice", "--console",
                             "flood", "--viewer", "rec", "--days", "2"},
                            {}, (fs::temp_directory_path() / ("gpt-sec-tool-" + std::to_string(::getpid()))).string());
    ASSERT_EQ(r.code, 0) << r.err;
    ASSERT_NE(r.out.find("console  alice"), std::string::npos) << r.out;
    // bob is a console, then revoked; his key and configuration are kept
    // aside, as a revoked console still has them.
    const RunResult b = run({"/bin/bash", GPT_DDS_SECURITY_TOOL, dir.string(), "--console", "bob"}, {},
                            (fs::temp_directory_path() / ("gpt-sec-tool-" + std::to_string(::getpid()))).string());
    ASSERT_EQ(b.code, 0) << b.err;
    fs::copy_file(dir / "bob.key", dir / "kept-bob.key");
    std::string xml = gpt::test::slurp_file((dir / "bob.xml").string());
    const auto k = xml.find("/bob.key");
    ASSERT_NE(k, std::string::npos);
    xml.replace(k, 8, "/kept-bob.key");
    std::ofstream(dir / "kept-bob.xml") << xml;
    const RunResult rv = run({"/bin/bash", GPT_DDS_SECURITY_TOOL, dir.string(), "--revoke", "bob"}, {},
                             (fs::temp_directory_path() / ("gpt-sec-tool-" + std::to_string(::getpid()))).string());
    ASSERT_EQ(rv.code, 0) << rv.err;
    ASSERT_FALSE(fs::exists(dir / "bob.key"));
  }
  static void TearDownTestSuite() { fs::remove_all(dir); }
  // A failed SetUpTestSuite must fail every test, not skip it.
  void SetUp() override {
    ASSERT_TRUE(fs::exists(dir / "alice.xml") && fs::exists(dir / "flood.xml") && fs::exists(dir / "kept-bob.xml") &&
                !fs::exists(dir / "bob.key"))
        << "the security material in " << dir << " was not made (see the failure above)";
  }

  std::string uri(const std::string& who) const {
    return "CYCLONEDDS_URI=file://" + (dir / "loopback.xml").string() + ",file://" + (dir / (who + ".xml")).string();
  }
  RunResult gptctl(const std::vector<std::string>& args, const std::string& env_uri, double timeout_s = 4.0) {
    std::vector<std::string> a{GPTCTL_BIN, "--domain", kDom, "--timeout", std::to_string(timeout_s)};
    a.insert(a.end(), args.begin(), args.end());
    return run(a, {env_uri}, (dir / "gptctl").string(), timeout_s + 30.0);
  }
};

TEST_F(Secured, OnlyAnOperatorIdentityCommands) {
  const fs::path scen = dir / "idle.yaml";
  {
    std::ofstream(scen) << "name: idle\nseed: 1\nend_time_s: 600\n";
  }
  // The daemon's own configuration decides: CYCLONEDDS_URI (plain
  // loopback, no security) must not open it.
  const std::string plain = "CYCLONEDDS_URI=file://" + std::string(GPT_DDS_LOOPBACK_XML);
  gpt::test::Proc daemon({GPTD_BIN, "--sim", "--scenario", scen.string(), "--dds-domain", kDom, "--dds-security",
                          dir.string(), "--duration", "120"},
                         {plain}, (dir / "gptd.out").string(), (dir / "gptd.err").string());
  ASSERT_TRUE(daemon.ok());

  // The operator sees the daemon (security handshake done) ...
  RunResult st = gptctl({"--json", "status"}, uri("alice"), 20.0);
  ASSERT_EQ(st.code, 0) << st.err << "\ngptd: " << gpt::test::slurp_file((dir / "gptd.err").string());
  EXPECT_NE(st.out.find("\"state\":\"Idle\""), std::string::npos) << st.out;

  // ... a participant without an identity does not: no status, and its Start goes nowhere.
  RunResult anon_status = gptctl({"status"}, plain, 3.0);
  EXPECT_EQ(anon_status.code, 3) << anon_status.out << anon_status.err;
  RunResult anon = gptctl({"start", "--subject", "1", "--force-N", "20"}, plain, 3.0);
  EXPECT_EQ(anon.code, 3) << "an unauthenticated Start must find no daemon: " << anon.out << anon.err;
  st = gptctl({"--json", "status"}, uri("alice"), 10.0);
  ASSERT_EQ(st.code, 0) << st.err;
  EXPECT_NE(st.out.find("\"state\":\"Idle\""), std::string::npos) << "the unauthenticated Start moved it: " << st.out;

  // A viewer identity reads the status but may not write commands.
  RunResult vs = gptctl({"--json", "status"}, uri("rec"), 10.0);
  EXPECT_EQ(vs.code, 0) << vs.err;
  RunResult vstart = gptctl({"start", "--subject", "1", "--force-N", "20"}, uri("rec"), 3.0);
  EXPECT_NE(vstart.code, 0) << "a viewer's Start was taken: " << vstart.out;
  st = gptctl({"--json", "status"}, uri("alice"), 10.0);
  EXPECT_NE(st.out.find("\"state\":\"Idle\""), std::string::npos) << "the viewer's Start moved it: " << st.out;

  // A revoked console, with its key, is shut out.
  RunResult revoked = gptctl({"start", "--subject", "1", "--force-N", "20"}, uri("kept-bob"), 3.0);
  EXPECT_NE(revoked.code, 0) << "a revoked console's Start was taken: " << revoked.out;
  st = gptctl({"--json", "status"}, uri("alice"), 10.0);
  EXPECT_NE(st.out.find("\"state\":\"Idle\""), std::string::npos) << "the revoked console's Start moved it: " << st.out;

  // The operator's Start is obeyed; the acknowledgement names the identity.
  RunResult start = gptctl({"start", "--subject", "1", "--force-N", "20"}, uri("alice"), 10.0);
  ASSERT_EQ(start.code, 0) << start.out << start.err;
  EXPECT_NE(start.out.find("[from alice]"), std::string::npos) << start.out;
  st = gptctl({"--json", "status"}, uri("alice"), 10.0);
  EXPECT_NE(st.out.find("\"in_trial\":true"), std::string::npos) << st.out;
  RunResult stop = gptctl({"stop"}, uri("alice"), 10.0);
  EXPECT_EQ(stop.code, 0) << stop.out << stop.err;
  EXPECT_NE(stop.out.find("[from alice]"), std::string::npos) << stop.out;

  daemon.kill();
  const std::string log = gpt::test::slurp_file((dir / "gptd.err").string());
  EXPECT_NE(log.find("DDS Security on"), std::string::npos) << log;
  EXPECT_EQ(log.find("DDS Security is OFF"), std::string::npos) << log;
}

TEST_F(Secured, ARigRefusesToStartWithoutASecurityDecision) {
  const fs::path cfg = fs::path(GPT_SOURCE_DIR) / "config" / "rig-bench.yaml";
  RunResult r = run({GPTD_BIN, "--config", cfg.string(), "--dds-domain", kDomRig, "--duration", "0.5"}, {},
                    (dir / "rig").string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--dds-security DIR"), std::string::npos) << r.err;
  // Explicitly off: it runs, and says so.
  RunResult off = run({GPTD_BIN, "--config", cfg.string(), "--dds-domain", kDomRig, "--dds-insecure", "--duration", "0.5"},
                      {}, (dir / "rig-off").string());
  EXPECT_EQ(off.code, 0) << off.err;
  EXPECT_NE(off.err.find("DDS Security is OFF"), std::string::npos) << off.err;
  // A directory that is not the tool's is a set-up error naming the file.
  RunResult bad = run({GPTD_BIN, "--config", cfg.string(), "--dds-domain", kDom, "--dds-security", "/nonexistent",
                       "--duration", "0.5"},
                      {}, (dir / "rig-bad").string());
  EXPECT_EQ(bad.code, 3) << bad.err;
  EXPECT_NE(bad.err.find("/nonexistent/roles"), std::string::npos) << bad.err;
}

TEST_F(Secured, AFloodFromOneConsoleDelaysAnothersStopByLessThan100ms) {
  // The flooder is another process (one identity per process): forked before
  // this process touches DDS, told when to start through a pipe, counting
  // what it has written in shared memory.
  auto* shared = static_cast<std::atomic<int>*>(
      mmap(nullptr, sizeof(std::atomic<int>) * 2, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0));
  ASSERT_NE(shared, MAP_FAILED);
  new (&shared[0]) std::atomic<int>(0);  // written
  new (&shared[1]) std::atomic<int>(0);  // 1 = matched, 2 = go
  gpt::test::Proc daemon({GPTD_BIN, "--sim", "--dds-domain", kDom, "--dds-security", dir.string(), "--duration", "120"},
                         {}, (dir / "gptd-flood.out").string(), (dir / "gptd-flood.err").string());
  ASSERT_TRUE(daemon.ok());
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::setenv("CYCLONEDDS_URI", uri("flood").substr(std::strlen("CYCLONEDDS_URI=")).c_str(), 1);
    int rc = 1;
    try {
      gpt::dds::Client flooder(kDomain, gpt::dds::kClientCommands, gpt::dds::make_sender_id("flood"));
      if (flooder.wait_command_reader(30.0)) {
        shared[1] = 1;
        while (shared[1].load() != 2) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        gpt_dds_Command c{};
        c.kind = static_cast<std::uint8_t>(gpt::core::CommandKind::kSetParam);
        c.param = static_cast<std::uint8_t>(gpt::core::ParamId::kRampTime_s);
        c.value = 0.06;
        for (int i = 0; i < 30000; ++i)
          if (flooder.send(c) != 0) ++shared[0];
        rc = 0;
      }
    } catch (...) {
    }
    ::_exit(rc);
  }
  struct Reap {
    pid_t pid;
    ~Reap() {
      if (pid <= 0) return;  // already reaped
      ::kill(pid, SIGKILL);
      int st = 0;
      ::waitpid(pid, &st, 0);
    }
  } reap{child};
  ::setenv("CYCLONEDDS_URI", uri("alice").substr(std::strlen("CYCLONEDDS_URI=")).c_str(), 1);
  {
    gpt::dds::Client console(kDomain, gpt::dds::kClientAll, gpt::dds::make_sender_id("console"));
    ASSERT_TRUE(console.wait_command_reader(30.0)) << gpt::test::slurp_file((dir / "gptd-flood.err").string());
    bool in_trial = false;
    for (int i = 0; i < 300 && !in_trial; ++i)
      for (const auto& t : console.take_telemetry(64, 0.1))
        in_trial = in_trial || t.state == static_cast<std::uint8_t>(gpt::core::State::kNonResisting) ||
                   t.state == static_cast<std::uint8_t>(gpt::core::State::kResisting);
    ASSERT_TRUE(in_trial) << "the default scenario's trial never started";
    for (int i = 0; i < 3000 && shared[1].load() != 1; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_EQ(shared[1].load(), 1) << "the flooding console never matched the daemon";
    const auto f0 = std::chrono::steady_clock::now();
    shared[1] = 2;
    while (shared[0].load() < 2000 && std::chrono::steady_clock::now() - f0 < std::chrono::seconds(30))
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    gpt_dds_Command stop{};
    stop.kind = static_cast<std::uint8_t>(gpt::core::CommandKind::kStop);
    const auto t0 = std::chrono::steady_clock::now();
    const std::uint32_t seq = console.send(stop);
    gpt_dds_Event ack{};
    const bool got = seq != 0 && console.wait_ack(seq, 10.0, ack);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const int at_stop = shared[0].load();
    int st = 0;
    ::waitpid(child, &st, 0);
    reap.pid = -1;
    const double flood_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - f0).count();
    std::printf("secured flood: %d commands from console 'flood' in %.2f s; console 'alice''s Stop answered after "
                "%.1f ms (%s; %d flood commands written by then)\n",
                shared[0].load(), flood_s, ms, got ? ack.text : "no ack", at_stop);
    ASSERT_TRUE(got) << "the Stop was never acknowledged";
    EXPECT_EQ(ack.kind, static_cast<std::uint8_t>(gpt::dds::EventKind::kCommandAccepted)) << ack.text;
    EXPECT_NE(std::string(ack.text).find("[from alice]"), std::string::npos) << ack.text;
    EXPECT_LT(ms, 100.0) << "a flood delayed another console's Stop";
    EXPECT_EQ(WIFEXITED(st) ? WEXITSTATUS(st) : -1, 0) << "the flooder failed";
    EXPECT_LT(at_stop, 30000) << "the flood was over before the Stop: nothing was measured";
  }
  munmap(shared, sizeof(std::atomic<int>) * 2);
}

}  // namespace
