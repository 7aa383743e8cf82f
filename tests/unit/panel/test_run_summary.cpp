// The end-of-run summary (gpt/runtime/run_summary.hpp) on hand-made samples:
// resisted steps, the Table 3.3 force window, Table 3.2 delays from true
// toe-offs, faults, rejections, files and the live counts.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "gpt/runtime/recorder.hpp"
#include "gpt/runtime/run_summary.hpp"

using namespace gpt::runtime;
using gpt::core::State;

namespace {

constexpr double kDt = 0.01;

struct Row {
  int k;  // tick: t = k·kDt
  State state;
  bool r_contact, ur_contact;
  double tension_N;
};

TelemetrySample sample(const Row& r, std::uint32_t flags, bool truth = true) {
  TelemetrySample s;
  s.tick = static_cast<std::uint64_t>(r.k);
  s.t_s = r.k * kDt;
  s.state = r.state;
  s.flags = flags;
  s.trial = 1;
  s.op.force_N = 50.0;
  s.op.subject = 3;
  s.force_des_N = (r.state == State::kResisting || r.state == State::kResistingTimer) ? 50.0 : 0.0;
  s.truth.valid = truth;
  s.truth.r_contact = r.r_contact;
  s.truth.ur_contact = r.ur_contact;
  s.truth.tension_N = r.tension_N;
  return s;
}

/// One trial, ticks 0..120, two resisted steps:
///   step 1: true UR toe-off at k=10, Resisting k=12..49, force > 4.5 N from
///           k=15 (onset delay 0.05 s), true R toe-off k=48, force < 4.5 N
///           from k=60 (termination delay 0.12 s); 60 N in the window
///   step 2: UR toe-off k=70, Resisting k=71..74, Resisting Timer k=75..77,
///           Resisting k=78..89 (still one step), force 40 N from k=73 (onset
///           0.03 s), R toe-off k=88, below 4.5 N from k=95 (termination 0.07 s)
std::vector<TelemetrySample> two_steps(bool truth = true) {
  std::vector<TelemetrySample> v;
  for (int k = 0; k <= 120; ++k) {
    Row r{k, State::kNonResisting, true, true, 2.0};
    if (k >= 10 && k < 55) r.ur_contact = false;
    if ((k >= 48 && k < 60) || (k >= 88 && k < 100)) r.r_contact = false;
    if (k >= 70 && k < 100) r.ur_contact = false;
    if (k >= 12 && k < 50) r.state = State::kResisting;
    if (k >= 71 && k < 90) r.state = (k >= 75 && k < 78) ? State::kResistingTimer : State::kResisting;
    if (k >= 15 && k < 60) r.tension_N = 60.0;
    if (k >= 73 && k < 95) r.tension_N = 40.0;
    if (k == 120) r.state = State::kIdle;
    std::uint32_t flags = kSampleInTrial;
    if (k == 0) flags |= kSampleTrialBegin;
    if (k == 120) flags |= kSampleTrialEnd;
    TelemetrySample s = sample(r, flags, truth);
    if (k == 30) {  // a rejected Reel and a raised fault inside the trial
      s.n_events = 2;
      s.events[0].kind = gpt::core::EventKind::kCommandRejected;
      s.events[0].a = static_cast<std::uint8_t>(gpt::core::CommandKind::kReel);
      s.events[0].b = static_cast<std::uint8_t>(gpt::core::RejectReason::kNotAllowedInState);
      s.events[1].kind = gpt::core::EventKind::kFaultRaised;
      s.events[1].bits = gpt::core::kFaultRadioStale;
      s.faults = gpt::core::kFaultRadioStale;
    }
    v.push_back(s);
  }
  return v;
}

}  // namespace

TEST(RunSummary, StepsForceWindowDelaysFaultsAndFiles) {
  RunSummary sum;
  TelemetrySample before = sample({0, State::kIdle, true, true, 0.0}, 0);
  before.trial = 0;
  sum.add(before);  // not in a trial: ignored
  EXPECT_EQ(sum.live().steps_resisted, -1);
  const auto rows = two_steps();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    sum.add(rows[i]);
    if (i == 0) sum.trial_file(false, 7, "/rec/trial-0007.csv");
    if (i == 20) {
      EXPECT_EQ(sum.live().steps_resisted, 1);
      EXPECT_TRUE(sum.live().in_trial);
    }
  }
  const auto t = sum.trials();
  ASSERT_EQ(t.size(), 1u);
  const TrialSummary& a = t[0];
  EXPECT_TRUE(a.complete);
  EXPECT_EQ(a.number, 7u);
  EXPECT_EQ(a.csv, "/rec/trial-0007.csv");
  EXPECT_EQ(a.yaml, "/rec/trial-0007.yaml");
  EXPECT_EQ(a.rows, 121u);
  EXPECT_EQ(a.subject, 3);
  EXPECT_DOUBLE_EQ(a.force_set_N, 50.0);
  EXPECT_EQ(a.steps_resisted, 2) << "the Resisting Timer inside step 2 is not a new step";
  // Window rows: step 1 k=15..59 (45 rows at 60 N), step 2 k=73..94 (22 rows at 40 N).
  EXPECT_EQ(a.force_made_N.n, 45u + 22u);
  EXPECT_NEAR(a.force_made_N.mean(), (45 * 60.0 + 22 * 40.0) / 67.0, 1e-9);
  EXPECT_EQ(a.force_step_mean_N.n, 2u);
  EXPECT_NEAR(a.force_step_mean_N.mean(), 50.0, 1e-9);
  ASSERT_EQ(a.onset_delay_s.n, 2u);
  EXPECT_NEAR(a.onset_delay_s.mean(), (0.05 + 0.03) / 2, 1e-9);
  ASSERT_EQ(a.termination_delay_s.n, 2u);
  EXPECT_NEAR(a.termination_delay_s.mean(), (0.12 + 0.07) / 2, 1e-9);
  EXPECT_EQ(a.force_asked_N.n, 38u + 19u);
  EXPECT_EQ(a.faults_seen, static_cast<std::uint32_t>(gpt::core::kFaultRadioStale));
  EXPECT_EQ(a.commands_rejected, 1u);
  EXPECT_EQ(a.end_reason, "stop");
  const auto live = sum.live();
  EXPECT_FALSE(live.in_trial);
  EXPECT_EQ(live.steps_resisted, 2);
  EXPECT_EQ(live.notice, "fault: foot-switch radio stale");
  EXPECT_NEAR(live.notice_t_s, 0.30, 1e-12);
  EXPECT_TRUE(live.notice_is_fault);

  const std::string text = sum.text();
  for (const char* k : {"Run summary: 1 trial", "Trial 7: 1.2 s, subject 3, force set 50.0 N, ended by stop",
                        "steps resisted        2", "mean force resisting  53.4 N made vs 50.0 N set (sd 14.1 N step to step)",
                        "onset delay           0.040 s (sd 0.014 s, 2 steps)",
                        "termination delay     0.095 s (sd 0.035 s, 2 steps)", "faults seen           foot-switch radio stale",
                        "commands rejected     1", "files                 /rec/trial-0007.csv",
                        "                      /rec/trial-0007.yaml"}) {
    EXPECT_NE(text.find(k), std::string::npos) << k << "\n" << text;
  }
}

TEST(RunSummary, ToeOffsOutsideTheWindowGiveNoDelay) {
  RunSummary::Options o;
  o.toe_off_window_s = 0.015;  // the UR toe-offs are 0.02 s and 0.01 s before the steps
  RunSummary sum(o);
  for (const auto& s : two_steps()) sum.add(s);
  const auto t = sum.trials();
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].onset_delay_s.n, 1u) << "only step 2's toe-off (0.01 s before) is within the window";
  EXPECT_EQ(t[0].termination_delay_s.n, 0u) << "the R toe-offs are 0.02 s before the steps end";
}

TEST(RunSummary, WithoutTruthSaysWhatIsMissing) {
  RunSummary sum;
  for (const auto& s : two_steps(false)) sum.add(s);
  const std::string text = sum.text();
  EXPECT_NE(text.find("steps resisted        2"), std::string::npos) << text;
  EXPECT_NE(text.find("not measured"), std::string::npos) << text;
  EXPECT_NE(text.find("need the true foot contacts"), std::string::npos) << text;
  EXPECT_NE(text.find("files                 none (recording off"), std::string::npos) << text;
}

TEST(RunSummary, NoTrialAndAnUnfinishedTrial) {
  EXPECT_EQ(RunSummary().text(), "Run summary: no trial was started.\n");
  RunSummary sum;
  auto rows = two_steps();
  rows.pop_back();  // the TrialEnd row never came
  for (const auto& s : rows) sum.add(s);
  const auto t = sum.trials();
  ASSERT_EQ(t.size(), 1u);
  EXPECT_FALSE(t[0].complete);
  EXPECT_EQ(t[0].end_reason, "recorder-end");
}

TEST(RunSummary, AttachFeedsFromTheRecorderAndKeepsTheOtherCallback) {
  RunSummary sum;
  RecorderMeta meta;
  int calls = 0;
  meta.on_trial = [&calls](bool, std::uint32_t, const std::string&, double) { ++calls; };
  sum.attach(meta);
  ASSERT_TRUE(meta.on_sample);
  const auto rows = two_steps();
  meta.on_sample(rows[0]);
  meta.on_trial(false, 4, "d/trial-0004.csv", 0.0);
  for (std::size_t i = 1; i < rows.size(); ++i) meta.on_sample(rows[i]);
  meta.on_trial(true, 4, "d/trial-0004.csv", 1.2);
  EXPECT_EQ(calls, 2);
  const auto t = sum.trials();
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].number, 4u);
  EXPECT_EQ(t[0].yaml, "d/trial-0004.yaml");
  EXPECT_EQ(t[0].steps_resisted, 2);
}
