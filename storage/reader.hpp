#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "storage/measurements.hpp"
#include "storage/results.hpp"
#include "storage/sessions.hpp"

namespace colocate::storage {

// A device as registered.
struct DeviceInfo {
  std::string workbench;
  std::string name;
  DeviceKind kind = DeviceKind::kPhantom;
};

struct ReaderOptions {
  // How long a read waits on a lock (only during WAL recovery or checkpoints). Default 5000 ms.
  int busy_timeout_ms = 5000;
};

// A read-only connection to a Colocate database, for profile lookups, history queries and the
// server's solves. Any number of Readers may be open next to the one Store: in WAL mode a reader
// sees the last committed state and never blocks the writer (nor is blocked by it). One Reader
// per thread. The file must exist and have the latest schema (run `colocate db init` to migrate).
class Reader {
 public:
  explicit Reader(const std::string& path, const ReaderOptions& options = {});
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  int schema_version() const;
  // Connection::VmSteps of this reader's connection: what a test pins the cost of a call with.
  std::int64_t vm_steps() const;

  // Between BeginSnapshot and EndSnapshot every query sees the same committed state (one read
  // transaction); without them each query sees the latest state.
  void BeginSnapshot();
  void EndSnapshot();

  // The user's active profile for an application, with the fallback documented at
  // ProfileQuery. Throws std::invalid_argument for an unknown user or workbench.
  Profile ActiveProfile(const ProfileQuery& query);
  HistoryPage History(const HistoryFilter& filter);
  std::optional<ResultRecord> GetResult(std::int64_t id);
  // Every active result of a workbench's profiles, in one query: the workbench's device results
  // and every user, application and user+application result (what StatePublisher composes the
  // profiles of every user and application from; storage::ComposeProfile).
  std::vector<ResultRecord> ActiveProfileResults(const std::string& workbench);
  // The (user, application) pairs with a stored user+application result of any status: the
  // pairs whose profile is more than the user's and the application's composed.
  std::vector<std::pair<std::string, std::string>> UserApplicationPairs();
  // Every active device-scope result of a workbench (one per device and kind), newest first,
  // however many user and application results exist: what the device state is made of.
  std::vector<ResultRecord> ActiveDeviceResults(const std::string& workbench);
  // Audit entries, newest first; when result_id is set, those that changed that result (as the
  // subject or as the result it replaced).
  std::vector<AuditEntry> AuditLog(std::optional<std::int64_t> result_id, int limit = 1000);

  // The record of a request served before (RequestMark), if it is still kept (for
  // kRequestRetentionUs).
  std::optional<RequestRecord> FindRequest(const std::string& requester, std::int64_t request_id,
                                           const std::string& service);

  // The session with its sample count: counting is O(samples of the session).
  std::optional<SessionInfo> FindSession(const std::string& name);
  // The highest stored sequence number of a session (nullopt: no such session or no sample), in
  // O(log samples): what every ingest acknowledgement reports.
  std::optional<std::int64_t> MaxSeq(const std::string& session);
  // Sessions, oldest first, narrowed by user and application when given.
  std::vector<SessionInfo> Sessions(const std::optional<std::string>& user,
                                    const std::optional<std::string>& application);
  // The stored samples of a session in sequence order.
  std::vector<Sample> SessionSamples(std::int64_t session_id);

  std::vector<std::string> Users();
  std::vector<std::string> Applications();
  std::vector<DeviceInfo> Devices();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace colocate::storage
