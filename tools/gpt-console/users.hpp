// users.hpp — the operators who may log in to a gpt-console (docs/console.md).
//
// A users file has one operator per line:
//
//   NAME IDENTITY HASH
//
// NAME is the login name, IDENTITY the DDS Security identity (in the
// console's --dds-security directory, role `console`) that operator's
// commands are sent as, HASH the salted password hash made by
// `gpt-console --hash-password`:
//
//   pbkdf2-sha256$ITERATIONS$SALT$KEY     (SALT 16 bytes, KEY 32 bytes, base64)
//
// PBKDF2-HMAC-SHA256 is OpenSSL's (PKCS5_PBKDF2_HMAC, RFC 8018 §5.2), the
// salt comes from RAND_bytes. Blank lines and lines starting with '#' are
// ignored. Loading is strict: any other line is an error naming file:line.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace gpt::console {

inline constexpr std::uint32_t kPbkdf2Iterations = 600000;  ///< OWASP's figure for PBKDF2-HMAC-SHA256 (2023)

struct User {
  std::string name;
  std::string identity;
  std::string hash;
  int line = 0;  ///< where it is in the users file
};

/// A new salted hash of `password` (throws std::runtime_error if OpenSSL fails).
std::string hash_password(const std::string& password, std::uint32_t iterations = kPbkdf2Iterations);
/// True when `password` matches `hash` (constant-time comparison). A hash
/// that does not parse never matches.
bool verify_password(const std::string& password, const std::string& hash);
/// Why `hash` is not a well-formed hash of ours ("" when it is).
std::string hash_problem(const std::string& hash);

/// Login names and identities: letters, digits, '-', '_', '.', 1..32 characters.
bool valid_name(const std::string& s);

/// Loads a users file. Throws std::runtime_error("FILE:LINE: ...") on a bad
/// line or field, a repeated name, a file readable or writable by group or
/// others (mode & 077), or a file without any operator.
std::vector<User> load_users(const std::string& file);

}  // namespace gpt::console
