// Integration tests of the DDS bridge, gptctl and gpt-record:
// real Cyclone DDS on loopback (config/dds/loopback.xml), every test on its
// own domain id (180..199) so parallel ctest processes never cross-talk.
// Waits are bounded by generous timeouts; nothing asserts on timing.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "fake_core.hpp"
#include "gpt/dds/bridge.hpp"
#include "gpt/dds/client.hpp"
#include "gpt/dds/names.hpp"

namespace fs = std::filesystem;
using gpt::core::CommandKind;
using gpt::core::ParamId;
using gpt::core::State;
using gpt::dds::Reason;

namespace {

constexpr double kWait_s = 10.0;  // upper bound of every wait (never reached when things work)

struct Proc {
  int rc = -1;
  std::string out;
};

/// Run a shell command, capture stdout, return the exit code.
Proc run(const std::string& cmd) {
  Proc r;
  std::FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = ::pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string gptctl(unsigned domain, const std::string& args, double timeout_s = 5.0) {
  std::ostringstream s;
  s << GPT_GPTCTL << " --domain " << domain << " --timeout " << timeout_s << " " << args;
  return s.str();
}

class DdsTest : public ::testing::Test {
 protected:
  void SetUp() override { ::setenv("CYCLONEDDS_URI", "file://" GPT_DDS_LOOPBACK_XML, 1); }

  /// A bridge on `domain` over a running fake core.
  void start_bridge(unsigned domain, double rate_Hz = 100.0,
                    gpt::core::DeviceProfile profile = gpt::core::DeviceProfile::kGpt) {
    gpt::dds::BridgeOptions o;
    o.domain_id = domain;
    o.params = profile == gpt::core::DeviceProfile::kGpt ? gpt::core::Params{} : gpt::core::force_display_defaults();
    o.telemetry_rate_Hz = rate_Hz;
    o.software_version = "test";
    o.config_digest = "0123456789abcdef";
    o.rt_status = "test (no real time)";
    core_ = std::make_unique<gpt::test::FakeCore>();
    bridge_ = std::make_unique<gpt::dds::Bridge>(o, core_->telemetry, core_->commands);
    bridge_->start();
    core_->start();
  }
  void TearDown() override {
    if (core_) core_->stop();
    if (bridge_) bridge_->stop();
    bridge_.reset();
    core_.reset();
  }

  /// Wait until the fake core reports state `s` (bounded).
  bool wait_core_state(State s) {
    for (int i = 0; i < 1000; ++i) {
      if (core_->state() == s) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }
  /// Wait until the bridge has seen telemetry in state `s` (its view for validation).
  bool wait_bridge_sees(State s) {
    const auto n0 = bridge_->counters().telemetry_in;
    if (!wait_core_state(s)) return false;
    for (int i = 0; i < 1000; ++i) {
      if (bridge_->counters().telemetry_in > n0 + 20) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }

  std::unique_ptr<gpt::test::FakeCore> core_;
  std::unique_ptr<gpt::dds::Bridge> bridge_;
};

gpt_dds_Command cmd(CommandKind k) {
  gpt_dds_Command c{};
  c.kind = static_cast<std::uint8_t>(k);
  return c;
}
gpt_dds_Command set_param(std::uint8_t p, double v) {
  gpt_dds_Command c = cmd(CommandKind::kSetParam);
  c.param = p;
  c.value = v;
  return c;
}
gpt_dds_Command start(double force_N, int subject = 1) {
  gpt_dds_Command c = cmd(CommandKind::kStart);
  c.force_N = force_N;
  c.subject = subject;
  return c;
}
std::uint8_t pid(ParamId p) { return static_cast<std::uint8_t>(p); }

/// Send through `cl`, wait for the ack; returns the reason (kNone = accepted).
Reason ack_reason(gpt::dds::Client& cl, const gpt_dds_Command& c, bool* got = nullptr) {
  const std::uint32_t seq = cl.send(c);
  gpt_dds_Event e{};
  const bool ok = seq != 0 && cl.wait_ack(seq, kWait_s, e);
  if (got) *got = ok;
  if (!ok) return static_cast<Reason>(255);
  return e.kind == static_cast<std::uint8_t>(gpt::dds::EventKind::kCommandAccepted) ? Reason::kNone
                                                                                     : static_cast<Reason>(e.b);
}

std::unique_ptr<gpt::dds::Client> connect(unsigned domain, unsigned topics = gpt::dds::kClientAll) {
  auto cl = std::make_unique<gpt::dds::Client>(domain, topics, gpt::dds::make_sender_id("test"));
  gpt_dds_Status st;
  EXPECT_TRUE(cl->wait_status(kWait_s, st));
  if (topics & gpt::dds::kClientCommands) {
    EXPECT_TRUE(cl->wait_command_reader(kWait_s));
  }
  return cl;
}

}  // namespace

// ---------------------------------------------------------------- telemetry

TEST_F(DdsTest, TelemetryArrivesDecimatedAt100Hz) {
  start_bridge(181, 100.0);
  auto cl = connect(181, gpt::dds::kClientTelemetry | gpt::dds::kClientStatus);
  std::vector<gpt_dds_Telemetry> got;
  for (int i = 0; i < 200 && got.size() < 30; ++i) {
    auto v = cl->take_telemetry(100, 0.2);
    got.insert(got.end(), v.begin(), v.end());
  }
  ASSERT_GE(got.size(), 30u);
  // Every sample is a whole 10th tick (1 kHz / 100 Hz) and carries the core's values.
  std::size_t decimated = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    const auto& t = got[i];
    EXPECT_DOUBLE_EQ(t.t_s, static_cast<double>(t.tick) * 1e-3);
    EXPECT_DOUBLE_EQ(t.theta_rad, static_cast<double>(t.tick) * 1e-3);
    EXPECT_EQ(t.switches, t.tick & 0x0FFF);
    EXPECT_TRUE(t.truth_valid);
    EXPECT_DOUBLE_EQ(t.true_tension_N, 4.5);
    EXPECT_DOUBLE_EQ(t.true_pelvis_v_m_s, 0.5);
    EXPECT_EQ(t.state, 0);
    if (i > 0) {
      EXPECT_GT(t.tick, got[i - 1].tick);
    }
    if (i > 0 && t.tick % 10 == 0) ++decimated;
  }
  EXPECT_EQ(decimated, got.size() - 1) << "all but the first sample fall on multiples of 10 ticks";
}

TEST_F(DdsTest, TelemetryAt1kHzAndRateCommand) {
  start_bridge(182, 1000.0);
  auto cl = connect(182);
  std::vector<gpt_dds_Telemetry> got;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (got.size() < 300 && std::chrono::steady_clock::now() < until) {
    auto v = cl->take_telemetry(1000, 0.2);
    got.insert(got.end(), v.begin(), v.end());
  }
  ASSERT_GE(got.size(), 300u);
  std::size_t consecutive = 0;
  for (std::size_t i = 1; i < got.size(); ++i) consecutive += got[i].tick == got[i - 1].tick + 1 ? 1 : 0;
  // 1 kHz: every tick is published (best-effort on loopback loses few, if any).
  EXPECT_GE(consecutive, got.size() * 9 / 10);

  // Lower the rate over DDS: accepted by the bridge itself, visible in status and decimation.
  EXPECT_EQ(ack_reason(*cl, set_param(gpt::dds::kParamTelemetryRate_Hz, 50.0)), Reason::kNone);
  EXPECT_DOUBLE_EQ(bridge_->telemetry_rate_Hz(), 50.0);
  gpt_dds_Status st;
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(cl->wait_status(kWait_s, st));
    if (st.telemetry_rate_Hz == 50.0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_DOUBLE_EQ(st.telemetry_rate_Hz, 50.0);
  (void)cl->take_telemetry(100000, 0.1);  // flush the 1 kHz backlog
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  (void)cl->take_telemetry(100000, 0.1);
  got.clear();
  for (int i = 0; i < 200 && got.size() < 10; ++i) {
    auto v = cl->take_telemetry(100, 0.2);
    got.insert(got.end(), v.begin(), v.end());
  }
  ASSERT_GE(got.size(), 10u);
  for (std::size_t i = 1; i < got.size(); ++i) EXPECT_EQ(got[i].tick % 20, 0u) << "50 Hz = every 20th tick";
  EXPECT_EQ(core_->received().size(), 0u) << "the rate is bridge-local: nothing reached the core";
}

// ----------------------------------------------------------------- commands

TEST_F(DdsTest, EveryInvalidCommandIsRejectedWithReasonAndNothingReachesTheRing) {
  start_bridge(183);
  auto cl = connect(183);
  struct Case {
    const char* what;
    gpt_dds_Command c;
    Reason want;
  };
  const double nan = std::nan("");
  const double inf = HUGE_VAL;
  std::vector<Case> cases = {
      {"kind None", cmd(CommandKind::kNone), Reason::kUnknownCommand},
      {"kind 7", [] { gpt_dds_Command c{}; c.kind = 7; return c; }(), Reason::kUnknownCommand},
      {"kind 255", [] { gpt_dds_Command c{}; c.kind = 255; return c; }(), Reason::kUnknownCommand},
      {"start NaN force", start(nan), Reason::kNotFinite},
      {"start inf force", start(inf), Reason::kNotFinite},
      {"start -inf force", start(-inf), Reason::kNotFinite},
      {"start negative force", start(-1.0), Reason::kOutOfRange},
      {"start force above max_force_N 140", start(140.5), Reason::kOutOfRange},
      {"start negative subject", start(56.0, -3), Reason::kOutOfRange},
      {"start NaN stiffness", [] { auto c = start(56.0); c.stiffness_N_m = std::nan(""); return c; }(),
       Reason::kNotFinite},
      {"ramp 0.6 s", set_param(pid(ParamId::kRampTime_s), 0.6), Reason::kOutOfRange},
      {"ramp -0.01 s", set_param(pid(ParamId::kRampTime_s), -0.01), Reason::kOutOfRange},
      {"ramp NaN", set_param(pid(ParamId::kRampTime_s), nan), Reason::kNotFinite},
      {"reel speed 0.5", set_param(pid(ParamId::kReelSpeed_rad_s), 0.5), Reason::kOutOfRange},
      {"reel speed 61", set_param(pid(ParamId::kReelSpeed_rad_s), 61.0), Reason::kOutOfRange},
      {"tau0 0.31", set_param(pid(ParamId::kReelTau0_Nm), 0.31), Reason::kOutOfRange},
      {"friction comp 0.16", set_param(pid(ParamId::kFrictionComp_Nm), 0.16), Reason::kOutOfRange},
      {"friction comp -inf", set_param(pid(ParamId::kFrictionComp_Nm), -inf), Reason::kNotFinite},
      {"force 141", set_param(pid(ParamId::kForce_N), 141.0), Reason::kOutOfRange},
      {"walking angle 1.2", set_param(pid(ParamId::kWalkingAngle_rad), 1.2), Reason::kOutOfRange},
      {"param None", set_param(0, 1.0), Reason::kUnknownCommand},
      {"walking angle comp 1.5", set_param(pid(ParamId::kWalkingAngleComp), 1.5), Reason::kOutOfRange},
      {"param 8 (the first unassigned)", set_param(8, 1.0), Reason::kUnknownCommand},
      {"param 99", set_param(99, 1.0), Reason::kUnknownCommand},
      {"telemetry rate 0", set_param(gpt::dds::kParamTelemetryRate_Hz, 0.0), Reason::kOutOfRange},
      {"telemetry rate 5 kHz", set_param(gpt::dds::kParamTelemetryRate_Hz, 5000.0), Reason::kOutOfRange},
      {"telemetry rate NaN", set_param(gpt::dds::kParamTelemetryRate_Hz, nan), Reason::kNotFinite},
      {"stop in Idle", cmd(CommandKind::kStop), Reason::kNotAllowedInState},
      {"manual reel stop in Idle", cmd(CommandKind::kManualReelStop), Reason::kNotAllowedInState},
  };
  for (const auto& k : cases) {
    bool got = false;
    EXPECT_EQ(ack_reason(*cl, k.c, &got), k.want) << k.what;
    EXPECT_TRUE(got) << k.what << ": no acknowledgement";
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // a wrongly posted command would show by now
  EXPECT_EQ(core_->received().size(), 0u);
  EXPECT_EQ(bridge_->counters().commands_posted, 0u);
  EXPECT_EQ(bridge_->counters().rejected_by_bridge, cases.size());
  EXPECT_DOUBLE_EQ(bridge_->telemetry_rate_Hz(), 100.0) << "rejected rate changed nothing";
}

TEST_F(DdsTest, MalformedSenderAndSequenceNumbersAreRejected) {
  start_bridge(184);
  auto cl = connect(184);
  auto events = std::make_unique<gpt::dds::Client>(184, gpt::dds::kClientEvents);
  auto raw = [&](const char* sender, std::uint32_t seq, const gpt_dds_Command& base) {
    gpt_dds_Command c = base;
    std::memset(c.sender, 0, sizeof c.sender);
    std::memcpy(c.sender, sender, std::min(std::strlen(sender), sizeof c.sender - 1));
    c.seq = seq;
    EXPECT_TRUE(cl->send_raw(c));
  };
  // Find the reject naming (sender, seq); sanitized senders show '?' for bad bytes.
  auto reason_for = [&](const char* sender, std::uint32_t seq) -> int {
    for (int i = 0; i < 200; ++i) {
      for (const auto& e : events->take_events(0.05)) {
        if (std::strcmp(e.sender, sender) == 0 && e.seq == seq) {
          if (e.kind == static_cast<std::uint8_t>(gpt::dds::EventKind::kCommandAccepted)) return 0;
          return e.b;
        }
      }
    }
    return -1;
  };
  const auto setp = set_param(pid(ParamId::kRampTime_s), 0.1);
  raw("", 1, setp);
  EXPECT_EQ(reason_for("", 1), static_cast<int>(Reason::kMalformed));
  raw("bad\x01name", 1, setp);
  EXPECT_EQ(reason_for("bad?name", 1), static_cast<int>(Reason::kMalformed));
  raw("alice", 0, setp);
  EXPECT_EQ(reason_for("alice", 0), static_cast<int>(Reason::kMalformed));

  raw("alice", 5, setp);  // accepted by the bridge, reaches the core, core acks
  EXPECT_EQ(reason_for("alice", 5), 0);
  raw("alice", 5, setp);  // same seq again
  EXPECT_EQ(reason_for("alice", 5), static_cast<int>(Reason::kDuplicateSeq));
  raw("alice", 4, setp);  // older
  EXPECT_EQ(reason_for("alice", 4), static_cast<int>(Reason::kStaleSeq));
  raw("bob", 4, setp);    // per sender: bob's 4 is fine
  EXPECT_EQ(reason_for("bob", 4), 0);
  raw("alice", 6, setp);
  EXPECT_EQ(reason_for("alice", 6), 0);

  const auto rx = core_->received();
  ASSERT_EQ(rx.size(), 3u) << "only alice#5, bob#4 and alice#6 reached the ring";
  for (const auto& c : rx) {
    EXPECT_EQ(c.kind, CommandKind::kSetParam);
    EXPECT_EQ(c.param, ParamId::kRampTime_s);
    EXPECT_DOUBLE_EQ(c.value, 0.1);
    EXPECT_EQ(c.seq & ~gpt::dds::kInternalSeqMask, gpt::dds::kInternalSeqTag);
  }
}

TEST_F(DdsTest, CommandsNotAllowedInTheCurrentStateAreRejected) {
  start_bridge(185);
  auto cl = connect(185);
  core_->force_state(State::kResisting);
  ASSERT_TRUE(wait_bridge_sees(State::kResisting));
  EXPECT_EQ(ack_reason(*cl, cmd(CommandKind::kReel)), Reason::kNotAllowedInState) << "Reel while Resisting";
  EXPECT_EQ(ack_reason(*cl, start(56.0)), Reason::kNotAllowedInState) << "Start while Resisting";
  EXPECT_EQ(ack_reason(*cl, cmd(CommandKind::kManualReelStart)), Reason::kNotAllowedInState);
  EXPECT_EQ(ack_reason(*cl, cmd(CommandKind::kManualReelStop)), Reason::kNotAllowedInState);
  core_->force_state(State::kMotorError);
  ASSERT_TRUE(wait_bridge_sees(State::kMotorError));
  EXPECT_EQ(ack_reason(*cl, cmd(CommandKind::kStop)), Reason::kMotorErrorLatched);
  EXPECT_EQ(ack_reason(*cl, set_param(pid(ParamId::kRampTime_s), 0.1)), Reason::kMotorErrorLatched);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(core_->received().size(), 0u);
}

TEST_F(DdsTest, RandomGarbageCommandsNeverPostNonFiniteOrOutOfBoundsCommands) {
  start_bridge(186);
  auto cl = connect(186);
  std::mt19937 rng(20261212);  // fixed seed: deterministic inputs
  std::uniform_int_distribution<int> byte(0, 255);
  const double specials[] = {std::nan(""), HUGE_VAL, -HUGE_VAL, 0.0, -0.0, 1e308, -1e-308, 56.0, 0.25, 140.0};
  constexpr int kN = 400;
  for (int i = 0; i < kN; ++i) {
    gpt_dds_Command c;
    auto* p = reinterpret_cast<unsigned char*>(&c);
    for (std::size_t b = 0; b < sizeof c; ++b) p[b] = static_cast<unsigned char>(byte(rng));
    c.sender[sizeof c.sender - 1] = '\0';  // the IDL bound (Cyclone enforces it on the wire)
    if (i % 2 == 0) std::snprintf(c.sender, sizeof c.sender, "fuzz%d", i % 7);
    if (i % 3 == 0) c.kind = static_cast<std::uint8_t>(byte(rng) % 8);
    if (i % 3 == 1) c.param = static_cast<std::uint8_t>(byte(rng) % 8);
    if (i % 4 == 0) c.force_N = specials[byte(rng) % 10];
    if (i % 4 == 1) c.value = specials[byte(rng) % 10];
    ASSERT_TRUE(cl->send_raw(c));
  }
  for (int i = 0; i < 1000 && bridge_->counters().commands_received < kN; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(bridge_->counters().commands_received, static_cast<std::uint64_t>(kN));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  for (const auto& c : core_->received()) {
    ASSERT_TRUE(std::isfinite(c.force_N) && std::isfinite(c.value) && std::isfinite(c.stiffness_N_m) &&
                std::isfinite(c.damping_Ns_m));
    EXPECT_GE(static_cast<int>(c.kind), 1);
    EXPECT_LE(static_cast<int>(c.kind), 6);
    EXPECT_GE(c.force_N, 0.0);
    EXPECT_LE(c.force_N, 140.0);
    if (c.kind == CommandKind::kSetParam) {
      EXPECT_GE(static_cast<int>(c.param), 1);
      EXPECT_LE(static_cast<int>(c.param), 6);
    }
  }
  const auto cnt = bridge_->counters();
  EXPECT_EQ(cnt.commands_posted + cnt.rejected_by_bridge, static_cast<std::uint64_t>(kN))
      << "every command was either posted or rejected";
}

// ------------------------------------------------------------------- gptctl

TEST_F(DdsTest, GptctlStartCarriesTheHapticElementToAForceDisplay) {
  start_bridge(194, 100.0, gpt::core::DeviceProfile::kForceDisplay);
  // Out of the core's bounds (core::kStiffnessMax_N_m, core::kDampingMax_Ns_m): refused by the
  // core's own check before sending, reported as a rejection; an unknown element: usage error.
  for (const char* bad : {"start --subject 1 --force-N 0 --haptic spring --stiffness-N-m 100001",
                          "start --subject 1 --force-N 0 --haptic damper --damping-Ns-m 10001"}) {
    Proc b = run(gptctl(194, bad));
    EXPECT_EQ(b.rc, 1) << bad << "\n" << b.out;
    EXPECT_NE(b.out.find("rejected: out of range (checked before sending)"), std::string::npos) << b.out;
  }
  EXPECT_EQ(run(gptctl(194, "start --subject 1 --force-N 0 --haptic wall")).rc, 2);
  Proc r = run(gptctl(194, "start --subject 1 --force-N 0 --haptic spring --stiffness-N-m 200 --damping-Ns-m 5"));
  EXPECT_EQ(r.rc, 0) << r.out;
  ASSERT_TRUE(wait_core_state(State::kNonResisting));
  auto rx = core_->received();
  ASSERT_EQ(rx.size(), 1u);
  EXPECT_EQ(rx[0].kind, CommandKind::kStart);
  EXPECT_EQ(rx[0].haptic, gpt::core::HapticKind::kSpring);
  EXPECT_DOUBLE_EQ(rx[0].stiffness_N_m, 200.0);
  EXPECT_DOUBLE_EQ(rx[0].damping_Ns_m, 5.0);
  ASSERT_TRUE(wait_bridge_sees(State::kNonResisting));
  r = run(gptctl(194, "stop"));
  EXPECT_EQ(r.rc, 0) << r.out;
  ASSERT_TRUE(wait_bridge_sees(State::kIdle));
  r = run(gptctl(194, "start --subject 1 --force-N 60 --haptic constant-force"));
  EXPECT_EQ(r.rc, 0) << r.out;
  ASSERT_TRUE(wait_bridge_sees(State::kNonResisting));
  rx = core_->received();
  ASSERT_EQ(rx.size(), 3u);
  EXPECT_EQ(rx[2].haptic, gpt::core::HapticKind::kConstantForce);
  EXPECT_DOUBLE_EQ(rx[2].force_N, 60.0);
  EXPECT_DOUBLE_EQ(rx[2].stiffness_N_m, 0.0);
}

TEST_F(DdsTest, GptctlHapticFieldsDoNotReachAGptCore) {
  start_bridge(193);
  Proc r = run(gptctl(193, "start --subject 2 --force-N 56 --haptic damper --damping-Ns-m 40"));
  EXPECT_EQ(r.rc, 0) << r.out;
  ASSERT_TRUE(wait_core_state(State::kNonResisting));
  const auto rx = core_->received();
  ASSERT_EQ(rx.size(), 1u);
  EXPECT_DOUBLE_EQ(rx[0].force_N, 56.0);
  EXPECT_EQ(rx[0].haptic, gpt::core::HapticKind::kFreeSpace) << "the GPT profile ignores the haptic fields";
  EXPECT_DOUBLE_EQ(rx[0].damping_Ns_m, 0.0);
}

TEST_F(DdsTest, GptctlAcceptedCommandReachesTheRingExactlyOnce) {
  start_bridge(187);
  Proc r = run(gptctl(187, "start --subject 7 --percent-bl 40 --baseline-N 140"));
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("Start accepted"), std::string::npos) << r.out;
  ASSERT_TRUE(wait_core_state(State::kNonResisting));
  auto rx = core_->received();
  ASSERT_EQ(rx.size(), 1u);
  EXPECT_EQ(rx[0].kind, CommandKind::kStart);
  EXPECT_EQ(rx[0].subject, 7);
  EXPECT_DOUBLE_EQ(rx[0].force_N, 56.0) << "40 % of 140 N (Table 3.3 baseline)";

  ASSERT_TRUE(wait_bridge_sees(State::kNonResisting));
  r = run(gptctl(187, "reel"));
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find("not allowed in the current state"), std::string::npos) << r.out;
  r = run(gptctl(187, "set ramp_time_s 0.1"));
  EXPECT_EQ(r.rc, 0) << r.out;
  r = run(gptctl(187, "set ramp_time_s 0.6"));
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find("out of range"), std::string::npos) << r.out;
  // gptctl refuses a non-finite number itself (usage error); the bridge's
  // own rejection of one is checked with raw samples above.
  r = run(gptctl(187, "--json set reel_speed_rad_s nan"));
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("not a finite number"), std::string::npos) << r.out;
  r = run(gptctl(187, "stop"));
  EXPECT_EQ(r.rc, 0) << r.out;
  ASSERT_TRUE(wait_bridge_sees(State::kIdle));
  r = run(gptctl(187, "manual-reel start"));
  EXPECT_EQ(r.rc, 0) << r.out;
  ASSERT_TRUE(wait_bridge_sees(State::kManualReel));
  r = run(gptctl(187, "manual-reel stop"));
  EXPECT_EQ(r.rc, 0) << r.out;

  rx = core_->received();
  ASSERT_EQ(rx.size(), 5u) << "Start, set ramp 0.1, Stop, ManualReelStart, ManualReelStop";
  EXPECT_EQ(rx[1].kind, CommandKind::kSetParam);
  EXPECT_DOUBLE_EQ(rx[1].value, 0.1);
  EXPECT_EQ(rx[2].kind, CommandKind::kStop);
  EXPECT_EQ(rx[3].kind, CommandKind::kManualReelStart);
  EXPECT_EQ(rx[4].kind, CommandKind::kManualReelStop);
  EXPECT_EQ(bridge_->counters().acks_from_core, 5u);
}

TEST_F(DdsTest, GptctlReportsTheCoresOwnRejection) {
  start_bridge(188);
  core_->reject_next(gpt::core::RejectReason::kOutOfRange);
  Proc r = run(gptctl(188, "set force_N 10"));
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find("SetParam rejected: out of range"), std::string::npos) << r.out;
  EXPECT_EQ(core_->received().size(), 1u) << "the bridge passed it; the core said no";
  r = run(gptctl(188, "set force_N 10"));
  EXPECT_EQ(r.rc, 0) << r.out;
}

TEST_F(DdsTest, GptctlWithoutDaemonExits3AfterItsTimeout) {
  Proc r = run(gptctl(189, "start --subject 1 --force-N 10", 1.0));
  EXPECT_EQ(r.rc, 3) << r.out;
  EXPECT_NE(r.out.find("no daemon"), std::string::npos) << r.out;
  r = run(gptctl(189, "status", 1.0));
  EXPECT_EQ(r.rc, 3) << r.out;
  r = run(gptctl(189, "monitor --count 1", 1.0));
  EXPECT_EQ(r.rc, 3) << r.out;
  r = run(gptctl(189, "start --subject 1"));  // neither --force-N nor --percent-bl
  EXPECT_EQ(r.rc, 2) << r.out;
  r = run(gptctl(189, "set no_such_key 1"));
  EXPECT_EQ(r.rc, 2) << r.out;
  r = run(gptctl(189, "start --subject 1 --force-N 10 --percent-bl 20 --baseline-N 140"));
  EXPECT_EQ(r.rc, 2) << r.out;
}

TEST_F(DdsTest, GptctlStatusMonitorAndEvents) {
  start_bridge(190);
  Proc r = run(gptctl(190, "--json status"));
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("\"config_digest\":\"0123456789abcdef\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"state\":\"Idle\""), std::string::npos) << r.out;
  r = run(gptctl(190, "--json monitor --count 5"));
  EXPECT_EQ(r.rc, 0) << r.out;
  int lines = 0;
  std::istringstream in(r.out);
  for (std::string l; std::getline(in, l);) lines += l.rfind("{\"tick\":", 0) == 0 ? 1 : 0;
  EXPECT_EQ(lines, 5) << r.out;
  r = run(gptctl(190, "start --subject 2 --force-N 30"));
  ASSERT_EQ(r.rc, 0) << r.out;
  r = run(gptctl(190, "events"));
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("Start accepted"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Idle -> NonResisting"), std::string::npos) << r.out;
}

// ----------------------------------------------------------- late joiner

TEST_F(DdsTest, LateJoiningSubscriberReceivesStatusAndRecentEvents) {
  start_bridge(191);
  {
    auto cl = connect(191);
    ASSERT_EQ(ack_reason(*cl, start(56.0, 9)), Reason::kNone);
  }
  ASSERT_TRUE(wait_bridge_sees(State::kNonResisting));
  core_->heel_strike();
  bridge_->trial_started(1, "/tmp/rec/trial-0001.csv", 1.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));

  // A new participant, created after all of that happened.
  gpt::dds::Client late(191, gpt::dds::kClientEvents | gpt::dds::kClientStatus, "late");
  gpt_dds_Status st;
  ASSERT_TRUE(late.wait_status(kWait_s, st));
  EXPECT_EQ(st.state, static_cast<std::uint8_t>(State::kNonResisting));
  EXPECT_STREQ(st.last_trial_file, "/tmp/rec/trial-0001.csv");
  EXPECT_STREQ(st.daemon_id, bridge_->daemon_id().c_str());
  EXPECT_STREQ(st.config_digest, "0123456789abcdef");
  EXPECT_TRUE(st.running);

  std::vector<gpt_dds_Event> ev;
  bool accepted = false, changed = false, heel = false, trial = false;
  for (int i = 0; i < 100 && !(accepted && changed && heel && trial); ++i) {
    for (const auto& e : late.take_events(0.1)) {
      ev.push_back(e);
      accepted |= e.kind == 5 && e.a == 1;
      changed |= e.kind == 0 && e.a == 0 && e.b == 1;
      heel |= e.kind == 1;
      trial |= e.kind == 7 && std::strcmp(e.text, "/tmp/rec/trial-0001.csv") == 0;
    }
  }
  EXPECT_TRUE(accepted) << "CommandAccepted(Start) from before we joined";
  EXPECT_TRUE(changed) << "StateChanged Idle -> NonResisting";
  EXPECT_TRUE(heel);
  EXPECT_TRUE(trial);
  for (std::size_t i = 1; i < ev.size(); ++i) EXPECT_EQ(ev[i].id, ev[i - 1].id + 1) << "history in order, no gaps";
}

// --------------------------------------------------------------- gpt-record

TEST_F(DdsTest, GptRecordWritesTheDaemonsColumns) {
  start_bridge(192);
  const fs::path dir = fs::temp_directory_path() / ("gpt-record-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string tel = (dir / "t.csv").string(), evf = (dir / "e.csv").string();
  std::ostringstream c;
  c << GPT_RECORD << " --domain 192 --count 20 --timeout 5 --telemetry " << tel << " --events " << evf;
  const Proc r = run(c.str());
  EXPECT_EQ(r.rc, 0) << r.out;
  std::ifstream f(tel);
  std::string header;
  ASSERT_TRUE(std::getline(f, header));
  // Same names and order as the daemon's trial CSV (recorder.cpp), truth columns in sim.
  EXPECT_EQ(header.rfind("t_s,state,r_stance,ur_stance,switches,link_age_s,theta_rad,omega_rad_s,force_des_N,"
                         "brake_cmd_A,motor_cmd_A,faults,load_cell_N,sonar_m,encoder_counts,walking_angle_rad,haptic,dev_frames,dev_bad_frames,dev_gaps,dev_reconnects,"
                         "true_r_contact,true_ur_contact,true_tension_N,"
                         "true_pelvis_x_m,true_pelvis_v_m_s,true_grf_r_N,true_grf_ur_N,true_brake_torque_Nm,"
                         "true_motor_torque_Nm,tick,",
                         0),
            0u)
      << header;
  int rows = 0;
  for (std::string l; std::getline(f, l);) {
    ++rows;
    EXPECT_NE(l.find(",Idle,"), std::string::npos) << l;
    EXPECT_NE(l.find(",4.500000,"), std::string::npos) << "true_tension_N: " << l;
  }
  EXPECT_EQ(rows, 20);
  std::ifstream e(evf);
  std::string eh;
  ASSERT_TRUE(std::getline(e, eh));
  EXPECT_EQ(eh, "t_s,daemon_id,id,kind,side,a,b,bits,trial,sender,seq,text");
  fs::remove_all(dir);
}

// ------------------------------------------------------------- end to end

TEST_F(DdsTest, EndToEndSimDaemonCommandedOnlyThroughGptctl) {
  const std::string gptd = GPT_GPTD;
  if (!fs::exists(gptd)) GTEST_SKIP() << gptd << " not built";
  const Proc help = run(gptd + " --help");
  ASSERT_NE(help.out.find("--dds-domain"), std::string::npos) << "gptd --help lists --dds-domain";

  const unsigned dom = 193;
  const fs::path dir = fs::temp_directory_path() / ("gptd-e2e-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string log = (dir / "gptd.log").string();
  // The default scenario carries its own operator script (Start at 1 s, ...):
  // use one without a script so that every command comes through gptctl.
  const std::string scen = (dir / "no-script.yaml").string();
  {
    std::ofstream y(scen);
    y << "name: dds-e2e\nseed: 1\nend_time_s: 600\n";
  }
  // Real-time pacing (no --fast); the daemon runs until SIGTERM.
  std::ostringstream d;
  d << gptd << " --sim --scenario " << scen << " --dds-domain " << dom << " --record " << dir.string() << " > "
    << log << " 2>&1 & echo $!";
  const Proc bg = run(d.str());
  const int pid = std::atoi(bg.out.c_str());
  ASSERT_GT(pid, 0) << bg.out;
  struct Killer {
    int pid;
    ~Killer() {
      ::kill(pid, SIGTERM);
      for (int i = 0; i < 100 && ::kill(pid, 0) == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  } killer{pid};

  Proc r = run(gptctl(dom, "status", 15.0));
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("Idle"), std::string::npos) << r.out;
  r = run(gptctl(dom, "start --subject 1 --percent-bl 40 --baseline-N 140"));
  ASSERT_EQ(r.rc, 0) << r.out;

  // Watch telemetry change state as the simulated person walks.
  auto cl = std::make_unique<gpt::dds::Client>(dom, gpt::dds::kClientAll, "e2e");
  bool resisting = false, non_resisting = false;
  for (int i = 0; i < 300 && !(resisting && non_resisting); ++i) {
    for (const auto& t : cl->take_telemetry(1000, 0.1)) {
      resisting |= t.state == static_cast<std::uint8_t>(State::kResisting);
      non_resisting |= t.state == static_cast<std::uint8_t>(State::kNonResisting);
    }
  }
  EXPECT_TRUE(resisting) << "the simulated person's resisted-leg stance was never resisted";
  EXPECT_TRUE(non_resisting);

  r = run(gptctl(dom, "stop"));
  EXPECT_EQ(r.rc, 0) << r.out;
  // Stop releases the brake over brake.release_time_s, then System Idle, where Reel is taken.
  bool idle = false;
  for (int i = 0; i < 100 && !idle; ++i)
    for (const auto& t : cl->take_telemetry(1000, 0.05)) idle |= t.state == static_cast<std::uint8_t>(State::kIdle);
  ASSERT_TRUE(idle) << "Idle after the release";
  // The simulated person is still clipped in right after Stop: the tether
  // check refuses Reel in words (DESIGN §9.10); either way gptctl reports the
  // daemon's verdict.
  r = run(gptctl(dom, "reel"));
  EXPECT_TRUE(r.rc == 0 || (r.rc == 1 && r.out.find("still attached") != std::string::npos)) << r.rc << " " << r.out;

  // The trial file appears and an event names it.
  std::string saved;
  for (int i = 0; i < 300 && saved.empty(); ++i)
    for (const auto& e : cl->take_events(0.1))
      if (e.kind == static_cast<std::uint8_t>(gpt::dds::EventKind::kTrialSaved)) saved = e.text;
  ASSERT_FALSE(saved.empty()) << "no TrialSaved event";
  EXPECT_TRUE(fs::exists(saved) || fs::exists(dir / fs::path(saved).filename())) << saved;
  fs::remove_all(dir);
}
