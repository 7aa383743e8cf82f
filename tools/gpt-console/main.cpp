// gpt-console — the operator's console in a browser (docs/console.md).
//
//   gpt-console [--domain N] [--listen ADDR:PORT] [--web-root DIR] [--chartjs FILE]
//               [--ack-timeout S] [--max-clients N]
//
// Joins the daemon's DDS domain as an operator console (the Fig. 3.5 GUI of
// thesis §3.3.4) and serves one page plus its HTTP API and WebSocket on a
// loopback address. Prints "gpt-console: <URL> ..." on stdout once it
// listens; runs until SIGINT or SIGTERM.
// Exit codes: 0 after a signal, 1 cannot start (DDS, port, page files),
// 2 usage error (including an address beyond loopback).
#include <CLI/CLI.hpp>

#include <arpa/inet.h>
#include <signal.h>

#include <csignal>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "gpt/dds/client.hpp"
#include "hub.hpp"
#include "server.hpp"

namespace {

namespace fs = std::filesystem;

enum Exit : int { kOk = 0, kCannotStart = 1, kUsage = 2 };

/// ADDR:PORT on loopback, or why not. Beyond loopback anyone who can reach
/// the port could command the rig: remote use needs TLS and an operator
/// login mapped to a DDS operator identity (DDS Security), which do not
/// exist yet.
bool parse_listen(const std::string& s, std::string& addr, unsigned& port, std::string& why) {
  const std::size_t colon = s.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == s.size()) {
    why = "--listen '" + s + "': expected ADDR:PORT, e.g. 127.0.0.1:8080";
    return false;
  }
  const std::string a = s.substr(0, colon), p = s.substr(colon + 1);
  if (p.size() > 5 || p.find_first_not_of("0123456789") != std::string::npos || std::stoul(p) > 65535) {
    why = "--listen '" + s + "': port must be 0..65535 (0 = any free port)";
    return false;
  }
  port = static_cast<unsigned>(std::stoul(p));
  std::string ip = a == "localhost" ? "127.0.0.1" : a;
  in_addr v4{};
  if (ip.find(':') != std::string::npos || ip.front() == '[') {
    why = "--listen '" + s + "': IPv6 is not supported by this build of civetweb; use 127.0.0.1";
    return false;
  }
  if (inet_pton(AF_INET, ip.c_str(), &v4) != 1) {
    why = "--listen '" + s + "': '" + a + "' is not an IPv4 address (use 127.0.0.1 or localhost)";
    return false;
  }
  if ((ntohl(v4.s_addr) >> 24) != 127) {
    why = "refusing to listen on " + s +
          ": only loopback addresses (127.0.0.0/8) are allowed. Over the network anyone who can reach the port "
          "could start, stop and reel the device; remote use needs TLS, an operator login and a DDS operator "
          "identity for each login (DDS Security), and those do not exist yet. Reach the console from another "
          "machine through an SSH tunnel instead (ssh -L 8080:127.0.0.1:8080 rig).";
    return false;
  }
  addr = ip;
  return true;
}

bool read_file(const fs::path& p, std::string& out) {
  std::ifstream f(p, std::ios::binary);
  if (!f) return false;
  std::ostringstream ss;
  ss << f.rdbuf();
  out = ss.str();
  return static_cast<bool>(f) || f.eof();
}

fs::path default_web_root() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "share/gpt-console";
  return exe.parent_path().parent_path() / "share" / "gpt-console";
}

unsigned default_domain() {
  const char* e = std::getenv("GPT_DDS_DOMAIN");
  if (e == nullptr) return 0;
  return static_cast<unsigned>(std::strtoul(e, nullptr, 10));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gpt-console — the operator's console for gptd in a browser (HTTP + WebSocket on loopback, DDS to the "
               "daemon). Exit: 0 after SIGINT/SIGTERM, 1 cannot start, 2 usage"};
  unsigned domain = default_domain();
  std::string listen = "127.0.0.1:8080";
  std::string web_root = default_web_root().string();
  std::string chartjs = GPT_CONSOLE_CHARTJS;
  double ack_timeout_s = 3.0;
  unsigned max_clients = 16;
  app.add_option("--domain", domain, "DDS domain id of the daemon (default $GPT_DDS_DOMAIN or 0)")
      ->check(CLI::Range(0u, 230u));
  app.add_option("--listen", listen, "ADDR:PORT to serve on; loopback only (default 127.0.0.1:8080, port 0 = any)");
  app.add_option("--web-root", web_root, "folder with index.html, console.js, console.css (default: " + web_root + ")");
  app.add_option("--chartjs", chartjs, "Chart.js file served as /vendor/chart.min.js (default: " + chartjs + ")");
  app.add_option("--ack-timeout", ack_timeout_s, "seconds to wait for the daemon's acknowledgement of a command")
      ->check(CLI::Range(0.1, 30.0));
  app.add_option("--max-clients", max_clients, "open WebSockets at most (1..64; more are refused)")
      ->check(CLI::Range(1u, 64u));
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    (void)app.exit(e);
    return kUsage;
  }

  gpt::console::ServerOptions so;
  std::string why;
  if (!parse_listen(listen, so.address, so.port, why)) {
    std::fprintf(stderr, "gpt-console: %s\n", why.c_str());
    return kUsage;
  }
  // The page: a fixed set of files, read once; nothing else is served from disk.
  const std::pair<const char*, fs::path> files[] = {
      {"/", fs::path(web_root) / "index.html"},
      {"/console.js", fs::path(web_root) / "console.js"},
      {"/console.css", fs::path(web_root) / "console.css"},
      {"/vendor/chart.min.js", fs::path(chartjs)},
  };
  for (const auto& [uri, path] : files) {
    std::string body;
    if (!read_file(path, body)) {
      std::fprintf(stderr, "gpt-console: cannot read %s (served as %s): %s\n", path.c_str(), uri,
                   uri == std::string("/vendor/chart.min.js") ? "install libjs-chart.js or give --chartjs"
                                                              : "give --web-root");
      return kCannotStart;
    }
    so.assets[uri] = std::move(body);
  }
  so.assets["/index.html"] = so.assets["/"];
  so.ack_timeout_s = ack_timeout_s;
  so.max_clients = max_clients;
  so.threads = max_clients + 32;  // every WebSocket holds a civetweb worker thread

  // SIGINT/SIGTERM are taken by sigwait below; every thread inherits the mask.
  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &sigs, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  try {
    gpt::console::Server server(so);
    gpt::console::Hub hub(domain, gpt::dds::make_sender_id("gpt-console"),
                          [&server](const std::string& m) { server.broadcast(m); });
    server.attach(&hub);
    hub.start();
    std::printf("gpt-console: %s (DDS domain %u)\n", server.url().c_str(), domain);
    std::fflush(stdout);
    int sig = 0;
    sigwait(&sigs, &sig);
    std::fprintf(stderr, "gpt-console: signal %d, stopping\n", sig);
    server.stop();  // no request handler runs after this
    hub.stop();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gpt-console: %s\n", e.what());
    return kCannotStart;
  }
  return kOk;
}
