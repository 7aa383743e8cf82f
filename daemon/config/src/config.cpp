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
#include <filesystem>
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

/// Files of a base chain at most (the file itself, its base, the base's base, ...).
constexpr std::size_t kMaxChain = 8;

Config load_chain(const std::string& path, std::vector<std::string>& chain, ErrorList& errs);

/// The chain as the loop error names it: "a.yaml -> b.yaml -> a.yaml".
std::string chain_text(const std::vector<std::string>& chain, const std::string& next) {
  std::string s;
  for (const std::string& f : chain) s += f + " -> ";
  return s + next;
}

/// The base a file names (`base:`, relative to the file) loaded into `c`;
/// false, with the error at the `base:` key, when there is none to load.
/// `chain`: the files that named this one as their base, outermost first;
/// null for a string, which cannot name a base.
bool load_base(Reader& top, const std::string& file, std::vector<std::string>* chain, ErrorList& errs,
               std::string& base, Config& c) {
  if (chain == nullptr) {
    top.opt("base", base);
    top.error("only a configuration file can name a base (a path relative to that file)", "base");
    return false;
  }
  if (!top.opt("base", base)) return false;
  if (base.empty()) {
    top.error("must name a configuration file", "base");
    return false;
  }
  namespace fs = std::filesystem;
  const fs::path bp = fs::path(file).parent_path() / base;
  const std::string shown = bp.lexically_normal().string();
  std::error_code ec;
  const std::string key = fs::weakly_canonical(bp, ec).string();
  for (const std::string& f : *chain) {
    if (fs::weakly_canonical(f, ec).string() == key) {
      top.error("a loop of bases: " + chain_text(*chain, shown), "base");
      return false;
    }
  }
  if (chain->size() >= kMaxChain) {
    top.error("more than " + std::to_string(kMaxChain) + " files in the chain of bases: " + chain_text(*chain, shown),
              "base");
    return false;
  }
  const std::size_t before = errs.issues().size();
  c = load_chain(shown, *chain, errs);
  if (errs.issues().size() == before) return true;
  top.error("the base " + shown + " did not load (its errors above)", "base");
  c = Config{};
  return false;
}

/// One file's keys over the embedded defaults, or over the Config of its
/// `base:`. Every key is optional, so a key the file leaves out keeps the
/// value below it; `devices:` replaces the whole list. When the base fails,
/// the file's own keys are still checked (every error at once) over the
/// defaults, but not their combinations, as the values below are unknown.
Config read(const YAML::Node& root, const std::string& file, ErrorList& errs, std::vector<std::string>* chain) {
  Reader top(root, file, "", errs);
  Config c;
  bool have_base = false, base_failed = false;
  std::string base;
  if (top.has("base")) {
    have_base = load_base(top, file, chain, errs, base, c);
    base_failed = !have_base;
  }
  c.source = file;
  const std::vector<std::string> profiles(core::kProfileNames.begin(), core::kProfileNames.end());
  int profile = static_cast<int>(c.params.profile);
  if (top.opt_enum("profile", profile, profiles)) {
    if (have_base && profile != static_cast<int>(c.params.profile)) {
      top.error(std::string("must be the base's profile (") +
                    core::kProfileNames[static_cast<std::size_t>(c.params.profile)] + " in " + base +
                    "): a file over a base changes values, not the device",
                "profile");
      base_failed = true;  // the rest is read over the base's device, its combinations not judged
    } else if (!have_base) {
      if (profile == 1) c.params = core::force_display_defaults();
      c.params.profile = static_cast<core::DeviceProfile>(profile);
    }
  }
  core::Params& p = c.params;

  YamlIn in{&top, {}};
  core::visit_params(p, in);
  if (!base_failed) {
    core::check_params_consistency(p, [&](const char* section, const char* key, const char* msg) {
      top.child(section).error(msg, key);
    });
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
    r.opt("record_min_free_min", d.record_min_free_min, between(0, 10080));
    if (!base_failed && d.telemetry_rate_Hz > p.control_rate_Hz) {
      r.error("must not exceed control_rate_Hz", "telemetry_rate_Hz");
    }
    r.finish();
  }
  if (top.has("devices")) c.devices.clear();  // over a base: the file's list replaces the base's
  for (Reader& dev : top.sequence("devices")) {
    // Kept as a node for its driver; its text must survive the canonical YAML.
    dev.check_texts();
    c.devices.push_back(dev.node());
  }
  if (!base_failed && c.daemon.backend == "rig" && c.devices.empty()) {
    top.error("daemon.backend is rig but there is no devices: section naming the rig's devices", "devices");
  }
  top.finish();
  return c;
}

}  // namespace

Config defaults() { return Config{}; }

namespace {

Config load_chain(const std::string& path, std::vector<std::string>& chain, ErrorList& errs) {
  const std::size_t before = errs.issues().size();
  YAML::Node root = yamlcheck::parse_file(path, errs);
  if (errs.issues().size() != before) return Config{};
  chain.push_back(path);
  Config c = read(root, path, errs, &chain);
  chain.pop_back();
  return c;
}

}  // namespace

Config load_file(const std::string& path) {
  ErrorList errs;
  std::vector<std::string> chain;
  Config c = load_chain(path, chain, errs);
  if (!errs.empty()) throw yamlcheck::LoadError(std::move(errs));
  return c;
}

Config load_string(const std::string& text, const std::string& display_name) {
  ErrorList errs;
  YAML::Node root = yamlcheck::parse_string(text, display_name, errs);
  if (!errs.empty()) throw yamlcheck::LoadError(std::move(errs));
  Config c = read(root, display_name, errs, nullptr);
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
