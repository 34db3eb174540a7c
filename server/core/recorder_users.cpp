#include "server/core/recorder_users.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "idl/wire/wire.hpp"

namespace colocate::server {
namespace {

std::string Trim(const std::string& text) {
  const std::size_t first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) return {};
  return text.substr(first, text.find_last_not_of(" \t\r") - first + 1);
}

std::string Upper(std::string text) {
  for (char& c : text) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return text;
}

// One attribute=value pair of a subject, the attribute's short name upper-cased.
using Attribute = std::pair<std::string, std::string>;

// The short name of attribute `name` (either case; OpenSSL's long names too).
std::string ShortName(const std::string& name) {
  static const std::map<std::string, std::string> kLongNames = {
      {"COMMONNAME", "CN"}, {"ORGANIZATIONNAME", "O"}, {"ORGANIZATIONALUNITNAME", "OU"},
      {"COUNTRYNAME", "C"}, {"LOCALITYNAME", "L"},     {"STATEORPROVINCENAME", "ST"}};
  const std::string upper = Upper(name);
  const auto it = kLongNames.find(upper);
  return it == kLongNames.end() ? upper : it->second;
}

// The attributes of `subject`, each as (short name, value), in the order written; throws
// std::invalid_argument saying why it is not one. Accepted: RFC 2253 (`CN=a,OU=recorder,
// O=Colocate`, as pki.sh prints), OpenSSL's one-line form (`O = Colocate, OU = recorder,
// CN = a`, openssl x509 -subject) and X509_NAME_oneline's (`/O=Colocate/OU=recorder/CN=a`), with
// any whitespace around '=' and the separators. Refused rather than guessed at: escapes and
// quotes, multi-valued RDNs ('+'), empty attributes or values, a second '=' in one attribute.
std::vector<Attribute> ParseSubject(const std::string& subject) {
  const bool slashes = !subject.empty() && subject[0] == '/';
  const char separator = slashes ? '/' : ',';
  for (const char c : subject) {
    if (c == '\\' || c == '"' || c == '+' || c == ';' || c == '<' || c == '>') {
      throw std::invalid_argument(std::string("'") + c +
                                  "' (escapes, quotes and multi-valued names are not supported)");
    }
  }
  const std::string text = slashes ? subject.substr(1) : subject;
  std::vector<Attribute> out;
  for (std::size_t from = 0;;) {
    const std::size_t at = text.find(separator, from);
    std::string part = text.substr(from, at == std::string::npos ? std::string::npos : at - from);
    part = Trim(part);
    const std::size_t equals = part.find('=');
    if (equals == std::string::npos) {
      throw std::invalid_argument("'" + part + "' is not ATTRIBUTE=VALUE");
    }
    const std::string name = Trim(part.substr(0, equals));
    const std::string value = Trim(part.substr(equals + 1));
    if (name.empty() || value.empty()) {
      throw std::invalid_argument("'" + part + "' has an empty attribute or value");
    }
    if (value.find('=') != std::string::npos) {
      throw std::invalid_argument("'" + part + "' has a second '=' (a missing '" +
                                  std::string(1, separator) + "'?)");
    }
    for (const char c : name) {
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-') {
        throw std::invalid_argument("'" + name + "' is not an attribute name");
      }
    }
    out.emplace_back(ShortName(name), value);
    if (at == std::string::npos) break;
    from = at + 1;
  }
  return out;
}

// The subject's attributes in one order whatever order it was written in (RFC 2253 lists the
// most specific first, OpenSSL's one-line forms the least), as "CN=a,O=Colocate,OU=recorder".
// Order-blind on purpose: a listed line restricts, so matching a name with the same attributes
// in another order can only restrict more.
std::string Canonical(std::vector<Attribute> attributes) {
  std::sort(attributes.begin(), attributes.end());
  std::string out;
  for (const auto& [name, value] : attributes) out += (out.empty() ? "" : ",") + name + "=" + value;
  return out;
}

bool HasOu(const std::vector<Attribute>& attributes, const std::string& role) {
  return std::find(attributes.begin(), attributes.end(), Attribute{"OU", role}) != attributes.end();
}

}  // namespace

RecorderUsers RecorderUsers::Load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("--recorder-users: cannot read '" + path + "'");
  RecorderUsers out;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::string where = "--recorder-users '" + path + "' line " + std::to_string(number);
    line = Trim(line);
    if (line.empty() || line[0] == '#') continue;
    const std::size_t colon = line.rfind(':');
    if (colon == std::string::npos) {
      throw std::invalid_argument(where + ": not 'SUBJECT: USER [USER ...]' (no ':')");
    }
    const std::string subject = Trim(line.substr(0, colon));
    if (subject.empty()) throw std::invalid_argument(where + ": no certificate subject");
    std::vector<Attribute> attributes;
    try {
      attributes = ParseSubject(subject);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(
          where + ": '" + subject +
          "' is not a certificate subject (ATTRIBUTE=VALUE, ...): " + e.what());
    }
    if (HasOu(attributes, "admin")) {
      throw std::invalid_argument(where + ": '" + subject +
                                  "' is an admin identity (OU=admin), which keeps full rights "
                                  "and cannot be tied to users");
    }
    if (!HasOu(attributes, "recorder")) {
      throw std::invalid_argument(where + ": '" + subject +
                                  "' is not a recorder identity (no OU=recorder): only recorders "
                                  "can be tied to users");
    }
    const std::string canonical = Canonical(std::move(attributes));
    if (out.users_.count(canonical) != 0) {
      throw std::invalid_argument(where + ": '" + subject + "' is listed twice");
    }
    std::set<std::string> users;
    std::stringstream names(line.substr(colon + 1));
    std::string user;
    while (names >> user) {
      try {
        wire::CheckName(user, "user");
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(where + ": " + e.what());
      }
      users.insert(user);
    }
    if (users.empty()) throw std::invalid_argument(where + ": '" + subject + "' lists no user");
    out.users_.emplace(canonical, std::move(users));
  }
  return out;
}

std::optional<std::string> RecorderUsers::Refusal(const std::string& subject,
                                                  const std::string& user,
                                                  const std::string& what) const {
  if (users_.empty()) return std::nullopt;
  std::string canonical;
  try {
    canonical = Canonical(ParseSubject(subject));
  } catch (const std::invalid_argument&) {
    return std::nullopt;  // no listed subject is unparsable (Load refuses them)
  }
  const auto it = users_.find(canonical);
  if (it == users_.end() || it->second.count(user) != 0) return std::nullopt;
  std::string allowed;
  for (const std::string& name : it->second)
    allowed += (allowed.empty() ? "'" : ", '") + name + "'";
  return "not authorized: " + what + " is " +
         (user.empty() ? std::string("a device session (no user)") : "of user '" + user + "'") +
         ", and the identity '" + subject + "' may write and solve only sessions of " + allowed +
         " (--recorder-users)";
}

}  // namespace colocate::server
