// sessions.cpp — gpt::console::Sessions (see sessions.hpp).
#include "sessions.hpp"

#include <openssl/rand.h>

#include <stdexcept>

namespace gpt::console {

namespace {
Sessions::Clock::duration secs(double s) {
  return std::chrono::duration_cast<Sessions::Clock::duration>(std::chrono::duration<double>(s));
}
}  // namespace

void Sessions::prune(Clock::time_point now) {
  for (auto it = sessions_.begin(); it != sessions_.end();)
    it = it->second.expires <= now ? sessions_.erase(it) : std::next(it);
  for (auto it = failures_.begin(); it != failures_.end();)
    it = (now - it->second.first > secs(kFailureWindow_s) && it->second.locked_until <= now) ? failures_.erase(it)
                                                                                             : std::next(it);
}

std::string Sessions::create(const std::string& user) {
  unsigned char b[16];
  if (RAND_bytes(b, sizeof b) != 1) throw std::runtime_error("RAND_bytes failed");
  static const char* hex = "0123456789abcdef";
  std::string token;
  for (const unsigned char c : b) {
    token += hex[c >> 4];
    token += hex[c & 15];
  }
  std::lock_guard lk(mu_);
  const auto now = Clock::now();
  prune(now);
  for (;;) {
    int n = 0;
    auto oldest = sessions_.end();
    for (auto it = sessions_.begin(); it != sessions_.end(); ++it) {
      if (it->second.user != user) continue;
      ++n;
      if (oldest == sessions_.end() || it->second.expires < oldest->second.expires) oldest = it;
    }
    if (n < kMaxSessionsPerUser) break;
    sessions_.erase(oldest);
  }
  sessions_[token] = Session{user, now + secs(lifetime_s_)};
  return token;
}

std::optional<std::string> Sessions::user_of(const std::string& token) {
  if (token.size() != 32) return std::nullopt;
  std::lock_guard lk(mu_);
  const auto it = sessions_.find(token);
  if (it == sessions_.end()) return std::nullopt;
  if (it->second.expires <= Clock::now()) {
    sessions_.erase(it);
    return std::nullopt;
  }
  return it->second.user;
}

std::optional<std::string> Sessions::end(const std::string& token) {
  std::lock_guard lk(mu_);
  const auto it = sessions_.find(token);
  if (it == sessions_.end()) return std::nullopt;
  std::string u = it->second.user;
  const bool live = it->second.expires > Clock::now();
  sessions_.erase(it);
  if (!live) return std::nullopt;
  return u;
}

int Sessions::count(const std::string& user) {
  std::lock_guard lk(mu_);
  prune(Clock::now());
  int n = 0;
  for (const auto& [t, s] : sessions_) n += s.user == user ? 1 : 0;
  return n;
}

double Sessions::locked_for_s(const std::string& addr) {
  std::lock_guard lk(mu_);
  const auto now = Clock::now();
  prune(now);
  const auto it = failures_.find(addr);
  if (it == failures_.end() || it->second.locked_until <= now) return 0.0;
  return std::chrono::duration<double>(it->second.locked_until - now).count();
}

void Sessions::failed(const std::string& addr) {
  std::lock_guard lk(mu_);
  const auto now = Clock::now();
  prune(now);
  Failures& f = failures_[addr];
  if (f.count == 0 || now - f.first > secs(kFailureWindow_s)) {
    f.count = 0;
    f.first = now;
  }
  if (++f.count >= kMaxFailures) {
    f.locked_until = now + secs(kLockout_s);
    f.count = 0;
    f.first = now;
  }
}

void Sessions::succeeded(const std::string& addr) {
  std::lock_guard lk(mu_);
  failures_.erase(addr);
}

std::string cookie_value(const char* header, const std::string& name) {
  if (header == nullptr) return "";
  const std::string h = header;
  std::size_t pos = 0;
  while (pos < h.size()) {
    const std::size_t semi = h.find(';', pos);
    std::string part = h.substr(pos, semi == std::string::npos ? std::string::npos : semi - pos);
    const std::size_t b = part.find_first_not_of(' ');
    part = b == std::string::npos ? "" : part.substr(b);
    if (part.size() > name.size() && part.compare(0, name.size(), name) == 0 && part[name.size()] == '=')
      return part.substr(name.size() + 1);
    if (semi == std::string::npos) break;
    pos = semi + 1;
  }
  return "";
}

}  // namespace gpt::console
