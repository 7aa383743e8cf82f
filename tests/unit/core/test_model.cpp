// The supervisor's transition table (gpt/core/transitions.hpp) against its
// SPIN model (daemon/core/model/supervisor.pml), and SPIN's proofs on it:
// Motor Error absorbing, the brake never on in Idle or the reels, the motor
// reeling only in the reels, every Resisting episode ends, a Stop reaches
// Idle. The C++ supervisor is held to the same table by
// test_supervisor_random.cpp.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <tuple>

#include "gpt/core/transitions.hpp"
#include "test_files.hpp"

namespace gpt::core {
namespace {

namespace fs = std::filesystem;
using Row = std::tuple<std::string, std::string, std::string>;

std::string model_text() { return gpt::test::slurp(std::string(GPT_SOURCE_DIR) + "/daemon/core/model/supervisor.pml"); }

std::set<Row> table_rows() {
  std::set<Row> rows;
  for (const TransitionRow& r : kTransitions)
    rows.emplace(promela_state_name(r.from), promela_state_name(r.to), trigger_name(r.trigger));
  return rows;
}

std::string describe(const std::set<Row>& rows) {
  std::string s;
  for (const auto& [f, t, g] : rows) s += "  GO(" + f + ", " + t + ", T_" + g + ")\n";
  return s;
}

TEST(SupervisorTable, RowsAreUniqueAndNothingLeavesMotorError) {
  EXPECT_EQ(table_rows().size(), std::size(kTransitions)) << "a (from, to, trigger) row is listed twice";
  for (const TransitionRow& r : kTransitions) {
    EXPECT_NE(r.from, State::kMotorError) << "Motor Error is absorbing (§3.3.4)";
    EXPECT_NE(r.from, r.to);
  }
  for (int i = 0; i < kStateCount; ++i) {
    const State s = static_cast<State>(i);
    bool found = false;
    for (const StateOutputs& o : kStateOutputs) found |= o.state == s;
    EXPECT_TRUE(found) << to_string(s) << " has no output row";
  }
  EXPECT_FALSE(output_allowed(State::kIdle, BrakeMode::kResist, MotorMode::kOff));
  EXPECT_FALSE(output_allowed(State::kReeling, BrakeMode::kOff, MotorMode::kFrictionComp));
  EXPECT_TRUE(output_allowed(State::kMotorError, BrakeMode::kLock, MotorMode::kOff));
}

// Every GO(from, to, trigger) of the model is a row, and every row is a GO.
TEST(SupervisorModel, StatementsAreExactlyTheTableRows) {
  const std::string text = model_text();
  ASSERT_FALSE(text.empty()) << "daemon/core/model/supervisor.pml not found";
  std::set<Row> model;
  const std::regex go(R"(GO\(([A-Z]+), ([A-Z]+), T_([A-Za-z]+)\))");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), go); it != std::sregex_iterator(); ++it)
    model.emplace((*it)[1].str(), (*it)[2].str(), (*it)[3].str());
  const std::set<Row> table = table_rows();
  std::set<Row> only_model, only_table;
  for (const Row& r : model)
    if (!table.count(r)) only_model.insert(r);
  for (const Row& r : table)
    if (!model.count(r)) only_table.insert(r);
  EXPECT_TRUE(only_model.empty()) << "in the model, not in gpt/core/transitions.hpp:\n" << describe(only_model);
  EXPECT_TRUE(only_table.empty()) << "in gpt/core/transitions.hpp, not in the model:\n" << describe(only_table);
}

int run(const std::string& cmd, std::string& out) {
  out.clear();
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return -1;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  return ::pclose(p);
}

bool have(const char* tool) {
  std::string out;
  return run(std::string("command -v ") + tool, out) == 0;
}

/// spin -a on `model` (with the generated table.pml beside it), pan compiled,
/// then one search per property; returns pan's output for `property`.
class Spin : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have("spin")) GTEST_SKIP() << "spin is not installed (Debian package spin; tools/setup installs it)";
    if (!have("cc")) GTEST_SKIP() << "no C compiler (cc) to build SPIN's verifier";
    dir_ = gpt::test::fresh_dir("gpt-spin", ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::ofstream(dir_ / "table.pml") << promela_table();
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  /// Writes `model` and builds the verifier; "" or the error.
  std::string build(const std::string& model) {
    std::ofstream(dir_ / "supervisor.pml") << model;
    std::string out;
    const std::string cd = "cd '" + dir_.string() + "' && ";
    if (run(cd + "spin -a supervisor.pml", out) != 0) return "spin -a failed:\n" + out;
    if (run(cd + "cc -O2 -DVECTORSZ=2048 -o pan pan.c", out) != 0) return "cc pan.c failed:\n" + out;
    return "";
  }
  std::string verify(const std::string& property) {
    std::string out;
    run("cd '" + dir_.string() + "' && ./pan -m1000000 -a -N " + property, out);
    return out;
  }
  static int errors(const std::string& pan_out) {
    const std::regex e(R"(errors: (\d+))");
    std::smatch m;
    return std::regex_search(pan_out, m, e) ? std::stoi(m[1].str()) : -1;
  }
  fs::path dir_;
};

TEST_F(Spin, ProvesTheSupervisorProperties) {
  const std::string err = build(model_text());
  ASSERT_EQ(err, "");
  for (const char* p : {"motor_error_absorbing", "brake_off_idle_reeling", "motor_reels_only_reeling",
                        "resisting_ends", "stop_reaches_idle"}) {
    const std::string out = verify(p);
    EXPECT_EQ(errors(out), 0) << p << ":\n" << out;
    EXPECT_EQ(out.find("max search depth too small"), std::string::npos) << p << ": search truncated\n" << out;
    std::printf("[spin] %s: errors %d\n", p, errors(out));
  }
}

// The properties can fail: with the episode bound tried after the gait (as
// Fig. 3.6's order puts it) and not in the Resisting Timer, a gait that
// flickers between Resisting and the timer holds the brake for ever, and
// SPIN finds that cycle.
TEST_F(Spin, FindsTheFlickerCycleWhenTheEpisodeBoundComesLast) {
  std::string model = model_text();
  std::string mutant;
  std::istringstream lines(model);
  for (std::string l; std::getline(lines, l);) {
    if (l.find("episode-bound-rt") != std::string::npos) continue;
    const std::string from = ":: ep >= EP_CAP -> GO(RES, NONRES, T_EpisodeBound)";
    if (const auto k = l.find(from); k != std::string::npos)
      l.replace(k, from.size(), ":: ep >= EP_CAP && link && gait != G_NONE && gait != G_UR -> GO(RES, NONRES, T_EpisodeBound)");
    mutant += l + "\n";
  }
  ASSERT_NE(mutant, model + "\n") << "the markers episode-bound-rt / the Resisting episode-bound line moved";
  ASSERT_EQ(build(mutant), "");
  const std::string out = verify("resisting_ends");
  EXPECT_GE(errors(out), 1) << out;
  EXPECT_NE(out.find("acceptance cycle"), std::string::npos) << out;
  EXPECT_EQ(errors(verify("motor_error_absorbing")), 0);
}

}  // namespace
}  // namespace gpt::core
