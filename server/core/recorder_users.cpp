#include "server/core/recorder_users.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "idl/wire/wire.hpp"

namespace colocate::server {
namespace {

std::string Trim(const std::string& text) {
  const std::size_t first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) return {};
  return text.substr(first, text.find_last_not_of(" \t\r") - first + 1);
}

bool IsAdminSubject(const std::string& subject) {
  std::stringstream parts(subject);
  std::string part;
  while (std::getline(parts, part, ',')) {
    if (Trim(part) == "OU=admin") return true;
  }
  return false;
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
    if (IsAdminSubject(subject)) {
      throw std::invalid_argument(where + ": '" + subject +
                                  "' is an admin identity (OU=admin), which keeps full rights "
                                  "and cannot be tied to users");
    }
    if (out.users_.count(subject) != 0) {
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
    out.users_.emplace(subject, std::move(users));
  }
  return out;
}

std::optional<std::string> RecorderUsers::Refusal(const std::string& subject,
                                                  const std::string& user,
                                                  const std::string& what) const {
  const auto it = users_.find(subject);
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
