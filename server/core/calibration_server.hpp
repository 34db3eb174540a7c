#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "idl/dds/participant.hpp"
#include "idl/dds/request_reply.hpp"
#include "idl/wire/wire.hpp"
#include "server/core/bounded_queue.hpp"
#include "server/core/instance_lock.hpp"
#include "server/core/recorder_users.hpp"
#include "server/core/reply_cache.hpp"
#include "server/core/server_options.hpp"
#include "server/core/state_publisher.hpp"
#include "storage/reader.hpp"
#include "storage/store.hpp"

namespace colocate::server {

// A request id the request log can hold (1..2^63-1); throws wire::WireError("request_id").
inline void RequireRecordableRequestId(std::uint64_t request_id) {
  if (request_id == 0 || request_id > static_cast<std::uint64_t>(INT64_MAX)) {
    throw wire::WireError("request_id", "must be 1.." + std::to_string(INT64_MAX) + ", got " +
                                            std::to_string(request_id));
  }
}

// The durable record of a request `context` names, if it was served before (also before a
// restart): storage's request log keyed by (client id, request id, service).
inline std::optional<storage::RequestRecord> Served(storage::Reader& reader,
                                                    const dds::RequestContext& context,
                                                    const char* service) {
  return reader.FindRequest(context.requester, static_cast<std::int64_t>(context.request_id),
                            service);
}

// What a running server has done, for ServerStatus and the logs.
struct ServerCounters {
  std::uint64_t batches_acknowledged = 0;
  std::uint64_t samples_stored = 0;     // new samples made durable
  std::uint64_t samples_duplicate = 0;  // retransmissions found already stored
  std::uint64_t samples_rejected = 0;
  std::uint64_t solves_completed = 0;  // replied, whatever the status
  std::uint64_t admin_requests = 0;
  std::uint64_t busy_replies = 0;
  std::uint64_t other_workbench_requests = 0;  // addressed to another workbench: left unanswered
  std::uint32_t solves_pending = 0;
};

// The Colocate calibration service on one workbench: owns the database writer (storage::Store),
// a DDS participant, the five services (Ingest, Solve, History, Activate, Rollback) and the
// state publications (UserProfile, DeviceState, ServerStatus).
//
// Threads: Fast DDS's listener threads only queue requests (a full queue is answered
// STATUS_BUSY at once); one ingest thread makes batches durable (group commit) and acknowledges
// them; `solver_threads` threads run solves, each with its own Reader; one admin thread answers
// history, activation and rollback. Every change of the stored results is republished.
//
// Durability: an IngestAck lists a sample only after Store::RecordBatch returned (committed and
// fsync'ed), so a SIGKILL loses nothing acknowledged; the next start publishes the same state.
class CalibrationServer {
 public:
  // Opens (creates, migrates) the database, registers the workbench, publishes the current
  // state and starts answering. Throws std::exception naming the file, the domain or the profile
  // when any of that fails.
  explicit CalibrationServer(ServerOptions options);
  // Stop() if still running.
  ~CalibrationServer();
  CalibrationServer(const CalibrationServer&) = delete;
  CalibrationServer& operator=(const CalibrationServer&) = delete;

  // Stops accepting requests, finishes (and answers) what is queued, publishes SERVER_STOPPING
  // and joins the threads. Idempotent.
  void Stop();

  ServerCounters counters() const;
  const ServerOptions& options() const { return options_; }
  // The server's DDS participant (valid until Stop()): what it knows of its peers' identities.
  dds::Participant& participant() { return *participant_; }

 private:
  template <class Request>
  struct Queued {
    Request request;
    dds::RequestContext context;
  };
  using QueuedBatch = Queued<MeasurementBatch>;
  using QueuedSolve = Queued<SolveRequest>;
  // One admin queue for the four admin services, so they are applied in arrival order.
  struct QueuedAdmin {
    enum class Kind { kHistory, kActivate, kRollback, kResultGet } kind;
    HistoryRequest history;
    ActivateRequest activate;
    RollbackRequest rollback;
    dds::RequestContext context;
    ResultGetRequest result_get;
  };

  void IngestLoop();
  void SolveLoop();
  void AdminLoop();
  void StatusLoop();
  // The periodic retry of a failed republication (ServerOptions::republish_retry_ms).
  bool RetryDue(std::chrono::steady_clock::time_point now);
  void NoteRepublished(bool ok);
  // `reader` (may be null) gives each ack the session's max_durable_seq.
  void AcknowledgeBatches(storage::Reader* reader, std::vector<QueuedBatch>& batches);
  SolveReply HandleSolve(storage::Reader& reader, const SolveRequest& request,
                         const dds::RequestContext& context);
  // A request served before (even before a restart) is answered from its durable record.
  AdminReply HandleActivate(storage::Reader& reader, const ActivateRequest& request,
                            const dds::RequestContext& context);
  AdminReply HandleRollback(storage::Reader& reader, const RollbackRequest& request,
                            const dds::RequestContext& context);
  HistoryReply HandleHistory(storage::Reader& reader, const HistoryRequest& request);
  ResultGetReply HandleResultGet(storage::Reader& reader, const ResultGetRequest& request);
  void Republish(const char* why);
  // For a state-changing admin request: true when it is new (to be served); a resend is
  // answered from `cache` (or ignored while the first is served) and gives false.
  template <class Service>
  bool FirstTime(ReplyCache<AdminReply>& cache, dds::ServiceServer<Service>& service,
                 const dds::RequestContext& context) {
    AdminReply cached;
    switch (cache.Begin(context.requester, context.request_id, &cached)) {
      case ReplyCache<AdminReply>::Seen::kNew:
        return true;
      case ReplyCache<AdminReply>::Seen::kAnswered:
        if (accepting_.load(std::memory_order_acquire)) service.SendReply(context, cached);
        return false;
      case ReplyCache<AdminReply>::Seen::kInProgress:
        return false;
    }
    return false;
  }
  // True when a request naming `workbench` (empty: any) is this server's to answer. Two
  // workbenches may share a domain and partition: the other one's server stays silent, so its
  // refusal cannot race the right server's reply, and it never solves, activates or rolls back
  // what was meant for the other (counted in other_workbench_requests).
  bool AddressedHere(const std::string& workbench);
  void PublishStatus(ServerStateCode state);
  void Log(const std::string& line) const;
  void NoteClient(const std::string& client_id);

  ServerOptions options_;
  // Loaded from options_.recorder_users_file (empty when none); read-only afterwards.
  RecorderUsers recorder_users_;
  std::int64_t started_us_ = 0;
  InstanceLock instance_lock_;  // before the Store: no second server opens, let alone migrates
  storage::Store store_;
  mutable std::mutex counters_mutex_;
  ServerCounters counters_;
  std::atomic<bool> stopping_{false};
  // Set once every service exists: listener callbacks may then reply through them.
  std::atomic<bool> accepting_{false};
  std::set<std::string> clients_seen_;
  std::atomic<bool> status_dirty_{true};
  std::mutex republish_mutex_;  // guards the three below
  bool republish_failed_ = false;
  std::chrono::milliseconds republish_retry_delay_{1000};
  std::chrono::steady_clock::time_point next_republish_retry_;

  BoundedQueue<QueuedBatch> batches_;
  BoundedQueue<QueuedSolve> solves_;
  BoundedQueue<QueuedAdmin> admin_;
  // At-most-once for the requests that change state: a client's resend is answered from here.
  ReplyCache<SolveReply> solve_replies_;
  ReplyCache<AdminReply> activate_replies_;
  ReplyCache<AdminReply> rollback_replies_;

  // DDS: the participant first (destroyed last), then the writers, then the services, whose
  // request readers are destroyed first so no request arrives into a half-destroyed server.
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<StatePublisher> publisher_;
  std::unique_ptr<dds::Writer<dds::ServerStatusType>> status_writer_;
  std::unique_ptr<dds::ServiceServer<dds::IngestService>> ingest_service_;
  std::unique_ptr<dds::ServiceServer<dds::SolveService>> solve_service_;
  std::unique_ptr<dds::ServiceServer<dds::HistoryService>> history_service_;
  std::unique_ptr<dds::ServiceServer<dds::ResultGetService>> result_get_service_;
  std::unique_ptr<dds::ServiceServer<dds::ActivateService>> activate_service_;
  std::unique_ptr<dds::ServiceServer<dds::RollbackService>> rollback_service_;

  std::vector<std::thread> threads_;
  std::mutex stop_mutex_;
  std::condition_variable stop_signal_;
  bool stopped_ = false;
};

}  // namespace colocate::server
