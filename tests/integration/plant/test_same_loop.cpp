// What is validated is what runs: the closed loop the validation tests use
// (closed_loop.hpp, the runtime's Session) and `gptd --sim --fast` produce
// the same trajectory, tick for tick, on a shipped scenario.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include "closed_loop.hpp"
#include "gpt/recording/schema.hpp"

namespace fs = std::filesystem;
using namespace gpt::plant;
using namespace gpt::plant::test;

TEST(SameLoop, ValidationLoopAndGptdRecordTheSameTrajectory) {
  const std::string scn = std::string(GPT_SOURCE_DIR) + "/config/scenarios/verification-40bl.yaml";
  const fs::path dir = fs::temp_directory_path() / ("gpt-same-loop-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const double end_s = 30.0;
  const std::string cmd = std::string(GPTD_BIN) + " --sim --fast --no-dds --log-level warn --scenario " + scn +
                          " --duration " + std::to_string(end_s) + " --record " + dir.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const gpt::recording::Table t = gpt::recording::read_csv((dir / "trial-0001.csv").string());
  ASSERT_TRUE(t.has_truth);
  ASSERT_GT(t.rows.size(), 10000u);

  const RunResult rr = run_closed_loop(load_scenario(scn), shipped_params(), end_s);  // gptd's embedded defaults
  std::map<long, const Sample*> by_tick;
  for (const Sample& s : rr.samples) by_tick[std::lround(s.t_s * 1000.0)] = &s;
  std::size_t compared = 0;
  for (const auto& row : t.rows) {
    const auto it = by_tick.find(std::lround(row.t_s * 1000.0));
    ASSERT_NE(it, by_tick.end()) << "t = " << row.t_s;
    const Sample& s = *it->second;
    ASSERT_EQ(row.state, static_cast<std::int64_t>(s.state)) << "t = " << row.t_s;
    ASSERT_NEAR(row.true_tension_N, s.tension_N, 5e-7) << "t = " << row.t_s;
    // The plant applies the command written on one tick from the next one on.
    const auto next = by_tick.find(std::lround(row.t_s * 1000.0) + 1);
    if (next != by_tick.end()) {
      ASSERT_NEAR(row.brake_cmd_A, next->second->brake_cmd_A, 5e-7) << "t = " << row.t_s;
    }
    ASSERT_NEAR(row.true_pelvis_x_m, s.x_m, 5e-7) << "t = " << row.t_s;
    ++compared;
  }
  EXPECT_EQ(compared, t.rows.size());
  fs::remove_all(dir);
}
