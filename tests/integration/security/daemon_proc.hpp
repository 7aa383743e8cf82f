// daemon_proc.hpp — gptd and gptctl as subprocesses for the security tests:
// spawn with arguments and extra environment, stderr to a log file, killed
// (SIGTERM, then SIGKILL) when the handle goes.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace gpt::test {

/// The environment of this process with `extra` ("NAME=value") put first
/// (an entry of the same NAME from the environment is dropped).
inline std::vector<std::string> env_with(const std::vector<std::string>& extra) {
  std::vector<std::string> env = extra;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string s(*e);
    bool overridden = false;
    for (const auto& x : extra)
      if (s.compare(0, x.find('=') + 1, x, 0, x.find('=') + 1) == 0) overridden = true;
    if (!overridden) env.push_back(s);
  }
  return env;
}

/// A running child process.
class Proc {
 public:
  Proc(const std::vector<std::string>& args, const std::vector<std::string>& extra_env, const std::string& out_file,
       const std::string& err_file) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<std::string> a = args, e = env_with(extra_env);
    std::vector<char*> argv, envp;
    for (auto& s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    for (auto& s : e) envp.push_back(s.data());
    envp.push_back(nullptr);
    if (posix_spawn(&pid_, a[0].c_str(), &fa, nullptr, argv.data(), envp.data()) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Proc() { kill(); }
  Proc(const Proc&) = delete;
  Proc& operator=(const Proc&) = delete;

  bool ok() const noexcept { return pid_ > 0; }
  /// Exit code (or 128 + signal); -1 if still running after timeout_s.
  int wait(double timeout_s) {
    if (pid_ <= 0) return -1;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      int st = 0;
      const pid_t r = ::waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        pid_ = -1;
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
      if (std::chrono::steady_clock::now() > end) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  void kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    if (wait(10.0) >= 0) return;
    ::kill(pid_, SIGKILL);
    int st = 0;
    ::waitpid(pid_, &st, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
};

struct RunResult {
  int code = -1;
  std::string out, err;
};

inline std::string slurp_file(const std::string& f) {
  std::ifstream in(f);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Run to completion (bounded by timeout_s; then killed, code -1).
inline RunResult run(const std::vector<std::string>& args, const std::vector<std::string>& extra_env,
                     const std::string& tmp_stem, double timeout_s = 60.0) {
  const std::string o = tmp_stem + ".out", e = tmp_stem + ".err";
  RunResult r;
  {
    Proc p(args, extra_env, o, e);
    if (!p.ok()) return r;
    r.code = p.wait(timeout_s);
  }
  r.out = slurp_file(o);
  r.err = slurp_file(e);
  std::remove(o.c_str());
  std::remove(e.c_str());
  return r;
}

}  // namespace gpt::test
