// CalibrationServer: construction, threads, shutdown and status. The request handlers are in
// ingest_handler.cpp, solve_handler.cpp and admin_handler.cpp.
#include "server/core/calibration_server.hpp"

#include <algorithm>
#include <chrono>
#include <iostream>

#include "idl/dds/qos.hpp"
#include "idl/dds/topics.hpp"
#include "idl/wire/wire.hpp"

namespace colocate::server {
namespace {

ServerOptions Validated(ServerOptions options) {
  if (options.db_path.empty()) throw std::invalid_argument("--db: a database file is required");
  wire::CheckName(options.workbench, "--workbench");
  if (options.solver_threads < 1 || options.solver_threads > 64) {
    throw std::invalid_argument("--solver-threads: must be 1..64, got " +
                                std::to_string(options.solver_threads));
  }
  if (options.max_queued_batches == 0 || options.max_queued_solves == 0 ||
      options.max_queued_admin == 0) {
    throw std::invalid_argument("queue capacities must be > 0");
  }
  if (options.republish_retry_ms < 1 ||
      options.republish_retry_max_ms < options.republish_retry_ms) {
    throw std::invalid_argument(
        "republish_retry_ms: must be >= 1 and at most republish_retry_max_ms, got " +
        std::to_string(options.republish_retry_ms) + " and " +
        std::to_string(options.republish_retry_max_ms));
  }
  if (options.server_id.empty()) options.server_id = "colocate-server/" + options.workbench;
  std::string why;
  if (!options.viewing_geometry.IsValid(&why)) {
    throw std::invalid_argument("viewing geometry: " + why);
  }
  if (!options.noise_model.IsValid(&why)) throw std::invalid_argument("noise model: " + why);
  if (!options.recorder_users_file.empty() && options.participant.security_identity_dir.empty()) {
    throw std::invalid_argument(
        "--recorder-users needs --security: without DDS-Security no requester has an identity "
        "to tie to users");
  }
  return options;
}

// The refusal of a request whose participant authenticated but announced a certificate subject
// that is not its own (dds::RequestContext::refusal).
std::string RefusalText(const dds::RequestContext& context) {
  return "not authorized: the requester is treated as unauthenticated because " + context.refusal;
}

}  // namespace

CalibrationServer::CalibrationServer(ServerOptions options)
    : options_(Validated(std::move(options))),
      recorder_users_(options_.recorder_users_file.empty()
                          ? RecorderUsers()
                          : RecorderUsers::Load(options_.recorder_users_file)),
      started_us_(storage::NowMicroseconds()),
      instance_lock_(options_.db_path),
      store_(IntactDatabase(options_.db_path)),
      batches_(options_.max_queued_batches, options_.max_queued_batch_bytes),
      solves_(options_.max_queued_solves, options_.max_queued_solve_bytes),
      admin_(options_.max_queued_admin) {
  store_.AddWorkbench(options_.workbench);
  participant_ = std::make_unique<dds::Participant>(options_.participant);
  status_writer_ = std::make_unique<dds::Writer<dds::ServerStatusType>>(
      *participant_, dds::kServerStatusTopic, dds::StateWriterQos());
  PublishStatus(SERVER_STARTING);
  // A new publication epoch per start (a durable write: a read-only database fails here, before
  // the server reports ready).
  const std::int64_t epoch = store_.NextCounter("publication_epoch");
  publisher_ = std::make_unique<StatePublisher>(*participant_, options_.db_path, options_.workbench,
                                                epoch, options_.viewing_geometry);
  const StatePublisher::RefreshReport published = publisher_->Refresh();

  // Listener threads only queue; a full (or closed) queue is answered at once.
  ingest_service_ = std::make_unique<dds::ServiceServer<dds::IngestService>>(
      *participant_,
      [this](const MeasurementBatch& request, const dds::RequestContext& context) {
        if (!AddressedHere(request.header().workbench())) return;
        if (!context.refusal.empty()) {  // authenticated, but not as whom it claims
          IngestAck ack;
          ack.session(request.header().session());
          ack.status(STATUS_NOT_AUTHORIZED);
          ack.message(wire::TruncateText(RefusalText(context), wire::kMaxWireMessageChars));
          ack.max_durable_seq(-1);
          Log("refused an ingest batch: " + RefusalText(context));
          if (accepting_.load(std::memory_order_acquire)) ingest_service_->SendReply(context, ack);
          return;
        }
        if (const auto why = recorder_users_.Refusal(
                context.subject, request.header().user(),
                "the ingest batch of session '" + std::string(request.header().session()) + "'")) {
          IngestAck ack;
          ack.session(request.header().session());
          ack.status(STATUS_NOT_AUTHORIZED);
          ack.message(wire::TruncateText(*why, wire::kMaxWireMessageChars));
          ack.max_durable_seq(-1);
          Log("refused: " + *why);
          if (accepting_.load(std::memory_order_acquire)) ingest_service_->SendReply(context, ack);
          return;
        }
        if (batches_.TryPush({request, context}, MeasurementBatch::getCdrSerializedSize(request))) {
          return;
        }
        IngestAck ack;
        ack.session(request.header().session());
        ack.status(STATUS_BUSY);
        ack.message(stopping_ ? "the server is stopping; resend to its successor"
                              : "ingest queue full (by count or bytes); resend later");
        ack.max_durable_seq(-1);
        if (accepting_.load(std::memory_order_acquire)) ingest_service_->SendReply(context, ack);
      },
      dds::MeasurementReaderQos(), dds::ReplyWriterQos());
  solve_service_ = std::make_unique<dds::ServiceServer<dds::SolveService>>(
      *participant_, [this](const SolveRequest& request, const dds::RequestContext& context) {
        if (!AddressedHere(request.workbench())) return;
        if (!context.refusal.empty()) {
          SolveReply reply;
          reply.status(STATUS_NOT_AUTHORIZED);
          reply.message(wire::TruncateText(RefusalText(context), wire::kMaxWireMessageChars));
          Log("refused a solve request: " + RefusalText(context));
          if (accepting_.load(std::memory_order_acquire)) solve_service_->SendReply(context, reply);
          return;
        }
        SolveReply cached;
        switch (solve_replies_.Begin(context.requester, context.request_id, &cached)) {
          case ReplyCache<SolveReply>::Seen::kInProgress:
            return;  // a resend while the first is served: its reply is on its way
          case ReplyCache<SolveReply>::Seen::kAnswered:
            if (accepting_.load(std::memory_order_acquire)) {
              solve_service_->SendReply(context, cached);
            }
            return;
          case ReplyCache<SolveReply>::Seen::kNew:
            break;
        }
        if (solves_.TryPush({request, context}, SolveRequest::getCdrSerializedSize(request)))
          return;
        solve_replies_.Abandon(context.requester, context.request_id);
        SolveReply reply;
        reply.status(STATUS_BUSY);
        reply.message(stopping_ ? "the server is stopping" : "solve queue full; retry later");
        if (accepting_.load(std::memory_order_acquire)) solve_service_->SendReply(context, reply);
      });
  // Answers an administration request without queueing it: busy, stopping, or refused.
  auto admin_refuse = [this](const dds::RequestContext& context, QueuedAdmin::Kind kind,
                             StatusCode status, const std::string& message) {
    if (!accepting_.load(std::memory_order_acquire)) return;
    if (kind == QueuedAdmin::Kind::kHistory) {
      HistoryReply reply;
      reply.status(status);
      reply.message(message);
      history_service_->SendReply(context, reply);
    } else if (kind == QueuedAdmin::Kind::kResultGet) {
      ResultGetReply reply;
      reply.status(status);
      reply.message(message);
      result_get_service_->SendReply(context, reply);
    } else {
      AdminReply reply;
      reply.status(status);
      reply.message(message);
      if (kind == QueuedAdmin::Kind::kActivate) {
        activate_service_->SendReply(context, reply);
      } else {
        rollback_service_->SendReply(context, reply);
      }
    }
  };
  auto admin_busy = [this, admin_refuse](const dds::RequestContext& context,
                                         QueuedAdmin::Kind kind) {
    admin_refuse(context, kind, STATUS_BUSY,
                 stopping_ ? "the server is stopping" : "admin queue full; retry later");
  };
  // Every administration request names its workbench. Every server on the domain refuses one
  // that names none (each naming itself), so no server acts on a request meant for another.
  auto addressed = [this, admin_refuse](const std::string& server_workbench,
                                        const dds::RequestContext& context,
                                        QueuedAdmin::Kind kind) {
    if (server_workbench.empty()) {
      admin_refuse(context, kind, STATUS_INVALID_ARGUMENT,
                   "server_workbench: empty; a request names the workbench whose server is to "
                   "answer (this server serves '" +
                       options_.workbench + "')");
      return false;
    }
    if (!AddressedHere(server_workbench)) return false;
    if (!context.refusal.empty()) {  // nothing is audited under a claimed name
      Log("refused an administration request: " + RefusalText(context));
      admin_refuse(context, kind, STATUS_NOT_AUTHORIZED,
                   wire::TruncateText(RefusalText(context), wire::kMaxWireMessageChars));
      return false;
    }
    return true;
  };
  history_service_ = std::make_unique<dds::ServiceServer<dds::HistoryService>>(
      *participant_, [this, admin_busy, addressed](const HistoryRequest& request,
                                                   const dds::RequestContext& context) {
        if (!addressed(request.server_workbench(), context, QueuedAdmin::Kind::kHistory)) return;
        QueuedAdmin item{QueuedAdmin::Kind::kHistory, request, {}, {}, context, {}};
        if (!admin_.TryPush(std::move(item))) admin_busy(context, QueuedAdmin::Kind::kHistory);
      });
  result_get_service_ = std::make_unique<dds::ServiceServer<dds::ResultGetService>>(
      *participant_, [this, admin_busy, addressed](const ResultGetRequest& request,
                                                   const dds::RequestContext& context) {
        if (!addressed(request.server_workbench(), context, QueuedAdmin::Kind::kResultGet)) return;
        QueuedAdmin item{QueuedAdmin::Kind::kResultGet, {}, {}, {}, context, request};
        if (!admin_.TryPush(std::move(item))) admin_busy(context, QueuedAdmin::Kind::kResultGet);
      });
  activate_service_ = std::make_unique<dds::ServiceServer<dds::ActivateService>>(
      *participant_, [this, admin_busy, addressed](const ActivateRequest& request,
                                                   const dds::RequestContext& context) {
        if (!addressed(request.server_workbench(), context, QueuedAdmin::Kind::kActivate)) return;
        if (!FirstTime(activate_replies_, *activate_service_, context)) return;
        QueuedAdmin item{QueuedAdmin::Kind::kActivate, {}, request, {}, context, {}};
        if (admin_.TryPush(std::move(item))) return;
        activate_replies_.Abandon(context.requester, context.request_id);
        admin_busy(context, QueuedAdmin::Kind::kActivate);
      });
  rollback_service_ = std::make_unique<dds::ServiceServer<dds::RollbackService>>(
      *participant_, [this, admin_busy, addressed](const RollbackRequest& request,
                                                   const dds::RequestContext& context) {
        if (!addressed(request.server_workbench(), context, QueuedAdmin::Kind::kRollback)) return;
        if (!FirstTime(rollback_replies_, *rollback_service_, context)) return;
        QueuedAdmin item{QueuedAdmin::Kind::kRollback, {}, {}, request, context, {}};
        if (admin_.TryPush(std::move(item))) return;
        rollback_replies_.Abandon(context.requester, context.request_id);
        admin_busy(context, QueuedAdmin::Kind::kRollback);
      });
  accepting_.store(true, std::memory_order_release);

  // Threads start after every member they use exists (thread creation orders the accesses).
  threads_.emplace_back([this] { IngestLoop(); });
  for (int i = 0; i < options_.solver_threads; ++i) threads_.emplace_back([this] { SolveLoop(); });
  threads_.emplace_back([this] { AdminLoop(); });
  threads_.emplace_back([this] { StatusLoop(); });
  PublishStatus(SERVER_READY);
  Log("ready: workbench '" + options_.workbench + "', database " + options_.db_path +
      ", DDS domain " + std::to_string(participant_->domain_id()) +
      (participant_->loopback_only() ? " (loopback only)"
                                     : " (profile " + participant_->profiles_file() + ")") +
      ", " + std::to_string(published.profiles_total - published.profiles_refused) +
      " profiles published" +
      (published.profiles_failed + published.profiles_refused > 0
           ? " (" + std::to_string(published.profiles_failed + published.profiles_refused) +
                 " left out: see above)"
           : ""));
}

CalibrationServer::~CalibrationServer() { Stop(); }

void CalibrationServer::Stop() {
  {
    std::lock_guard<std::mutex> lock(stop_mutex_);
    if (stopped_) return;
    stopped_ = true;
  }
  stopping_ = true;
  PublishStatus(SERVER_STOPPING);
  // Queued requests are still answered; new ones are refused with STATUS_BUSY.
  batches_.Close();
  solves_.Close();
  admin_.Close();
  stop_signal_.notify_all();
  for (auto& t : threads_) t.join();
  threads_.clear();
  PublishStatus(SERVER_STOPPING);  // after the status thread, which may have written READY
  // Give the last replies a moment to be acknowledged before the writers go away.
  ingest_service_->WaitForReplyAcknowledgments(std::chrono::milliseconds(500));
  solve_service_->WaitForReplyAcknowledgments(std::chrono::milliseconds(500));
  accepting_.store(false, std::memory_order_release);
  // No listener runs once every request reader is gone; only then are the services destroyed
  // (a listener still running could otherwise reply through a pointer being reset).
  rollback_service_->Close();
  activate_service_->Close();
  result_get_service_->Close();
  history_service_->Close();
  solve_service_->Close();
  ingest_service_->Close();
  rollback_service_.reset();
  activate_service_.reset();
  result_get_service_.reset();
  history_service_.reset();
  solve_service_.reset();
  ingest_service_.reset();
  publisher_.reset();
  status_writer_->WaitForAcknowledgments(std::chrono::milliseconds(200));
  status_writer_.reset();
  participant_.reset();
  const ServerCounters c = counters();
  Log("stopped: " + std::to_string(c.samples_stored) + " samples stored, " +
      std::to_string(c.solves_completed) + " solves");
}

ServerCounters CalibrationServer::counters() const {
  std::lock_guard<std::mutex> lock(counters_mutex_);
  ServerCounters c = counters_;
  c.solves_pending = static_cast<std::uint32_t>(solves_.size()) + c.solves_pending;
  return c;
}

void CalibrationServer::StatusLoop() {
  // Wakes every 100 ms: status at most once a second, a pending republication when due.
  using Clock = std::chrono::steady_clock;
  std::unique_lock<std::mutex> lock(stop_mutex_);
  Clock::time_point next_status = Clock::now();
  while (!stop_signal_.wait_for(lock, std::chrono::milliseconds(100),
                                [&] { return stopping_.load(); })) {
    const Clock::time_point now = Clock::now();
    const bool status_due = now >= next_status && status_dirty_.exchange(false);
    const bool retry_due = RetryDue(now);
    if (!status_due && !retry_due) continue;
    lock.unlock();
    if (retry_due) Republish("a failed republication (retried)");
    if (status_due) {
      PublishStatus(SERVER_READY);
      next_status = now + std::chrono::seconds(1);
    }
    lock.lock();
  }
}

bool CalibrationServer::RetryDue(std::chrono::steady_clock::time_point now) {
  std::lock_guard<std::mutex> lock(republish_mutex_);
  return republish_failed_ && now >= next_republish_retry_;
}

void CalibrationServer::NoteRepublished(bool ok) {
  std::lock_guard<std::mutex> lock(republish_mutex_);
  if (ok) {
    republish_failed_ = false;
    republish_retry_delay_ = std::chrono::milliseconds(options_.republish_retry_ms);
    return;
  }
  if (!republish_failed_) {
    republish_retry_delay_ = std::chrono::milliseconds(options_.republish_retry_ms);
  } else {
    republish_retry_delay_ = std::min(2 * republish_retry_delay_,
                                      std::chrono::milliseconds(options_.republish_retry_max_ms));
  }
  republish_failed_ = true;
  next_republish_retry_ = std::chrono::steady_clock::now() + republish_retry_delay_;
}

void CalibrationServer::PublishStatus(ServerStateCode state) {
  const ServerCounters c = counters();
  ServerStatus status;
  status.server_id(options_.server_id);
  status.workbench(options_.workbench);
  status.state(state);
  status.version(COLOCATE_VERSION);
  // With DDS-Security on, no file paths go on the wire (status is signed, not encrypted).
  status.database_path(participant_->secured() ? std::string() : options_.db_path);
  status.started_us(started_us_);
  status.updated_us(storage::NowMicroseconds());
  status.samples_stored(c.samples_stored);
  status.solves_completed(c.solves_completed);
  status.solves_pending(c.solves_pending);
  {
    std::lock_guard<std::mutex> lock(counters_mutex_);
    status.clients_seen(static_cast<std::uint32_t>(clients_seen_.size()));
  }
  try {
    status_writer_->Write(status);
  } catch (const std::exception& e) {
    Log(std::string("status not published: ") + e.what());
  }
}

bool CalibrationServer::AddressedHere(const std::string& workbench) {
  // An empty one passes here so that the request's own check refuses it by name.
  if (workbench.empty() || workbench == options_.workbench) return true;
  std::lock_guard<std::mutex> lock(counters_mutex_);
  ++counters_.other_workbench_requests;
  return false;
}

void CalibrationServer::NoteClient(const std::string& client_id) {
  std::lock_guard<std::mutex> lock(counters_mutex_);
  if (clients_seen_.size() < 100'000) clients_seen_.insert(client_id);
  status_dirty_ = true;
}

void CalibrationServer::Republish(const char* why) {
  try {
    if (options_.before_republish) options_.before_republish();
    const StatePublisher::RefreshReport r = publisher_->Refresh();
    if (r.profiles_written > 0 || r.device_state_written) {
      Log(std::string("republished after ") + why + ": " + std::to_string(r.profiles_written) +
          " of " + std::to_string(r.profiles_total) + " profiles" +
          (r.device_state_written ? ", device state" : ""));
    }
    // Keys the writer refused are written again at the next refresh: make it come.
    NoteRepublished(r.profiles_refused == 0);
  } catch (const std::exception& e) {
    NoteRepublished(false);
    std::lock_guard<std::mutex> lock(republish_mutex_);
    Log(std::string("republishing after ") + why + " failed: " + e.what() + "; retried in " +
        std::to_string(republish_retry_delay_.count()) + " ms");
  }
}

void CalibrationServer::Log(const std::string& line) const {
  std::cerr << "colocate-server: " << line << std::endl;
}

}  // namespace colocate::server
