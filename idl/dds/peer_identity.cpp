#include "idl/dds/peer_identity.hpp"

#include <openssl/evp.h>
#include <openssl/objects.h>
#include <openssl/x509.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <vector>

namespace colocate::dds {
namespace {

struct NameFree {
  void operator()(X509_NAME* name) const { X509_NAME_free(name); }
};
using NamePtr = std::unique_ptr<X509_NAME, NameFree>;

using PrefixBytes = std::array<unsigned char, 6>;

struct Entry {
  int nid = NID_undef;
  std::string value;
};

// How the certificate's issuer encoded the values (a DER name records the string type).
enum class Encoding { kUtf8, kPrintableWherePossible };

// The announced one-line form back into its entries, or an empty vector and `why`.
std::vector<Entry> Parse(const std::string& oneline, std::string* why) {
  if (oneline.empty() || oneline[0] != '/') {
    *why = "is not in OpenSSL's one-line form (it does not start with '/')";
    return {};
  }
  std::vector<Entry> entries;
  std::size_t at = 1;
  while (at <= oneline.size()) {
    const std::size_t next = std::min(oneline.find('/', at), oneline.size());
    const std::string part = oneline.substr(at, next - at);
    const std::size_t eq = part.find('=');
    if (eq == std::string::npos || eq == 0) {
      *why = "has a part '" + part +
             "' that is not KEY=VALUE (a '/' inside a value cannot be "
             "told apart from a separator)";
      return {};
    }
    Entry entry;
    entry.nid = OBJ_txt2nid(part.substr(0, eq).c_str());
    entry.value = part.substr(eq + 1);
    if (entry.nid == NID_undef) {
      *why = "names an attribute '" + part.substr(0, eq) + "' OpenSSL does not know";
      return {};
    }
    if (entry.value.find('\\') != std::string::npos) {
      *why = "has an escaped character in '" + part + "' (its DER string type is not known)";
      return {};
    }
    entries.push_back(std::move(entry));
    at = next + 1;
  }
  return entries;
}

bool Printable(const std::string& value) {
  for (const char c : value) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    std::string(" '()+,-./:=?").find(c) != std::string::npos;
    if (!ok) return false;
  }
  return true;
}

int StringType(int nid, const std::string& value, Encoding encoding) {
  if (nid == NID_pkcs9_emailAddress || nid == NID_domainComponent) return V_ASN1_IA5STRING;
  if (nid == NID_countryName || nid == NID_serialNumber || nid == NID_dnQualifier) {
    return V_ASN1_PRINTABLESTRING;
  }
  if (encoding == Encoding::kPrintableWherePossible && Printable(value)) {
    return V_ASN1_PRINTABLESTRING;
  }
  return V_ASN1_UTF8STRING;
}

NamePtr Build(const std::vector<Entry>& entries, Encoding encoding) {
  NamePtr name(X509_NAME_new());
  if (!name) throw std::runtime_error("OpenSSL could not allocate an X509_NAME");
  for (const Entry& entry : entries) {
    if (X509_NAME_add_entry_by_NID(name.get(), entry.nid,
                                   StringType(entry.nid, entry.value, encoding),
                                   reinterpret_cast<const unsigned char*>(entry.value.data()),
                                   static_cast<int>(entry.value.size()), -1, 0) != 1) {
      return nullptr;
    }
  }
  return name;
}

// Fast DDS's adjust_participant_key: 0x80 | the first 47 bits of SHA-256 of the DER name.
PrefixBytes PrefixOf(const X509_NAME* name) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (X509_NAME_digest(name, EVP_sha256(), md, &length) != 1 || length != 32) {
    throw std::runtime_error("OpenSSL could not hash a subject name with SHA-256");
  }
  PrefixBytes out{};
  out[0] = static_cast<unsigned char>(0x80 | (md[0] >> 1));
  for (std::size_t i = 1; i < out.size(); ++i) {
    out[i] = static_cast<unsigned char>((md[i - 1] << 7) | (md[i] >> 1));
  }
  return out;
}

std::string Hex(const unsigned char* bytes, std::size_t n) {
  std::string out;
  char two[3];
  for (std::size_t i = 0; i < n; ++i) {
    std::snprintf(two, sizeof two, "%02x", bytes[i]);
    out += two;
  }
  return out;
}

}  // namespace

std::string GuidPrefixHex(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) {
  return Hex(prefix.value, prefix.size);
}

std::string SubjectPrefixHex(const std::string& der) {
  const auto* at = reinterpret_cast<const unsigned char*>(der.data());
  NamePtr name(d2i_X509_NAME(nullptr, &at, static_cast<long>(der.size())));
  if (!name) throw std::runtime_error("not a DER-encoded X.509 name");
  const PrefixBytes prefix = PrefixOf(name.get());
  return Hex(prefix.data(), prefix.size());
}

AnnouncedSubjectCheck CheckAnnouncedSubject(const std::string& oneline_subject,
                                            const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) {
  AnnouncedSubjectCheck check;
  const std::string who = "the subject '" + oneline_subject + "' announced by participant " +
                          GuidPrefixHex(prefix) + " ";
  std::string why;
  const std::vector<Entry> entries = Parse(oneline_subject, &why);
  if (entries.empty()) {
    check.reason = who + why +
                   ": it cannot be checked against the GUID prefix, so it is not "
                   "trusted";
    return check;
  }
  std::string expected;
  for (const Encoding encoding : {Encoding::kUtf8, Encoding::kPrintableWherePossible}) {
    const NamePtr name = Build(entries, encoding);
    if (!name) continue;
    const PrefixBytes bytes = PrefixOf(name.get());
    if (std::equal(bytes.begin(), bytes.end(), prefix.value)) {
      check.verified = true;
      return check;
    }
    if (expected.empty()) expected = Hex(bytes.data(), bytes.size());
  }
  check.reason = who +
                 "is not the subject of the certificate it authenticated with: its "
                 "SHA-256 gives a GUID prefix starting " +
                 expected +
                 ", the participant's "
                 "starts " +
                 Hex(prefix.value, 6) +
                 " (DDS-Security binds the GUID prefix, not "
                 "the announced name, to the certificate)";
  return check;
}

}  // namespace colocate::dds
