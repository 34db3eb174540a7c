#include "server/core/instance_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "storage/errors.hpp"
#include "storage/maintenance.hpp"

namespace colocate::server {

InstanceLock::InstanceLock(const std::string& db_path) : path_(db_path + ".server-lock") {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw std::runtime_error("cannot open the lock file " + path_ + ": " + std::strerror(errno));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    char holder[32] = {};
    const ssize_t n = ::pread(fd_, holder, sizeof holder - 1, 0);
    ::close(fd_);
    fd_ = -1;
    if (error == EWOULDBLOCK) {
      std::string pid = n > 0 ? std::string(holder, static_cast<std::size_t>(n)) : "";
      while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
      throw std::runtime_error(db_path + " is served by another colocate-server" +
                               (pid.empty() ? std::string() : " (pid " + pid + ")") +
                               ": one server per database file (its lock: " + path_ + ")");
    }
    throw std::runtime_error("cannot lock " + path_ + ": " + std::strerror(error));
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) < 0) {
    // The lock holds without the pid; only the message of a second server is poorer.
  }
}

InstanceLock::~InstanceLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

std::string IntactDatabase(const std::string& db_path) {
  std::error_code error;
  if (!std::filesystem::exists(db_path, error)) return db_path;
  const std::string advice =
      "; the server will not write into it. Restore a backup (colocate db backup makes one) or "
      "see colocate db check --db " +
      db_path;
  storage::CheckReport report;
  try {
    report = storage::CheckDatabase(db_path);
  } catch (const storage::StorageError& e) {  // so damaged SQLite cannot even run the check
    throw std::runtime_error(db_path + " failed its integrity check (" + e.what() + ")" + advice);
  }
  if (!report.ok()) {
    std::string problems;
    for (std::size_t i = 0; i < report.problems.size() && i < 3; ++i) {
      problems += (i ? "; " : "") + report.problems[i];
    }
    throw std::runtime_error(db_path + " failed its integrity check (" +
                             std::to_string(report.problems.size()) + " problems: " + problems +
                             ")" + advice);
  }
  return db_path;
}

}  // namespace colocate::server
