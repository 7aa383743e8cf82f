// sessions.hpp — operator logins of a gpt-console (docs/console.md).
//
// A session is a random 128-bit token (RAND_bytes, 32 hex digits) handed to
// the browser as the cookie `gpt_session` (Secure; HttpOnly;
// SameSite=Strict; Max-Age = the session's lifetime). A session ends at
// logout or when its lifetime is over, whichever comes first.
//
// Failed logins are counted per source address: kMaxFailures failures
// within kFailureWindow_s lock that address out of login for
// kLockout_s (answered 429 with Retry-After), before any password is
// checked. A successful login clears its address's count.
// Thread-safe (HTTP worker threads).
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>

namespace gpt::console {

inline constexpr int kMaxFailures = 5;
inline constexpr double kFailureWindow_s = 300.0;
inline constexpr double kLockout_s = 60.0;
inline constexpr const char* kSessionCookie = "gpt_session";
/// Live sessions one operator may hold; a further login ends the oldest.
inline constexpr int kMaxSessionsPerUser = 16;

class Sessions {
 public:
  using Clock = std::chrono::steady_clock;
  explicit Sessions(double lifetime_s) : lifetime_s_(lifetime_s) {}

  double lifetime_s() const noexcept { return lifetime_s_; }
  /// A new session for `user` (ending that user's oldest beyond
  /// kMaxSessionsPerUser); returns its token.
  std::string create(const std::string& user);
  /// The user of a live session, or none.
  std::optional<std::string> user_of(const std::string& token);
  /// Ends the session; returns its user, or none if it was not live.
  std::optional<std::string> end(const std::string& token);
  /// Live sessions of `user`.
  int count(const std::string& user);

  /// Seconds `addr` must still wait before it may try to log in (0: may try now).
  double locked_for_s(const std::string& addr);
  void failed(const std::string& addr);
  void succeeded(const std::string& addr);

 private:
  struct Session {
    std::string user;
    Clock::time_point expires;
  };
  struct Failures {
    int count = 0;
    Clock::time_point first, locked_until;
  };
  void prune(Clock::time_point now);  // mu_ held

  double lifetime_s_;
  std::mutex mu_;
  std::map<std::string, Session> sessions_;
  std::map<std::string, Failures> failures_;
};

/// The value of cookie `name` in a Cookie header, or "".
std::string cookie_value(const char* header, const std::string& name);

}  // namespace gpt::console
