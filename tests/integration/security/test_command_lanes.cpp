// Fair and bounded commands against gptd --sim in real time on DDS domain
// 206 (no security: what is checked here is the command path itself):
//  * a 30 000-command flood from one participant delays another console's
//    Stop by less than 100 ms (the delay is measured and printed);
//  * under bursts from two participants every command gets exactly one
//    acknowledgement;
//  * a forged name with sequence number 0xFFFFFFFF does not lock a console
//    out, many forged names do not make the daemon forget a console, and an
//    old command does not replay;
//  * a console's Start followed at once by its Stop (two topics) reaches
//    the core in that order.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "daemon_proc.hpp"
#include "gpt/core/types.hpp"
#include "gpt/dds/client.hpp"
#include "gpt/dds/names.hpp"

namespace fs = std::filesystem;
using gpt::core::CommandKind;
using gpt::dds::Client;
using gpt::dds::EventKind;
using gpt::dds::Reason;
using Clock = std::chrono::steady_clock;

namespace {

constexpr unsigned kDomain = 206;  // this file's DDS domain (201–204: the console tests)
constexpr auto kAccepted = static_cast<std::uint8_t>(EventKind::kCommandAccepted);
constexpr auto kRejected = static_cast<std::uint8_t>(EventKind::kCommandRejected);

gpt_dds_Command set_ramp(double v = 0.06) {
  gpt_dds_Command c{};
  c.kind = static_cast<std::uint8_t>(CommandKind::kSetParam);
  c.param = static_cast<std::uint8_t>(gpt::core::ParamId::kRampTime_s);
  c.value = v;
  return c;
}
gpt_dds_Command kind(CommandKind k) {
  gpt_dds_Command c{};
  c.kind = static_cast<std::uint8_t>(k);
  if (k == CommandKind::kStart) {
    c.subject = 1;
    c.force_N = 20.0;
  }
  return c;
}
gpt_dds_Command raw(gpt_dds_Command c, const std::string& sender, std::uint32_t seq) {
  std::snprintf(c.sender, sizeof c.sender, "%s", sender.c_str());
  c.seq = seq;
  return c;
}

/// gptd --sim on kDomain with `scenario` ("" = the default one: a trial from 1 s).
struct Daemon {
  fs::path dir;
  std::unique_ptr<gpt::test::Proc> proc;
  explicit Daemon(const std::string& scenario_text) {
    dir = fs::temp_directory_path() / ("gpt-lanes-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    std::vector<std::string> args{GPTD_BIN, "--sim", "--dds-domain", std::to_string(kDomain), "--duration", "120"};
    if (!scenario_text.empty()) {
      std::ofstream(dir / "s.yaml") << scenario_text;
      args.push_back("--scenario");
      args.push_back((dir / "s.yaml").string());
    }
    proc = std::make_unique<gpt::test::Proc>(args, std::vector<std::string>{}, (dir / "gptd.out").string(),
                                             (dir / "gptd.err").string());
  }
  ~Daemon() {
    proc.reset();
    fs::remove_all(dir);
  }
  std::string log() const { return gpt::test::slurp_file((dir / "gptd.err").string()); }
};

const char* kIdle = "name: idle\nseed: 1\nend_time_s: 600\n";

bool wait_state(Client& c, std::initializer_list<gpt::core::State> want, double timeout_s) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < end)
    for (const auto& t : c.take_telemetry(64, 0.1))
      for (auto s : want)
        if (t.state == static_cast<std::uint8_t>(s)) return true;
  return false;
}

/// Acknowledgements of `sender`, by seq, collected until `n` distinct seqs
/// are in (or timeout_s), then for `settle_s` more to catch duplicates.
std::map<std::uint32_t, int> collect_acks(Client& c, const std::string& sender, std::size_t n, double timeout_s,
                                          double settle_s, std::map<std::uint32_t, std::uint8_t>* reasons = nullptr) {
  std::map<std::uint32_t, int> acks;
  auto take = [&](double t) {
    for (const auto& e : c.take_events(t)) {
      if ((e.kind != kAccepted && e.kind != kRejected) || sender != e.sender) continue;
      ++acks[e.seq];
      if (reasons != nullptr) (*reasons)[e.seq] = e.kind == kAccepted ? 0 : e.b;
    }
  };
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (acks.size() < n && Clock::now() < end) take(0.05);
  const auto settle = Clock::now() + std::chrono::duration<double>(settle_s);
  while (Clock::now() < settle) take(0.05);
  return acks;
}

/// Send and wait for the acknowledgement; returns its reason (0 accepted, 255 none).
std::uint8_t ask(Client& c, const gpt_dds_Command& cmd, double* delay_ms = nullptr) {
  const auto t0 = Clock::now();
  const std::uint32_t seq = c.send(cmd);
  gpt_dds_Event ack{};
  if (seq == 0 || !c.wait_ack(seq, 10.0, ack)) return 255;
  if (delay_ms != nullptr) *delay_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return ack.kind == kAccepted ? 0 : ack.b;
}

/// Raw send, then the acknowledgement naming (sender, seq) as seen by `listener`.
std::uint8_t ask_raw(Client& via, Client& listener, const gpt_dds_Command& cmd, bool commands_topic = true) {
  if (!via.send_on(cmd, commands_topic)) return 255;
  const auto end = Clock::now() + std::chrono::seconds(10);
  while (Clock::now() < end)
    for (const auto& e : listener.take_events(0.05))
      if ((e.kind == kAccepted || e.kind == kRejected) && e.seq == cmd.seq &&
          std::strncmp(e.sender, cmd.sender, sizeof e.sender) == 0)
        return e.kind == kAccepted ? 0 : e.b;
  return 255;
}

}  // namespace

TEST(CommandLanes, AFloodDelaysAnotherConsolesStopByLessThan100ms) {
  Daemon d("");  // the default scenario starts a trial at 1 s
  Client console(kDomain, gpt::dds::kClientAll, gpt::dds::make_sender_id("console"));
  Client flooder(kDomain, gpt::dds::kClientCommands, gpt::dds::make_sender_id("flood"));
  ASSERT_TRUE(console.wait_command_reader(20.0)) << d.log();
  ASSERT_TRUE(flooder.wait_command_reader(20.0));
  ASSERT_TRUE(wait_state(console, {gpt::core::State::kNonResisting, gpt::core::State::kResisting}, 20.0))
      << "the default scenario's trial never started";

  constexpr int kFlood = 30000;
  std::atomic<int> sent{0}, failed{0};
  const auto f0 = Clock::now();
  std::thread flood([&] {
    for (int i = 0; i < kFlood; ++i) (flooder.send(set_ramp()) != 0 ? sent : failed)++;
  });
  while (sent.load() < 2000 && failed.load() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));

  // An ordinary command of the console during the flood (printed), then its Stop (bounded).
  double set_ms = -1.0, stop_ms = -1.0;
  const std::uint8_t set_r = ask(console, set_ramp(0.05), &set_ms);
  const int sent_at_stop = sent.load();
  const std::uint8_t stop_r = ask(console, kind(CommandKind::kStop), &stop_ms);
  flood.join();
  const double flood_s = std::chrono::duration<double>(Clock::now() - f0).count();
  std::printf("flood: %d commands written in %.2f s (%d write errors); during it the other console's SetParam "
              "was answered after %.1f ms (%s), its Stop after %.1f ms (%s, %d flood commands written by then)\n",
              sent.load(), flood_s, failed.load(), set_ms, set_r == 0 ? "accepted" : gpt::dds::reason_name(set_r),
              stop_ms, stop_r == 0 ? "accepted" : gpt::dds::reason_name(stop_r), sent_at_stop);
  ASSERT_EQ(stop_r, 0) << "the Stop was not accepted: " << (stop_r == 255 ? "no ack" : gpt::dds::reason_name(stop_r));
  EXPECT_LT(stop_ms, 100.0) << "a flood delayed another console's Stop";
  EXPECT_EQ(set_r, 0) << "the other console's SetParam was refused during the flood";
  EXPECT_GT(sent_at_stop, 2000 - 1);
  EXPECT_LT(sent_at_stop, kFlood) << "the flood was over before the Stop: nothing was measured";
}

TEST(CommandLanes, UnderBurstsEveryCommandGetsExactlyOneAck) {
  Daemon d(kIdle);
  Client a(kDomain, gpt::dds::kClientEvents | gpt::dds::kClientCommands, gpt::dds::make_sender_id("burst-a"));
  Client b(kDomain, gpt::dds::kClientEvents | gpt::dds::kClientCommands, gpt::dds::make_sender_id("burst-b"));
  ASSERT_TRUE(a.wait_command_reader(20.0)) << d.log();
  ASSERT_TRUE(b.wait_command_reader(20.0));
  constexpr std::uint32_t kN = 1000;
  // A write the daemon's full queue held back beyond the writer's blocking
  // time fails at the sender (send() returns 0): that command was never
  // sent, is known to its console as not sent, and has no acknowledgement.
  std::set<std::uint32_t> unsent_a, unsent_b;
  auto burst = [&](Client& c, std::set<std::uint32_t>& unsent) {
    for (std::uint32_t i = 0; i < kN; ++i)
      if (c.send(i % 50 == 49 ? kind(CommandKind::kStop) : set_ramp()) == 0) unsent.insert(i + 1);
  };
  std::thread tb([&] { burst(b, unsent_b); });
  burst(a, unsent_a);
  tb.join();
  std::map<std::uint32_t, std::uint8_t> why_a;
  const auto acks_a = collect_acks(a, a.sender(), kN - unsent_a.size(), 60.0, 1.0, &why_a);
  const auto acks_b = collect_acks(b, b.sender(), kN - unsent_b.size(), 60.0, 0.2);
  std::map<std::uint8_t, int> by_reason;
  for (const auto& [seq, r] : why_a) ++by_reason[r];
  std::printf("burst: %zu / %zu acknowledgements for %zu + %zu commands sent (%zu + %zu writes timed out); console a's:",
              acks_a.size(), acks_b.size(), kN - unsent_a.size(), kN - unsent_b.size(), unsent_a.size(),
              unsent_b.size());
  for (const auto& [r, n] : by_reason) std::printf(" %d %s;", n, r == 0 ? "accepted" : gpt::dds::reason_name(r));
  std::printf("\n");
  d.proc->kill();  // its closing "dds:" line counts what it received and any failed writes
  std::string dds_line;
  {
    std::istringstream log(d.log());
    for (std::string l; std::getline(log, l);)
      if (l.find("dds: ") != std::string::npos) dds_line = l;
  }
  std::printf("daemon: %s\n", dds_line.c_str());
  EXPECT_NE(dds_line.find(" 0 write errors"), std::string::npos) << "the daemon failed to publish some events";
  EXPECT_LT(unsent_a.size() + unsent_b.size(), kN / 10) << "most of a burst could not even be written";
  for (const auto& [acks, unsent] : {std::pair{&acks_a, &unsent_a}, std::pair{&acks_b, &unsent_b}}) {
    EXPECT_EQ(acks->size(), kN - unsent->size());
    for (std::uint32_t s = 1; s <= kN; ++s) {
      const auto it = acks->find(s);
      if (unsent->count(s) != 0) {
        EXPECT_EQ(it, acks->end()) << "seq " << s << " was not sent, yet acknowledged";
        continue;
      }
      ASSERT_NE(it, acks->end()) << "no acknowledgement for seq " << s;
      ASSERT_EQ(it->second, 1) << "seq " << s << " acknowledged " << it->second << " times";
    }
  }
}

TEST(CommandLanes, ForgedSequenceNumbersNeitherLockOutNorReplay) {
  Daemon d(kIdle);
  Client console(kDomain, gpt::dds::kClientEvents | gpt::dds::kClientCommands, gpt::dds::make_sender_id("console"));
  Client forger(kDomain, gpt::dds::kClientEvents | gpt::dds::kClientCommands, gpt::dds::make_sender_id("forger"));
  ASSERT_TRUE(console.wait_command_reader(20.0)) << d.log();
  ASSERT_TRUE(forger.wait_command_reader(20.0));
  const std::string me = console.sender();

  EXPECT_EQ(ask_raw(console, console, raw(set_ramp(), me, 1)), 0);
  // Another participant forges the console's name with the highest sequence number ...
  const std::uint8_t forged = ask_raw(forger, forger, raw(set_ramp(), me, 0xFFFFFFFFu));
  EXPECT_NE(forged, 255) << "the forged command got no acknowledgement";
  // ... and the console's next command is still taken.
  EXPECT_EQ(ask_raw(console, console, raw(set_ramp(), me, 2)), 0) << "a forged sequence number locked the console out";

  // Many forged names: the forger is refused beyond its share; nobody is forgotten.
  int too_many = 0;
  for (int i = 0; i < 100; ++i)
    too_many += ask_raw(forger, forger, raw(set_ramp(), "forged-" + std::to_string(i), 1)) ==
                static_cast<std::uint8_t>(Reason::kTooMany);
  EXPECT_GT(too_many, 80) << "one participant was allowed a sender table of its own size";
  // An old command of the console does not replay, nor a repeat.
  EXPECT_EQ(ask_raw(console, console, raw(set_ramp(), me, 1)), static_cast<std::uint8_t>(Reason::kStaleSeq));
  EXPECT_EQ(ask_raw(console, console, raw(set_ramp(), me, 2)), static_cast<std::uint8_t>(Reason::kDuplicateSeq));
  // A command overtaken by the same console's later Stop (gpt_stop) is stale.
  EXPECT_EQ(ask_raw(console, console, raw(kind(CommandKind::kStop), me, 10), false),
            static_cast<std::uint8_t>(Reason::kNotAllowedInState));  // Idle: nothing to stop, still answered
  EXPECT_EQ(ask_raw(console, console, raw(set_ramp(), me, 9)), static_cast<std::uint8_t>(Reason::kStaleSeq));
  // gpt_stop carries Stop and ManualReelStop only.
  EXPECT_EQ(ask_raw(console, console, raw(kind(CommandKind::kStart), me, 11), false),
            static_cast<std::uint8_t>(Reason::kUnknownCommand));
}

// A Start then a Stop from one console: a Stop that finds the console's Start
// already received serves it first, so both are taken in order. DDS does not
// order samples across two topics (gpt_commands, gpt_stop), so on a loaded
// machine the Stop can arrive first: it is then taken alone and the late Start
// is stale — never a trial that starts after its Stop. Every round ends in
// Idle either way.
TEST(CommandLanes, StartThenStopKeepTheirOrder) {
  Daemon d(kIdle);
  Client console(kDomain, gpt::dds::kClientAll, gpt::dds::make_sender_id("console"));
  ASSERT_TRUE(console.wait_command_reader(20.0)) << d.log();
  int in_order = 0;
  for (int round = 0; round < 5; ++round) {
    const std::uint32_t s1 = console.send(kind(CommandKind::kStart));
    const std::uint32_t s2 = console.send(kind(CommandKind::kStop));
    gpt_dds_Event a1{}, a2{};
    ASSERT_TRUE(console.wait_ack(s1, 10.0, a1));
    ASSERT_TRUE(console.wait_ack(s2, 10.0, a2));
    if (a1.kind == kAccepted) {
      ++in_order;
      EXPECT_EQ(a2.kind, kAccepted) << "round " << round << ": a Stop after an accepted Start: " << a2.text;
    } else {
      // The Stop arrived first: the Start is stale, the Stop found Idle.
      EXPECT_EQ(a1.b, static_cast<std::uint8_t>(Reason::kStaleSeq)) << "round " << round << ": " << a1.text;
      EXPECT_EQ(a2.b, static_cast<std::uint8_t>(Reason::kNotAllowedInState)) << "round " << round << ": " << a2.text;
    }
    ASSERT_TRUE(wait_state(console, {gpt::core::State::kIdle}, 20.0)) << "round " << round;
    // Nothing is left to start a trial after the Stop: Idle stays Idle.
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    for (const auto& t : console.take_telemetry(64, 0.3))
      EXPECT_EQ(t.state, static_cast<std::uint8_t>(gpt::core::State::kIdle)) << "round " << round;
  }
  std::printf("[start then stop] %d of 5 rounds taken in order\n", in_order);
}
