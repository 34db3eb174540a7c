#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

// Administrator operations on a database file: integrity check and online backup.
namespace colocate::storage {

// What `colocate db check` reports. ok() is true when SQLite's integrity and foreign key checks
// found nothing; an older schema is reported (needs_migration) but is not a problem.
struct CheckReport {
  int schema_version = 0;
  int latest_schema_version = 0;
  bool needs_migration = false;
  std::string journal_mode;
  std::int64_t page_size = 0;
  std::int64_t page_count = 0;
  std::vector<std::string> problems;               // integrity_check and foreign_key_check findings
  std::map<std::string, std::int64_t> row_counts;  // per table

  bool ok() const { return problems.empty(); }
};

// Opens the file read-only and checks it. Throws StorageError (naming the file) for a missing
// file, a file that is not an SQLite database, another program's database or one newer than
// this program; corruption found by the checks is listed in problems (or thrown when SQLite
// cannot even read the schema).
CheckReport CheckDatabase(const std::string& path);

// Copies a live database to `destination` with SQLite's online backup API: a consistent
// snapshot, taken without blocking the writer (WAL). The copy is written to a temporary file,
// checked, converted to a self-contained rollback-journal file, synced and renamed into place,
// so `destination` is either the old file or a complete copy; the file and its directory are
// fsynced after the rename. Refuses (std::invalid_argument naming the path and what it is)
// destination == source and a destination that exists and is not a regular file: a symbolic
// link (not followed), a directory, a FIFO, a device or a socket is left as it is, never
// replaced by the copy.
void BackupDatabase(const std::string& source, const std::string& destination);

}  // namespace colocate::storage
