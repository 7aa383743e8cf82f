// operator_link.cpp — gpt::console::OperatorLink (see operator_link.hpp).
#include "operator_link.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "gpt/core/types.hpp"

namespace gpt::console {

namespace {

void require_file(const std::string& f) {
  struct stat st {};
  if (::stat(f.c_str(), &st) != 0) throw std::runtime_error(f + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw std::runtime_error(f + ": not a regular file");
}

struct Qos {
  dds_qos_t* q;
  ~Qos() { dds_delete_qos(q); }
};

}  // namespace

dds_qos_t* identity_qos(const std::string& dir, const std::string& identity) {
  const std::string cert = dir + "/" + identity + ".pem", key = dir + "/" + identity + ".key";
  for (const std::string& f : {dir + "/ca.pem", cert, key, dir + "/governance.p7s", dir + "/permissions.p7s",
                              dir + "/crl.pem"})
    require_file(f);
  // The same plugins and files as the <Security> section tools/dds-security
  // writes for an identity (NAME.xml), as participant QoS properties.
  dds_qos_t* q = dds_create_qos();
  dds_qset_prop(q, "dds.sec.auth.library.path", "dds_security_auth");
  dds_qset_prop(q, "dds.sec.auth.library.init", "init_authentication");
  dds_qset_prop(q, "dds.sec.auth.library.finalize", "finalize_authentication");
  dds_qset_prop(q, "dds.sec.crypto.library.path", "dds_security_crypto");
  dds_qset_prop(q, "dds.sec.crypto.library.init", "init_crypto");
  dds_qset_prop(q, "dds.sec.crypto.library.finalize", "finalize_crypto");
  dds_qset_prop(q, "dds.sec.access.library.path", "dds_security_ac");
  dds_qset_prop(q, "dds.sec.access.library.init", "init_access_control");
  dds_qset_prop(q, "dds.sec.access.library.finalize", "finalize_access_control");
  dds_qset_prop(q, "dds.sec.auth.identity_ca", ("file:" + dir + "/ca.pem").c_str());
  dds_qset_prop(q, "dds.sec.auth.identity_certificate", ("file:" + cert).c_str());
  dds_qset_prop(q, "dds.sec.auth.private_key", ("file:" + key).c_str());
  dds_qset_prop(q, "org.eclipse.cyclonedds.sec.auth.crl", ("file:" + dir + "/crl.pem").c_str());
  dds_qset_prop(q, "dds.sec.access.permissions_ca", ("file:" + dir + "/ca.pem").c_str());
  dds_qset_prop(q, "dds.sec.access.governance", ("file:" + dir + "/governance.p7s").c_str());
  dds_qset_prop(q, "dds.sec.access.permissions", ("file:" + dir + "/permissions.p7s").c_str());
  return q;
}

OperatorLink::OperatorLink(std::uint32_t domain, const std::string& dir, const std::string& identity,
                           std::string sender)
    : identity_(identity), sender_(std::move(sender)) {
  if (sender_.size() > 48) sender_.resize(48);
  Qos qos{identity_qos(dir, identity)};
  const dds_entity_t pp = dds_create_participant(domain, qos.q, nullptr);
  if (pp < 0)
    throw std::runtime_error("DDS participant for identity '" + identity + "' (" + dir +
                             "): " + dds_strretcode(pp));
  participant_ = gpt::dds::Entity(pp);
  using gpt::dds::TopicId;
  try {
    cmd_writer_ = gpt::dds::create_writer(pp, gpt::dds::create_topic(pp, TopicId::kCommands), TopicId::kCommands);
    stop_writer_ = gpt::dds::create_writer(pp, gpt::dds::create_topic(pp, TopicId::kStop), TopicId::kStop);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string(e.what()) + " (identity '" + identity +
                             "': is it a console identity, and is CYCLONEDDS_URI free of a <Security> section?)");
  }
}

bool OperatorLink::wait_command_reader(double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  auto matched = [](dds_entity_t w) {
    dds_publication_matched_status_t st;
    return dds_get_publication_matched_status(w, &st) == DDS_RETCODE_OK && st.current_count > 0;
  };
  for (;;) {
    if (matched(cmd_writer_) && matched(stop_writer_)) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

std::uint32_t OperatorLink::send(gpt_dds_Command c) {
  std::lock_guard lk(mu_);
  gpt::dds::set_string(c.sender, sender_);
  c.seq = next_seq_++;
  const bool stop = c.kind == static_cast<std::uint8_t>(core::CommandKind::kStop) ||
                    c.kind == static_cast<std::uint8_t>(core::CommandKind::kManualReelStop);
  return dds_write(stop ? stop_writer_ : cmd_writer_, &c) >= 0 ? c.seq : 0;
}

}  // namespace gpt::console
