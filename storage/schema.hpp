#pragma once

#include <cstdint>
#include <vector>

#include "storage/sqlite.hpp"

// The database schema as numbered migrations kept in code. The schema version is the file's
// PRAGMA user_version; PRAGMA application_id marks the file as Colocate's, so another program's
// SQLite file is recognised and refused rather than modified.
namespace colocate::storage {

// "CoLo" in ASCII.
constexpr std::int32_t kApplicationId = 0x436F4C6F;

// One step of the schema: applying `prepare` (when set) and then `sql` to a version-(version - 1)
// database gives `version`. `prepare` is for what SQL alone cannot say (widening a CHECK).
struct Migration {
  int version;
  const char* description;
  const char* sql;
  void (*prepare)(Connection&) = nullptr;
};

// Every migration, in order, numbered 1..LatestSchemaVersion(). Published migrations are
// never edited: a change is a new migration.
const std::vector<Migration>& Migrations();
int LatestSchemaVersion();

// Reads the schema version of an open database: 0 for an empty file (no tables, no marks).
// Throws StorageError for a file that is not an SQLite database, is another program's database
// (foreign application_id, or tables without our mark), or is newer than this program knows.
int ReadSchemaVersion(Connection& connection);

// Migrates the database up to `target_version` (default: the latest), each migration in its own
// write transaction together with its user_version, so a crash leaves a consistent version.
// Returns the version the file had before. Throws as ReadSchemaVersion does.
int Migrate(Connection& connection, int target_version = -1);

}  // namespace colocate::storage
