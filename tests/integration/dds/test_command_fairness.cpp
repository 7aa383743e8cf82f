// Fair and bounded commands (CommandValidator, no DDS traffic): sequence
// numbers per (source = sending participant, sender name), so a forged name
// from another participant cannot lock a console out, and never forgotten
// while the source lives, so no old command replays; a token bucket per
// source; Stop and ManualReelStop never rate limited; invalid commands spend
// no tokens.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "gpt/core/params.hpp"
#include "gpt/dds/bridge.hpp"
#include "gpt/dds/names.hpp"
#include "gpt/dds/qos.hpp"  // gpt_dds_Command (generated from idl/gpt.idl)

using gpt::core::CommandKind;
using gpt::core::State;
using gpt::dds::CommandValidator;
using gpt::dds::Reason;

namespace {

gpt_dds_Command command(CommandKind k, const char* sender, std::uint32_t seq) {
  gpt_dds_Command c{};
  c.kind = static_cast<std::uint8_t>(k);
  std::strncpy(c.sender, sender, sizeof c.sender - 1);
  c.seq = seq;
  if (k == CommandKind::kSetParam) {
    c.param = static_cast<std::uint8_t>(gpt::core::ParamId::kRampTime_s);
    c.value = 0.06;
  }
  return c;
}

}  // namespace

TEST(CommandFairness, AForgedNameFromAnotherWriterCannotMakeAConsoleStale) {
  CommandValidator v{gpt::core::Params{}};
  const char* console = "gptctl:rig:1234:0badf00d";
  // The console's writer is 1; someone else's writer (2) forges its name with the highest seq.
  EXPECT_EQ(v.check(command(CommandKind::kSetParam, console, 0xFFFFFFFFu), State::kIdle, 2, 0.0), Reason::kNone);
  EXPECT_EQ(v.check(command(CommandKind::kSetParam, console, 5), State::kIdle, 1, 0.0), Reason::kNone)
      << "the console's own sequence numbers are its writer's";
  EXPECT_EQ(v.check(command(CommandKind::kSetParam, console, 5), State::kIdle, 1, 0.0), Reason::kDuplicateSeq);
  EXPECT_EQ(v.check(command(CommandKind::kSetParam, console, 4), State::kIdle, 1, 0.0), Reason::kStaleSeq);
}

TEST(CommandFairness, AFloodingWriterIsRateLimitedButNeverItsStop) {
  CommandValidator v{gpt::core::Params{}};
  int accepted = 0, limited = 0;
  std::uint32_t seq = 1;
  for (int i = 0; i < 1000; ++i) {
    const Reason r = v.check(command(CommandKind::kSetParam, "flood", seq++), State::kNonResisting, 7, 1.0);
    accepted += r == Reason::kNone;
    limited += r == Reason::kRateLimited;
  }
  EXPECT_EQ(accepted, static_cast<int>(CommandValidator::kBurst));
  EXPECT_EQ(limited, 1000 - accepted);
  EXPECT_EQ(v.check(command(CommandKind::kStop, "flood", seq++), State::kNonResisting, 7, 1.0), Reason::kNone)
      << "Stop is never rate limited";
  EXPECT_EQ(v.check(command(CommandKind::kManualReelStop, "flood", seq++), State::kManualReel, 7, 1.0), Reason::kNone);
  // Another writer has its own bucket.
  EXPECT_EQ(v.check(command(CommandKind::kSetParam, "console", 1), State::kNonResisting, 8, 1.0), Reason::kNone);
  // Tokens come back at kRate_Hz.
  EXPECT_EQ(v.check(command(CommandKind::kSetParam, "flood", seq++), State::kNonResisting, 7, 1.0),
            Reason::kRateLimited);
  EXPECT_EQ(v.check(command(CommandKind::kSetParam, "flood", seq++), State::kNonResisting, 7,
                    1.0 + 1.0 / CommandValidator::kRate_Hz),
            Reason::kNone);
}

TEST(CommandFairness, InvalidCommandsSpendNoTokens) {
  CommandValidator v{gpt::core::Params{}};
  std::uint32_t seq = 1;
  for (int i = 0; i < 200; ++i) {
    gpt_dds_Command c = command(CommandKind::kSetParam, "w", seq++);
    c.value = 1e9;  // out of range
    EXPECT_EQ(v.check(c, State::kIdle, 3, 0.0), Reason::kOutOfRange);
  }
  EXPECT_EQ(v.check(command(CommandKind::kSetParam, "w", seq++), State::kIdle, 3, 0.0), Reason::kNone);
}

TEST(CommandFairness, WithoutAClockThereIsNoRateLimit) {
  CommandValidator v{gpt::core::Params{}};
  for (std::uint32_t s = 1; s <= 500; ++s)
    ASSERT_EQ(v.check(command(CommandKind::kSetParam, "w", s), State::kIdle), Reason::kNone) << s;
}

TEST(CommandFairness, ManyForgedNamesNeverMakeTheValidatorForgetAConsole) {
  CommandValidator v{gpt::core::Params{}};
  const char* console = "gptctl:rig:1234:0badf00d";
  ASSERT_EQ(v.check(command(CommandKind::kSetParam, console, 7), State::kIdle, 1, -1.0), Reason::kNone);
  // One other source tries thousands of names: beyond its share, refused.
  int too_many = 0;
  for (int i = 0; i < 5000; ++i) {
    const std::string name = "forged-" + std::to_string(i);
    too_many += v.check(command(CommandKind::kSetParam, name.c_str(), 1), State::kIdle, 2, -1.0) == Reason::kTooMany;
  }
  EXPECT_EQ(too_many, 5000 - static_cast<int>(CommandValidator::kMaxNamesPerSource));
  // Many sources, a few names each, fill the table: new ones are refused, nobody is forgotten.
  for (std::uint64_t src = 10; src < 10 + 200; ++src)
    for (int i = 0; i < 4; ++i) {
      const std::string name = "n" + std::to_string(i);
      (void)v.check(command(CommandKind::kSetParam, name.c_str(), 1), State::kIdle, src, -1.0);
    }
  EXPECT_EQ(v.senders_in_use(), CommandValidator::kMaxSenders);
  EXPECT_EQ(v.check(command(CommandKind::kSetParam, console, 7), State::kIdle, 1, -1.0), Reason::kDuplicateSeq)
      << "the console's last sequence number was forgotten: an old command would replay";
  EXPECT_EQ(v.check(command(CommandKind::kSetParam, console, 3), State::kIdle, 1, -1.0), Reason::kStaleSeq);
  EXPECT_EQ(v.check(command(CommandKind::kSetParam, console, 8), State::kIdle, 1, -1.0), Reason::kNone);
  // A source that leaves gives its entries back.
  for (std::uint64_t src = 10; src < 10 + 200; ++src) v.forget(src);
  v.forget(2);
  EXPECT_EQ(v.senders_in_use(), 1u);
  EXPECT_EQ(v.check(command(CommandKind::kSetParam, "new", 1), State::kIdle, 500, -1.0), Reason::kNone);
}

TEST(CommandFairness, TooManySourcesAreRefusedNotEvicted) {
  CommandValidator v{gpt::core::Params{}};
  for (std::uint64_t src = 1; src <= CommandValidator::kMaxSources; ++src)
    ASSERT_EQ(v.check(command(CommandKind::kSetParam, "c", 1), State::kIdle, src, 0.0), Reason::kNone) << src;
  EXPECT_EQ(v.check(command(CommandKind::kSetParam, "c", 1), State::kIdle, 1000, 0.0), Reason::kTooMany);
  // The first source still has its bucket (31 tokens left of kBurst).
  EXPECT_EQ(v.check(command(CommandKind::kSetParam, "c", 2), State::kIdle, 1, 0.0), Reason::kNone);
}
