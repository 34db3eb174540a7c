#pragma once

// Helpers of the DDS-Security tests: a PKI made by deploy/pki.sh in a temporary directory, an
// identity's permissions re-issued with more topics (as a CA that misissued them would), and a
// certificate's subject as Fast DDS announces it and as the handshake hashes it. The including
// target defines COLOCATE_DEPLOY_DIR and links OpenSSL::Crypto.
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <fastdds/rtps/common/GuidPrefix_t.hpp>

#include "idl/dds/peer_identity.hpp"

namespace colocate::dds::testing {

// Runs a shell command quietly; its exit status.
inline int QuietShell(const std::string& command) {
  return std::system((command + " > /dev/null 2>&1").c_str());
}

// `deploy/pki.sh DIR IDENTITIES` into a fresh temporary directory named after `tag` and the
// process, removed with this object. ok() is false when pki.sh failed.
class TempPki {
 public:
  TempPki(const std::string& tag, const std::string& identities)
      : root_(std::filesystem::temp_directory_path() /
              ("colocate-" + tag + "-" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(root_);
    ok_ = QuietShell("'" COLOCATE_DEPLOY_DIR "/pki.sh' '" + Pki() + "' " + identities) == 0;
  }
  ~TempPki() { std::filesystem::remove_all(root_); }
  TempPki(const TempPki&) = delete;
  TempPki& operator=(const TempPki&) = delete;

  bool ok() const { return ok_; }
  std::string Pki() const { return (root_ / "pki").string(); }
  // The identity directory of `name` (what --security takes).
  std::string Dir(const std::string& name) const { return Pki() + "/" + name; }

  // Re-issues the permissions of recorder identity `name`, signed by the CA, with `topics` added
  // after rq/IngestRequest in what it may publish. False when a step failed.
  bool GrantRecorderPublish(const std::string& name, const std::vector<std::string>& topics) const {
    std::string added;
    for (const auto& t : topics) added += "<topic>" + t + "</topic>";
    const std::string xml = Dir(name) + "/permissions.xml";
    return QuietShell("sed -i 's|<topic>rq/IngestRequest</topic>|&" + added + "|' '" + xml +
                      "' && grep -q '</topic>" + added + "' '" + xml +
                      "' && openssl smime -sign -text -in '" + xml + "' -out '" + Dir(name) +
                      "/permissions.p7s' -signer '" + Pki() + "/ca/ca.cert.pem' -inkey '" + Pki() +
                      "/ca/ca.key.pem'") == 0;
  }

 private:
  std::filesystem::path root_;
  bool ok_ = false;
};

// A certificate's subject: OpenSSL's one-line form (what Fast DDS announces) and its DER.
struct CertificateSubject {
  std::string oneline;
  std::string der;
};

// The subject of the PEM certificate `certificate`; empty fields when it cannot be read.
inline CertificateSubject SubjectOfCertificate(const std::filesystem::path& certificate) {
  CertificateSubject out;
  FILE* file = std::fopen(certificate.c_str(), "r");
  if (file == nullptr) return out;
  X509* cert = PEM_read_X509(file, nullptr, nullptr, nullptr);
  std::fclose(file);
  if (cert == nullptr) return out;
  const X509_NAME* name = X509_get_subject_name(cert);
  char* text = X509_NAME_oneline(name, nullptr, 0);
  out.oneline = text;
  OPENSSL_free(text);
  unsigned char* der = nullptr;
  const int length = i2d_X509_NAME(name, &der);
  out.der.assign(reinterpret_cast<const char*>(der), static_cast<std::size_t>(length));
  OPENSSL_free(der);
  X509_free(cert);
  return out;
}

// The GUID prefix written as 24 hex digits.
inline eprosima::fastrtps::rtps::GuidPrefix_t PrefixOfHex(const std::string& hex) {
  eprosima::fastrtps::rtps::GuidPrefix_t prefix;
  for (std::size_t i = 0; i < prefix.size; ++i) {
    prefix.value[i] = static_cast<unsigned char>(std::stoul(hex.substr(2 * i, 2), nullptr, 16));
  }
  return prefix;
}

// The GUID prefix a secured participant with this subject gets (its first six bytes bound to
// the subject by the PKI-DH handshake), the other six `tail` (12 hex digits).
inline eprosima::fastrtps::rtps::GuidPrefix_t PrefixForSubject(const CertificateSubject& subject,
                                                               const std::string& tail) {
  return PrefixOfHex(SubjectPrefixHex(subject.der) + tail);
}

}  // namespace colocate::dds::testing
