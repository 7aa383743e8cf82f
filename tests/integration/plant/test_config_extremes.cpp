// Configurations nobody tuned: every number of the field list
// (gpt/core/params_fields.hpp) set, one at a time, to each end of the range
// the config loader accepts, on top of config/gpt-plus.yaml (every controller
// option on) and config/gpt.yaml (the seed's controllers). Each override is a
// site file `base: <shipped>` + the one key, loaded as gptd loads it; what
// the loader refuses (a rule joining two fields, check_params_consistency)
// is counted and skipped. What it accepts runs a short trial through the
// loop gptd ships (closed_loop.hpp): walk, Stop, Reel the cable in. On every
// tick, DESIGN §9.3 for the configuration in force: the brake command within
// [0, brake.max_current_A], the motor within motor.max_current_A, the desired
// force never above supervisor.max_force_N, nothing non-finite (no
// non_finite fault), no failed plant step; and §9.8: nothing resists after
// Stop once brake.release_time_s has passed.
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <string>
#include <vector>

#include "gpt/config/config.hpp"
#include "gpt/core/params_fields.hpp"
#include "gpt/core/types.hpp"
#include "gpt/plant/scenario.hpp"
#include "gpt/yamlcheck/reader.hpp"
#include "closed_loop.hpp"
#include "safety_metrics.hpp"
#include "shipped_files.hpp"

using namespace gpt::plant;
using namespace gpt::plant::test;
namespace core = gpt::core;

namespace {

struct Field {
  std::string key;  ///< dotted path, "brake.ramp_time_s"
  core::Bound bound;
  bool integer = false;
};

/// Every number of the field list with its bound.
struct Numbers : core::KeyPath {
  std::vector<Field> out;
  void real(const char* k, double, const core::Bound& b, const char*, const char*) { out.push_back({key(k), b}); }
  void integer(const char* k, int, const core::Bound& b, const char*, const char*) {
    out.push_back({key(k), b, true});
  }
  void flag(const char*, bool, const char*) {}
  template <class E, std::size_t N>
  void choice(const char*, E, const std::array<const char*, N>&, const char*) {}
};

std::string number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// The ends of a bound that the loader takes: a closed end itself, an open
/// one nudged inside; an infinite upper end is replaced by 1e6 above the lower.
std::vector<double> ends(const Field& f) {
  const core::Bound& b = f.bound;
  auto inside = [&](double v, double towards) {
    if (f.integer) return std::round(v + (towards > v ? 1.0 : -1.0));
    const double step = std::max(1e-9, std::fabs(v) * 1e-9);
    return v + (towards > v ? step : -step);
  };
  const double hi = std::isfinite(b.hi) ? b.hi : b.lo + 1e6;
  const double lo = b.lo_open ? inside(b.lo, hi) : b.lo;
  const double top = b.hi_open && std::isfinite(b.hi) ? inside(b.hi, lo) : hi;
  return {lo, top};
}

/// `base: <shipped file>` and the one key, as a site's config would say it.
std::string site_yaml(const char* shipped, const std::string& key, double v) {
  std::string y = "base: " + source_path(std::string("config/") + shipped) + "\n";
  std::string indent;
  std::size_t from = 0;
  for (std::size_t dot = key.find('.'); dot != std::string::npos; dot = key.find('.', from)) {
    y += indent + key.substr(from, dot - from) + ":\n";
    indent += "  ";
    from = dot + 1;
  }
  return y + indent + key.substr(from) + ": " + number(v) + "\n";
}

/// A short trial of the default walker: 56 N from 1 s, Stop at 8 s (mid-walk),
/// harness off at the walk's end + 2 s, Reel at 17 s, end at 40 s (the reel
/// takes ≈ 25 s at eq. 3.3.1's speed; a slower configured reel is cut short).
Scenario short_trial() {
  Scenario s = default_scenario();
  s.script.clear();
  ScriptCommand start, stop, reel;
  start.t_s = 1.0;
  start.kind = ScriptKind::kStart;
  start.force_N = 56.0;
  stop.t_s = 8.0;
  stop.kind = ScriptKind::kStop;
  reel.t_s = 17.0;
  reel.kind = ScriptKind::kReel;
  s.script = {start, stop, reel};
  s.end_time_s = 40.0;
  return s;
}

struct Tally {
  int runs = 0, refused = 0, trials = 0;
  std::vector<std::string> motor_error;  ///< overrides that ended in Motor Error (the §3.3.4 checks, as configured)
};

void check(const char* shipped, const Field& f, double v, const Scenario& sc, const std::string& file, Tally& t) {
  const std::string yaml = site_yaml(shipped, f.key, v);
  {
    std::ofstream(file) << yaml;
  }
  core::Params p;
  try {
    p = gpt::config::load_file(file).params;
  } catch (const gpt::yamlcheck::LoadError&) {
    ++t.refused;
    return;
  }
  const RunResult rr = run_closed_loop(sc, p);
  ++t.runs;
  t.trials += rr.trials_started;
  const std::string what = std::string(shipped) + " with " + f.key + " = " + number(v);
  EXPECT_EQ(rr.stats.failures, 0u) << "plant steps failed: " << what;
  const double stop_s = sc.script[1].t_s;
  int shown = 0;
  bool motor_error = false;
  for (const Sample& a : rr.samples) {
    motor_error |= a.state == core::State::kMotorError;
    const bool ok = outputs_bounded(a, p) && (a.faults & core::kFaultNonFinite) == 0 &&
                    (a.t_s < stop_s + p.brake.release_time_s + 0.002 || a.state != core::State::kResisting);
    if (!ok && shown++ < 2) {
      ADD_FAILURE() << what << ": t " << a.t_s << " brake " << a.brake_cmd_A << " A, motor " << a.motor_cmd_A
                    << " A, desired " << a.force_des_N << " N, state " << static_cast<int>(a.state) << ", faults "
                    << a.faults;
    }
  }
  if (motor_error) t.motor_error.push_back(what);
}

TEST(ConfigExtremes, EveryNumberAtEitherEndKeepsTheOutputsBounded) {
  Numbers n;
  core::Params defaults;
  core::visit_params(defaults, n);
  ASSERT_GT(n.out.size(), 50u);
  const Scenario sc = short_trial();
  const std::string file =
      (std::filesystem::temp_directory_path() / ("gpt-config-extremes-" + std::to_string(::getpid()) + ".yaml"))
          .string();
  Tally t;
  for (const char* shipped : {"gpt-plus.yaml", "gpt.yaml"})
    for (const Field& f : n.out)
      for (double v : ends(f)) check(shipped, f, v, sc, file, t);
  std::filesystem::remove(file);
  std::printf("[config extremes] %zu numbers x 2 ends x 2 configurations: %d ran (%d trials), %d refused by the "
              "loader's cross-field rules\n",
              n.out.size(), t.runs, t.trials, t.refused);
  for (const std::string& m : t.motor_error) std::printf("[config extremes] Motor Error: %s\n", m.c_str());
  EXPECT_GT(t.runs, t.refused) << "most ends are configurations the loader takes";
}

}  // namespace
