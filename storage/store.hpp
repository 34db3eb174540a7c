#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "storage/measurements.hpp"
#include "storage/results.hpp"
#include "storage/sessions.hpp"

namespace colocate::storage {

// Settings of a Store. Defaults are what the server uses.
struct StoreOptions {
  // How long a write waits for another connection's lock before failing. Default 5000 ms.
  int busy_timeout_ms = 5000;
  // Create the file when it does not exist. Default true.
  bool create = true;
  // Migrate an older schema to the latest. Default true; false refuses an old file.
  bool migrate = true;
};

// The one writer connection to a Colocate database: the only way in which measurements, results
// and administrator changes get written. Opening it creates or migrates the schema, sets WAL
// journaling and synchronous=FULL, so every method that returns has made its change durable
// (committed and fsync'ed): what it acknowledges survives a crash or power loss of the process.
// Readers use their own connections (Reader) and never block it. Methods are serialised by an
// internal mutex, so a Store may be shared between threads; one Store per file per process.
// Errors: std::invalid_argument for bad input (naming the field), StorageError for the database.
class Store {
 public:
  explicit Store(const std::string& path, const StoreOptions& options = {});
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  // Registry. Each Add* is idempotent: it returns the existing id when the name exists.
  // Times are integer microseconds since the Unix epoch (UTC); `now_us` 0 means the clock.
  std::int64_t AddWorkbench(const std::string& name, std::int64_t now_us = 0);
  // A device of a workbench; an existing device with the same name but another kind is an error.
  std::int64_t AddDevice(const std::string& workbench, DeviceKind kind, const std::string& name,
                         std::int64_t now_us = 0);
  std::int64_t AddUser(const std::string& name, std::int64_t now_us = 0);
  std::int64_t AddApplication(const std::string& name, std::int64_t now_us = 0);

  // Opens a measurement session (creating its user and application when new) and returns its
  // id. Re-opening a session with the same name and attributes returns the same id (a client
  // resuming after a restart); different attributes are an error naming the attribute.
  std::int64_t OpenSession(const SessionSpec& spec);
  void EndSession(std::int64_t session_id, std::int64_t ended_us);

  // Group commit: stores every sample of the batch in one write transaction and returns when it
  // is durable. A sample whose (session, seq) is already stored with identical contents is a
  // duplicate (a retransmission; stored once); with different contents a conflict (nothing
  // written for it, the message names the field); either way the other samples are stored.
  // Throws std::invalid_argument before writing anything when a sample is malformed (NaN,
  // non-unit quaternion), names an unknown session or does not match the session's kind.
  BatchReport RecordBatch(const std::vector<Sample>& samples);

  // Stores a result with the sessions it came from and returns its id. Status must be
  // kCandidate or kActive (then activated at once, as Activate does). Audited as "store".
  std::int64_t StoreResult(const ResultRecord& result, const std::string& actor);
  // Stores the results of one solve (an eye and its head frame) in one transaction, in order,
  // and returns their ids; with `request`, records it (RequestMark) in the same transaction.
  // Throws DuplicateRequestError, storing nothing, when that request is already recorded.
  std::vector<std::int64_t> StoreResults(const std::vector<ResultRecord>& results,
                                         const std::string& actor,
                                         const std::optional<RequestMark>& request = std::nullopt);
  // Makes the result the active one of its slot, retiring the previously active result in the
  // same transaction (which is remembered as this result's replaced_id); returns that previous
  // one (for a result already active, nothing changes and it returns the one it replaced then).
  // With `request`, records it as StoreResults does. Audited.
  std::optional<std::int64_t> Activate(std::int64_t result_id, const std::string& actor,
                                       const std::string& reason,
                                       const std::optional<RequestMark>& request = std::nullopt);
  // Retires the active result of the slot and re-activates the one it replaced; returns the
  // re-activated id. Throws std::invalid_argument when the slot has no active result or the
  // active result replaced none. With `request`, records it as StoreResults does. Audited.
  std::int64_t Rollback(const ResultSlot& slot, const std::string& actor, const std::string& reason,
                        const std::optional<RequestMark>& request = std::nullopt);
  // Advances the named counter by one, durably, and returns its new value (1 for a new name).
  // The server takes a new publication epoch at every start, so revisions keep growing across
  // restarts.
  std::int64_t NextCounter(const std::string& name);
  // Retires a result (candidate or active; an active slot then has no active result). Audited.
  void Retire(std::int64_t result_id, const std::string& actor, const std::string& reason);

  const std::string& path() const;
  // The schema version the file had when this Store opened it: 0 for a new file, less than
  // LatestSchemaVersion() when it was migrated.
  int opened_schema_version() const;

  // The connection's durability settings as SQLite reports them now: journal_mode "wal" and
  // synchronous "full" (Store refuses to open otherwise).
  struct Durability {
    std::string journal_mode;
    std::string synchronous;  // "off", "normal", "full" or "extra"
  };
  Durability durability();

  // Connection::VmSteps of the writer's connection: what a test pins the cost of a call with.
  std::int64_t vm_steps();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::mutex mutex_;
};

// Microseconds since the Unix epoch, UTC, from the system clock.
std::int64_t NowMicroseconds();

}  // namespace colocate::storage
