// Small file helpers shared by the tests: read a whole file, and fresh
// directories under the system's temporary directory that the test process
// removes when it exits (GPT_KEEP_TEST_DIRS=1 keeps them for a post-mortem).
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

namespace gpt::test {

/// The whole file as bytes ("" when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

namespace detail {
/// The directories this process made, removed at its exit.
inline std::vector<std::filesystem::path>& made_dirs() {
  static std::vector<std::filesystem::path> v;
  return v;
}
struct RemoveAtExit {
  ~RemoveAtExit() {
    if (std::getenv("GPT_KEEP_TEST_DIRS") != nullptr) return;
    for (const auto& d : made_dirs()) {
      std::error_code ec;
      std::filesystem::remove_all(d, ec);
    }
  }
};
inline void remove_at_exit(const std::filesystem::path& d) {
  auto& v = made_dirs();      // constructed first, so destroyed after the remover
  static RemoveAtExit remover;
  for (const auto& x : v)
    if (x == d) return;
  v.push_back(d);
}
}  // namespace detail

/// TMPDIR/<prefix>-<pid>-<name>, emptied and created; removed at exit.
inline std::filesystem::path fresh_dir(const std::string& prefix, const std::string& name) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / (prefix + "-" + std::to_string(::getpid()) + "-" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  detail::remove_at_exit(d);
  return d;
}

/// TMPDIR/<prefix>-<pid>, created once per process (kept for the whole
/// run, not emptied); removed at exit.
inline std::filesystem::path process_dir(const std::string& prefix) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / (prefix + "-" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  detail::remove_at_exit(d);
  return d;
}

}  // namespace gpt::test
