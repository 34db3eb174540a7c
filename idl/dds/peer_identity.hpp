#pragma once

#include <string>

#include <fastdds/rtps/common/GuidPrefix_t.hpp>

// Whether the certificate subject a remote participant announces in its identity token
// (`dds.cert.sn`) is the subject of the certificate it authenticated with. The only place
// Colocate uses OpenSSL directly.
//
// Why this is needed: Fast DDS 2.9's PKI-DH plugin never compares `dds.cert.sn` with the
// certificate (PKIDH::validate_remote_identity ignores it), so the token is the peer's own claim.
// What the handshake does bind is the GUID prefix: DDS-Security 1.1 §9.3.3 and Fast DDS's
// adjust_participant_key make bytes 0..5 of a secured participant's GUID prefix
//   0x80 | the first 47 bits of SHA-256(DER of the certificate's subject name)
// (X509_NAME_digest(subject, EVP_sha256())), and process_handshake_request refuses a peer whose
// c.pdata GUID does not carry those bits for the certificate it presented.
//
// So a subject is accepted only when the DER name rebuilt from the announced string hashes to
// the GUID prefix. Chosen over looking the subject up among certificates in a PKI directory:
// a host gets only its own identity directory (deploy/pki.sh's layout: `copy DIR/NAME alone`),
// so the server does not have the other identities' certificates, and such a copy would go stale
// on every --rotate. The price: the announced one-line string must be rebuildable into the
// exact DER of the certificate. It is for pki.sh's certificates (O, OU, CN as UTF8String, the
// OpenSSL default) and for PrintableString names; a subject that cannot be rebuilt (escapes,
// '/' inside a value, other string types, multi-valued RDNs) fails closed: refused, never
// accepted.
namespace colocate::dds {

// The outcome of checking one announcement. Invariant: verified == reason.empty().
struct AnnouncedSubjectCheck {
  bool verified = false;
  // Why the subject is not accepted (names the subject, the GUID prefix and the cause).
  std::string reason;
};

// Checks `oneline_subject` (OpenSSL's X509_NAME_oneline form, "/O=Colocate/OU=admin/CN=admin",
// as Fast DDS announces it) against `prefix`, the GUID prefix of the participant that announced
// it. Thread-safe (no global OpenSSL state is changed).
AnnouncedSubjectCheck CheckAnnouncedSubject(const std::string& oneline_subject,
                                            const eprosima::fastrtps::rtps::GuidPrefix_t& prefix);

// Bytes 0..5 of the GUID prefix Fast DDS's PKI-DH gives a participant whose certificate subject
// has the DER encoding `der` (0x80 | the first 47 bits of its SHA-256), as lowercase hex
// ("8c1f..."), for messages and tests. Throws std::runtime_error when OpenSSL cannot hash.
std::string SubjectPrefixHex(const std::string& der);

// The GUID prefix as 24 lowercase hex digits.
std::string GuidPrefixHex(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix);

}  // namespace colocate::dds
