#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "clients/lib/connection.hpp"
#include "idl/dds/request_reply.hpp"
#include "idl/wire/wire.hpp"
#include "storage/results.hpp"

namespace colocate::client {

// A history query: every set field narrows the result. Newest first; page with before_id.
struct HistoryQuery {
  std::string user;         // empty: any
  std::string application;  // empty: any
  std::string device;       // empty: any
  std::optional<storage::ResultKind> kind;
  std::optional<storage::ResultStatus> lifecycle;
  std::int64_t from_us = 0;    // 0: no lower bound
  std::int64_t to_us = 0;      // 0: no upper bound
  std::int64_t before_id = 0;  // 0: from the newest
  int limit = 100;             // 1..1000
};

struct HistoryOutcome {
  StatusCode status = STATUS_INTERNAL_ERROR;
  std::string message;
  std::vector<ResultSummaryMsg> results;
  std::int64_t next_before_id = 0;  // 0: no more
  bool ok() const { return status == STATUS_OK; }
};

// One stored result whole: its record (estimate and uncertainty included) and audit entries.
struct ResultGetOutcome {
  StatusCode status = STATUS_INTERNAL_ERROR;
  std::string message;
  wire::FullResult result;  // set when ok()
  bool ok() const { return status == STATUS_OK; }
};

// A slot to roll back: re-activate the result its active one replaced.
struct RollbackSpec {
  storage::ResultKind kind = storage::ResultKind::kView;
  storage::Scope scope = storage::Scope::kUser;
  std::string workbench;  // device scope only
  std::string device;     // device scope only
  std::string user;
  std::string application;
  std::optional<storage::Eye> eye;  // view results only
  std::string reason;
};

struct AdminOutcome {
  StatusCode status = STATUS_INTERNAL_ERROR;
  std::string message;
  std::int64_t active_result_id = 0;    // the slot's active result afterwards
  std::int64_t previous_result_id = 0;  // the one it replaced (0: none)
  bool ok() const { return status == STATUS_OK; }
};

// Administration over its own services (History, ResultGet, Activate, Rollback), so that access
// control can guard them. Every call throws NoServerError when no server matched within `timeout`
// and RequestTimeoutError when the matched server did not answer in time; refusals come back as a
// status and message.
class AdminClient {
 public:
  // `actor` is recorded in the audit log; empty: the connection's client id. `workbench` names
  // the workbench whose server is to answer (every request's server_workbench; default
  // "bench-1", as SolveOptions and RecorderOptions): a server of another workbench on the same
  // domain and partition stays silent, and a server refuses a request that names none. Throws
  // std::invalid_argument for a bad or empty name.
  explicit AdminClient(Connection& connection, std::string actor = "",
                       std::string workbench = "bench-1");

  HistoryOutcome History(const HistoryQuery& query, std::chrono::milliseconds timeout);
  // One stored result with its estimate, uncertainty and audit entries (service ResultGet).
  // A reply that breaks the wire contract throws wire::WireError naming the field.
  ResultGetOutcome GetResult(std::int64_t result_id, std::chrono::milliseconds timeout);
  AdminOutcome Activate(std::int64_t result_id, const std::string& reason,
                        std::chrono::milliseconds timeout);
  AdminOutcome Rollback(const RollbackSpec& spec, std::chrono::milliseconds timeout);

 private:
  template <class Service>
  typename Service::ReplyType::type Call(dds::ServiceClient<Service>& client,
                                         typename Service::RequestType::type request,
                                         std::chrono::milliseconds timeout, const char* what);

  Connection& connection_;
  std::string actor_;
  std::string workbench_;
  dds::ServiceClient<dds::HistoryService> history_;
  dds::ServiceClient<dds::ResultGetService> result_get_;
  dds::ServiceClient<dds::ActivateService> activate_;
  dds::ServiceClient<dds::RollbackService> rollback_;
};

}  // namespace colocate::client
