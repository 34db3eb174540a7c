#include "storage/maintenance.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include "storage/errors.hpp"
#include "storage/schema.hpp"
#include "storage/sqlite.hpp"

namespace colocate::storage {
namespace {

// Row counts shown by `db check`; tables of every schema version.
constexpr const char* kCountQueries[][2] = {
    {"workbenches", "SELECT count(*) FROM workbenches"},
    {"devices", "SELECT count(*) FROM devices"},
    {"users", "SELECT count(*) FROM users"},
    {"applications", "SELECT count(*) FROM applications"},
    {"sessions", "SELECT count(*) FROM sessions"},
    {"phantom_grid_samples", "SELECT count(*) FROM phantom_grid_samples"},
    {"tracker_link_samples", "SELECT count(*) FROM tracker_link_samples"},
    {"pivot_poses", "SELECT count(*) FROM pivot_poses"},
    {"touch_points", "SELECT count(*) FROM touch_points"},
    {"eye_alignments", "SELECT count(*) FROM eye_alignments"},
    {"world_points", "SELECT count(*) FROM world_points"},
    {"screen_points", "SELECT count(*) FROM screen_points"},
    {"results", "SELECT count(*) FROM results"},
    {"audit_log", "SELECT count(*) FROM audit_log"},
};

// Tables that later versions added, with the version that added them.
struct LaterTable {
  int since_version;
  const char* table;
  const char* sql;
};
constexpr LaterTable kLaterCountQueries[] = {
    {6, "projector_grid_points", "SELECT count(*) FROM projector_grid_points"},
};

void RequireFile(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw StorageError(path + ": no such database file");
  }
}

void SyncPath(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags);
  if (fd < 0) throw StorageError(path + ": cannot open to sync");
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throw StorageError(path + ": fsync failed");
}

// What a path is, for a refusal ("a directory", "a FIFO (named pipe)", ...).
const char* KindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISLNK(mode)) return "a symbolic link";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

// A backup is renamed into place, which would replace whatever `destination` is: a device
// (`--out /dev/null` as root replaced the device with a regular file), a FIFO, a symbolic link
// (the link, not what it points at) or an empty directory. Only a regular file or nothing is
// replaced; anything else is refused and left as it is. A link is not followed: name the file.
void RequireReplaceable(const std::string& destination) {
  struct stat info {};
  if (::lstat(destination.c_str(), &info) != 0) {
    if (errno == ENOENT) return;
    throw std::invalid_argument("backup: the copy '" + destination +
                                "' cannot be examined: " + std::strerror(errno));
  }
  if (S_ISREG(info.st_mode)) return;
  if (S_ISLNK(info.st_mode)) {
    throw std::invalid_argument("backup: the copy '" + destination +
                                "' is a symbolic link; a backup replaces a regular file only and "
                                "does not follow links: name the file itself");
  }
  throw std::invalid_argument("backup: the copy '" + destination + "' is " + KindOf(info.st_mode) +
                              ", not a regular file; a backup replaces a regular file only, "
                              "and it is left as it is");
}

}  // namespace

CheckReport CheckDatabase(const std::string& path) {
  RequireFile(path);
  Connection db(path, Connection::Mode::kReadOnly, 5000);
  CheckReport report;
  report.schema_version = ReadSchemaVersion(db);
  report.latest_schema_version = LatestSchemaVersion();
  report.needs_migration = report.schema_version < report.latest_schema_version;
  {
    Statement mode(db, "PRAGMA journal_mode");
    if (mode.Step()) report.journal_mode = mode.Text(0);
  }
  report.page_size = db.QueryInt("PRAGMA page_size", "reading the page size");
  report.page_count = db.QueryInt("PRAGMA page_count", "reading the page count");
  {
    Statement integrity(db, "PRAGMA integrity_check");
    while (integrity.Step()) {
      const std::string line = integrity.Text(0);
      if (line != "ok") report.problems.push_back("integrity: " + line);
    }
  }
  {
    Statement foreign(db, "PRAGMA foreign_key_check");
    while (foreign.Step()) {
      report.problems.push_back("foreign key: table " + foreign.Text(0) + " row " +
                                std::to_string(foreign.Int(1)) + " refers to a missing " +
                                foreign.Text(2) + " row");
    }
  }
  if (report.schema_version == 0) return report;
  for (const auto& [table, sql] : kCountQueries) {
    report.row_counts[table] = db.QueryInt(sql, "counting rows");
  }
  for (const LaterTable& later : kLaterCountQueries) {
    if (report.schema_version >= later.since_version) {
      report.row_counts[later.table] = db.QueryInt(later.sql, "counting rows");
    }
  }
  return report;
}

void BackupDatabase(const std::string& source, const std::string& destination) {
  RequireFile(source);
  RequireReplaceable(destination);
  std::error_code error;
  if (std::filesystem::exists(destination, error) &&
      std::filesystem::equivalent(source, destination, error)) {
    throw std::invalid_argument("backup: the copy '" + destination + "' is the database itself");
  }
  Connection from(source, Connection::Mode::kReadOnly, 5000);
  ReadSchemaVersion(from);  // refuse foreign, too-new and non-database files
  const std::string temporary = destination + ".tmp-" + std::to_string(::getpid());
  std::filesystem::remove(temporary, error);
  try {
    {
      Connection to(temporary, Connection::Mode::kReadWriteCreate, 5000);
      sqlite3_backup* backup = sqlite3_backup_init(to.handle(), "main", from.handle(), "main");
      if (backup == nullptr) to.Fail(sqlite3_errcode(to.handle()), "starting the backup");
      int rc;
      // One step copies every page inside a single read transaction of the source: a consistent
      // snapshot, and in WAL mode the writer is not blocked meanwhile.
      while ((rc = sqlite3_backup_step(backup, -1)) == SQLITE_BUSY || rc == SQLITE_LOCKED) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      const int finish = sqlite3_backup_finish(backup);
      if (rc != SQLITE_DONE) to.Fail(rc, "copying pages");
      if (finish != SQLITE_OK) to.Fail(finish, "finishing the backup");
      Statement mode(to, "PRAGMA journal_mode = DELETE");
      mode.Step();
      Statement check(to, "PRAGMA quick_check");
      if (!check.Step() || check.Text(0) != "ok") {
        throw StorageError(destination + ": the copy failed its check: " + check.Text(0));
      }
    }
    SyncPath(temporary, O_RDONLY);
    RequireReplaceable(destination);  // again: it may have changed during the copy
    std::filesystem::rename(temporary, destination);
    const auto directory = std::filesystem::absolute(destination).parent_path();
    SyncPath(directory.string(), O_RDONLY | O_DIRECTORY);
  } catch (...) {
    std::filesystem::remove(temporary, error);
    throw;
  }
}

}  // namespace colocate::storage
