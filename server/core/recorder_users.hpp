#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>

// Recorders tied to users (`colocate-server --recorder-users FILE`): which users' sessions a
// recorder identity may write and solve from. DDS-Security permissions grant per topic and
// partition, never per field value (a session's user is a field of every batch on the one
// rq/IngestRequest topic), so this is the server's check, on the certificate subject the
// handshake verified (dds::PeerIdentity; never a name from the payload).
//
// FILE: one identity per line, `SUBJECT: USER [USER ...]`, split from the users at its last
// ':'; '#' starts a comment line, blank lines are ignored. The subject may be written in RFC
// 2253 form as pki.sh prints it (`CN=alice-pc,OU=recorder,O=Colocate`), in OpenSSL's one-line
// form as `openssl x509 -subject` prints it (`O = Colocate, OU = recorder, CN = alice-pc`, the
// reverse order) or as `/O=Colocate/OU=recorder/CN=alice-pc`: subjects are compared as their
// attribute=value pairs (attribute names in either case, long names such as commonName too,
// whitespace around '=' and the separators ignored, in any order), never as strings. An
// identity listed there may write and solve only sessions whose user it lists (device
// sessions, which have no user, included: refused, since every user's profile depends on
// them); an identity not listed keeps its role's rights. Only recorder identities (OU=recorder)
// may be listed: a line that does not parse, or names an admin (which keeps full rights) or
// any other role, stops the server at start rather than silently matching nobody.
namespace colocate::server {

// Invariant: every key is a recorder subject's canonical form (its attribute=value pairs
// sorted, short attribute names upper-cased), never an admin's; every user set is non-empty
// and holds valid names (wire::CheckName).
class RecorderUsers {
 public:
  RecorderUsers() = default;
  // Reads FILE. Throws std::invalid_argument naming the file, the line and the reason (missing
  // ':', a subject that does not parse or lacks OU=recorder, an admin subject, no user, an
  // invalid user name, a subject listed twice, in any of its forms), and
  // std::runtime_error when it cannot be read.
  static RecorderUsers Load(const std::string& path);

  bool empty() const { return users_.empty(); }
  // Why `subject` (a verified subject, RFC 2253 form; compared as Load compares) may not write
  // or solve from a session of `user` (empty: none, i.e. no user),
  // naming both; std::nullopt when it may (not tied, or `user` is one of its users). `what`
  // names the request ("the ingest batch of session 'x'").
  std::optional<std::string> Refusal(const std::string& subject, const std::string& user,
                                     const std::string& what) const;

 private:
  std::map<std::string, std::set<std::string>> users_;
};

}  // namespace colocate::server
