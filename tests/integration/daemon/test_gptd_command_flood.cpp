// One participant's command flood must not delay another console's Stop:
// gptd --sim in real time on DDS domain 230, a trial running (the default
// scenario starts one at 1.0 s), one client writing up to 30 000 valid
// SetParam commands as fast as DDS lets it (it stops once the Stop has been
// answered; about 2 000 are written by then) while a second client sends Stop and
// waits for its acknowledgement. The Stop must be accepted (never refused
// as busy, never lost); its delay (send → CommandAccepted) is printed, not
// asserted (no timed assertions: this machine's load decides it).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "gpt/core/types.hpp"
#include "gpt/dds/client.hpp"
#include "gpt/dds/names.hpp"

extern char** environ;

namespace {

// $GPTD_UNDER_TEST runs another build of gptd (to compare), else this build's.
const std::string kGptd = std::getenv("GPTD_UNDER_TEST") != nullptr ? std::getenv("GPTD_UNDER_TEST") : GPTD_BIN;
constexpr unsigned kDomain = 230;  // this file's DDS domain

using Clock = std::chrono::steady_clock;

gpt_dds_Command set_ramp() {
  gpt_dds_Command c{};
  c.kind = static_cast<std::uint8_t>(gpt::core::CommandKind::kSetParam);
  c.param = static_cast<std::uint8_t>(gpt::core::ParamId::kRampTime_s);
  c.value = 0.06;
  return c;
}

}  // namespace

TEST(GptdCommandFlood, AnotherConsolesStopIsAcceptedDuringAFlood) {
  const std::string log = "/tmp/gptd-flood-" + std::to_string(::getpid()) + ".log";
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> args{kGptd, "--sim", "--dds-domain", std::to_string(kDomain), "--duration", "60"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  ASSERT_EQ(posix_spawn(&pid, kGptd.c_str(), &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  struct Reaper {
    pid_t pid;
    ~Reaper() {
      ::kill(pid, SIGTERM);
      int st = 0;
      for (int i = 0; i < 200 && ::waitpid(pid, &st, WNOHANG) == 0; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &st, 0);
    }
  } reaper{pid};

  gpt::dds::Client console(kDomain, gpt::dds::kClientAll, gpt::dds::make_sender_id("console"));
  gpt::dds::Client flooder(kDomain, gpt::dds::kClientCommands, gpt::dds::make_sender_id("flood"));
  ASSERT_TRUE(console.wait_command_reader(20.0));
  ASSERT_TRUE(flooder.wait_command_reader(20.0));
  // Wait for the scripted trial (Non-Resisting or Resisting).
  bool in_trial = false;
  for (int i = 0; i < 200 && !in_trial; ++i)
    for (const auto& t : console.take_telemetry(64, 0.1))
      in_trial = in_trial || t.state == static_cast<std::uint8_t>(gpt::core::State::kNonResisting) ||
                 t.state == static_cast<std::uint8_t>(gpt::core::State::kResisting);
  ASSERT_TRUE(in_trial) << "the default scenario's trial never started";

  std::atomic<int> sent{0};
  std::atomic<bool> go{true};
  std::thread flood([&] {
    for (int i = 0; i < 30000 && go.load(); ++i)
      if (flooder.send(set_ramp()) != 0) ++sent;
  });
  while (sent.load() < 2000) std::this_thread::sleep_for(std::chrono::milliseconds(1));  // the flood is on

  gpt_dds_Command stop{};
  stop.kind = static_cast<std::uint8_t>(gpt::core::CommandKind::kStop);
  const auto t0 = Clock::now();
  const std::uint32_t seq = console.send(stop);
  gpt_dds_Event ack{};
  const bool got = seq != 0 && console.wait_ack(seq, 10.0, ack);
  const double delay_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  const int sent_at_stop = sent.load();
  go = false;
  flood.join();
  std::printf("flood: %d SetParam written (%d before the Stop's ack); Stop acknowledged after %.1f ms (%s)\n",
              sent.load(), sent_at_stop, delay_ms, got ? gpt::dds::event_kind_name(ack.kind) : "no ack");
  ASSERT_TRUE(got) << "the Stop was never acknowledged";
  EXPECT_EQ(ack.kind, static_cast<std::uint8_t>(gpt::dds::EventKind::kCommandAccepted))
      << "Stop rejected: " << ack.text;
  std::remove(log.c_str());
}
