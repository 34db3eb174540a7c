#include "idl/dds/security.hpp"

#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace colocate::dds {
namespace {

std::string Absolute(const std::string& path) {
  char resolved[PATH_MAX];
  if (::realpath(path.c_str(), resolved) == nullptr) {
    throw std::runtime_error("security identity directory '" + path +
                             "' does not exist (make one with deploy/pki.sh DIR NAME:ROLE, then "
                             "give --security DIR/NAME)");
  }
  return resolved;
}

std::string Required(const std::string& dir, const std::string& file, const std::string& what) {
  const std::string path = dir + "/" + file;
  if (::access(path.c_str(), R_OK) != 0) {
    throw std::runtime_error("security identity '" + dir + "' has no readable " + file + " (" +
                             what + "); is it a directory deploy/pki.sh made (DIR/NAME)?");
  }
  return path;
}

std::string FileUri(const std::string& path) { return "file://" + path; }

}  // namespace

SecurityIdentity LoadSecurityIdentity(const std::string& dir) {
  if (dir.empty()) throw std::runtime_error("security identity directory is empty");
  SecurityIdentity identity;
  identity.dir = Absolute(dir);
  identity.ca_certificate = Required(identity.dir, "ca.cert.pem", "the CA certificate");
  identity.certificate = Required(identity.dir, "identity.cert.pem", "this identity's certificate");
  identity.private_key = Required(identity.dir, "identity.key.pem", "this identity's private key");
  identity.governance = Required(identity.dir, "governance.p7s", "the signed governance");
  identity.permissions = Required(identity.dir, "permissions.p7s", "the signed permissions");
  if (::access((identity.dir + "/crl.pem").c_str(), R_OK) == 0) {
    identity.crl = identity.dir + "/crl.pem";
  }
  std::ifstream role(identity.dir + "/role");
  if (role) role >> identity.role;
  return identity;
}

void AddSecurityProperties(const SecurityIdentity& identity,
                           eprosima::fastdds::dds::DomainParticipantQos& qos) {
  auto& properties = qos.properties().properties();
  const auto add = [&](const std::string& name, const std::string& value) {
    properties.emplace_back(name, value);
  };
  add("dds.sec.auth.plugin", "builtin.PKI-DH");
  add("dds.sec.auth.builtin.PKI-DH.identity_ca", FileUri(identity.ca_certificate));
  add("dds.sec.auth.builtin.PKI-DH.identity_certificate", FileUri(identity.certificate));
  add("dds.sec.auth.builtin.PKI-DH.private_key", FileUri(identity.private_key));
  if (!identity.crl.empty()) {
    add("dds.sec.auth.builtin.PKI-DH.identity_crl", FileUri(identity.crl));
  }
  add("dds.sec.access.plugin", "builtin.Access-Permissions");
  add("dds.sec.access.builtin.Access-Permissions.permissions_ca", FileUri(identity.ca_certificate));
  add("dds.sec.access.builtin.Access-Permissions.governance", FileUri(identity.governance));
  add("dds.sec.access.builtin.Access-Permissions.permissions", FileUri(identity.permissions));
  add("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace colocate::dds
