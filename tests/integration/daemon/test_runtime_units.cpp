// Unit tests of the gptd runtime pieces that need no control core or plant:
// SPSC ring, command mailbox, loop statistics, CSV formatting, the recorder
// (fed synthetic samples), script translation, the watchdog supervisor.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "test_files.hpp"

#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "gpt/runtime/loop_stats.hpp"
#include "gpt/runtime/mailbox.hpp"
#include "gpt/runtime/notify.hpp"
#include "gpt/rt/rt.hpp"
#include "gpt/runtime/status_line.hpp"
#include "gpt/runtime/recorder.hpp"
#include "gpt/rt/spsc_ring.hpp"
#include "gpt/runtime/telemetry.hpp"

namespace fs = std::filesystem;
using namespace gpt::runtime;
using namespace gpt::rt;

namespace {

fs::path fresh_dir(const std::string& name) { return gpt::test::fresh_dir("gptd-unit", name); }

using gpt::test::slurp;

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string l;
  while (std::getline(ss, l)) out.push_back(l);
  return out;
}

}  // namespace

// ---------------------------------------------------------------- SpscRing
TEST(SpscRing, RejectsCapacityThatIsNotAPowerOfTwo) {
  EXPECT_THROW(SpscRing<int>(3), std::invalid_argument);
  EXPECT_THROW(SpscRing<int>(0), std::invalid_argument);
  EXPECT_THROW(SpscRing<int>(1), std::invalid_argument);
  EXPECT_NO_THROW(SpscRing<int>(8));
}

TEST(SpscRing, FifoOrderFullAndEmpty) {
  SpscRing<int> r(4);
  int v = -1;
  EXPECT_FALSE(r.try_pop(v));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(r.try_push(i));
  EXPECT_FALSE(r.try_push(99));       // full: not counted
  EXPECT_EQ(r.dropped(), 0u);
  EXPECT_FALSE(r.push_or_drop(100));  // full: counted
  EXPECT_EQ(r.dropped(), 1u);
  EXPECT_EQ(r.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(r.try_pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(r.try_pop(v));
  // wrap-around many times
  for (int i = 0; i < 1000; ++i) {
    ASSERT_TRUE(r.try_push(i));
    ASSERT_TRUE(r.try_pop(v));
    ASSERT_EQ(v, i);
  }
  EXPECT_EQ(r.pushed(), 1004u);
}

TEST(SpscRing, LargeAndOverAlignedRingsKeepTheirRecordsInOrder) {
  // A ring of 512 KiB or more asked for huge pages is placed on one, others
  // on the heap at their element's alignment; each keeps its records whole
  // and in order while the indices wrap with a backlog in the ring.
  struct Record {
    std::uint64_t seq = 7;
    double payload[63] = {};
  };
  struct alignas(64) Line {
    std::uint32_t v = 3;
  };
  auto exercise = [](SpscRing<Record>& r) {
    Record rec;
    for (std::uint64_t i = 0; i < 5 * r.capacity(); ++i) {
      rec.seq = i;
      rec.payload[62] = static_cast<double>(i);
      ASSERT_TRUE(r.try_push(rec));
      if (i % 3 == 2) {
        for (int k = 0; k < 3; ++k) ASSERT_TRUE(r.try_pop(rec));
        ASSERT_EQ(rec.seq, i);
        ASSERT_EQ(rec.payload[62], static_cast<double>(i));
      }
    }
    for (std::size_t i = r.size(); i < r.capacity(); ++i) ASSERT_TRUE(r.try_push(rec));
    EXPECT_FALSE(r.try_push(rec)) << "full at its capacity";
  };
  SpscRing<Record> huge(1u << 11, SpscRing<Record>::Pages::kHugeWhenLarge);  // 2048 × 512 B = 1 MiB
  SpscRing<Record> small_pages(1u << 11);
  exercise(huge);
  exercise(small_pages);
  SpscRing<Line> lines(16);
  Line line;
  for (int i = 0; i < 40; ++i) {
    line.v = static_cast<std::uint32_t>(i);
    ASSERT_TRUE(lines.try_push(line));
    ASSERT_TRUE(lines.try_pop(line));
    ASSERT_EQ(line.v, static_cast<std::uint32_t>(i));
  }
}

TEST(SpscRing, TwoThreadsDeliverEverySequenceNumberInOrder) {
  SpscRing<std::uint64_t> r(64);
  constexpr std::uint64_t kN = 200000;
  std::thread prod([&] {
    for (std::uint64_t i = 0; i < kN; ++i) {
      while (!r.try_push(i)) std::this_thread::yield();
    }
  });
  std::uint64_t expect = 0, v = 0;
  bool in_order = true;
  while (expect < kN) {
    if (r.try_pop(v)) {
      if (v != expect) in_order = false;
      ++expect;
    } else {
      std::this_thread::yield();
    }
  }
  prod.join();
  EXPECT_TRUE(in_order);
  EXPECT_TRUE(r.empty());
  EXPECT_EQ(r.dropped(), 0u);
}

// ---------------------------------------------------------------- mailbox
TEST(CommandMailbox, PollsEveryProducerRoundRobinOneAtATime) {
  CommandMailbox mb;
  CommandRing& a = mb.add_producer();
  CommandRing& b = mb.add_producer();
  gpt::core::OperatorCommand c;
  EXPECT_FALSE(mb.poll(c));
  c.kind = gpt::core::CommandKind::kStart;
  c.seq = 1;
  ASSERT_TRUE(a.try_push(c));
  c.seq = 2;
  ASSERT_TRUE(a.try_push(c));
  c.kind = gpt::core::CommandKind::kStop;
  c.seq = 10;
  ASSERT_TRUE(b.try_push(c));
  std::vector<std::uint32_t> seen;
  while (mb.poll(c)) seen.push_back(c.seq);
  EXPECT_EQ(seen, (std::vector<std::uint32_t>{1, 10, 2}));
  for (std::size_t i = 2; i < CommandMailbox::kMaxProducers; ++i) mb.add_producer();
  EXPECT_THROW(mb.add_producer(), std::length_error);
}

// ---------------------------------------------------------------- stats
TEST(Histogram, BinsAndQuantilesOfKnownData) {
  EXPECT_EQ(Histogram::bin_of(-1.0), 0);
  EXPECT_EQ(Histogram::bin_of(0.5e-6), 0);
  EXPECT_EQ(Histogram::bin_of(1.5e-6), 1);
  EXPECT_EQ(Histogram::bin_of(1.0239e-3), 1023);
  EXPECT_EQ(Histogram::bin_of(1.024e-3 + 1e-9), 1024);
  EXPECT_EQ(Histogram::bin_of(1.0), Histogram::kBins - 1);
  Histogram h;
  for (int i = 1; i <= 1000; ++i) h.add(i * 1e-6 - 0.5e-6);  // 0.5 .. 999.5 µs
  const StatsSummary s = h.summary();
  EXPECT_EQ(s.count, 1000u);
  EXPECT_NEAR(s.min_s, 0.5e-6, 1e-12);
  EXPECT_NEAR(s.max_s, 999.5e-6, 1e-12);
  EXPECT_NEAR(s.mean_s, 500e-6, 1e-9);
  EXPECT_NEAR(s.p50_s, 500e-6, 1.01e-6);
  EXPECT_NEAR(s.p99_s, 990e-6, 1.01e-6);
  EXPECT_NEAR(s.p999_s, 999.5e-6, 1.01e-6);
  h.add(0.5);  // overflow bin: the quantile reports the true max
  EXPECT_DOUBLE_EQ(h.quantile(1.0), 0.5);
  h.reset();
  EXPECT_EQ(h.summary().count, 0u);
}

TEST(LoopStats, WindowClosesEveryNTicksAndCountsOverruns) {
  LoopStats st(10);
  for (int i = 0; i < 9; ++i) EXPECT_FALSE(st.record(10e-6, 5e-6));
  EXPECT_EQ(st.snapshot().window_index, 0u);
  EXPECT_TRUE(st.record(2e-3, 5e-6));
  EXPECT_EQ(st.snapshot().window_index, 1u);
  EXPECT_EQ(st.snapshot().latency.count, 10u);
  EXPECT_NEAR(st.snapshot().latency.max_s, 2e-3, 1e-12);
  EXPECT_NEAR(st.snapshot().max_latency_s, 2e-3, 1e-12);
  st.overrun(3);
  st.overrun(1);
  EXPECT_EQ(st.overruns(), 2u);
  EXPECT_EQ(st.missed_cycles(), 4u);
  EXPECT_EQ(st.total_latency().count, 10u);
}

// ---------------------------------------------------------------- CSV
TEST(RecorderCsv, HeaderHasTheIssueColumnsInOrder) {
  EXPECT_EQ(csv_header(false),
            "t_s,state,r_stance,ur_stance,switches,link_age_s,theta_rad,omega_rad_s,force_des_N,brake_cmd_A,"
            "motor_cmd_A,faults,load_cell_N,sonar_m,encoder_counts,walking_angle_rad,haptic,dev_frames,dev_bad_frames,dev_gaps,dev_reconnects");
  EXPECT_EQ(csv_header(true),
            "t_s,state,r_stance,ur_stance,switches,link_age_s,theta_rad,omega_rad_s,force_des_N,brake_cmd_A,"
            "motor_cmd_A,faults,load_cell_N,sonar_m,encoder_counts,walking_angle_rad,haptic,dev_frames,dev_bad_frames,dev_gaps,dev_reconnects,true_r_contact,true_ur_contact,true_tension_N,true_pelvis_x_m,true_pelvis_v_m_s,"
            "true_grf_r_N,true_grf_ur_N,true_brake_torque_Nm,true_motor_torque_Nm");
}

TEST(RecorderCsv, RowUsesFixedFormatsAndStateNames) {
  TelemetrySample s;
  s.t_s = 1.234;
  s.state = gpt::core::State::kResistingTimer;
  s.r_on = true;
  s.switches = 0x0831;
  s.link_age_s = 0.0125;
  s.theta_rad = -3.5;
  s.omega_rad_s = 12.0;
  s.force_des_N = 56.0;
  s.brake_cmd_A = 0.1146;
  s.motor_cmd_A = 0.75;
  s.faults = 5;
  s.truth.r_contact = true;
  s.truth.tension_N = 55.5;
  s.truth.pelvis_x_m = 2.25;
  s.truth.pelvis_v_m_s = 1.1;
  s.truth.grf_r_N = 100.0;
  s.truth.grf_ur_N = -20.0;
  s.truth.brake_torque_Nm = 0.9;
  s.truth.motor_torque_Nm = 0.057;
  s.frame.load_cell_N = 54.25;
  s.frame.load_cell_stamp_s = 1.2;  // delivered: written
  s.frame.encoder_counts = -123;
  s.frame.encoder_stamp_s = 1.23;
  s.op.walking_angle_rad = 0.35;    // no sonar (stamp < 0) and no haptic flag: empty fields
  s.devices = gpt::DeviceCounters{7, 2, 3, 1};  // link counters: frames, bad, gaps, reconnects
  char buf[1024];
  int n = format_csv_row(s, false, buf, sizeof buf);
  EXPECT_EQ(std::string(buf, static_cast<std::size_t>(n)),
            "1.234000,ResistingTimer,1,0,2097,0.012500,-3.500000,12.000000,56.000000,0.114600,0.750000,5,54.250000,,-123,"
            "0.350000,,7,2,3,1\n");
  n = format_csv_row(s, true, buf, sizeof buf);
  EXPECT_EQ(std::string(buf, static_cast<std::size_t>(n)),
            "1.234000,ResistingTimer,1,0,2097,0.012500,-3.500000,12.000000,56.000000,0.114600,0.750000,5,54.250000,,"
            "-123,0.350000,,7,2,3,1,1,0,55.500000,2.250000,1.100000,100.000000,-20.000000,0.900000,0.057000\n");
  // a too-small buffer never overflows and stays terminated
  char small[16];
  n = format_csv_row(s, true, small, sizeof small);
  EXPECT_EQ(n, 0) << "a row that does not fit is not written in part";
}

TEST(RecorderFiles, HighestTrialNumberIgnoresOtherFiles) {
  const fs::path d = fresh_dir("numbers");
  EXPECT_EQ(highest_trial_number(d.string()), 0u);
  std::ofstream(d / "trial-0003.csv") << "x";
  std::ofstream(d / "trial-0012.yaml") << "x";
  std::ofstream(d / "trial-0099.csv.bak") << "x";
  std::ofstream(d / "trial-abc.csv") << "x";
  std::ofstream(d / "notes.txt") << "x";
  EXPECT_EQ(highest_trial_number(d.string()), 12u);
  EXPECT_EQ(highest_trial_number((d / "missing").string()), 0u);
  fs::remove_all(d);
}

// ---------------------------------------------------------------- Recorder
namespace {

TelemetrySample sample_at(std::uint64_t tick, gpt::core::State st, std::uint32_t flags, double brake_A) {
  TelemetrySample s;
  s.tick = tick;
  s.t_s = static_cast<double>(tick) * 1e-3;
  s.state = st;
  s.flags = flags;
  s.trial = 1;
  s.brake_cmd_A = brake_A;
  s.force_des_N = brake_A > 0 ? 56.0 : 0.0;
  s.op.subject = 7;
  s.op.force_N = 56.0;
  s.truth.valid = true;
  return s;
}

/// One trial of n ticks, preceded and followed by idle ticks outside trials.
void feed_trial(TelemetryRing& ring, std::uint64_t t0, int n, bool close) {
  using gpt::core::State;
  ring.try_push(sample_at(t0 - 1, State::kIdle, 0, 0.0));
  for (int i = 0; i < n; ++i) {
    std::uint32_t f = kSampleInTrial;
    if (i == 0) f |= kSampleTrialBegin;
    State st = (i % 10 < 5) ? State::kResisting : State::kNonResisting;
    if (close && i == n - 1) {
      f |= kSampleTrialEnd;
      st = State::kIdle;
    }
    ASSERT_TRUE(ring.try_push(sample_at(t0 + static_cast<std::uint64_t>(i), st, f,
                                        st == State::kResisting ? 0.1 : 0.0)));
  }
}

RecorderMeta meta_for(const fs::path& d, bool fast) {
  RecorderMeta m;
  m.dir = d.string();
  m.fast = fast;
  m.sim = true;
  m.software_version = "test";
  m.backend = "fake";
  m.config_source = "<test>";
  m.config_digest = "0123456789abcdef";
  m.config_yaml = "brake:\n  ramp_time_s: 0.06\n";
  m.scenario_source = "<test scenario>";
  m.scenario_name = "unit";
  m.scenario_yaml = "name: unit\nseed: 3\n";
  m.seed = 3;
  return m;
}

}  // namespace

TEST(Recorder, WritesOneCsvRowPerTrialTickAndACompleteYaml) {
  const fs::path d = fresh_dir("rec");
  TelemetryRing ring(1024);
  feed_trial(ring, 100, 50, true);
  ring.try_push(sample_at(200, gpt::core::State::kReeling, 0, 0.0));  // outside the trial: not recorded
  std::atomic<bool> done{true};
  Recorder rec(ring, meta_for(d, true));
  rec.run(done);
  EXPECT_EQ(rec.trials_completed(), 1u);
  EXPECT_TRUE(rec.error().empty()) << rec.error();
  const auto rows = lines_of(slurp(d / "trial-0001.csv"));
  ASSERT_EQ(rows.size(), 51u);  // header + 50
  EXPECT_EQ(rows[0], csv_header(true));
  EXPECT_EQ(rows[1].rfind("0.100000,Resisting,", 0), 0u) << rows[1];
  EXPECT_EQ(rows[50].rfind("0.149000,Idle,", 0), 0u) << rows[50];
  const std::string y = slurp(d / "trial-0001.yaml");
  EXPECT_NE(y.find("status: complete"), std::string::npos) << y;
  EXPECT_NE(y.find("reason: stop"), std::string::npos);
  EXPECT_NE(y.find("subject: 7"), std::string::npos);
  EXPECT_NE(y.find("rows: 50"), std::string::npos);
  EXPECT_NE(y.find("resisting_time_s: 0.025000"), std::string::npos) << y;
  EXPECT_NE(y.find("config_digest: \"0123456789abcdef\""), std::string::npos) << y;
  EXPECT_NE(y.find("ramp_time_s: 0.06"), std::string::npos);  // the embedded config
  EXPECT_EQ(y.find("utc"), std::string::npos) << "fast mode must not write wall-clock times";
  EXPECT_FALSE(fs::exists(d / "trial-0001.yaml.tmp"));
  fs::remove_all(d);
}

// The embedded canonical YAML stays a mapping whose quoted text stays quoted:
// for PyYAML (tools/analysis) a name "123" is then a string, not a number.
TEST(Recorder, EmbeddedCanonicalYamlKeepsQuotedTextQuoted) {
  const fs::path d = fresh_dir("rec-quoted");
  TelemetryRing ring(1024);
  feed_trial(ring, 100, 10, true);
  std::atomic<bool> done{true};
  RecorderMeta m = meta_for(d, true);
  m.config_digest = "0000000000001234";
  m.scenario_name = "123";
  m.config_yaml = "daemon:\n  record_dir: \"a: b # c\\n---\"\n  rt_priority: 80\n";
  m.scenario_yaml =
      "name: \"123\"\ndescription: \"true\"\nseed: 3\nfaults: []\n"
      "script:\n  - {t_s: 1, command: set, param: \"ramp_time_s: 1\", value: 0.08}\n";
  Recorder rec(ring, m);
  rec.run(done);
  ASSERT_EQ(rec.trials_completed(), 1u);
  const std::string y = slurp(d / "trial-0001.yaml");
  EXPECT_NE(y.find("config_digest: \"0000000000001234\""), std::string::npos) << y;
  EXPECT_NE(y.find("scenario_name: \"123\""), std::string::npos) << y;
  EXPECT_NE(y.find("record_dir: \"a: b # c\\n---\""), std::string::npos) << y;
  EXPECT_NE(y.find("name: \"123\""), std::string::npos) << y;
  EXPECT_NE(y.find("description: \"true\""), std::string::npos) << y;
  EXPECT_NE(y.find("faults: []"), std::string::npos) << y;
  EXPECT_NE(y.find("- {t_s: 1, command: set, param: \"ramp_time_s: 1\", value: 0.08}"), std::string::npos) << y;
  const YAML::Node n = YAML::Load(y);
  EXPECT_EQ(n["config"]["daemon"]["record_dir"].as<std::string>(), "a: b # c\n---");
  EXPECT_EQ(n["config"]["daemon"]["rt_priority"].Tag(), "?");  // numbers stay plain
  EXPECT_EQ(n["scenario"]["name"].Tag(), "!");
  EXPECT_EQ(n["scenario"]["script"][0]["param"].as<std::string>(), "ramp_time_s: 1");
  fs::remove_all(d);
}

TEST(Recorder, NumbersContinueAfterExistingTrialsAndUnclosedTrialsAreFinalised) {
  const fs::path d = fresh_dir("rec2");
  std::ofstream(d / "trial-0041.csv") << "old";
  TelemetryRing ring(1024);
  feed_trial(ring, 10, 20, true);
  feed_trial(ring, 100, 30, false);  // never returns to Idle
  std::atomic<bool> done{true};
  Recorder rec(ring, meta_for(d, false));
  rec.run(done);
  EXPECT_EQ(slurp(d / "trial-0041.csv"), "old");
  EXPECT_EQ(lines_of(slurp(d / "trial-0042.csv")).size(), 21u);
  EXPECT_EQ(lines_of(slurp(d / "trial-0043.csv")).size(), 31u);
  const std::string y = slurp(d / "trial-0043.yaml");
  EXPECT_NE(y.find("status: complete"), std::string::npos);
  EXPECT_NE(y.find("reason: recorder-end"), std::string::npos) << y;
  EXPECT_NE(y.find("utc:"), std::string::npos) << "real-time mode records wall-clock start/stop";
  EXPECT_EQ(rec.trials_completed(), 2u);
  fs::remove_all(d);
}

TEST(Recorder, YamlSaysRecordingWhileTheTrialRuns) {
  const fs::path d = fresh_dir("rec3");
  TelemetryRing ring(1024);
  feed_trial(ring, 10, 5, false);
  std::atomic<bool> done{false};
  Recorder rec(ring, meta_for(d, true));
  std::thread th([&] { rec.run(done); });
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!fs::exists(d / "trial-0001.yaml") && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  while (ring.size() > 0 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const std::string during = slurp(d / "trial-0001.yaml");
  EXPECT_NE(during.find("status: recording"), std::string::npos) << during;
  done = true;
  th.join();
  EXPECT_NE(slurp(d / "trial-0001.yaml").find("status: complete"), std::string::npos);
  fs::remove_all(d);
}


// ---------------------------------------------------------------- watchdog
TEST(WatchdogSupervisor, PingsOnlyWhileProgressAdvances) {
  std::atomic<std::uint64_t> ticks{0};
  std::atomic<bool> advance{true};
  std::thread ticker([&] {
    for (int i = 0; i < 4000 && advance.load(); ++i) {
      ++ticks;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  WatchdogSupervisor wd([&] { return ticks.load(); }, 20000);  // check every 10 ms
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (wd.pings() < 3 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_GE(wd.pings(), 3u);
  advance = false;
  ticker.join();
  const std::uint64_t w0 = wd.withheld();
  while (wd.withheld() < w0 + 3 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const std::uint64_t p_frozen = wd.pings();
  while (wd.withheld() < w0 + 6 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_GE(wd.withheld(), w0 + 6);
  EXPECT_EQ(wd.pings(), p_frozen) << "no ping while the counter is frozen";
  wd.stop();
}

TEST(WatchdogSupervisor, OffWithoutWatchdogUsec) {
  WatchdogSupervisor wd([] { return 0u; }, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(wd.pings(), 0u);
  EXPECT_EQ(wd.withheld(), 0u);
}

// ---------------------------------------------------------------- status line
TEST(StatusLine, ShowsStatePhaseForcesLatencyAndDegraded) {
  TelemetrySample s;
  s.t_s = 12.5;
  s.state = gpt::core::State::kResisting;
  s.r_on = true;
  s.link_ok = true;
  s.force_des_N = 56.0;
  s.truth.valid = true;
  s.truth.tension_N = 54.3;
  s.truth.pelvis_v_m_s = 1.05;
  s.loop.latency.p99_s = 123e-6;
  s.loop.overruns = 4;
  s.trial = 2;
  std::string l = format_status_line(s);
  for (const char* k : {"time 12.5 s", "Resisting", "R stance / UR swing", "asked 56.0 N", "made 54.3 N",
                        "speed 1.05 m/s", "p99 123 us", "overruns 4", "trial 2"}) {
    EXPECT_NE(l.find(k), std::string::npos) << k << " in: " << l;
  }
  EXPECT_EQ(l.find("DEGRADED"), std::string::npos);
  s.flags |= kSampleDegraded;
  s.ur_on = true;
  l = format_status_line(s);
  EXPECT_NE(l.find("DEGRADED"), std::string::npos) << l;
  EXPECT_NE(l.find("R stance / UR stance"), std::string::npos) << l;
}

TEST(StatusLine, ACalibrationRunShowsCalibrating) {
  TelemetrySample s;
  s.state = gpt::core::State::kResisting;
  EXPECT_NE(format_status_line(s).find("| Resisting |"), std::string::npos) << format_status_line(s);
  s.flags |= kSampleCalibrating;  // Session: Controller::calibrating()
  const std::string l = format_status_line(s);
  EXPECT_NE(l.find("| Calibrating |"), std::string::npos) << l;
  EXPECT_EQ(l.find("Resisting"), std::string::npos) << l;
}

TEST(RtSetup, DescribesWhatWasRefused) {
  RtRequest req;
  req.priority = 80;
  RtResult r;
  r.requested = true;
  r.sched_ok = false;
  r.sched_errno = EPERM;
  r.mlock_ok = true;
  EXPECT_TRUE(r.degraded());
  char buf[256];
  describe(r, req, buf, sizeof buf);
  EXPECT_NE(std::string(buf).find("SCHED_FIFO 80 refused"), std::string::npos) << buf;
  EXPECT_NE(std::string(buf).find("DEGRADED"), std::string::npos) << buf;
  RtResult off;
  EXPECT_FALSE(off.degraded());
  RtRequest none;
  none.enable = false;
  const RtResult skipped = setup_control_thread_rt(none);
  EXPECT_FALSE(skipped.requested);
  EXPECT_FALSE(skipped.degraded());
}

TEST(RtSetup, DriverIoThreadsRunBelowTheControlThreadWhenAsked) {
  // Priority 0 (the default): an I/O thread stays SCHED_OTHER.
  gpt::rt::set_io_thread_priority(0);
  int policy = -1;
  sched_param sp{};
  std::thread([&] {
    EXPECT_TRUE(gpt::rt::enter_io_thread());
    pthread_getschedparam(pthread_self(), &policy, &sp);
  }).join();
  EXPECT_EQ(policy, SCHED_OTHER);
  // Asked for SCHED_FIFO 70: raised where the kernel allows it, else counted as refused.
  gpt::rt::set_io_thread_priority(70);
  EXPECT_EQ(gpt::rt::io_thread_priority(), 70);
  const unsigned raised0 = gpt::rt::io_threads_raised(), refused0 = gpt::rt::io_threads_refused();
  bool ok = false;
  std::thread([&] {
    ok = gpt::rt::enter_io_thread();
    pthread_getschedparam(pthread_self(), &policy, &sp);
  }).join();
  gpt::rt::set_io_thread_priority(0);
  if (!ok) {
    EXPECT_EQ(gpt::rt::io_threads_refused(), refused0 + 1);
    GTEST_SKIP() << "SCHED_FIFO refused here (no CAP_SYS_NICE / RLIMIT_RTPRIO): the refusal is counted";
  }
  EXPECT_EQ(gpt::rt::io_threads_raised(), raised0 + 1);
  EXPECT_EQ(policy, SCHED_FIFO);
  EXPECT_EQ(sp.sched_priority, 70);
  gpt::rt::set_io_thread_priority(150);  // clamped to the kernel's range
  EXPECT_EQ(gpt::rt::io_thread_priority(), 99);
  gpt::rt::set_io_thread_priority(0);
}
