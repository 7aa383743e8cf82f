// gpt-console — the operator's console in a browser (docs/console.md).
//
//   gpt-console [--domain N] [--listen ADDR:PORT] [--web-root DIR] [--chartjs FILE]
//               [--ack-timeout S] [--max-clients N]
//               [--tls-cert FILE --tls-key FILE] [--users FILE --dds-security DIR]
//               [--dds-viewer NAME] [--server-name NAME]... [--session-hours H]
//   gpt-console --hash-password      (reads a password on stdin, prints its hash)
//
// Joins the daemon's DDS domain as an operator console (the Fig. 3.5 GUI of
// thesis §3.3.4) and serves one page plus its HTTP API and WebSocket.
// Beyond loopback only with TLS and operator logins, each login sending its
// commands as its own DDS Security identity (docs/console.md, "Remote use").
// Prints "gpt-console: <URL> ..." on stdout once it listens; runs until
// SIGINT or SIGTERM.
// Exit codes: 0 after a signal (or a hash printed), 1 cannot start (DDS,
// port, page files, TLS files), 2 usage error (including an address beyond
// loopback without TLS and logins, and a bad users file).
#include <CLI/CLI.hpp>

#include <arpa/inet.h>
#include <signal.h>

#include <csignal>
#include <termios.h>
#include <unistd.h>

#include <iostream>
#include <memory>
#include <random>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "gpt/dds/client.hpp"
#include "gpt/dds/security.hpp"
#include "hub.hpp"
#include "operator_link.hpp"
#include "server.hpp"
#include "users.hpp"

namespace {

namespace fs = std::filesystem;

enum Exit : int { kOk = 0, kCannotStart = 1, kUsage = 2 };

/// ADDR:PORT (IPv4), or why not; `loopback` says whether ADDR is in 127.0.0.0/8.
bool parse_listen(const std::string& s, std::string& addr, unsigned& port, bool& loopback, std::string& why) {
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
  loopback = (ntohl(v4.s_addr) >> 24) == 127;
  addr = ip;
  return true;
}

/// The password for --hash-password: one line of stdin, not echoed on a terminal.
bool read_password(std::string& pw) {
  const bool tty = ::isatty(STDIN_FILENO) != 0;
  termios old{};
  if (tty) {
    std::fprintf(stderr, "password: ");
    ::tcgetattr(STDIN_FILENO, &old);
    termios quiet = old;
    quiet.c_lflag &= ~static_cast<tcflag_t>(ECHO);
    ::tcsetattr(STDIN_FILENO, TCSANOW, &quiet);
  }
  const bool got = static_cast<bool>(std::getline(std::cin, pw));
  if (tty) {
    ::tcsetattr(STDIN_FILENO, TCSANOW, &old);
    std::fprintf(stderr, "\n");
  }
  if (!pw.empty() && pw.back() == '\r') pw.pop_back();
  return got;
}

/// A command label for an operator's participant: "gpt-console:NAME:nonce".
std::string link_sender(const std::string& user) {
  std::random_device rd;
  char b[64];
  std::snprintf(b, sizeof b, "gpt-console:%.24s:%08x", user.c_str(), rd());
  return b;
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
  CLI::App app{"gpt-console — the operator's console for gptd in a browser (HTTP or HTTPS + WebSocket, DDS to the "
               "daemon; beyond loopback only with TLS and operator logins). Exit: 0 after SIGINT/SIGTERM (or a hash "
               "printed), 1 cannot start, 2 usage"};
  unsigned domain = default_domain();
  std::string listen = "127.0.0.1:8080";
  std::string web_root = default_web_root().string();
  std::string chartjs = GPT_CONSOLE_CHARTJS;
  double ack_timeout_s = 3.0;
  unsigned max_clients = 16;
  app.add_option("--domain", domain, "DDS domain id of the daemon (default $GPT_DDS_DOMAIN or 0)")
      ->check(CLI::Range(0u, 230u));
  app.add_option("--listen", listen,
                 "ADDR:PORT to serve on (default 127.0.0.1:8080, port 0 = any); beyond loopback (127.0.0.0/8) only "
                 "with --tls-cert, --tls-key and --users");
  app.add_option("--web-root", web_root, "folder with index.html, console.js, console.css (default: " + web_root + ")");
  app.add_option("--chartjs", chartjs, "Chart.js file served as /vendor/chart.min.js (default: " + chartjs + ")");
  app.add_option("--ack-timeout", ack_timeout_s, "seconds to wait for the daemon's acknowledgement of a command")
      ->check(CLI::Range(0.1, 30.0));
  app.add_option("--max-clients", max_clients, "open WebSockets at most (1..64; more are refused)")
      ->check(CLI::Range(1u, 64u));
  std::string tls_cert, tls_key, users_file, security_dir, viewer;
  std::vector<std::string> server_names;
  double session_hours = 12.0;
  bool hash_pw = false;
  app.add_option("--tls-cert", tls_cert, "PEM certificate (and chain) to serve HTTPS with; needs --tls-key");
  app.add_option("--tls-key", tls_key, "PEM private key of --tls-cert");
  app.add_option("--users", users_file,
                 "operators who may log in: 'NAME IDENTITY HASH' per line, mode 0600 (needs --dds-security)");
  app.add_option("--dds-security", security_dir,
                 "tools/dds-security directory with the console identities of the users file");
  app.add_option("--dds-identity", viewer,
                 "console identity in --dds-security of the console's shared participant that reads telemetry, "
                 "events and status (needed with --dds-security)");
  app.add_option("--server-name", server_names,
                 "further name (NAME or NAME:PORT) the browser may use for this console in Host (repeatable)");
  app.add_option("--session-hours", session_hours, "lifetime of a login session (default 12)")
      ->check(CLI::Range(0.001, 168.0));
  app.add_flag("--hash-password", hash_pw,
               "read a password from stdin and print its hash for the users file (PBKDF2-HMAC-SHA256), then exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    (void)app.exit(e);
    return kUsage;
  }

  if (hash_pw) {
    std::string pw;
    if (!read_password(pw) || pw.empty()) {
      std::fprintf(stderr, "gpt-console: --hash-password: no password on stdin\n");
      return kUsage;
    }
    try {
      std::printf("%s\n", gpt::console::hash_password(pw).c_str());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "gpt-console: %s\n", e.what());
      return kCannotStart;
    }
    return kOk;
  }

  gpt::console::ServerOptions so;
  std::string why;
  bool loopback = true;
  if (!parse_listen(listen, so.address, so.port, loopback, why)) {
    std::fprintf(stderr, "gpt-console: %s\n", why.c_str());
    return kUsage;
  }
  if (tls_cert.empty() != tls_key.empty()) {
    std::fprintf(stderr, "gpt-console: --tls-cert and --tls-key go together (%s is missing)\n",
                 tls_cert.empty() ? "--tls-cert" : "--tls-key");
    return kUsage;
  }
  if (!loopback && (tls_cert.empty() || users_file.empty())) {
    std::string missing;
    if (tls_cert.empty()) missing = "--tls-cert and --tls-key";
    if (users_file.empty()) missing += (missing.empty() ? "" : " and ") + std::string("--users");
    std::fprintf(stderr,
                 "gpt-console: refusing to listen on %s beyond loopback without %s. Over the network anyone who "
                 "can reach the port could start, stop and reel the device: remote use needs TLS (--tls-cert, "
                 "--tls-key) and operator logins (--users, each mapped to a DDS Security identity of "
                 "--dds-security). Or reach the console through an SSH tunnel "
                 "(ssh -L 8080:127.0.0.1:8080 rig).\n",
                 listen.c_str(), missing.c_str());
    return kUsage;
  }
  if (so.address == "0.0.0.0" && server_names.empty()) {
    std::fprintf(stderr,
                 "gpt-console: --listen %s (every interface) needs --server-name: the name or address:port the "
                 "browsers use, which their Host header must carry\n",
                 listen.c_str());
    return kUsage;
  }
  if (!users_file.empty() && security_dir.empty()) {
    std::fprintf(stderr,
                 "gpt-console: --users needs --dds-security DIR: each operator's commands go out as that "
                 "operator's DDS Security identity from DIR\n");
    return kUsage;
  }
  if (viewer.empty() != security_dir.empty()) {
    std::fprintf(stderr, "gpt-console: --dds-security DIR and --dds-identity NAME go together (the console's "
                         "reading participant needs an identity of DIR too)\n");
    return kUsage;
  }
  if (!viewer.empty() && !gpt::console::valid_name(viewer)) {
    std::fprintf(stderr, "gpt-console: --dds-identity '%s': not an identity name\n", viewer.c_str());
    return kUsage;
  }
  for (const auto& n : server_names)
    if (n.empty() || n.find_first_of(" \t\r\n/") != std::string::npos || n.size() > 255) {
      std::fprintf(stderr, "gpt-console: --server-name '%s': expected NAME or NAME:PORT\n", n.c_str());
      return kUsage;
    }
  if (!security_dir.empty()) {
    // The reading participant's identity must be a console identity too:
    // with a viewer identity first in the process, Cyclone DDS 0.10.2
    // refused the operators' participants their topics (dds_create_topic:
    // Not Allowed By Security).
    try {
      const gpt::dds::IdentityTable ids(security_dir);
      const gpt::dds::Identity* id = nullptr;
      for (const auto& x : ids.identities())
        if (x.name == viewer) id = &x;
      if (id == nullptr || id->role != gpt::dds::Role::kConsole)
        throw std::runtime_error("--dds-identity " + viewer + ": not a console identity in " + security_dir +
                                 "/roles (make one with tools/dds-security " + security_dir + " --console " + viewer +
                                 ")");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "gpt-console: %s\n", e.what());
      return kUsage;
    }
  }
  if (!users_file.empty()) {
    try {
      so.users = gpt::console::load_users(users_file);
      // Every operator's identity must be an operator console of DIR.
      const gpt::dds::IdentityTable ids(security_dir);
      for (const auto& u : so.users) {
        const gpt::dds::Identity* id = nullptr;
        for (const auto& x : ids.identities())
          if (x.name == u.identity) id = &x;
        const std::string where = users_file + ":" + std::to_string(u.line) + ": ";
        if (id == nullptr)
          throw std::runtime_error(where + "IDENTITY '" + u.identity + "' is not in " + security_dir +
                                   "/roles (make it with tools/dds-security " + security_dir + " --console " +
                                   u.identity + ")");
        if (id->role != gpt::dds::Role::kConsole)
          throw std::runtime_error(where + "IDENTITY '" + u.identity + "' is not an operator console identity in " +
                                   security_dir + "/roles");
        if (!fs::exists(security_dir + "/" + u.identity + ".key"))
          throw std::runtime_error(where + "IDENTITY '" + u.identity + "': " + security_dir + "/" + u.identity +
                                   ".key is missing");
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "gpt-console: %s\n", e.what());
      return kUsage;
    }
  }
  so.tls_cert = tls_cert;
  so.tls_key = tls_key;
  so.tls_shim = (fs::path(default_web_root()).parent_path().parent_path() / GPT_CONSOLE_TLS_SHIM).string();
  so.server_names = server_names;
  so.session_lifetime_s = session_hours * 3600.0;
  if (!so.users.empty())
    so.make_link = [domain, security_dir](const gpt::console::User& u) {
      return std::make_shared<gpt::console::OperatorLink>(domain, security_dir, u.identity, link_sender(u.name));
    };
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
    // With DDS Security every participant of this process gets its identity
    // from participant QoS properties (see identity_qos).
    std::unique_ptr<dds_qos_t, void (*)(dds_qos_t*)> hub_qos(
        viewer.empty() ? nullptr : gpt::console::identity_qos(security_dir, viewer), dds_delete_qos);
    gpt::console::Server server(so);
    gpt::console::Hub hub(domain, gpt::dds::make_sender_id("gpt-console"),
                          [&server](const std::string& m) { server.broadcast(m); }, so.users.empty(),
                          hub_qos.get());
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
