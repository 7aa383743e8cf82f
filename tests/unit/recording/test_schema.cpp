// The trial CSV written once: header, fixed formats, empty fields for absent
// sensors, and a reader that gives back what the writer wrote.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "gpt/core/types.hpp"
#include "gpt/recording/schema.hpp"
#include "test_files.hpp"

namespace fs = std::filesystem;
using namespace gpt::recording;

namespace {

fs::path temp_file(const std::string& name) {
  const fs::path d = gpt::test::process_dir("gpt-recording-test");
  return d / name;
}

Row sample_row(int k) {
  Row r;
  r.t_s = 0.001 * k;
  r.state = k % 7;
  r.r_stance = k % 2;
  r.ur_stance = 1 - k % 2;
  r.switches = 0x0831;
  r.link_age_s = 0.004;
  r.theta_rad = -1.25 + 0.01 * k;
  r.omega_rad_s = 12.5;
  r.force_des_N = 56.0;
  r.brake_cmd_A = 0.1146;
  r.motor_cmd_A = -0.75;
  r.faults = 16;
  r.load_cell_N = k % 3 == 0 ? kNoValue : 55.5;
  r.sonar_m = k % 5 == 0 ? kNoValue : 2.25;
  r.encoder_counts = k % 4 == 0 ? kAbsent : -1234567 + k;
  r.walking_angle_rad = -0.35;
  r.haptic = k % 2 == 0 ? kAbsent : 2;
  r.true_r_contact = 1;
  r.true_tension_N = 57.125;
  r.true_grf_r_N = -20.5;
  return r;
}

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

}  // namespace

TEST(RecordingSchema, ColumnsAreUniqueSiNamedAndTruthLast) {
  std::set<std::string> names;
  bool truth_seen = false;
  for (const Column& c : columns()) {
    EXPECT_TRUE(names.insert(c.name).second) << c.name;
    if (c.sim_only) truth_seen = true;
    EXPECT_EQ(c.sim_only, truth_seen) << c.name << ": the truth columns come last";
    EXPECT_EQ(c.sim_only, std::string(c.name).rfind("true_", 0) == 0) << c.name;
  }
  for (const char* n : {"load_cell_N", "sonar_m", "encoder_counts", "walking_angle_rad", "haptic"})
    EXPECT_TRUE(names.count(n)) << n;
}

TEST(RecordingSchema, StateNamesAreTheCoresNames) {
  for (int s = 0; s < gpt::core::kStateCount; ++s) {
    Row r;
    r.state = s;
    char buf[kMaxRowBytes];
    ASSERT_GT(format_row(r, false, buf, sizeof buf), 0u);
    const std::string line(buf);
    EXPECT_EQ(line.substr(line.find(',') + 1, line.find(',', line.find(',') + 1) - line.find(',') - 1),
              gpt::core::to_string(static_cast<gpt::core::State>(s)));
  }
}

TEST(RecordingSchema, WriterAndReaderRoundTripAFileWithAbsentSensors) {
  for (const bool truth : {false, true}) {
    const fs::path p = temp_file(truth ? "truth.csv" : "rig.csv");
    {
      std::ofstream f(p);
      f << header(truth) << "\n";
      for (int k = 0; k < 200; ++k) {
        char buf[kMaxRowBytes];
        const std::size_t n = format_row(sample_row(k), truth, buf, sizeof buf);
        ASSERT_GT(n, 0u);
        f.write(buf, static_cast<std::streamsize>(n));
      }
    }
    const Table t = read_csv(p.string());
    EXPECT_EQ(t.has_truth, truth);
    ASSERT_EQ(t.rows.size(), 200u);
    for (int k = 0; k < 200; ++k) {
      const Row w = sample_row(k);
      const Row& r = t.rows[static_cast<std::size_t>(k)];
      for (const Column& c : columns()) {
        if (c.sim_only && !truth) continue;
        if (c.kind == ColumnKind::kReal) {
          ASSERT_TRUE(same(std::round((w.*(c.real)) * 1e6) / 1e6, r.*(c.real))) << c.name << " row " << k;
        } else {
          ASSERT_EQ(w.*(c.integer), r.*(c.integer)) << c.name << " row " << k;
        }
      }
    }
  }
}

TEST(RecordingSchema, ReaderNamesFileAndLineOfWhatItCannotRead) {
  const fs::path p = temp_file("bad.csv");
  {
    std::ofstream f(p);
    f << header(false) << "\n";
    char buf[kMaxRowBytes];
    f.write(buf, static_cast<std::streamsize>(format_row(sample_row(1), false, buf, sizeof buf)));
    f << "0.1,Idle,1\n";
  }
  try {
    (void)read_csv(p.string());
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p.string() + ":3: 3 fields"), std::string::npos) << e.what();
  }
  {
    std::ofstream f(p);
    f << "t_s,state\n";
  }
  EXPECT_THROW((void)read_csv(p.string()), std::runtime_error);
  {
    std::ofstream f(p);
    f << header(false) << "\n";
    std::string line = "0.1,Walking";
    std::size_t plain = 0;
    for (const Column& c : columns()) plain += c.sim_only ? 0 : 1;
    for (std::size_t i = 2; i < plain; ++i) line += ",0";
    f << line << "\n";
  }
  try {
    (void)read_csv(p.string());
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("column state"), std::string::npos) << e.what();
  }
}

TEST(RecordingSchema, JsonListsEveryColumn) {
  const std::string j = schema_json();
  EXPECT_NE(j.find(std::string("\"format\": \"") + kFormat + "\""), std::string::npos);
  for (const Column& c : columns()) EXPECT_NE(j.find(std::string("\"name\": \"") + c.name + "\""), std::string::npos);
}

TEST(RecordingSchema, ARowThatDoesNotFitIsNotWrittenInPart) {
  char small[32];
  EXPECT_EQ(format_row(sample_row(3), true, small, sizeof small), 0u);
}
