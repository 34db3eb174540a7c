// The solver threads: a SolveRequest checked, solved against the database, its results stored
// (active when they pass their thresholds), the state republished and the reply sent.
#include <chrono>
#include <optional>

#include "idl/wire/wire.hpp"
#include "server/core/calibration_server.hpp"
#include "server/solve/solve.hpp"
#include "server/solve/solve_request.hpp"
#include "storage/errors.hpp"
#include "storage/names.hpp"
#include "storage/reader.hpp"

namespace colocate::server {
namespace {

StatusCode ToWire(SolveStatus status) {
  switch (status) {
    case SolveStatus::kOk:
      return STATUS_OK;
    case SolveStatus::kInvalidArgument:
      return STATUS_INVALID_ARGUMENT;
    case SolveStatus::kNotFound:
      return STATUS_NOT_FOUND;
    case SolveStatus::kDegenerateData:
      return STATUS_DEGENERATE_DATA;
    case SolveStatus::kValidationFailed:
      return STATUS_VALIDATION_FAILED;
    case SolveStatus::kInternalError:
      return STATUS_INTERNAL_ERROR;
  }
  return STATUS_INTERNAL_ERROR;
}

// The record of this solve request: what its reply says besides the result ids.
storage::RequestMark SolveMark(const dds::RequestContext& context, const SolveReply& reply) {
  storage::RequestMark mark;
  mark.requester = context.requester;
  mark.request_id = static_cast<std::int64_t>(context.request_id);
  mark.service = "solve";
  storage::Json metrics = storage::Json::array();
  for (const auto& m : reply.metrics()) metrics.push_back({m.name(), m.value()});
  mark.outcome = {{"status", static_cast<int>(reply.status())},
                  {"message", reply.message()},
                  {"metrics", metrics},
                  {"warnings", reply.warnings()}};
  return mark;
}

// The lifecycle of a stored result as the reply names it.
void SetLifecycle(SolveReply& reply, const storage::ResultRecord& stored) {
  reply.lifecycle(wire::ToWire(stored.status));
  reply.lifecycle_reason(wire::TruncateText(stored.status_reason, wire::kMaxWireMessageChars));
  reply.estimate_json(stored.estimate.dump());
}

// The reply of a solve served before (also before a restart), from its record: the same status,
// message, metrics and result; the result's lifecycle as it is now.
SolveReply ReplayedSolve(storage::Reader& reader, const storage::RequestRecord& record) {
  SolveReply reply;
  const storage::Json& o = record.mark.outcome;
  reply.status(static_cast<StatusCode>(o.value("status", static_cast<int>(STATUS_OK))));
  reply.message(wire::TruncateText(o.value("message", std::string()), wire::kMaxWireMessageChars));
  for (const auto& m : o.value("metrics", storage::Json::array())) {
    MetricMsg metric;
    metric.name(m.at(0).get<std::string>());
    metric.value(m.at(1).get<double>());
    reply.metrics().push_back(metric);
  }
  for (const auto& w : o.value("warnings", storage::Json::array())) {
    reply.warnings().push_back(w.get<std::string>());
  }
  if (!record.result_ids.empty()) {
    reply.result_id(record.result_ids.back());
    if (auto stored = reader.GetResult(record.result_ids.back())) SetLifecycle(reply, *stored);
  }
  return reply;
}

}  // namespace

void CalibrationServer::SolveLoop() {
  std::optional<storage::Reader> reader;
  for (;;) {
    std::optional<QueuedSolve> item = solves_.Pop();
    if (!item) return;
    {
      std::lock_guard<std::mutex> lock(counters_mutex_);
      ++counters_.solves_pending;
    }
    SolveReply reply;
    try {
      if (!reader) reader.emplace(options_.db_path);
      // A resend of a request served before a restart is answered from its durable record.
      const auto served = Served(*reader, item->context, "solve");
      reply = served ? ReplayedSolve(*reader, *served)
                     : HandleSolve(*reader, item->request, item->context);
    } catch (const std::exception& e) {
      reply = SolveReply();
      reply.status(STATUS_INTERNAL_ERROR);
      reply.message(
          wire::TruncateText(std::string("server: ") + e.what(), wire::kMaxWireMessageChars));
      reader.reset();  // a fresh connection for the next job
    }
    {
      std::lock_guard<std::mutex> lock(counters_mutex_);
      --counters_.solves_pending;
      ++counters_.solves_completed;
    }
    status_dirty_ = true;
    solve_replies_.Finish(item->context.requester, item->context.request_id, reply);
    try {
      solve_service_->SendReply(item->context, reply);
    } catch (const std::exception& e) {
      Log(std::string("solve reply not sent: ") + e.what());
    }
  }
}

SolveReply CalibrationServer::HandleSolve(storage::Reader& reader, const SolveRequest& request,
                                          const dds::RequestContext& context) {
  const auto started = std::chrono::steady_clock::now();
  NoteClient(wire::TruncateText(context.client_id, wire::kMaxWireNameChars));
  SolveReply reply;
  auto finish = [&](SolveReply& r) -> SolveReply& {
    r.solve_duration_us(std::chrono::duration_cast<std::chrono::microseconds>(
                            std::chrono::steady_clock::now() - started)
                            .count());
    if (r.message().size() > wire::kMaxWireMessageChars) {
      r.message(wire::TruncateText(r.message(), wire::kMaxWireMessageChars));
    }
    return r;
  };
  SolveJob job;
  try {
    RequireRecordableRequestId(context.request_id);
    job = DecodeSolveRequest(request, options_.workbench);
    // A recorder tied to users (--recorder-users) solves only from its users' sessions, and
    // only for one of them when the result names a user.
    std::optional<std::string> refusal;
    for (std::size_t i = 0; !refusal && i < job.sessions.size(); ++i) {
      if (const auto session = reader.FindSession(job.sessions[i])) {
        refusal = recorder_users_.Refusal(context.subject, session->spec.user.value_or(""),
                                          "the solve's session '" + job.sessions[i] + "'");
      }
    }
    if (!refusal && job.user) {
      refusal = recorder_users_.Refusal(context.subject, *job.user,
                                        "the solve's result for user '" + *job.user + "'");
    }
    if (refusal) {
      Log("refused: " + *refusal);
      reply.status(STATUS_NOT_AUTHORIZED);
      reply.message(*refusal);
      return finish(reply);
    }
    if (!context.subject.empty()) {  // DDS-Security: who asked is who authenticated
      job.requested_by = request.requested_by().empty()
                             ? context.subject
                             : context.subject + " (as '" + request.requested_by() + "')";
    }
  } catch (const std::invalid_argument& e) {
    reply.status(STATUS_INVALID_ARGUMENT);
    reply.message(e.what());
    return finish(reply);
  }

  SolveOutcome outcome = Solve(reader, job, options_.thresholds, options_.noise_model);
  reply.status(ToWire(outcome.status));
  reply.message(outcome.message);
  for (const auto& [name, value] : outcome.metrics) {
    if (reply.metrics().size() >= 64) break;
    MetricMsg metric;
    metric.name(name);
    metric.value(value);
    reply.metrics().push_back(metric);
  }
  for (const auto& warning : outcome.warnings) {
    if (reply.warnings().size() >= 64) break;
    reply.warnings().push_back(wire::TruncateText(warning, wire::kMaxWireMessageChars));
  }
  if (outcome.status != SolveStatus::kOk && outcome.status != SolveStatus::kValidationFailed) {
    return finish(reply);
  }
  if (outcome.results.empty()) {
    reply.status(STATUS_INTERNAL_ERROR);
    reply.message("the solve produced no result");
    return finish(reply);
  }
  const std::int64_t now_us = storage::NowMicroseconds();
  for (storage::ResultRecord& record : outcome.results) {
    record.created_us = now_us;
    if (record.requested_by.empty()) record.requested_by = job.requested_by;
  }
  // Every result of the solve and the record of this request in one transaction: a crash
  // leaves all or nothing, and a resend after it is answered from the record.
  std::vector<std::int64_t> ids;
  try {
    ids = store_.StoreResults(outcome.results, job.requested_by, SolveMark(context, reply));
  } catch (const storage::DuplicateRequestError&) {
    if (auto served = Served(reader, context, "solve")) {
      return ReplayedSolve(reader, *served);
    }
    throw;
  } catch (const std::invalid_argument& e) {
    reply.status(STATUS_INTERNAL_ERROR);
    reply.message(std::string("storing the result: ") + e.what());
    return finish(reply);
  }
  const std::int64_t last_id = ids.back();
  reply.result_id(last_id);
  // The lifecycle as stored: the store keeps a result a candidate when an input was superseded
  // while it was solved. The results are committed: a failing read must not turn the reply into
  // an error (a resend would be told so from the cache), so it falls back to the solve's own.
  std::optional<storage::ResultRecord> stored;
  try {
    stored = reader.GetResult(last_id);
  } catch (const std::exception& e) {
    Log(std::string("lifecycle of a stored result unknown: ") + e.what());
  }
  SetLifecycle(reply, stored ? *stored : outcome.results.back());
  Log("solved " + std::string(storage::ToString(job.kind)) + " for " + job.requested_by +
      ": result " + std::to_string(last_id) + " " +
      (stored ? storage::ToString(stored->status) : "stored") +
      (stored && !stored->status_reason.empty() ? " (" + stored->status_reason + ")" : ""));
  Republish("a solve");
  return finish(reply);
}

}  // namespace colocate::server
