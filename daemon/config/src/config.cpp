// Device profile and controller parameters from YAML (see config.hpp).
//
// The YAML layout mirrors gpt::core::Params field by field; the key path of
// every value is its field path (`brake.ramp_time_s`). config/gpt.yaml is
// the commented reference of every key.
#include "gpt/config/config.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <sstream>

#include "gpt/yamlcheck/reader.hpp"

namespace gpt::config {

using yamlcheck::above;
using yamlcheck::at_least;
using yamlcheck::between;
using yamlcheck::ErrorList;
using yamlcheck::Reader;

namespace {

/// (lo, hi]: strictly above lo, at most hi.
yamlcheck::Range above_upto(double lo, double hi) { return yamlcheck::Range{lo, hi, true, false}; }

const std::vector<std::string> kProfiles{"gpt", "force_display"};
const std::vector<std::string> kBrakeModels{"gpt_power", "force_display_hysteresis"};
const std::vector<std::string> kBackends{"sim"};

void read_power(Reader& parent, const char* key, core::PowerModel& m) {
  Reader r = parent.child(key);
  r.opt("c0_A", m.c0_A, between(-10, 10));
  r.opt("c1_A", m.c1_A, between(-100, 100));
  r.opt("c2_A", m.c2_A, between(-100, 100));
  r.opt("c3_A", m.c3_A, between(-100, 100));
  r.finish();
}

Config read(const YAML::Node& root, const std::string& file, ErrorList& errs) {
  Reader top(root, file, "", errs);
  int profile = 0;
  top.opt_enum("profile", profile, kProfiles);
  Config c;
  c.source = file;
  if (profile == 1) c.params = core::force_display_defaults();
  c.params.profile = static_cast<core::DeviceProfile>(profile);
  core::Params& p = c.params;

  top.opt("control_rate_Hz", p.control_rate_Hz, between(10, 10000));

  {
    Reader r = top.child("spool");
    r.opt("radius_m", p.spool.radius_m, above_upto(0.001, 0.2));
    r.opt("encoder_counts_per_rev", p.spool.encoder_counts_per_rev, between(4, 1 << 24));
    r.finish();
  }
  {
    Reader r = top.child("brake");
    int model = static_cast<int>(p.brake.model);
    if (r.opt_enum("model", model, kBrakeModels)) p.brake.model = static_cast<core::BrakeModel>(model);
    read_power(r, "gpt", p.brake.gpt);
    read_power(r, "rising", p.brake.rising);
    read_power(r, "falling", p.brake.falling);
    r.opt("max_torque_Nm", p.brake.max_torque_Nm, above_upto(0, 100));
    r.opt("max_current_A", p.brake.max_current_A, above_upto(0, 10));
    r.opt("ramp_time_s", p.brake.ramp_time_s, between(0, 0.5));
    r.opt("lock_torque_Nm", p.brake.lock_torque_Nm, above_upto(0, 100));
    r.opt("rate_limit_A_s", p.brake.rate_limit_A_s, above_upto(0, 1e6));
    r.opt("compensate_walking_angle", p.brake.compensate_walking_angle);
    if (p.brake.lock_torque_Nm > p.brake.max_torque_Nm) {
      r.error("must not exceed brake.max_torque_Nm", "lock_torque_Nm");
    }
    r.finish();
  }
  {
    Reader r = top.child("motor");
    r.opt("kt_Nm_A", p.motor.kt_Nm_A, above_upto(0, 10));
    r.opt("max_current_A", p.motor.max_current_A, above_upto(0, 50));
    r.opt("friction_comp_Nm", p.motor.friction_comp_Nm, between(0, 0.15));
    r.opt("reel_tau0_Nm", p.motor.reel_tau0_Nm, between(0, 0.3));
    r.opt("reel_gain_Nms", p.motor.reel_gain_Nms, between(0, 1.0));
    r.opt("reel_speed_rad_s", p.motor.reel_speed_rad_s, between(1, 60));
    r.opt("rate_limit_A_s", p.motor.rate_limit_A_s, above_upto(0, 1e6));
    r.finish();
  }
  {
    Reader r = top.child("gait");
    r.opt("link_timeout_s", p.gait.link_timeout_s, between(0.005, 5));
    r.finish();
  }
  {
    Reader r = top.child("supervisor");
    auto& s = p.supervisor;
    r.opt("resisting_timer_s", s.resisting_timer_s, between(0, 1));
    r.opt("motor_error_speed_rad_s", s.motor_error_speed_rad_s, above_upto(0, 100));
    r.opt("motor_error_window_s", s.motor_error_window_s, between(0, 1));
    r.opt("reel_overspeed_rad_s", s.reel_overspeed_rad_s, above_upto(0, 1000));
    r.opt("reel_coast_s", s.reel_coast_s, between(0, 5));
    r.opt("reel_done_angle_rad", s.reel_done_angle_rad, between(0, 100));
    r.opt("reel_timeout_s", s.reel_timeout_s, above_upto(0, 3600));
    r.opt("max_force_N", s.max_force_N, above_upto(0, 1000));
    if (s.reel_overspeed_rad_s <= p.motor.reel_speed_rad_s) {
      r.error("must exceed motor.reel_speed_rad_s, or every reel would be a runaway", "reel_overspeed_rad_s");
    }
    if (p.spool.radius_m > 0 && s.max_force_N * p.spool.radius_m > p.brake.max_torque_Nm + 1e-12) {
      r.error("max_force_N x spool.radius_m exceeds brake.max_torque_Nm", "max_force_N");
    }
    r.finish();
  }
  {
    Reader r = top.child("force_display");
    auto& f = p.force_display;
    r.opt("reel_threshold_rad", f.reel_threshold_rad, between(0, 100));
    r.opt("free_space_comp_Nm", f.free_space_comp_Nm, between(0, 0.15));
    r.opt("sonar_timeout_s", f.sonar_timeout_s, between(0.01, 5));
    r.opt("reel_kp_1_s2", f.reel_kp_1_s2, at_least(0));
    r.opt("reel_kd_1_s", f.reel_kd_1_s, at_least(0));
    r.opt("inertia_kgm2", f.inertia_kgm2, above_upto(0, 1));
    r.opt("damping_Nms", f.damping_Nms, between(0, 1));
    r.opt("friction_Nm", f.friction_Nm, between(0, 1));
    r.finish();
  }
  {
    Reader r = top.child("ident");
    auto& i = p.ident;
    r.opt("amplitude_rad", i.amplitude_rad, above_upto(0, 1000));
    r.opt("kp_1_s2", i.kp_1_s2, at_least(0));
    r.opt("kd_1_s", i.kd_1_s, at_least(0));
    r.opt("friction_Nm", i.friction_Nm, between(0, 1));
    r.opt("gamma_J", i.gamma_J, at_least(0));
    r.opt("gamma_b", i.gamma_b, at_least(0));
    r.opt("J0_kgm2", i.J0_kgm2, above_upto(0, 1));
    r.opt("b0_Nms", i.b0_Nms, between(0, 1));
    r.finish();
  }
  {
    Reader r = top.child("daemon");
    auto& d = c.daemon;
    r.opt("rt_priority", d.rt_priority, between(1, 99));
    r.opt("lock_memory", d.lock_memory);
    r.opt("cpu", d.cpu, between(-1, 1023));
    r.opt("telemetry_rate_Hz", d.telemetry_rate_Hz, between(1, 10000));
    r.opt("stats_window_s", d.stats_window_s, between(0.01, 3600));
    int backend = 0;
    if (r.opt_enum("backend", backend, kBackends)) d.backend = kBackends[static_cast<std::size_t>(backend)];
    r.opt("record_dir", d.record_dir);
    if (d.telemetry_rate_Hz > p.control_rate_Hz) {
      r.error("must not exceed control_rate_Hz", "telemetry_rate_Hz");
    }
    r.finish();
  }
  top.finish();
  return c;
}

}  // namespace

Config defaults() { return Config{}; }

Config load_file(const std::string& path) {
  ErrorList errs;
  YAML::Node root = yamlcheck::parse_file(path, errs);
  if (!errs.empty()) throw yamlcheck::LoadError(std::move(errs));
  Config c = read(root, path, errs);
  if (!errs.empty()) throw yamlcheck::LoadError(std::move(errs));
  return c;
}

Config load_string(const std::string& text, const std::string& display_name) {
  ErrorList errs;
  YAML::Node root = yamlcheck::parse_string(text, display_name, errs);
  if (!errs.empty()) throw yamlcheck::LoadError(std::move(errs));
  Config c = read(root, display_name, errs);
  if (!errs.empty()) throw yamlcheck::LoadError(std::move(errs));
  return c;
}

namespace {

std::string num(double v) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, res.ptr);
  // Keep it a YAML float when it looks like an integer.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

void power(std::ostringstream& os, const char* key, const core::PowerModel& m) {
  os << "  " << key << ": {c0_A: " << num(m.c0_A) << ", c1_A: " << num(m.c1_A) << ", c2_A: " << num(m.c2_A)
     << ", c3_A: " << num(m.c3_A) << "}\n";
}

}  // namespace

std::string to_yaml(const Config& c) {
  const core::Params& p = c.params;
  std::ostringstream os;
  os << "profile: " << kProfiles[static_cast<std::size_t>(p.profile)] << "\n";
  os << "control_rate_Hz: " << num(p.control_rate_Hz) << "\n";
  os << "spool:\n  radius_m: " << num(p.spool.radius_m) << "\n  encoder_counts_per_rev: "
     << p.spool.encoder_counts_per_rev << "\n";
  os << "brake:\n  model: " << kBrakeModels[static_cast<std::size_t>(p.brake.model)] << "\n";
  power(os, "gpt", p.brake.gpt);
  power(os, "rising", p.brake.rising);
  power(os, "falling", p.brake.falling);
  os << "  max_torque_Nm: " << num(p.brake.max_torque_Nm) << "\n  max_current_A: " << num(p.brake.max_current_A)
     << "\n  ramp_time_s: " << num(p.brake.ramp_time_s) << "\n  lock_torque_Nm: " << num(p.brake.lock_torque_Nm)
     << "\n  rate_limit_A_s: " << num(p.brake.rate_limit_A_s)
     << "\n  compensate_walking_angle: " << (p.brake.compensate_walking_angle ? "true" : "false") << "\n";
  os << "motor:\n  kt_Nm_A: " << num(p.motor.kt_Nm_A) << "\n  max_current_A: " << num(p.motor.max_current_A)
     << "\n  friction_comp_Nm: " << num(p.motor.friction_comp_Nm) << "\n  reel_tau0_Nm: " << num(p.motor.reel_tau0_Nm)
     << "\n  reel_gain_Nms: " << num(p.motor.reel_gain_Nms) << "\n  reel_speed_rad_s: " << num(p.motor.reel_speed_rad_s)
     << "\n  rate_limit_A_s: " << num(p.motor.rate_limit_A_s) << "\n";
  os << "gait:\n  link_timeout_s: " << num(p.gait.link_timeout_s) << "\n";
  const auto& s = p.supervisor;
  os << "supervisor:\n  resisting_timer_s: " << num(s.resisting_timer_s)
     << "\n  motor_error_speed_rad_s: " << num(s.motor_error_speed_rad_s)
     << "\n  motor_error_window_s: " << num(s.motor_error_window_s)
     << "\n  reel_overspeed_rad_s: " << num(s.reel_overspeed_rad_s)
     << "\n  reel_coast_s: " << num(s.reel_coast_s)
     << "\n  reel_done_angle_rad: " << num(s.reel_done_angle_rad) << "\n  reel_timeout_s: " << num(s.reel_timeout_s)
     << "\n  max_force_N: " << num(s.max_force_N) << "\n";
  const auto& f = p.force_display;
  os << "force_display:\n  reel_threshold_rad: " << num(f.reel_threshold_rad)
     << "\n  free_space_comp_Nm: " << num(f.free_space_comp_Nm) << "\n  sonar_timeout_s: " << num(f.sonar_timeout_s)
     << "\n  reel_kp_1_s2: " << num(f.reel_kp_1_s2) << "\n  reel_kd_1_s: " << num(f.reel_kd_1_s)
     << "\n  inertia_kgm2: " << num(f.inertia_kgm2) << "\n  damping_Nms: " << num(f.damping_Nms)
     << "\n  friction_Nm: " << num(f.friction_Nm) << "\n";
  const auto& i = p.ident;
  os << "ident:\n  amplitude_rad: " << num(i.amplitude_rad) << "\n  kp_1_s2: " << num(i.kp_1_s2)
     << "\n  kd_1_s: " << num(i.kd_1_s) << "\n  friction_Nm: " << num(i.friction_Nm) << "\n  gamma_J: " << num(i.gamma_J)
     << "\n  gamma_b: " << num(i.gamma_b) << "\n  J0_kgm2: " << num(i.J0_kgm2) << "\n  b0_Nms: " << num(i.b0_Nms)
     << "\n";
  const auto& d = c.daemon;
  os << "daemon:\n  rt_priority: " << d.rt_priority << "\n  lock_memory: " << (d.lock_memory ? "true" : "false")
     << "\n  cpu: " << d.cpu << "\n  telemetry_rate_Hz: " << num(d.telemetry_rate_Hz)
     << "\n  stats_window_s: " << num(d.stats_window_s) << "\n  backend: " << d.backend << "\n  record_dir: \""
     << d.record_dir << "\"\n";
  return os.str();
}

std::string digest(const Config& c) {
  const std::string y = to_yaml(c);
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : y) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace gpt::config
