// Child processes for the tests that run gptd, gptctl and friends: spawn
// with stdout and stderr in files, wait with a timeout, or both at once.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "test_files.hpp"

extern char** environ;

namespace gpt::test {

struct Proc {
  pid_t pid = -1;  ///< -1: posix_spawn failed
  std::filesystem::path out, err;
};

struct SpawnOptions {
  std::vector<std::string> extra_env;  ///< NAME=value, added after the inherited environment
  /// Drop NOTIFY_SOCKET and WATCHDOG_* (a test run under systemd must not
  /// have its children notify the manager).
  bool drop_systemd_env = true;
  /// stdin (/dev/null by default); stdout "" = DIR/stdout.
  std::string stdin_path = "/dev/null";
  std::string stdout_path;
};

/// exe with args; stdout in DIR/stdout (or opts.stdout_path), stderr in DIR/stderr.
inline Proc spawn(const std::string& exe, const std::vector<std::string>& args, const std::filesystem::path& dir,
                  const SpawnOptions& opts = {}) {
  Proc p;
  std::filesystem::create_directories(dir);
  p.out = opts.stdout_path.empty() ? dir / "stdout" : std::filesystem::path(opts.stdout_path);
  p.err = dir / "stderr";
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, opts.stdin_path.c_str(), O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, p.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, p.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> all{exe};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_s;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string kv = *e;
    if (opts.drop_systemd_env && (kv.rfind("NOTIFY_SOCKET=", 0) == 0 || kv.rfind("WATCHDOG_", 0) == 0)) continue;
    env_s.push_back(kv);
  }
  for (const auto& e : opts.extra_env) env_s.push_back(e);
  std::vector<char*> envp;
  for (auto& e : env_s) envp.push_back(e.data());
  envp.push_back(nullptr);
  if (posix_spawn(&p.pid, exe.c_str(), &fa, nullptr, argv.data(), envp.data()) != 0) p.pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return p;
}

/// Exit code, 128+signal if killed, -1 on timeout (then the child is killed).
inline int wait_for(pid_t pid, double timeout_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int st = 0;
  for (;;) {
    if (waitpid(pid, &st, WNOHANG) == pid) break;
    if (std::chrono::steady_clock::now() > until) {
      kill(pid, SIGKILL);
      waitpid(pid, &st, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
  return -2;
}

struct Result {
  int code = -1;  ///< as wait_for; -1 also when the spawn failed
  std::string out, err;
};

/// spawn + wait_for + both outputs read back.
inline Result run(const std::string& exe, const std::vector<std::string>& args, const std::filesystem::path& dir,
                  double timeout_s, const SpawnOptions& opts = {}) {
  const Proc p = spawn(exe, args, dir, opts);
  Result r;
  if (p.pid < 0) return r;
  r.code = wait_for(p.pid, timeout_s);
  r.out = slurp(p.out);
  r.err = slurp(p.err);
  return r;
}

}  // namespace gpt::test
