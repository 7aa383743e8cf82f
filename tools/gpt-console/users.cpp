// users.cpp — the users file and password hashes (see users.hpp).
#include "users.hpp"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/rand.h>
#include <sys/stat.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace gpt::console {

namespace {

constexpr std::size_t kSaltBytes = 16, kKeyBytes = 32;
constexpr const char* kScheme = "pbkdf2-sha256";

std::string b64(const unsigned char* p, std::size_t n) {
  std::string out(4 * ((n + 2) / 3) + 1, '\0');
  const int m = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()), p, static_cast<int>(n));
  out.resize(static_cast<std::size_t>(m));
  return out;
}

/// Base64 of exactly `want` bytes, or false.
bool unb64(const std::string& s, std::size_t want, std::vector<unsigned char>& out) {
  if (s.empty() || s.size() % 4 != 0 || s.size() > 256) return false;
  for (const char ch : s)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '+' || ch == '/' || ch == '=')) return false;
  std::vector<unsigned char> buf(s.size());
  const int m = EVP_DecodeBlock(buf.data(), reinterpret_cast<const unsigned char*>(s.data()), static_cast<int>(s.size()));
  if (m < 0) return false;
  std::size_t n = static_cast<std::size_t>(m);
  // EVP_DecodeBlock counts the padding's zero bytes.
  if (s.size() >= 1 && s[s.size() - 1] == '=') --n;
  if (s.size() >= 2 && s[s.size() - 2] == '=') --n;
  if (n != want) return false;
  buf.resize(n);
  out = std::move(buf);
  return true;
}

struct Parsed {
  std::uint32_t iterations = 0;
  std::vector<unsigned char> salt, key;
};

std::string parse(const std::string& h, Parsed& p) {
  std::vector<std::string> f;
  std::size_t pos = 0;
  for (;;) {
    const std::size_t d = h.find('$', pos);
    f.push_back(h.substr(pos, d == std::string::npos ? std::string::npos : d - pos));
    if (d == std::string::npos) break;
    pos = d + 1;
  }
  if (f.size() != 4 || f[0] != kScheme)
    return "expected pbkdf2-sha256$ITERATIONS$SALT$KEY (made by gpt-console --hash-password)";
  if (f[1].empty() || f[1].size() > 9 || f[1].find_first_not_of("0123456789") != std::string::npos)
    return "iterations '" + f[1].substr(0, 12) + "' is not a number";
  p.iterations = static_cast<std::uint32_t>(std::stoul(f[1]));
  if (p.iterations < 100000 || p.iterations > 100000000) return "iterations must be 100000..100000000";
  if (!unb64(f[2], kSaltBytes, p.salt)) return "the salt is not 16 bytes of base64";
  if (!unb64(f[3], kKeyBytes, p.key)) return "the key is not 32 bytes of base64";
  return "";
}

std::vector<unsigned char> derive(const std::string& password, const std::vector<unsigned char>& salt,
                                  std::uint32_t iterations) {
  std::vector<unsigned char> key(kKeyBytes);
  if (PKCS5_PBKDF2_HMAC(password.data(), static_cast<int>(password.size()), salt.data(), static_cast<int>(salt.size()),
                        static_cast<int>(iterations), EVP_sha256(), static_cast<int>(key.size()), key.data()) != 1)
    throw std::runtime_error("PKCS5_PBKDF2_HMAC failed");
  return key;
}

}  // namespace

bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > 32) return false;
  for (const char ch : s)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.')) return false;
  return true;
}

std::string hash_password(const std::string& password, std::uint32_t iterations) {
  std::vector<unsigned char> salt(kSaltBytes);
  if (RAND_bytes(salt.data(), static_cast<int>(salt.size())) != 1) throw std::runtime_error("RAND_bytes failed");
  const auto key = derive(password, salt, iterations);
  return std::string(kScheme) + "$" + std::to_string(iterations) + "$" + b64(salt.data(), salt.size()) + "$" +
         b64(key.data(), key.size());
}

std::string hash_problem(const std::string& hash) {
  Parsed p;
  return parse(hash, p);
}

bool verify_password(const std::string& password, const std::string& hash) {
  Parsed p;
  if (!parse(hash, p).empty()) return false;
  const auto key = derive(password, p.salt, p.iterations);
  return CRYPTO_memcmp(key.data(), p.key.data(), kKeyBytes) == 0;
}

std::vector<User> load_users(const std::string& file) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) throw std::runtime_error(file + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw std::runtime_error(file + ": not a regular file");
  if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    throw std::runtime_error(file + ": mode " + mode +
                             " lets group or others read or change the password hashes; chmod 600 " + file);
  }
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file + ": " + std::strerror(errno));
  std::vector<User> users;
  std::set<std::string> names;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string where = file + ":" + std::to_string(lineno) + ": ";
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ls(line);
    User u;
    u.line = lineno;
    std::string extra;
    ls >> u.name >> u.identity >> u.hash;
    if (u.hash.empty()) throw std::runtime_error(where + "expected 'NAME IDENTITY HASH' (3 fields)");
    if (ls >> extra) throw std::runtime_error(where + "more than 3 fields (NAME IDENTITY HASH)");
    if (!valid_name(u.name))
      throw std::runtime_error(where + "NAME '" + u.name.substr(0, 40) +
                               "': letters, digits, '-', '_', '.', 1..32 characters");
    if (!valid_name(u.identity))
      throw std::runtime_error(where + "IDENTITY '" + u.identity.substr(0, 40) +
                               "': letters, digits, '-', '_', '.', 1..32 characters");
    if (const std::string why = hash_problem(u.hash); !why.empty())
      throw std::runtime_error(where + "HASH of '" + u.name + "': " + why);
    if (!names.insert(u.name).second) throw std::runtime_error(where + "operator '" + u.name + "' is listed twice");
    users.push_back(std::move(u));
  }
  if (in.bad()) throw std::runtime_error(file + ": read error");
  if (users.empty()) throw std::runtime_error(file + ": no operator in the file (NAME IDENTITY HASH per line)");
  return users;
}

}  // namespace gpt::console
