// security.cpp — the daemon's DDS configuration and the identity table
// (gpt/dds/security.hpp, docs/security.md).
#include "gpt/dds/security.hpp"

#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/sha.h>
#include <openssl/x509.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace gpt::dds {

namespace {

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  throw std::runtime_error(file + ": " + what);
}

void require_file(const std::string& f) {
  struct stat st{};
  if (::stat(f.c_str(), &st) != 0) fail(f, std::strerror(errno));
  if (!S_ISREG(st.st_mode)) fail(f, "not a regular file");
}

bool name_ok(const std::string& n, std::size_t max) {
  if (n.empty() || n.size() > max) return false;
  for (const char ch : n)
    if (!((ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '-' ||
          ch == '_' || ch == '.'))
      return false;
  return true;
}

struct FileCloser {
  void operator()(std::FILE* f) const noexcept { std::fclose(f); }
};
struct X509Free {
  void operator()(X509* x) const noexcept { X509_free(x); }
};

std::unique_ptr<X509, X509Free> read_cert(const std::string& pem_file) {
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(pem_file.c_str(), "r"));
  if (!f) fail(pem_file, std::strerror(errno));
  std::unique_ptr<X509, X509Free> x(PEM_read_X509(f.get(), nullptr, nullptr, nullptr));
  if (!x) fail(pem_file, "not a PEM certificate");
  return x;
}

std::string subject_text(X509* x) {
  BIO* b = BIO_new(BIO_s_mem());
  X509_NAME_print_ex(b, X509_get_subject_name(x), 0, XN_FLAG_RFC2253);
  char* p = nullptr;
  const long n = BIO_get_mem_data(b, &p);
  std::string s(p, static_cast<std::size_t>(n > 0 ? n : 0));
  BIO_free(b);
  return s;
}

std::array<std::uint8_t, 6> prefix_of(X509* x, const std::string& file) {
  unsigned char* der = nullptr;
  const int n = i2d_X509_NAME(X509_get_subject_name(x), &der);
  if (n <= 0) fail(file, "cannot encode the subject name");
  unsigned char h[SHA256_DIGEST_LENGTH];
  SHA256(der, static_cast<std::size_t>(n), h);
  OPENSSL_free(der);
  // DDS Security 1.1 §9.3.3: bit 47 set, then the first 47 bits of the hash.
  std::array<std::uint8_t, 6> p{};
  std::uint8_t hb = 0x80;
  for (int i = 0; i < 6; ++i) {
    p[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(hb | (h[i] >> 1));
    hb = static_cast<std::uint8_t>(h[i] << 7);
  }
  return p;
}

}  // namespace

std::array<std::uint8_t, 6> IdentityTable::guid_prefix_of(const std::string& pem_file) {
  auto x = read_cert(pem_file);
  return prefix_of(x.get(), pem_file);
}

IdentityTable::IdentityTable(const std::string& dir) {
  const std::string roles = dir + "/roles";
  std::ifstream in(roles);
  if (!in) fail(roles, std::string(std::strerror(errno)) + " (make DIR with tools/dds-security DIR)");
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    std::istringstream ls(line);
    std::string name, role, extra;
    ls >> name >> role;
    const std::string where = roles + ":" + std::to_string(lineno);
    if (!name_ok(name, 32) || role.empty() || (ls >> extra)) fail(where, "expected 'NAME ROLE', got '" + line + "'");
    Identity id;
    id.name = name;
    if (role == "daemon") id.role = Role::kDaemon;
    else if (role == "console") id.role = Role::kConsole;
    else if (role == "viewer") id.role = Role::kViewer;
    else if (role == "revoked") id.role = Role::kRevoked;
    else fail(where, "role must be daemon, console, viewer or revoked, not '" + role + "'");
    const std::string pem = dir + "/" + name + ".pem";
    auto x = read_cert(pem);
    id.subject = subject_text(x.get());
    id.prefix = prefix_of(x.get(), pem);
    ids_.push_back(std::move(id));
  }
}

const Identity* IdentityTable::lookup(const std::uint8_t (&guid)[16]) const noexcept {
  for (const auto& id : ids_)
    if (std::memcmp(id.prefix.data(), guid, id.prefix.size()) == 0) return &id;
  return nullptr;
}

std::string domain_config_xml(const NetworkOptions& o) {
  const std::string ifname = o.interface.empty() ? "lo" : o.interface;
  if (!name_ok(ifname, 15)) throw std::runtime_error("DDS interface '" + ifname + "': not an interface name");
  const bool loopback = ifname == "lo";
  std::ostringstream x;
  x << "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain Id=\"any\"><General><Interfaces>"
    << "<NetworkInterface name=\"" << ifname << "\"/></Interfaces>";
  // lo is not multicast-capable: discover the local peers by unicast.
  if (loopback) x << "<AllowMulticast>false</AllowMulticast>";
  x << "</General>";
  if (loopback)
    x << "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>"
         "<Peers><Peer Address=\"localhost\"/></Peers></Discovery>";
  if (!o.security_dir.empty()) {
    const std::string& d = o.security_dir;
    if (!name_ok(o.identity, 32)) throw std::runtime_error("DDS identity '" + o.identity + "': not a name");
    for (const std::string& f : {d + "/ca.pem", d + "/" + o.identity + ".pem", d + "/" + o.identity + ".key",
                                d + "/governance.p7s", d + "/permissions.p7s", d + "/crl.pem"})
      require_file(f);
    for (const char ch : d)
      if (ch == '<' || ch == '>' || ch == '&' || ch == '"' || ch == ',')
        throw std::runtime_error("DDS security directory '" + d + "': the characters <>&\", are not allowed");
    x << "<Security><Authentication>"
         "<Library path=\"dds_security_auth\" initFunction=\"init_authentication\" "
         "finalizeFunction=\"finalize_authentication\"/>"
      << "<IdentityCertificate>file:" << d << "/" << o.identity << ".pem</IdentityCertificate>"
      << "<IdentityCA>file:" << d << "/ca.pem</IdentityCA>"
      << "<PrivateKey>file:" << d << "/" << o.identity << ".key</PrivateKey>"
      << "<CRL>file:" << d << "/crl.pem</CRL>"
      << "</Authentication><AccessControl>"
         "<Library path=\"dds_security_ac\" initFunction=\"init_access_control\" "
         "finalizeFunction=\"finalize_access_control\"/>"
      << "<PermissionsCA>file:" << d << "/ca.pem</PermissionsCA>"
      << "<Governance>file:" << d << "/governance.p7s</Governance>"
      << "<Permissions>file:" << d << "/permissions.p7s</Permissions>"
      << "</AccessControl><Cryptographic>"
         "<Library path=\"dds_security_crypto\" initFunction=\"init_crypto\" finalizeFunction=\"finalize_crypto\"/>"
         "</Cryptographic></Security>";
  }
  x << "<Tracing><Verbosity>warning</Verbosity><OutputFile>stderr</OutputFile></Tracing></Domain></CycloneDDS>";
  return x.str();
}

}  // namespace gpt::dds
