#pragma once

#include <chrono>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "clients/lib/admin_client.hpp"
#include "idl/wire/wire.hpp"
#include "storage/results.hpp"

// Stored results whole (estimate, uncertainty, metrics and their audit entries), read either
// from a database file or from a running server over DDS: what `colocate report` and
// `colocate result get` show. Both sources give the same values.
namespace colocate::cli {

struct StoredResults {
  std::vector<storage::ResultRecord> results;  // newest first
  std::vector<storage::AuditEntry> audit;      // the entries of those results, newest first
};

// From a database file, read-only (a running server may be writing it): the newest `limit`
// results and their audit entries. Throws std::runtime_error naming the file when it cannot be
// read (missing, not a Colocate database, an older schema).
StoredResults ReadStoredResultsFromDb(const std::string& path, int limit);
// One result with its audit entries, or nullopt when the database has no result `id`.
std::optional<wire::FullResult> ReadResultFromDb(const std::string& path, std::int64_t id);

// The same over DDS: the history (newest first, pages of kMaxHistoryLimit) and then each
// result whole. Throws std::runtime_error with the server's message when it refuses.
StoredResults FetchStoredResults(client::AdminClient& admin, std::chrono::milliseconds timeout,
                                 int limit);

// A stored result as `db export` writes it, with an "audit" array of its changes.
nlohmann::json StoredResultToJson(const wire::FullResult& result);
// A readable summary: slot, lifecycle and why, provenance, figures, changes.
std::string StoredResultText(const wire::FullResult& result);

}  // namespace colocate::cli
