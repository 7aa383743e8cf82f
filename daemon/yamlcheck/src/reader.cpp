#include "gpt/yamlcheck/reader.hpp"

#include "gpt/yamlcheck/emit.hpp"

#include <sys/stat.h>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <utility>

namespace gpt::yamlcheck {

std::string Issue::str() const {
  std::ostringstream os;
  os << file;
  if (line > 0) os << ':' << line << ':' << column;
  os << ": ";
  if (!path.empty()) os << path << ": ";
  os << message;
  return os.str();
}

std::string ErrorList::str() const {
  std::string s;
  for (const auto& i : issues_) s += i.str() + "\n";
  return s;
}

LoadError::LoadError(ErrorList errors)
    : std::runtime_error(errors.str()), errors_(std::move(errors)) {}

namespace {

constexpr int kMaxDepth = 64;  ///< deeper nesting is refused (no loader needs more than a few levels)

std::string key_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

/// yaml-cpp keeps every pair of a mapping, but a lookup finds only the
/// first: a repeated key would silently lose its later value. Each repeat is
/// an error at the repeat, naming the first occurrence's line.
/// `nodes_left` bounds the walk: an alias (`*a`) repeats its anchor's node,
/// so aliases of aliases expand a short text into more nodes than memory
/// holds, and an alias inside its own anchor is a cycle (a fuzz_config
/// finding: 1.6 GB from 98 bytes). A tree without aliases has fewer nodes
/// than its text has bytes.
void check_keys(const YAML::Node& n, const std::string& name, const std::string& path, int depth, ErrorList& errs,
                std::size_t& nodes_left) {
  if (nodes_left == 0) return;
  if (--nodes_left == 0) {
    errs.add({name, n.Mark().line + 1, n.Mark().column + 1, path,
              "the document expands to more nodes than its text has bytes: aliases (*name) repeat their anchors "
              "(&name) too often"});
    return;
  }
  if (depth > kMaxDepth) {
    errs.add({name, n.Mark().line + 1, n.Mark().column + 1, path,
              "nested deeper than " + std::to_string(kMaxDepth) + " levels"});
    nodes_left = 0;  // one message: beyond it lie aliases, or more of the same nesting
    return;
  }
  if (n.IsMap()) {
    std::vector<std::pair<std::string, YAML::Mark>> seen;
    for (const auto& kv : n) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string();
      if (kv.first.IsScalar()) {
        for (const auto& [k, mark] : seen) {
          if (k == key) {
            // A mapping reached again through an alias reports its repeat once.
            const int line = kv.first.Mark().line + 1, column = kv.first.Mark().column + 1;
            bool reported = false;
            for (const Issue& is : errs.issues()) reported = reported || (is.line == line && is.column == column);
            if (!reported) {
              errs.add({name, line, column, key_path(path, key),
                        "duplicate key (first at line " + std::to_string(mark.line + 1) + ", column " +
                            std::to_string(mark.column + 1) + ")"});
            }
            break;
          }
        }
        seen.emplace_back(key, kv.first.Mark());
      }
      check_keys(kv.second, name, key_path(path, key), depth + 1, errs, nodes_left);
    }
  } else if (n.IsSequence()) {
    std::size_t i = 0;
    for (const auto& item : n) check_keys(item, name, path + "[" + std::to_string(i++) + "]", depth + 1, errs, nodes_left);
  }
}

/// Sees whether a YAML document holds anything (a null is nothing) and where
/// its first content begins, from the parser's events (no nodes are built).
class DocumentProbe : public YAML::EventHandler {
 public:
  bool content = false;
  YAML::Mark first;
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { note(m); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t, const std::string&) override { note(m); }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    note(m);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    note(m);
  }
  void OnMapEnd() override {}

 private:
  void note(const YAML::Mark& m) {
    if (!content) first = m;
    content = true;
  }
};

/// More documents than this is not a file of ours. It also bounds the walk:
/// yaml-cpp's parser can return empty documents without end on a stray
/// flow indicator (a lone `,`), which made YAML::LoadAll grow until it ran
/// out of memory.
constexpr int kMaxDocuments = 64;

/// A file is one document. YAML::Load reads the first and drops the rest
/// unseen: keys after a `---` or `...` would silently not apply. Empty
/// documents (a lone trailing `---`) carry nothing and pass. Only a text
/// with a document marker can hold a second document.
bool one_document(const std::string& text, const std::string& name, ErrorList& errs) {
  if (text.find("---") == std::string::npos && text.find("...") == std::string::npos) return true;
  std::istringstream in(text);
  YAML::Parser parser(in);
  for (int docs = 0;; ++docs) {
    DocumentProbe probe;
    if (!parser.HandleNextDocument(probe)) return true;
    if (docs > 0 && probe.content) {
      errs.add({name, probe.first.line + 1, probe.first.column + 1, "",
                "a second YAML document (after '---' or '...'): a file holds one document, and this one would "
                "be ignored"});
      return false;
    }
    if (docs >= kMaxDocuments) {
      errs.add({name, 0, 0, "",
                "more than " + std::to_string(kMaxDocuments) +
                    " YAML documents, or a stray ',', ']' or '}' that the YAML parser does not get past: a file "
                    "holds one document"});
      return false;
    }
  }
}

YAML::Node parse_impl(const std::string& text, const std::string& name, ErrorList& errs) {
  try {
    std::istringstream in(text);
    YAML::Node n = YAML::Load(in);
    if (!one_document(text, name, errs)) return YAML::Node();
    if (!n.IsDefined() || n.IsNull()) return YAML::Node(YAML::NodeType::Map);
    if (!n.IsMap()) {
      errs.add({name, n.Mark().line + 1, n.Mark().column + 1, "", "top level must be a mapping of keys"});
      return YAML::Node();
    }
    const std::size_t before = errs.issues().size();
    std::size_t nodes_left = text.size() + 2;
    check_keys(n, name, "", 0, errs, nodes_left);
    if (errs.issues().size() != before) return YAML::Node();
    return n;
  } catch (const YAML::Exception& e) {
    errs.add({name, e.mark.line + 1, e.mark.column + 1, "", "YAML syntax error: " + e.msg});
    return YAML::Node();
  }
}

}  // namespace

namespace {
/// Only a regular file: a directory would be read as garbage, a FIFO or a
/// device could block forever.
bool check_regular(const std::string& file, ErrorList& errs) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) {
    errs.add({file, 0, 0, "", std::string("cannot open file: ") + std::strerror(errno)});
    return false;
  }
  if (!S_ISREG(st.st_mode)) {
    errs.add({file, 0, 0, "",
              S_ISDIR(st.st_mode) ? "is a directory, not a YAML file" : "is not a regular file (FIFO, socket or device)"});
    return false;
  }
  return true;
}
}  // namespace

YAML::Node parse_file(const std::string& file, ErrorList& errs) {
  std::string text;
  if (!read_file(file, text, errs)) return YAML::Node();
  return parse_impl(text, file, errs);
}

bool read_file(const std::string& file, std::string& out, ErrorList& errs) {
  if (!check_regular(file, errs)) return false;
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    errs.add({file, 0, 0, "", std::string("cannot open file: ") + std::strerror(errno)});
    return false;
  }
  // One buffer of the file's size (an ostringstream doubles its buffer as
  // it reads: about 2.6 times the file at its peak), then whatever a file
  // that grew meanwhile still has.
  out.clear();
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size > 0 && in) {
    out.resize(static_cast<std::size_t>(size));
    in.read(out.data(), size);
    out.resize(static_cast<std::size_t>(in.gcount()));
  }
  if (!in.bad()) {
    in.clear();
    out.append(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  if (in.bad()) {
    errs.add({file, 0, 0, "", std::string("cannot read file: ") + std::strerror(errno)});
    return false;
  }
  return true;
}

YAML::Node parse_string(const std::string& text, const std::string& name, ErrorList& errs) {
  return parse_impl(text, name, errs);
}

Reader::Reader(YAML::Node node, std::string file, std::string path, ErrorList& errs)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)), errs_(&errs) {
  if (!node_.IsDefined() || node_.IsNull()) {
    node_ = YAML::Node(YAML::NodeType::Map);
  } else if (!node_.IsMap()) {
    issue_at(node_, path_, "must be a mapping of keys");
    node_ = YAML::Node(YAML::NodeType::Map);
  }
  for (const auto& kv : node_) {
    entries_.push_back({kv.first.IsScalar() ? kv.first.Scalar() : std::string(), kv.first, kv.second, false});
  }
}

std::string Reader::sub(const char* key) const { return path_.empty() ? std::string(key) : path_ + "." + key; }

void Reader::issue_at(const YAML::Node& n, const std::string& p, const std::string& msg) {
  ok_ = false;
  int line = 0, col = 0;
  if (n.IsDefined() && n.Mark().line >= 0) {
    line = n.Mark().line + 1;
    col = n.Mark().column + 1;
  }
  errs_->add({file_, line, col, p, msg});
}

void Reader::error(const std::string& message, const char* key) {
  if (key && has(key)) {
    issue_at(at(key), sub(key), message);
  } else {
    issue_at(node_, key ? sub(key) : path_, message);
  }
}

namespace {
/// Why a mapping key that is not a scalar cannot be a key: a key is a name.
/// An empty key (`~: x`) has none; nor has a list or mapping as a key
/// (YAML's complex keys, `[]: x`, `? {a: 1}`), and yaml-cpp cannot read
/// back the form its emitter writes for one.
const char* key_not_a_name(const YAML::Node& key) {
  return key.IsNull() ? "key is empty: a key must be a name (text)"
                      : "key must be a name (text), not a list or mapping";
}

/// Depth-first over `n`: each scalar (keys too) that text_problem rejects.
template <class Report>
void walk_texts(const YAML::Node& n, const std::string& path, Report& report, int depth) {
  if (depth > 64) return;  // the reader's own nesting limit has refused deeper documents
  switch (n.Type()) {
    case YAML::NodeType::Scalar:
      if (const std::string why = text_problem(n.Scalar()); !why.empty()) report(n, path, why);
      break;
    case YAML::NodeType::Sequence: {
      std::size_t i = 0;
      for (const auto& v : n) walk_texts(v, path + "[" + std::to_string(i++) + "]", report, depth + 1);
      break;
    }
    case YAML::NodeType::Map:
      for (const auto& kv : n) {
        if (!kv.first.IsScalar()) {
          report(kv.first, path, key_not_a_name(kv.first));
          continue;
        }
        const std::string& key = kv.first.Scalar();
        if (const std::string why = text_problem(key); !why.empty()) {
          report(kv.first, path, "key " + why);
          continue;  // the key itself cannot be named in the path
        }
        walk_texts(kv.second, path + "." + key, report, depth + 1);
      }
      break;
    default:
      break;
  }
}
}  // namespace

bool Reader::check_texts() {
  bool ok = true;
  auto report = [&](const YAML::Node& at_node, const std::string& p, const std::string& why) {
    issue_at(at_node, p, why.rfind("key ", 0) == 0 ? why : "text " + why);
    ok = false;
  };
  walk_texts(node_, path_, report, 0);
  return ok;
}

bool Reader::has(const char* key) const { return node_.IsMap() && at(key).IsDefined(); }

// The pairs are indexed once, when the reader is made. yaml-cpp's own lookup
// (operator[]) compares the key with every key of the mapping by converting
// each one to a new string, and the non-const operator[] also inserts a
// (key, undefined value) pair for a key the mapping lacks, a node that lives
// as long as the whole document. Every loader asks for every key it knows,
// so that cost grew with (keys asked) × (keys present).
YAML::Node Reader::at(const char* key) const {
  for (const Entry& e : entries_) {
    if (e.key == key) return e.value;
  }
  return YAML::Node(YAML::NodeType::Undefined);
}

YAML::Node Reader::lookup(const char* key, bool required) {
  const Entry* first = nullptr;
  for (Entry& e : entries_) {
    if (e.key != key) continue;
    if (first == nullptr) first = &e;
    e.used = true;
  }
  if (first != nullptr) return first->value;
  if (required) issue_at(node_, sub(key), "required key is missing");
  return YAML::Node(YAML::NodeType::Undefined);
}

bool Reader::check_range(const YAML::Node& n, const std::string& p, double v, Range r) {
  const bool lo_bad = r.lo_open ? !(v > r.lo) : !(v >= r.lo);
  const bool hi_bad = r.hi_open ? !(v < r.hi) : !(v <= r.hi);
  if (lo_bad || hi_bad) {
    std::ostringstream os;
    os << "value " << v << " is out of range " << (r.lo_open ? "(" : "[") << r.lo << ", " << r.hi
       << (r.hi_open ? ")" : "]");
    issue_at(n, p, os.str());
    return false;
  }
  return true;
}

bool Reader::scalar_double(const YAML::Node& n, const std::string& p, double& out, Range r) {
  if (!n.IsScalar()) {
    issue_at(n, p, "expected a number");
    return false;
  }
  const std::string& s = n.Scalar();
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end == s.c_str() || *end != '\0') {
    issue_at(n, p, "expected a number, got '" + s + "'");
    return false;
  }
  if (!std::isfinite(v)) {
    issue_at(n, p, "value must be finite");
    return false;
  }
  if (!check_range(n, p, v, r)) return false;
  out = v;
  return true;
}

bool Reader::get(const char* key, double& out, Range r) {
  YAML::Node n = lookup(key, true);
  return n.IsDefined() && scalar_double(n, sub(key), out, r);
}
bool Reader::opt(const char* key, double& out, Range r) {
  YAML::Node n = lookup(key, false);
  return n.IsDefined() && scalar_double(n, sub(key), out, r);
}

static bool parse_int(const std::string& s, long long& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtoll(s.c_str(), &end, 10);
  return end != s.c_str() && *end == '\0';
}

bool Reader::get(const char* key, int& out, Range r) {
  YAML::Node n = lookup(key, true);
  if (!n.IsDefined()) return false;
  long long v = 0;
  if (!n.IsScalar() || !parse_int(n.Scalar(), v)) {
    issue_at(n, sub(key), "expected an integer");
    return false;
  }
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    issue_at(n, sub(key), "integer out of range");
    return false;
  }
  if (!check_range(n, sub(key), static_cast<double>(v), r)) return false;
  out = static_cast<int>(v);
  return true;
}
bool Reader::opt(const char* key, int& out, Range r) {
  if (!has(key)) return false;
  return get(key, out, r);
}

static bool parse_bool(const std::string& s, bool& b) {
  if (s == "true" || s == "True" || s == "TRUE" || s == "yes" || s == "on") return b = true, true;
  if (s == "false" || s == "False" || s == "FALSE" || s == "no" || s == "off") return b = false, true;
  return false;
}

bool Reader::get(const char* key, bool& out) {
  YAML::Node n = lookup(key, true);
  if (!n.IsDefined()) return false;
  bool b = false;
  if (!n.IsScalar() || !parse_bool(n.Scalar(), b)) {
    issue_at(n, sub(key), "expected true or false");
    return false;
  }
  out = b;
  return true;
}
bool Reader::opt(const char* key, bool& out) {
  if (!has(key)) return false;
  return get(key, out);
}

bool Reader::get(const char* key, std::string& out) {
  YAML::Node n = lookup(key, true);
  if (!n.IsDefined()) return false;
  if (!n.IsScalar()) {
    issue_at(n, sub(key), "expected a string");
    return false;
  }
  // Text the emitter could not write back unchanged (gpt/yamlcheck/emit.hpp).
  if (const std::string why = text_problem(n.Scalar()); !why.empty()) {
    issue_at(n, sub(key), "text " + why);
    return false;
  }
  out = n.Scalar();
  return true;
}
bool Reader::opt(const char* key, std::string& out) {
  if (!has(key)) return false;
  return get(key, out);
}

bool Reader::get_enum(const char* key, int& out, const std::vector<std::string>& names) {
  std::string s;
  if (!get(key, s)) return false;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == s) {
      out = static_cast<int>(i);
      return true;
    }
  }
  std::string list;
  for (const auto& nm : names) list += (list.empty() ? "" : ", ") + nm;
  issue_at(at(key), sub(key), "'" + s + "' is not one of: " + list);
  return false;
}
bool Reader::opt_enum(const char* key, int& out, const std::vector<std::string>& names) {
  if (!has(key)) return false;
  return get_enum(key, out, names);
}

Reader Reader::child(const char* key, bool required) {
  YAML::Node n = lookup(key, required);
  if (n.IsDefined() && !n.IsMap() && !n.IsNull()) {
    issue_at(n, sub(key), "must be a mapping of keys");
    return Reader(YAML::Node(YAML::NodeType::Map), file_, sub(key), *errs_);
  }
  return Reader(n, file_, sub(key), *errs_);
}

std::vector<Reader> Reader::sequence(const char* key, bool required) {
  std::vector<Reader> out;
  YAML::Node n = lookup(key, required);
  if (!n.IsDefined() || n.IsNull()) return out;
  if (!n.IsSequence()) {
    issue_at(n, sub(key), "must be a list");
    return out;
  }
  for (std::size_t i = 0; i < n.size(); ++i) {
    out.emplace_back(n[i], file_, sub(key) + "[" + std::to_string(i) + "]", *errs_);
  }
  return out;
}

bool Reader::opt_numbers(const char* key, std::vector<double>& out, Range r) {
  YAML::Node n = lookup(key, false);
  if (!n.IsDefined()) return false;
  if (!n.IsSequence()) {
    issue_at(n, sub(key), "must be a list of numbers");
    return false;
  }
  std::vector<double> v;
  bool good = true;
  for (std::size_t i = 0; i < n.size(); ++i) {
    double d = 0;
    if (scalar_double(n[i], sub(key) + "[" + std::to_string(i) + "]", d, r)) v.push_back(d); else good = false;
  }
  if (good) out = std::move(v);
  return good;
}

bool Reader::opt_names(const char* key, std::vector<std::string>& out, const std::vector<std::string>& allowed) {
  YAML::Node n = lookup(key, false);
  if (!n.IsDefined()) return false;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : "|") + a;
  if (!n.IsSequence()) {
    issue_at(n, sub(key), "must be a list of " + list);
    return false;
  }
  std::vector<std::string> v;
  bool good = true;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string p = sub(key) + "[" + std::to_string(i) + "]";
    const std::string s = n[i].IsScalar() ? n[i].Scalar() : "";
    bool known = false;
    for (const auto& a : allowed) known = known || a == s;
    if (!known) {
      issue_at(n[i], p, "must be one of " + list);
      good = false;
    } else {
      for (const auto& seen : v)
        if (seen == s) {
          issue_at(n[i], p, "'" + s + "' listed twice");
          good = false;
        }
      v.push_back(s);
    }
  }
  if (good) out = std::move(v);
  return good;
}

void Reader::finish() {
  for (const Entry& e : entries_) {
    if (e.used) continue;
    if (!e.key_node.IsScalar()) {
      issue_at(e.key_node, path_, key_not_a_name(e.key_node));
    } else {
      issue_at(e.key_node, sub(e.key.c_str()), "unknown key");
    }
  }
}

}  // namespace gpt::yamlcheck
