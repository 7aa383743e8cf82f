// Device verification of §3.4.1 against the virtual plant: the shipped
// scenarios config/scenarios/verification-{0,20,30,40,50,60}bl.yaml driven by
// the control core with the seed's settings; Tables 3.2 and 3.3.
#include <gtest/gtest.h>

#include <string>

#include "analysis.hpp"
#include "gpt/plant/scenario.hpp"

using namespace gpt::plant;
using namespace gpt::plant::test;

namespace {

struct Case {
  const char* file;
  double actual_N;  ///< Table 3.3 mean
  double sd_N;      ///< Table 3.3 σ
};

// Table 3.3 (140 N baseline).
const Case kCases[] = {
    {"verification-0bl.yaml", 4.5, 1.1},   {"verification-20bl.yaml", 29.6, 2.8}, {"verification-30bl.yaml", 47.5, 3.7},
    {"verification-40bl.yaml", 62.5, 3.8}, {"verification-50bl.yaml", 77.7, 3.8}, {"verification-60bl.yaml", 85.6, 4.1},
};

Scenario load(const char* file) { return load_scenario(std::string(GPT_SOURCE_DIR) + "/config/scenarios/" + file); }

class Verification_ : public ::testing::TestWithParam<Case> {};

TEST_P(Verification_, Table33ForceAndTable32Delays) {
  const Case c = GetParam();
  const Scenario s = load(c.file);
  const RunResult rr = run_closed_loop(s, seed_params());
  EXPECT_EQ(rr.trials_started, 5) << "five trials per condition (§3.4.1)";
  const Verification v = analyse(rr.samples);
  print(c.file, v);
  std::printf("  stats: rhs %llu steps %llu reinits %llu failures %llu periods %llu\n",
              static_cast<unsigned long long>(rr.stats.rhs_evals), static_cast<unsigned long long>(rr.stats.steps),
              static_cast<unsigned long long>(rr.stats.reinits), static_cast<unsigned long long>(rr.stats.failures),
              static_cast<unsigned long long>(rr.stats.periods));
  EXPECT_EQ(rr.stats.failures, 0u);
  if (c.actual_N < 10.0) {
    // 0 % BL: the brake never acts; all data while walking away (Table 3.3).
    EXPECT_EQ(v.episodes, 0);
    EXPECT_NEAR(v.walk_tension_N.mean(), c.actual_N, c.sd_N);
    // Heel-strike and toe-off delays are properties of the wearable (Table 3.2).
    EXPECT_GT(v.heel_strike_s.n, 50);
    EXPECT_NEAR(v.heel_strike_s.mean(), 0.082, 0.019);
    EXPECT_NEAR(v.toe_off_s.mean(), -0.005, 0.013);
    return;
  }
  ASSERT_GT(v.episodes, 25) << "≈ 8 resisted steps per trial × 5 trials";
  EXPECT_NEAR(v.active_tension_N.mean(), c.actual_N, c.sd_N) << "Table 3.3";
  // Table 3.2 delays (μ ± σ): the simulated means within one seed σ.
  EXPECT_NEAR(v.onset_s.mean(), 0.051, 0.022);
  EXPECT_NEAR(v.termination_s.mean(), 0.113, 0.020);
  EXPECT_NEAR(v.heel_strike_s.mean(), 0.082, 0.019);
  EXPECT_NEAR(v.toe_off_s.mean(), -0.005, 0.013);
  // Energy: with the brake on the cable only takes energy out of the walker.
  EXPECT_LT(v.work_neg_J, 0.0);
  EXPECT_EQ(v.episodes_with_net_positive_work, 0);
  EXPECT_LT(v.work_pos_J, 0.01 * -v.work_neg_J);
}

INSTANTIATE_TEST_SUITE_P(Seed, Verification_, ::testing::ValuesIn(kCases), [](const ::testing::TestParamInfo<Case>& pinfo) {
  std::string n = pinfo.param.file;
  n = n.substr(13, n.find('.') - 13);  // "0bl" ...
  return "BL" + n.substr(0, n.size() - 2);
});

}  // namespace
