#pragma once

#include <string>

namespace colocate::server {

// Keeps a second colocate-server off a database file: an exclusive flock(2) on
// `<db>.server-lock`, held for the lifetime of this object and released by the kernel when the
// process ends however it ends (SIGKILL included). The file holds the holder's pid for the
// message. Two servers on one file would each publish from their own view and serve results the
// other has retired; readers (`colocate db check|backup|export`, `colocate report --db`) take no
// lock and keep working.
class InstanceLock {
 public:
  // Throws std::runtime_error naming the file (and the pid holding it) when another process
  // holds the lock, or the OS reason when the lock file cannot be opened.
  explicit InstanceLock(const std::string& db_path);
  ~InstanceLock();
  InstanceLock(const InstanceLock&) = delete;
  InstanceLock& operator=(const InstanceLock&) = delete;

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

// The database path, after refusing a file that exists and fails `colocate db check`'s checks
// (SQLite's integrity and foreign-key checks): the server never acknowledges samples into a
// corrupt file. A missing file passes (the Store creates it). Throws std::runtime_error listing
// the first problems.
std::string IntactDatabase(const std::string& db_path);

}  // namespace colocate::server
