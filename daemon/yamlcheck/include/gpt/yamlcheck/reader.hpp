// gpt/yamlcheck/reader.hpp — strict, all-errors-at-once YAML reading.
//
// Used by every loader (device config, scenarios). A Reader walks one YAML
// mapping; each get/opt call consumes a key, checks its type and range and
// records an Issue (file, line, column, key path, message) instead of
// throwing, so one pass reports every problem. finish() reports keys that
// were never consumed (unknown keys). Loaders read into a local copy and
// only publish it if the ErrorList is empty: nothing is half-applied.
//
// Not for the control thread (allocates, may throw LoadError).
#pragma once

#include <yaml-cpp/yaml.h>

#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace gpt::yamlcheck {

struct Issue {
  std::string file;
  int line = 0;    ///< 1-based; 0 = unknown
  int column = 0;  ///< 1-based; 0 = unknown
  std::string path;
  std::string message;
  /// "file:line:column: key.path: message"
  std::string str() const;
};

class ErrorList {
 public:
  void add(Issue i) { issues_.push_back(std::move(i)); }
  bool empty() const { return issues_.empty(); }
  const std::vector<Issue>& issues() const { return issues_; }
  /// One issue per line.
  std::string str() const;

 private:
  std::vector<Issue> issues_;
};

/// Thrown by loaders when an ErrorList is not empty.
class LoadError : public std::runtime_error {
 public:
  explicit LoadError(ErrorList errors);
  const ErrorList& errors() const { return errors_; }

 private:
  ErrorList errors_;
};

struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;  ///< true: value must be > lo
  bool hi_open = false;  ///< true: value must be < hi
};
inline Range at_least(double lo) { return Range{lo, std::numeric_limits<double>::infinity(), false, false}; }
inline Range above(double lo) { return Range{lo, std::numeric_limits<double>::infinity(), true, false}; }
inline Range between(double lo, double hi) { return Range{lo, hi, false, false}; }

/// Parse a file (or a string, with a display name). On syntax errors records
/// an Issue and returns a null node.
YAML::Node parse_file(const std::string& file, ErrorList& errs);
YAML::Node parse_string(const std::string& text, const std::string& display_name, ErrorList& errs);
/// The whole text of a regular file (the checks and messages of parse_file);
/// false with an Issue otherwise.
bool read_file(const std::string& file, std::string& out, ErrorList& errs);

class Reader {
 public:
  /// `node` must be a mapping (or null → empty mapping when allow_null).
  Reader(YAML::Node node, std::string file, std::string path, ErrorList& errs);

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  ErrorList& errors() { return *errs_; }
  bool ok() const { return ok_; }
  bool has(const char* key) const;
  /// The mapping this reader walks (to hand a sub-section to its own loader).
  const YAML::Node& node() const { return node_; }

  // Required keys: a missing key is an Issue. Optional keys: `out` keeps
  // its (default) value when the key is absent. Both return true when the
  // key was present and valid.
  bool get(const char* key, double& out, Range r = {});
  bool opt(const char* key, double& out, Range r = {});
  bool get(const char* key, int& out, Range r = {});
  bool opt(const char* key, int& out, Range r = {});
  bool get(const char* key, bool& out);
  bool opt(const char* key, bool& out);
  /// Text must be valid UTF-8 without noncharacters (text_problem() of
  /// gpt/yamlcheck/emit.hpp), so that canonical YAML can write it back.
  bool get(const char* key, std::string& out);
  bool opt(const char* key, std::string& out);
  /// One of `names`; out = index into names.
  bool get_enum(const char* key, int& out, const std::vector<std::string>& names);
  bool opt_enum(const char* key, int& out, const std::vector<std::string>& names);

  /// A nested mapping. Missing (optional) → a Reader over an empty map.
  Reader child(const char* key, bool required = false);
  /// A sequence of mappings; each element becomes a Reader ("key[3]").
  std::vector<Reader> sequence(const char* key, bool required = false);
  /// A sequence of numbers.
  bool opt_numbers(const char* key, std::vector<double>& out, Range r = {});

  /// A list of names, each one of `allowed`, none twice.
  bool opt_names(const char* key, std::vector<std::string>& out, const std::vector<std::string>& allowed);

  /// Report an Issue located at this mapping (or at `key` if present).
  void error(const std::string& message, const char* key = nullptr);
  /// Every key and scalar below this node is text the emitter writes back
  /// unchanged (text_problem, gpt/yamlcheck/emit.hpp); each one that is not
  /// is an error at its own line. For a subtree kept as a node (a device
  /// entry that its driver reads later). True when all are.
  bool check_texts();

  /// Report every key of this mapping that no call consumed.
  void finish();

 private:
  /// One pair of the mapping, in document order. A key that is not a
  /// scalar has an empty `key` and matches no lookup (finish() names it).
  struct Entry {
    std::string key;
    YAML::Node key_node;
    YAML::Node value;
    bool used = false;
  };
  YAML::Node lookup(const char* key, bool required);
  YAML::Node at(const char* key) const;  ///< read-only lookup (adds nothing to the document)
  void issue_at(const YAML::Node& n, const std::string& path, const std::string& msg);
  std::string sub(const char* key) const;
  bool check_range(const YAML::Node& n, const std::string& p, double v, Range r);
  bool scalar_double(const YAML::Node& n, const std::string& p, double& out, Range r);

  YAML::Node node_;
  std::string file_;
  std::string path_;
  ErrorList* errs_;
  std::vector<Entry> entries_;
  bool ok_ = true;
};

}  // namespace gpt::yamlcheck
