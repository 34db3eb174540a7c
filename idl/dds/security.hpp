#pragma once

#include <string>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

// DDS-Security for Colocate's participants: the identity directories deploy/pki.sh lays out
// (DIR/NAME) loaded into a participant's properties (Fast DDS 2.9's builtin plugins PKI-DH,
// Access-Permissions and AES-GCM-GMAC).
namespace colocate::dds {

// The files of one identity directory made by deploy/pki.sh, as absolute paths. Invariant
// (after LoadSecurityIdentity): every path names a readable file; crl may be empty (none).
struct SecurityIdentity {
  std::string dir;
  std::string ca_certificate;  // ca.cert.pem: identity CA and permissions CA
  std::string certificate;     // identity.cert.pem
  std::string private_key;     // identity.key.pem
  std::string governance;      // governance.p7s
  std::string permissions;     // permissions.p7s
  std::string crl;             // crl.pem when present, else empty
  std::string role;            // the `role` file's word when present, else empty
};

// Reads the identity directory `dir` (relative paths are made absolute). Throws
// std::runtime_error naming the directory and the first missing or unreadable file, and saying
// how to make it (deploy/pki.sh), before Fast DDS would only print "Cannot create participant
// due to initialization error".
SecurityIdentity LoadSecurityIdentity(const std::string& dir);

// Adds the builtin plugins' properties for `identity` to `qos` (authentication, access control,
// crypto; the CRL when the identity has one).
void AddSecurityProperties(const SecurityIdentity& identity,
                           eprosima::fastdds::dds::DomainParticipantQos& qos);

}  // namespace colocate::dds
