// Device profile and controller parameters from YAML (see config.hpp).
//
// The YAML layout mirrors gpt::core::Params field by field; the key path of
// every value is its field path (`brake.ramp_time_s`). config/gpt.yaml is
// the commented reference of every key.
#include "gpt/config/config.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>

#include "gpt/core/params_fields.hpp"
#include "gpt/yamlcheck/emit.hpp"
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

/// Writes canonical YAML through the core's field list, into yaml-cpp's
/// emitter: one block mapping per section, numbers as plain scalars in their
/// shortest round-trip form.
struct YamlOut {
  YAML::Emitter& e;
  void section(const char* key, const auto& body) {
    e << YAML::Key << key << YAML::Value << YAML::BeginMap;
    body();
    e << YAML::EndMap;
  }
  void real(const char* key, double v, const core::Bound&, const char*, const char*) {
    e << YAML::Key << key << YAML::Value << num(v);
  }
  void integer(const char* key, int v, const core::Bound&, const char*, const char*) {
    e << YAML::Key << key << YAML::Value << v;
  }
  void flag(const char* key, bool v, const char*) { e << YAML::Key << key << YAML::Value << v; }
  template <class E, std::size_t N>
  void choice(const char* key, E v, const std::array<const char*, N>& names, const char*) {
    e << YAML::Key << key << YAML::Value << names[static_cast<std::size_t>(v)];
  }
};

}  // namespace

std::string to_yaml(const Config& c) {
  const core::Params& p = c.params;
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "profile" << YAML::Value << core::kProfileNames[static_cast<std::size_t>(p.profile)];
  YamlOut out{e};
  core::visit_params(p, out);
  const auto& d = c.daemon;
  e << YAML::Key << "daemon" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "rt_priority" << YAML::Value << d.rt_priority;
  e << YAML::Key << "lock_memory" << YAML::Value << d.lock_memory;
  e << YAML::Key << "cpu" << YAML::Value << d.cpu;
  e << YAML::Key << "telemetry_rate_Hz" << YAML::Value << num(d.telemetry_rate_Hz);
  e << YAML::Key << "stats_window_s" << YAML::Value << num(d.stats_window_s);
  e << YAML::Key << "backend" << YAML::Value << d.backend;
  e << YAML::Key << "record_dir" << YAML::Value;
  yamlcheck::emit_text(e, d.record_dir);
  e << YAML::Key << "record_min_free_min" << YAML::Value << num(d.record_min_free_min);
  e << YAML::EndMap;
  if (!c.devices.empty()) {
    e << YAML::Key << "devices" << YAML::Value << YAML::BeginSeq;
    for (const YAML::Node& n : c.devices) yamlcheck::emit_node(e, n);
    e << YAML::EndSeq;
  }
  e << YAML::EndMap;
  if (!e.good()) throw std::logic_error("config::to_yaml: YAML emitter: " + e.GetLastError());
  return std::string(e.c_str(), e.size()) + "\n";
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
