// Real-time factor of `gptd --sim --fast` on the embedded default scenario,
// with and without --record. Usage: gptd_rtf_bench PATH/TO/gptd [repeats]
// Prints a table; exits non-zero only if gptd fails. RTF_med uses the whole
// process wall time (start-up, config, plant set-up, file close included);
// RTF_loop_med is gptd's own "real-time factor" log line (loop only).
#include <spawn.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;
namespace fs = std::filesystem;

namespace {

struct Out {
  int code = -1;
  double wall_s = 0.0;
  double virtual_s = 0.0;
  double loop_rtf = 0.0;  ///< gptd's own figure: virtual time / loop wall time
};

Out run(const std::string& gptd, std::vector<std::string> args, const fs::path& log) {
  args.insert(args.begin(), gptd);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  Out o;
  pid_t pid = -1;
  const auto t0 = std::chrono::steady_clock::now();
  if (posix_spawn(&pid, gptd.c_str(), &fa, nullptr, argv.data(), environ) != 0) return o;
  int st = 0;
  waitpid(pid, &st, 0);
  o.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  posix_spawn_file_actions_destroy(&fa);
  o.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream f(log);
  std::stringstream ss;
  ss << f.rdbuf();
  std::smatch m;
  const std::string text = ss.str();
  if (std::regex_search(text, m, std::regex(R"(t = ([0-9.]+) s \(virtual time\))"))) o.virtual_s = std::stod(m[1]);
  if (std::regex_search(text, m, std::regex(R"(real-time factor ([0-9.]+)x)"))) o.loop_rtf = std::stod(m[1]);
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s PATH/TO/gptd [repeats]\n", argv[0]);
    return 2;
  }
  const std::string gptd = argv[1];
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  const fs::path tmp = fs::temp_directory_path() / ("gptd-rtf-" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  std::printf("gptd --sim --fast, embedded default scenario, %d run(s) each (process wall time incl. start-up)\n",
              repeats);
  std::printf("%-22s %12s %12s %12s %12s %14s\n", "mode", "virtual_s", "wall_med_s", "wall_min_s", "RTF_med",
              "RTF_loop_med");
  int rc = 0;
  for (int rec = 0; rec < 2; ++rec) {
    std::vector<double> walls, loop_rtfs;
    double virt = 0.0;
    for (int i = 0; i < repeats; ++i) {
      std::vector<std::string> args{"--sim", "--fast"};
      const fs::path dir = tmp / ("rec-" + std::to_string(i));
      if (rec) {
        fs::remove_all(dir);
        args.push_back("--record");
        args.push_back(dir.string());
      }
      const Out o = run(gptd, args, tmp / "log");
      if (o.code != 0) {
        std::fprintf(stderr, "gptd failed with %d; see %s\n", o.code, (tmp / "log").c_str());
        rc = 1;
        break;
      }
      walls.push_back(o.wall_s);
      loop_rtfs.push_back(o.loop_rtf);
      virt = o.virtual_s;
    }
    if (walls.empty()) continue;
    std::sort(walls.begin(), walls.end());
    std::sort(loop_rtfs.begin(), loop_rtfs.end());
    const double med = walls[walls.size() / 2];
    std::printf("%-22s %12.3f %12.3f %12.3f %12.1f %14.1f\n", rec ? "--fast --record DIR" : "--fast", virt, med,
                walls.front(), med > 0 ? virt / med : 0.0, loop_rtfs[loop_rtfs.size() / 2]);
  }
  fs::remove_all(tmp);
  return rc;
}
