// server.cpp — gpt::console::Server (see server.hpp).
#include "server.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <civetweb.h>
#include <dlfcn.h>
#include <openssl/err.h>
#include <openssl/ssl.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <stdexcept>
#include <thread>
#include <vector>

#include "command_json.hpp"

namespace gpt::console {

namespace {

const char* status_text(int s) {
  switch (s) {
    case 200: return "OK";
    case 204: return "No Content";
    case 400: return "Bad Request";
    case 401: return "Unauthorized";
    case 403: return "Forbidden";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 409: return "Conflict";
    case 413: return "Payload Too Large";
    case 415: return "Unsupported Media Type";
    case 429: return "Too Many Requests";
    case 500: return "Internal Server Error";
    case 503: return "Service Unavailable";
    case 504: return "Gateway Timeout";
  }
  return "Error";
}

// Headers on every answer: nothing cached, no content sniffing, no framing
// by other sites; the page may load only its own scripts and connect only
// to this console.
constexpr const char* kCommonHeaders =
    "Cache-Control: no-store\r\n"
    "X-Content-Type-Options: nosniff\r\n"
    "X-Frame-Options: DENY\r\n"
    "Referrer-Policy: no-referrer\r\n"
    "Content-Security-Policy: default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self'; "
    "connect-src 'self'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'\r\n"
    "Connection: close\r\n";

int respond(mg_connection* conn, int status, const char* content_type, const std::string& body,
            const std::string& extra_headers = "") {
  mg_printf(conn, "HTTP/1.1 %d %s\r\nContent-Type: %s\r\nContent-Length: %zu\r\n%s%s\r\n", status, status_text(status),
            content_type, body.size(), kCommonHeaders, extra_headers.c_str());
  if (body.size() > 0) mg_write(conn, body.data(), body.size());
  return status;
}

int respond_json(mg_connection* conn, int status, const json& j, const std::string& extra_headers = "") {
  // Strings from DDS or from a request may hold bytes that are not UTF-8: replaced, never thrown.
  return respond(conn, status, "application/json; charset=utf-8",
                 dump(j) + "\n", extra_headers);
}

/// Every refused request: {"result":"invalid","reason":...}.
int refuse(mg_connection* conn, int status, const std::string& reason, const std::string& extra_headers = "") {
  return respond_json(conn, status, json{{"result", "invalid"}, {"reason", reason}}, extra_headers);
}

const char* content_type_of(const std::string& uri) {
  auto ends = [&](const char* s) {
    const std::size_t n = std::strlen(s);
    return uri.size() >= n && uri.compare(uri.size() - n, n, s) == 0;
  };
  if (ends(".html") || uri == "/") return "text/html; charset=utf-8";
  if (ends(".js")) return "text/javascript; charset=utf-8";
  if (ends(".css")) return "text/css; charset=utf-8";
  return "application/octet-stream";
}

/// Strict "a=1&b=2" with only the given names, each a decimal integer.
bool parse_query(const char* q, const std::vector<std::string>& names, std::map<std::string, std::uint64_t>& out,
                 std::string& why) {
  if (q == nullptr || *q == '\0') return true;
  std::string s(q);
  std::size_t pos = 0;
  while (pos <= s.size()) {
    const std::size_t amp = s.find('&', pos);
    const std::string part = s.substr(pos, amp == std::string::npos ? std::string::npos : amp - pos);
    const std::size_t eq = part.find('=');
    const std::string name = part.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : part.substr(eq + 1);
    bool known = false;
    for (const auto& n : names) known |= n == name;
    if (!known) {
      why = "unknown query parameter '" + name.substr(0, 40) + "'";
      return false;
    }
    if (value.empty() || value.size() > 18 || value.find_first_not_of("0123456789") != std::string::npos) {
      why = "query parameter '" + name + "' must be a non-negative integer";
      return false;
    }
    out[name] = std::stoull(value);
    if (amp == std::string::npos) break;
    pos = amp + 1;
  }
  return true;
}

// C trampolines
int request_cb(mg_connection* c, void* self) {
  try {
    return static_cast<Server*>(self)->on_request(c);
  } catch (const std::exception& e) {  // nothing a request does may end the console
    std::fprintf(stderr, "gpt-console: request failed: %s\n", e.what());
    return respond(c, 500, "text/plain; charset=utf-8", std::string("internal error: ") + e.what() + "\n");
  }
}
int ws_connect_cb(const mg_connection* c, void* self) { return static_cast<Server*>(self)->on_ws_connect(c); }
void ws_ready_cb(mg_connection* c, void* self) { static_cast<Server*>(self)->on_ws_ready(c); }
int ws_data_cb(mg_connection* c, int bits, char* d, std::size_t n, void* self) {
  return static_cast<Server*>(self)->on_ws_data(c, bits, d, n);
}
void ws_close_cb(const mg_connection* c, void* self) { static_cast<Server*>(self)->on_ws_close(c); }
int init_ssl_cb(void* ssl_ctx, void* self) { return static_cast<Server*>(self)->on_init_ssl(ssl_ctx); }

std::string openssl_errors() {
  std::string s;
  char buf[256];
  while (const unsigned long e = ERR_get_error()) {
    ERR_error_string_n(e, buf, sizeof buf);
    s += s.empty() ? "" : "; ";
    s += buf;
  }
  return s.empty() ? "no OpenSSL error recorded" : s;
}

/// Reads a JSON body of at most kMaxCommandBody bytes; 0 when read, else the
/// refusal already sent.
int read_json_body(mg_connection* conn, std::string& body) {
  const mg_request_info* ri = mg_get_request_info(conn);
  const char* ct = mg_get_header(conn, "Content-Type");
  const std::string cts = ct ? ct : "";
  if (cts != "application/json" && cts.rfind("application/json;", 0) != 0)
    return refuse(conn, 415, "Content-Type must be application/json (got '" + cts.substr(0, 60) + "')");
  if (ri->content_length > static_cast<long long>(kMaxCommandBody))
    return refuse(conn, 413,
                  "body of " + std::to_string(ri->content_length) + " bytes is larger than " +
                      std::to_string(kMaxCommandBody));
  char buf[1024];
  for (;;) {
    const int n = mg_read(conn, buf, sizeof buf);
    if (n <= 0) break;
    body.append(buf, static_cast<std::size_t>(n));
    if (body.size() > kMaxCommandBody)
      return refuse(conn, 413, "body is larger than " + std::to_string(kMaxCommandBody) + " bytes");
  }
  return 0;
}

int log_cb(const mg_connection*, const char* message) {
  std::fprintf(stderr, "gpt-console: http: %s\n", message);
  return 1;
}

}  // namespace

/// One WebSocket: a bounded queue and its own writer thread, so that a slow
/// browser delays nobody else; one that falls kMaxQueued messages behind is
/// closed ("too slow").
struct Server::WsClient {
  static constexpr std::size_t kMaxQueued = 200;  // 10 s of telemetry messages
  mg_connection* conn = nullptr;
  std::mutex qmu;
  std::condition_variable cv;
  std::deque<std::string> q;
  bool stop = false, overflow = false, ended = false;
  std::string token;  // the session it was opened with (operator logins)
  std::mutex wmu;  // held around every write; the close handler takes it before the connection goes
  bool closed = false;
  std::thread writer;
  std::chrono::steady_clock::time_point created;

  void push(const std::string& m) {
    {
      std::lock_guard lk(qmu);
      if (q.size() >= kMaxQueued) overflow = true;
      else q.push_back(m);
    }
    cv.notify_one();
  }
  /// The session is over (logout, expiry): the writer closes the socket.
  void end() {
    {
      std::lock_guard lk(qmu);
      ended = true;
    }
    cv.notify_one();
  }
  void run() {
    for (;;) {
      std::unique_lock lk(qmu);
      cv.wait(lk, [&] { return stop || overflow || ended || !q.empty(); });
      if (stop) return;
      if (ended) {
        lk.unlock();
        std::lock_guard w(wmu);
        if (!closed) {
          static const char kEnded[] = "\x03\xf0" "session ended: log in again";  // 1008
          (void)mg_websocket_write(conn, MG_WEBSOCKET_OPCODE_CONNECTION_CLOSE, kEnded, sizeof kEnded - 1);
        }
        return;
      }
      if (overflow) {
        lk.unlock();
        std::lock_guard w(wmu);
        if (!closed) {
          static const char kTooSlow[] = "\x03\xf0" "too slow: messages queued beyond the limit";  // 1008
          (void)mg_websocket_write(conn, MG_WEBSOCKET_OPCODE_CONNECTION_CLOSE, kTooSlow, sizeof kTooSlow - 1);
        }
        return;
      }
      std::string m = std::move(q.front());
      q.pop_front();
      lk.unlock();
      std::lock_guard w(wmu);
      if (closed) return;
      if (mg_websocket_write(conn, MG_WEBSOCKET_OPCODE_TEXT, m.data(), m.size()) <= 0) return;
    }
  }
};

Server::Server(ServerOptions opt) : opt_(std::move(opt)), sessions_(opt_.session_lifetime_s) {
  if (logins()) dummy_hash_ = hash_password("not a password of anyone");
  unsigned features = MG_FEATURES_WEBSOCKET;
  if (tls()) {
    // Debian's civetweb finds OpenSSL 3 only through this library
    // (civetweb_openssl3.c); it must be loaded before civetweb looks.
    if (dlopen(opt_.tls_shim.c_str(), RTLD_NOW) == nullptr)
      throw std::runtime_error("cannot load " + opt_.tls_shim + " (civetweb's OpenSSL 3 adapter): " + dlerror());
    features |= MG_FEATURES_SSL;
  }
  const unsigned got = mg_init_library(features);
  if (tls() && (got & MG_FEATURES_SSL) == 0)
    throw std::runtime_error("civetweb could not load OpenSSL (libssl.so) for TLS: mg_init_library answered " +
                             std::to_string(got) + " without MG_FEATURES_SSL (mg_check_feature(2) = " +
                             std::to_string(mg_check_feature(MG_FEATURES_SSL)) + ")");
  const std::string ports = opt_.address + ":" + std::to_string(opt_.port) + (tls() ? "s" : "");
  const std::string threads = std::to_string(opt_.threads);
  const char* options[] = {
      "listening_ports", ports.c_str(),
      "num_threads", threads.c_str(),
      // A client that sends its request (or reads its answer) more slowly
      // than this loses its connection and frees its worker thread.
      "request_timeout_ms", "10000",
      // WebSocket reads wake every 10 s; a browser that answers 5 pings in
      // a row with nothing is gone.
      "websocket_timeout_ms", "10000",
      "enable_websocket_ping_pong", "yes",
      "enable_keep_alive", "no",
      "max_request_size", "16384",
      // With TLS: TLS 1.2 or newer (the certificate and key are loaded by
      // on_init_ssl, which also sets this floor).
      "ssl_protocol_version", "4",
      nullptr,
  };
  mg_callbacks cb{};
  cb.log_message = log_cb;
  if (tls()) cb.init_ssl = init_ssl_cb;
  char err[256] = "";
  unsigned code = 0;
  mg_error_data ed{&code, err, sizeof err};
  mg_init_data init{&cb, this, options};
  ctx_ = mg_start2(&init, &ed);
  if (ctx_ == nullptr)
    throw std::runtime_error("cannot listen on " + opt_.address + ":" + std::to_string(opt_.port) +
                             (tls() ? " (TLS)" : "") + ": " + (err[0] ? err : "civetweb failed") +
                             (tls_error_.empty() ? "" : " (" + tls_error_ + ")"));
  mg_server_port sp[4]{};
  const int n = mg_get_server_ports(ctx_, 4, sp);
  port_ = n > 0 ? static_cast<unsigned>(sp[0].port) : opt_.port;
  mg_set_request_handler(ctx_, "/", request_cb, this);
  mg_set_websocket_handler(ctx_, "/ws", ws_connect_cb, ws_ready_cb, ws_data_cb, ws_close_cb, this);
}

Server::~Server() {
  stop();
  mg_exit_library();
}

void Server::stop() {
  if (ctx_ != nullptr) mg_stop(ctx_);  // ends every connection (close handlers join the writers)
  ctx_ = nullptr;
}

std::string Server::url() const {
  return std::string(tls() ? "https://" : "http://") + opt_.address + ":" + std::to_string(port_) + "/";
}

int Server::on_init_ssl(void* ssl_ctx) {
  // Separate certificate (with its chain) and key files, checked to belong
  // together; TLS 1.2 at least.
  auto* ctx = static_cast<SSL_CTX*>(ssl_ctx);
  ERR_clear_error();
  if (SSL_CTX_use_certificate_chain_file(ctx, opt_.tls_cert.c_str()) != 1) {
    tls_error_ = "--tls-cert " + opt_.tls_cert + ": " + openssl_errors();
    return -1;
  }
  if (SSL_CTX_use_PrivateKey_file(ctx, opt_.tls_key.c_str(), SSL_FILETYPE_PEM) != 1) {
    tls_error_ = "--tls-key " + opt_.tls_key + ": " + openssl_errors();
    return -1;
  }
  if (SSL_CTX_check_private_key(ctx) != 1) {
    tls_error_ = "--tls-key " + opt_.tls_key + " is not the key of --tls-cert " + opt_.tls_cert + ": " + openssl_errors();
    return -1;
  }
  SSL_CTX_set_min_proto_version(ctx, TLS1_2_VERSION);
  return 1;
}

const User* Server::user(const std::string& name) const {
  for (const auto& u : opt_.users)
    if (u.name == name) return &u;
  return nullptr;
}

std::optional<std::string> Server::session_user(const mg_connection* conn, std::string* token) {
  const std::string t = cookie_value(mg_get_header(conn, "Cookie"), kSessionCookie);
  if (token != nullptr) *token = t;
  if (t.empty()) return std::nullopt;
  return sessions_.user_of(t);
}

std::shared_ptr<OperatorLink> Server::link_of(const std::string& u) {
  std::lock_guard lk(links_mu_);
  const auto it = links_.find(u);
  return it == links_.end() ? nullptr : it->second;
}

void Server::drop_idle_links() {
  std::vector<std::shared_ptr<OperatorLink>> gone;
  {
    std::lock_guard lk(links_mu_);
    for (auto it = links_.begin(); it != links_.end();) {
      if (it->second && sessions_.count(it->first) == 0) {
        gone.push_back(std::move(it->second));
        it = links_.erase(it);
      } else {
        ++it;
      }
    }
  }
  for (const auto& l : gone)
    if (hub_ != nullptr) hub_->forget_sender(l->sender());
}

int Server::login(mg_connection* conn) {
  drop_idle_links();
  const mg_request_info* ri = mg_get_request_info(conn);
  const std::string addr = ri->remote_addr;
  if (const double wait_s = sessions_.locked_for_s(addr); wait_s > 0) {
    const long retry = static_cast<long>(std::ceil(wait_s));
    return refuse(conn, 429,
                  "too many failed logins from " + addr + ": try again in " + std::to_string(retry) + " s",
                  "Retry-After: " + std::to_string(retry) + "\r\n");
  }
  std::string body;
  if (const int r = read_json_body(conn, body); r != 0) return r;
  const json j = json::parse(body, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return refuse(conn, 400, "the body must be a JSON object {\"name\", \"password\"}");
  for (const auto& [k, v] : j.items())
    if (k != "name" && k != "password") return refuse(conn, 400, "unknown field '" + k.substr(0, 40) + "'");
  if (!j.contains("name") || !j["name"].is_string() || !j.contains("password") || !j["password"].is_string())
    return refuse(conn, 400, "'name' and 'password' must both be strings");
  const std::string name = j["name"], password = j["password"];
  if (name.size() > 64 || password.size() > 1024) return refuse(conn, 400, "'name' or 'password' is too long");
  const User* u = user(name);
  // An unknown name costs the same hash as a known one.
  const bool ok = verify_password(password, u != nullptr ? u->hash : dummy_hash_) && u != nullptr;
  if (!ok) {
    sessions_.failed(addr);
    std::fprintf(stderr, "gpt-console: failed login as '%s' from %s\n", name.substr(0, 32).c_str(), addr.c_str());
    return refuse(conn, 401, "wrong name or password");
  }
  sessions_.succeeded(addr);
  // The operator's own DDS participant, shared by that operator's sessions.
  std::shared_ptr<OperatorLink> link;
  {
    std::lock_guard lk(links_mu_);
    auto& l = links_[u->name];
    if (!l && opt_.make_link) {
      try {
        l = opt_.make_link(*u);
      } catch (const std::exception& e) {
        links_.erase(u->name);
        return refuse(conn, 503, std::string("cannot join DDS as identity ") + u->identity + ": " + e.what());
      }
      if (hub_ != nullptr) hub_->add_sender(l->sender());
    }
    link = l;
  }
  const std::string token = sessions_.create(u->name);
  std::fprintf(stderr, "gpt-console: %s logged in from %s (DDS identity %s)\n", u->name.c_str(), addr.c_str(),
               u->identity.c_str());
  const long max_age = static_cast<long>(opt_.session_lifetime_s);
  return respond_json(conn, 200,
                      json{{"result", "ok"}, {"user", u->name}, {"identity", u->identity}, {"expires_in_s", max_age}},
                      std::string("Set-Cookie: ") + kSessionCookie + "=" + token + "; Path=/; Max-Age=" +
                          std::to_string(max_age) + "; Secure; HttpOnly; SameSite=Strict\r\n");
}

int Server::logout(mg_connection* conn) {
  std::string token;
  const auto u = session_user(conn, &token);
  if (!u) return refuse(conn, 401, "not logged in");
  (void)sessions_.end(token);
  drop_idle_links();  // the operator's participant goes with the last session
  {
    std::lock_guard lk(ws_mu_);  // WebSockets opened with this session close now
    for (auto& [c_conn, c] : ws_)
      if (c->token == token) c->end();
  }
  std::fprintf(stderr, "gpt-console: %s logged out\n", u->c_str());
  return respond_json(conn, 200, json{{"result", "ok"}, {"user", *u}},
                      std::string("Set-Cookie: ") + kSessionCookie +
                          "=; Path=/; Max-Age=0; Secure; HttpOnly; SameSite=Strict\r\n");
}

void Server::broadcast(const std::string& message) {
  std::lock_guard lk(ws_mu_);
  for (auto& [conn, c] : ws_) {
    if (c->conn == nullptr) continue;
    // A WebSocket lives no longer than its session (the hub broadcasts every 50 ms).
    if (logins() && !sessions_.user_of(c->token)) c->end();
    else c->push(message);
  }
}

bool Server::host_ok(const mg_connection* conn, std::string& why) const {
  // The Host header must name this console's loopback address (a page that
  // re-resolved its own name to 127.0.0.1 sends its own name here), and an
  // Origin, when present, must be this console's page.
  const char* host = mg_get_header(conn, "Host");
  if (host == nullptr) {
    why = "the request has no Host header";
    return false;
  }
  const std::string p = ":" + std::to_string(port_);
  const std::string h = host;
  const bool loopback = opt_.address.rfind("127.", 0) == 0;
  bool ok_host = h == opt_.address + p || (loopback && (h == "localhost" + p || h == "127.0.0.1" + p));
  // --server-name NAME or NAME:PORT; a bare NAME also matches the scheme's
  // default port, where browsers leave the port out of Host.
  const bool default_port = port_ == (tls() ? 443u : 80u);
  for (const auto& n : opt_.server_names)
    ok_host = ok_host || h == n || h == n + p || (default_port && n.find(':') == std::string::npos && h == n);
  if (!ok_host) {
    why = "Host '" + h.substr(0, 80) + "' is not this console (" + opt_.address + p +
          (opt_.server_names.empty() ? std::string() : " or a --server-name") + ")";
    return false;
  }
  const std::string scheme = tls() ? "https://" : "http://";
  const char* origin = mg_get_header(conn, "Origin");
  if (origin != nullptr && std::string(origin) != scheme + h) {
    why = "Origin '" + std::string(origin).substr(0, 80) + "' is not this console's page (" + scheme + h + ")";
    return false;
  }
  return true;
}

int Server::on_request(mg_connection* conn) {
  const mg_request_info* ri = mg_get_request_info(conn);
  std::string why;
  if (!host_ok(conn, why)) return refuse(conn, 403, why);
  if (ri->local_uri == nullptr) return refuse(conn, 400, "the request URI does not address this console");
  const std::string uri = ri->local_uri;
  const std::string method = ri->request_method ? ri->request_method : "";
  const bool get = method == "GET" || method == "HEAD";

  // Static files: a fixed table loaded at start; nothing else of the disk.
  if (const auto it = opt_.assets.find(uri); it != opt_.assets.end()) {
    if (!get) return refuse(conn, 405, "only GET is allowed on " + uri, "Allow: GET\r\n");
    return respond(conn, 200, content_type_of(uri), it->second);
  }
  if (uri == "/favicon.ico") return respond(conn, 204, "text/plain", "");  // the page has no icon
  if (hub_ == nullptr) return refuse(conn, 503, "the console is starting");

  // Operator logins: everything below needs a live session, but the login.
  std::optional<std::string> who;
  if (logins()) {
    if (uri == "/api/login") {
      if (method != "POST") return refuse(conn, 405, "only POST is allowed on " + uri, "Allow: POST\r\n");
      return login(conn);
    }
    who = session_user(conn);
    if (!who) return refuse(conn, 401, "log in first (POST /api/login with name and password)");
    if (uri == "/api/logout") {
      if (method != "POST") return refuse(conn, 405, "only POST is allowed on " + uri, "Allow: POST\r\n");
      return logout(conn);
    }
    if (uri == "/api/session") {
      if (!get) return refuse(conn, 405, "only GET is allowed on " + uri, "Allow: GET\r\n");
      const User* u = user(*who);
      return respond_json(conn, 200, json{{"user", *who}, {"identity", u ? u->identity : ""}});
    }
  } else if (uri == "/api/session") {
    if (!get) return refuse(conn, 405, "only GET is allowed on " + uri, "Allow: GET\r\n");
    return respond_json(conn, 200, json{{"user", nullptr}, {"identity", nullptr}, {"logins", false}});
  }

  if (uri == "/api/status") {
    if (!get) return refuse(conn, 405, "only GET is allowed on " + uri, "Allow: GET\r\n");
    if (ri->query_string != nullptr) return refuse(conn, 400, uri + " takes no query parameters");
    return respond_json(conn, 200, hub_->status_json());
  }
  if (uri == "/api/events") {
    if (!get) return refuse(conn, 405, "only GET is allowed on " + uri, "Allow: GET\r\n");
    std::map<std::string, std::uint64_t> q;
    if (!parse_query(ri->query_string, {"limit", "since", "gait"}, q, why)) return refuse(conn, 400, why);
    const std::uint64_t limit = q.count("limit") ? q["limit"] : 200;
    if (limit < 1 || limit > kEventHistory)
      return refuse(conn, 400, "query parameter 'limit' must be 1.." + std::to_string(kEventHistory));
    if (q.count("gait") && q["gait"] > 1) return refuse(conn, 400, "query parameter 'gait' must be 0 or 1");
    return respond_json(conn, 200, hub_->events_json(limit, q.count("since") ? q["since"] : 0, q["gait"] == 1));
  }
  if (uri == "/api/trials") {
    if (!get) return refuse(conn, 405, "only GET is allowed on " + uri, "Allow: GET\r\n");
    if (ri->query_string != nullptr) return refuse(conn, 400, uri + " takes no query parameters");
    return respond_json(conn, 200, hub_->trials_json());
  }
  if (uri.rfind("/api/trials/", 0) == 0) {
    // /api/trials/<id>/csv | /api/trials/<id>/yaml — the id indexes the
    // trials the daemon announced; the URI never names a path.
    const std::string rest = uri.substr(std::strlen("/api/trials/"));
    const std::size_t slash = rest.find('/');
    const std::string id_s = rest.substr(0, slash);
    const std::string what = slash == std::string::npos ? "" : rest.substr(slash + 1);
    if (id_s.empty() || id_s.size() > 9 || id_s.find_first_not_of("0123456789") != std::string::npos ||
        (what != "csv" && what != "yaml"))
      return refuse(conn, 404, "no such resource: expected /api/trials/<id>/csv or /api/trials/<id>/yaml");
    if (!get) return refuse(conn, 405, "only GET is allowed on " + uri, "Allow: GET\r\n");
    const auto f = hub_->trial_file(std::stoull(id_s), what == "yaml");
    if (f.http_status != 200) return refuse(conn, f.http_status, f.reason);
    const int fd = ::open(f.file.path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    struct stat sb {};
    if (fd < 0 || ::fstat(fd, &sb) != 0 || !S_ISREG(sb.st_mode)) {
      if (fd >= 0) ::close(fd);
      return refuse(conn, 404, "cannot open " + f.file.path + ": " + std::strerror(errno));
    }
    mg_printf(conn,
              "HTTP/1.1 200 OK\r\nContent-Type: %s\r\nContent-Length: %lld\r\n"
              "Content-Disposition: attachment; filename=\"%s\"\r\n%s\r\n",
              what == "csv" ? "text/csv; charset=utf-8" : "application/yaml; charset=utf-8",
              static_cast<long long>(sb.st_size), f.file.name.c_str(), kCommonHeaders);
    if (method == "GET") {
      std::vector<char> buf(65536);
      long long left = sb.st_size;  // exactly the length announced, even if the file grows
      while (left > 0) {
        const ssize_t n = ::read(fd, buf.data(), static_cast<std::size_t>(std::min<long long>(left, 65536)));
        if (n <= 0 || mg_write(conn, buf.data(), static_cast<std::size_t>(n)) <= 0) break;
        left -= n;
      }
    }
    ::close(fd);
    return 200;
  }
  if (uri == "/api/command") {
    if (method != "POST") return refuse(conn, 405, "only POST is allowed on " + uri, "Allow: POST\r\n");
    std::string body;
    if (const int r = read_json_body(conn, body); r != 0) return r;
    const CommandParse p = parse_command(body);
    if (!p.ok) return refuse(conn, p.http_status, p.reason);
    // With logins the command goes out from the operator's own identity.
    std::shared_ptr<OperatorLink> link;
    if (who) {
      link = link_of(*who);
      if (!link) return refuse(conn, 503, "no DDS participant for " + *who + ": log in again");
    }
    const CommandOutcome o = hub_->command(p.command, opt_.ack_timeout_s, link.get());
    json j;
    switch (o.result) {
      case CommandOutcome::kAccepted: j = {{"result", "accepted"}, {"reason", nullptr}}; break;
      case CommandOutcome::kRejected: j = {{"result", "rejected"}, {"reason", o.reason}}; break;
      case CommandOutcome::kNoDaemon: j = {{"result", "no_daemon"}, {"reason", o.reason}}; break;
    }
    j["event"] = o.event;
    // A rejection without the daemon's event came from the core's command
    // check made here before sending (gpt::dds::precheck_command).
    if (o.result == CommandOutcome::kRejected && o.event.is_null()) j["checked_by"] = "console";
    const bool timed_out = o.result == CommandOutcome::kNoDaemon && !o.reason.empty() &&
                           o.reason.rfind("no acknowledgement", 0) == 0;
    return respond_json(conn, o.result == CommandOutcome::kNoDaemon ? (timed_out ? 504 : 503) : 200, j);
  }
  return refuse(conn, 404, "no such resource: " + uri.substr(0, 100));
}

int Server::on_ws_connect(const mg_connection* conn) {
  // A refused handshake is answered like any refused request (JSON reason);
  // civetweb hands the connect handler a const connection, the answer is
  // written on it before the handshake would have been.
  auto* w = const_cast<mg_connection*>(conn);
  std::string why;
  if (!host_ok(conn, why)) {
    refuse(w, 403, why);
    return 1;
  }
  std::string token;
  if (logins() && !session_user(conn, &token)) {
    refuse(w, 401, "log in first (POST /api/login with name and password)");
    return 1;
  }
  std::lock_guard lk(ws_mu_);
  // A handshake that failed after this handler accepted it never reaches the
  // close handler: its slot is reclaimed here once it is 10 s old.
  const auto now = std::chrono::steady_clock::now();
  for (auto it = ws_.begin(); it != ws_.end();) {
    if (it->second->conn == nullptr && now - it->second->created > std::chrono::seconds(10)) it = ws_.erase(it);
    else ++it;
  }
  if (ws_.size() >= opt_.max_clients) {
    refuse(w, 429, std::to_string(opt_.max_clients) + " WebSockets are open already (gpt-console --max-clients)");
    return 1;
  }
  auto c = std::make_shared<WsClient>();
  c->created = now;
  c->token = token;
  ws_[conn] = c;
  return 0;
}

void Server::on_ws_ready(mg_connection* conn) {
  std::shared_ptr<WsClient> c;
  {
    std::lock_guard lk(ws_mu_);
    const auto it = ws_.find(conn);
    if (it == ws_.end()) return;
    c = it->second;
    c->conn = conn;
    if (hub_ != nullptr) c->push(hub_->hello_message());  // first in the queue, before any broadcast
  }
  c->writer = std::thread([c] { c->run(); });
}

int Server::on_ws_data(mg_connection*, int bits, char*, std::size_t) {
  // The stream is one-way: a browser that sends a text or binary message is
  // closed; control frames (close) end the connection as usual.
  const int op = bits & 0xf;
  if (op == MG_WEBSOCKET_OPCODE_TEXT || op == MG_WEBSOCKET_OPCODE_BINARY ||
      op == MG_WEBSOCKET_OPCODE_CONTINUATION || op == MG_WEBSOCKET_OPCODE_CONNECTION_CLOSE)
    return 0;
  return 1;
}

void Server::on_ws_close(const mg_connection* conn) {
  std::shared_ptr<WsClient> c;
  {
    std::lock_guard lk(ws_mu_);
    const auto it = ws_.find(conn);
    if (it == ws_.end()) return;
    c = it->second;
    ws_.erase(it);
  }
  {
    std::lock_guard w(c->wmu);  // waits for a write in progress
    c->closed = true;
  }
  {
    std::lock_guard q(c->qmu);
    c->stop = true;
  }
  c->cv.notify_one();
  if (c->writer.joinable()) c->writer.join();
}

}  // namespace gpt::console
