// server.hpp — the console's HTTP API, static page and WebSocket (civetweb).
//
// Routes (docs/console.md):
//   GET  /                       the page (index.html), /console.js, /console.css
//   GET  /vendor/chart.min.js    Chart.js from Debian's libjs-chart.js
//   GET  /api/status             daemon status, allowed commands, latest telemetry
//   GET  /api/events             recent events (?limit=N&since=ID&gait=0|1)
//   GET  /api/trials             trials the daemon announced
//   GET  /api/trials/ID/csv|yaml a saved trial's files
//   POST /api/command            one command (JSON), answered after the daemon's acknowledgement
//   WS   /ws                     "hello", then telemetry (20 Hz), events, status and trial-list changes
// With operator logins (ServerOptions::users):
//   POST /api/login              {"name","password"} -> session cookie
//   POST /api/logout             ends the session
//   GET  /api/session            who is logged in
// and every /api/ route but /api/login, and /ws, need a live session (401).
//
// Every request must name this console in its Host header (and, when it
// carries an Origin, come from this console's own page): a page from
// elsewhere in the operator's browser cannot drive the rig through it.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "hub.hpp"
#include "operator_link.hpp"
#include "sessions.hpp"
#include "users.hpp"

struct mg_context;
struct mg_connection;

namespace gpt::console {

struct ServerOptions {
  std::string address = "127.0.0.1";  ///< beyond loopback only with TLS and users (checked by the caller)
  unsigned port = 8080;                ///< 0 = any free port
  std::string tls_cert, tls_key;       ///< PEM files; both set = HTTPS only
  std::string tls_shim;                ///< civetweb_openssl3.c's library (loaded before civetweb's TLS)
  std::vector<std::string> server_names;  ///< further names the Host header may carry (NAME or NAME:PORT)
  std::vector<User> users;             ///< empty = no login (loopback only)
  double session_lifetime_s = 12 * 3600.0;
  /// Makes the DDS participant of an operator's identity (with users).
  std::function<std::shared_ptr<OperatorLink>(const User&)> make_link;
  std::map<std::string, std::string> assets;  ///< URI -> file contents, loaded at start
  double ack_timeout_s = 3.0;
  unsigned max_clients = 16;           ///< concurrent WebSockets
  unsigned threads = 48;               ///< civetweb worker threads (one per open connection)
};

class Server {
 public:
  /// Starts listening (throws std::runtime_error with civetweb's reason).
  explicit Server(ServerOptions opt);
  ~Server();  ///< stop()s
  /// Closes every connection and stops listening; no handler runs afterwards.
  void stop();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Connects the DDS side; messages the hub broadcasts go to every WebSocket.
  void attach(Hub* hub) { hub_ = hub; }
  void broadcast(const std::string& message);
  unsigned port() const noexcept { return port_; }
  std::string url() const;

  // civetweb callbacks (public for the C trampolines)
  int on_request(mg_connection* conn);
  int on_ws_connect(const mg_connection* conn);
  void on_ws_ready(mg_connection* conn);
  int on_ws_data(mg_connection* conn, int bits, char* data, std::size_t len);
  void on_ws_close(const mg_connection* conn);
  int on_init_ssl(void* ssl_ctx);

 private:
  struct WsClient;
  bool host_ok(const mg_connection* conn, std::string& why) const;
  bool tls() const noexcept { return !opt_.tls_cert.empty(); }
  bool logins() const noexcept { return !opt_.users.empty(); }
  /// The logged-in user of this request's session cookie, or none.
  std::optional<std::string> session_user(const mg_connection* conn, std::string* token = nullptr);
  int login(mg_connection* conn);
  int logout(mg_connection* conn);
  const User* user(const std::string& name) const;
  std::shared_ptr<OperatorLink> link_of(const std::string& user);
  void drop_idle_links();

  ServerOptions opt_;
  mg_context* ctx_ = nullptr;
  unsigned port_ = 0;
  Hub* hub_ = nullptr;
  std::mutex ws_mu_;
  std::map<const mg_connection*, std::shared_ptr<WsClient>> ws_;
  Sessions sessions_;
  std::string dummy_hash_;  // checked for unknown names, so they take as long as known ones
  std::mutex links_mu_;
  std::map<std::string, std::shared_ptr<OperatorLink>> links_;  // user -> participant, while logged in
  std::string tls_error_;
};

}  // namespace gpt::console
