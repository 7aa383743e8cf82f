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

#include "gpt/core/params_fields.hpp"
#include "gpt/yamlcheck/reader.hpp"

namespace gpt::config {

using yamlcheck::between;
using yamlcheck::ErrorList;
using yamlcheck::Reader;

namespace {

const std::vector<std::string> kBackends{"sim", "rig"};

yamlcheck::Range range_of(const core::Bound& b) { return yamlcheck::Range{b.lo, b.hi, b.lo_open, b.hi_open}; }

/// Reads YAML through the core's field list.
struct YamlIn {
  Reader* top;
  std::vector<Reader> stack;  ///< open sections below top
  Reader& cur() { return stack.empty() ? *top : stack.back(); }
  void section(const char* key, const auto& body) {
    stack.push_back(cur().child(key));
    body();
    stack.back().finish();
    stack.pop_back();
  }
  void real(const char* key, double& v, const core::Bound& b, const char*, const char*) {
    cur().opt(key, v, range_of(b));
  }
  void integer(const char* key, int& v, const core::Bound& b, const char*, const char*) {
    cur().opt(key, v, range_of(b));
  }
  void flag(const char* key, bool& v, const char*) { cur().opt(key, v); }
  template <class E, std::size_t N>
  void choice(const char* key, E& v, const std::array<const char*, N>& names, const char*) {
    const std::vector<std::string> n(names.begin(), names.end());
    int i = static_cast<int>(v);
    if (cur().opt_enum(key, i, n)) v = static_cast<E>(i);
  }
};

Config read(const YAML::Node& root, const std::string& file, ErrorList& errs) {
  Reader top(root, file, "", errs);
  int profile = 0;
  const std::vector<std::string> profiles(core::kProfileNames.begin(), core::kProfileNames.end());
  top.opt_enum("profile", profile, profiles);
  Config c;
  c.source = file;
  if (profile == 1) c.params = core::force_display_defaults();
  c.params.profile = static_cast<core::DeviceProfile>(profile);
  core::Params& p = c.params;

  YamlIn in{&top, {}};
  core::visit_params(p, in);
  core::check_params_consistency(p, [&](const char* section, const char* key, const char* msg) {
    top.child(section).error(msg, key);
  });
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
    r.opt("record_min_free_min", d.record_min_free_min, between(0, 10080));
    if (d.telemetry_rate_Hz > p.control_rate_Hz) {
      r.error("must not exceed control_rate_Hz", "telemetry_rate_Hz");
    }
    r.finish();
  }
  for (Reader& dev : top.sequence("devices")) c.devices.push_back(dev.node());
  if (c.daemon.backend == "rig" && c.devices.empty()) {
    top.error("daemon.backend is rig but there is no devices: section naming the rig's devices", "devices");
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
  std::string str(buf, res.ptr);
  // Keep it a YAML float when it looks like an integer.
  if (str.find_first_of(".eEn") == std::string::npos) str += ".0";
  return str;
}

/// Writes canonical YAML through the core's field list.
struct YamlOut {
  std::ostringstream& os;
  std::string indent;
  void section(const char* key, const auto& body) {
    os << indent << key << ":\n";
    indent += "  ";
    body();
    indent.resize(indent.size() - 2);
  }
  void real(const char* key, double v, const core::Bound&, const char*, const char*) {
    os << indent << key << ": " << num(v) << "\n";
  }
  void integer(const char* key, int v, const core::Bound&, const char*, const char*) {
    os << indent << key << ": " << v << "\n";
  }
  void flag(const char* key, bool v, const char*) { os << indent << key << ": " << (v ? "true" : "false") << "\n"; }
  template <class E, std::size_t N>
  void choice(const char* key, E v, const std::array<const char*, N>& names, const char*) {
    os << indent << key << ": " << names[static_cast<std::size_t>(v)] << "\n";
  }
};

}  // namespace

std::string to_yaml(const Config& c) {
  const core::Params& p = c.params;
  std::ostringstream os;
  os << "profile: " << core::kProfileNames[static_cast<std::size_t>(p.profile)] << "\n";
  YamlOut out{os, ""};
  core::visit_params(p, out);
  const auto& d = c.daemon;
  YAML::Emitter dir;  // a quoted scalar, whatever the directory name holds
  dir << YAML::DoubleQuoted << d.record_dir;
  os << "daemon:\n  rt_priority: " << d.rt_priority << "\n  lock_memory: " << (d.lock_memory ? "true" : "false")
     << "\n  cpu: " << d.cpu << "\n  telemetry_rate_Hz: " << num(d.telemetry_rate_Hz)
     << "\n  stats_window_s: " << num(d.stats_window_s) << "\n  backend: " << d.backend
     << "\n  record_dir: " << dir.c_str() << "\n  record_min_free_min: " << num(d.record_min_free_min) << "\n";
  if (!c.devices.empty()) {
    YAML::Emitter e;
    e << YAML::BeginMap << YAML::Key << "devices" << YAML::Value << YAML::BeginSeq;
    for (const YAML::Node& n : c.devices) e << n;
    e << YAML::EndSeq << YAML::EndMap;
    os << e.c_str() << "\n";
  }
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
