// The admin thread: history queries, result reads, activation and rollback, in arrival order.
#include <algorithm>
#include <iostream>
#include <optional>

#include "idl/wire/wire.hpp"
#include "server/core/calibration_server.hpp"
#include "storage/errors.hpp"
#include "storage/names.hpp"
#include "storage/reader.hpp"

namespace colocate::server {
namespace {

bool Contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

template <class Reply>
Reply Error(StatusCode status, const std::string& message) {
  Reply reply;
  reply.status(status);
  reply.message(wire::TruncateText(message, wire::kMaxWireMessageChars));
  return reply;
}

// The actor of an admin change: the named one, else the requesting client; with DDS-Security
// the authenticated certificate subject, followed by the name it gave ("CN=admin,OU=admin,
// O=Colocate (as 'alice')"): the audit never rests on a name from the payload alone.
std::string ActorOf(const std::string& actor, const dds::RequestContext& context) {
  wire::CheckName(actor, "actor", /*allow_empty=*/true);
  if (!context.subject.empty()) {
    return actor.empty() ? context.subject : context.subject + " (as '" + actor + "')";
  }
  return actor.empty() ? context.client_id : actor;
}

// Sends a reply of a change already made and cached: a failure to send is only logged (the
// client's resend is answered from the cache), never taken for a failure of the change.
template <class Service>
void SendAdminReply(dds::ServiceServer<Service>& service, const dds::RequestContext& context,
                    const AdminReply& reply) {
  try {
    service.SendReply(context, reply);
  } catch (const std::exception& e) {
    std::cerr << "colocate-server: admin reply not sent (a resend gets it): " << e.what()
              << std::endl;
  }
}

// The durable record of an activation or rollback (its reply is rebuilt from the result ids).
storage::RequestMark AdminMark(const dds::RequestContext& context, const char* service) {
  storage::RequestMark mark;
  mark.requester = context.requester;
  mark.request_id = static_cast<std::int64_t>(context.request_id);
  mark.service = service;
  return mark;
}

AdminReply ReplayedAdmin(const storage::RequestRecord& record) {
  AdminReply reply;
  reply.status(STATUS_OK);
  reply.active_result_id(record.result_ids.empty() ? 0 : record.result_ids.front());
  reply.previous_result_id(record.previous_result_id.value_or(0));
  return reply;
}

}  // namespace

void CalibrationServer::AdminLoop() {
  std::optional<storage::Reader> reader;
  for (;;) {
    std::optional<QueuedAdmin> item = admin_.Pop();
    if (!item) return;
    NoteClient(wire::TruncateText(item->context.client_id, wire::kMaxWireNameChars));
    {
      std::lock_guard<std::mutex> lock(counters_mutex_);
      ++counters_.admin_requests;
    }
    try {
      if (!reader) reader.emplace(options_.db_path);
      switch (item->kind) {
        case QueuedAdmin::Kind::kHistory:
          history_service_->SendReply(item->context, HandleHistory(*reader, item->history));
          break;
        case QueuedAdmin::Kind::kResultGet:
          result_get_service_->SendReply(item->context, HandleResultGet(*reader, item->result_get));
          break;
        case QueuedAdmin::Kind::kActivate: {
          const AdminReply reply = HandleActivate(*reader, item->activate, item->context);
          activate_replies_.Finish(item->context.requester, item->context.request_id, reply);
          SendAdminReply(*activate_service_, item->context, reply);
          break;
        }
        case QueuedAdmin::Kind::kRollback: {
          const AdminReply reply = HandleRollback(*reader, item->rollback, item->context);
          rollback_replies_.Finish(item->context.requester, item->context.request_id, reply);
          SendAdminReply(*rollback_service_, item->context, reply);
          break;
        }
      }
    } catch (const std::exception& e) {
      Log(std::string("admin request not answered: ") + e.what());
      // Failed before any change was made (the handlers catch what follows a commit): a resend
      // is served afresh.
      // Request ids are numbered per service: only this request's own cache entry goes.
      if (item->kind == QueuedAdmin::Kind::kActivate) {
        activate_replies_.Abandon(item->context.requester, item->context.request_id);
      } else if (item->kind == QueuedAdmin::Kind::kRollback) {
        rollback_replies_.Abandon(item->context.requester, item->context.request_id);
      }
      reader.reset();
    }
  }
}

HistoryReply CalibrationServer::HandleHistory(storage::Reader& reader,
                                              const HistoryRequest& request) {
  storage::HistoryFilter filter;
  try {
    filter = wire::FromWire(request);
  } catch (const std::invalid_argument& e) {
    return Error<HistoryReply>(STATUS_INVALID_ARGUMENT, e.what());
  }
  try {
    if (filter.user && !Contains(reader.Users(), *filter.user)) {
      return Error<HistoryReply>(STATUS_NOT_FOUND, "user: unknown user '" + *filter.user + "'");
    }
    if (filter.application && !Contains(reader.Applications(), *filter.application)) {
      return Error<HistoryReply>(STATUS_NOT_FOUND,
                                 "application: unknown application '" + *filter.application + "'");
    }
    const storage::HistoryPage page = reader.History(filter);
    HistoryReply reply;
    reply.status(STATUS_OK);
    for (const auto& record : page.results) reply.results().push_back(wire::ToWireSummary(record));
    reply.next_before_id(page.next_before_id.value_or(0));
    return reply;
  } catch (const std::invalid_argument& e) {
    return Error<HistoryReply>(STATUS_INVALID_ARGUMENT, e.what());
  }
}

ResultGetReply CalibrationServer::HandleResultGet(storage::Reader& reader,
                                                  const ResultGetRequest& request) {
  try {
    wire::CheckName(request.client_id(), "client_id");
    if (request.result_id() <= 0) {
      throw wire::WireError("result_id", "must be > 0, got " + std::to_string(request.result_id()));
    }
  } catch (const std::invalid_argument& e) {
    return Error<ResultGetReply>(STATUS_INVALID_ARGUMENT, e.what());
  }
  // Both reads in one snapshot, so the audit matches the record's lifecycle.
  reader.BeginSnapshot();
  std::optional<storage::ResultRecord> result;
  std::vector<storage::AuditEntry> audit;
  try {
    result = reader.GetResult(request.result_id());
    if (result)
      audit = reader.AuditLog(request.result_id(), static_cast<int>(wire::kMaxAuditEntries));
  } catch (...) {
    reader.EndSnapshot();
    throw;
  }
  reader.EndSnapshot();
  if (!result) {
    return Error<ResultGetReply>(STATUS_NOT_FOUND,
                                 "result_id: no result " + std::to_string(request.result_id()));
  }
  return wire::ToWireResult(*result, audit);
}

AdminReply CalibrationServer::HandleActivate(storage::Reader& reader,
                                             const ActivateRequest& request,
                                             const dds::RequestContext& context) {
  try {
    RequireRecordableRequestId(context.request_id);
  } catch (const std::invalid_argument& e) {
    return Error<AdminReply>(STATUS_INVALID_ARGUMENT, e.what());
  }
  if (auto served = Served(reader, context, "activate")) {
    return ReplayedAdmin(*served);  // served before a restart: never run twice
  }
  std::string actor;
  try {
    wire::ResultIdFromWire(request);
    actor = ActorOf(request.actor(), context);
  } catch (const std::invalid_argument& e) {
    return Error<AdminReply>(STATUS_INVALID_ARGUMENT, e.what());
  }
  const std::optional<storage::ResultRecord> result = reader.GetResult(request.result_id());
  if (!result) {
    return Error<AdminReply>(STATUS_NOT_FOUND,
                             "result_id: no result " + std::to_string(request.result_id()));
  }
  std::optional<std::int64_t> previous;
  try {
    previous =
        store_.Activate(request.result_id(), actor,
                        request.reason().empty() ? "activated by " + actor : request.reason(),
                        AdminMark(context, "activate"));
  } catch (const storage::DuplicateRequestError&) {
    if (auto served = Served(reader, context, "activate")) {
      return ReplayedAdmin(*served);
    }
    throw;
  } catch (const std::invalid_argument& e) {
    return Error<AdminReply>(STATUS_INVALID_ARGUMENT, e.what());
  }
  AdminReply reply;
  reply.status(STATUS_OK);
  reply.active_result_id(request.result_id());
  reply.previous_result_id(previous.value_or(0));
  Log("activated result " + std::to_string(request.result_id()) + " (" + actor + ")");
  Republish("an activation");
  return reply;
}

AdminReply CalibrationServer::HandleRollback(storage::Reader& reader,
                                             const RollbackRequest& request,
                                             const dds::RequestContext& context) {
  try {
    RequireRecordableRequestId(context.request_id);
  } catch (const std::invalid_argument& e) {
    return Error<AdminReply>(STATUS_INVALID_ARGUMENT, e.what());
  }
  if (auto served = Served(reader, context, "rollback")) {
    return ReplayedAdmin(*served);  // served before a restart: never run twice
  }
  storage::ResultSlot slot;
  std::string actor;
  try {
    RollbackRequest filled = request;
    if (filled.scope() == SCOPE_DEVICE && filled.workbench().empty()) {
      filled.workbench(options_.workbench);
    }
    // A device slot of another workbench is not this server's to roll back (its database may
    // hold rows of that name from an import): the request reached it by server_workbench.
    if (filled.scope() == SCOPE_DEVICE && filled.workbench() != options_.workbench) {
      throw wire::WireError("workbench", "'" + filled.workbench() +
                                             "' is another workbench's "
                                             "device slot; this server serves '" +
                                             options_.workbench + "'");
    }
    slot = wire::SlotFromWire(filled);
    actor = ActorOf(request.actor(), context);
    wire::CheckText(request.reason(), "reason", wire::kMaxWireMessageChars);
  } catch (const std::invalid_argument& e) {
    return Error<AdminReply>(STATUS_INVALID_ARGUMENT, e.what());
  }
  std::int64_t restored = 0;
  try {
    restored = store_.Rollback(
        slot, actor, request.reason().empty() ? "rolled back by " + actor : request.reason(),
        AdminMark(context, "rollback"));
  } catch (const storage::DuplicateRequestError&) {
    if (auto served = Served(reader, context, "rollback")) {
      return ReplayedAdmin(*served);
    }
    throw;
  } catch (const std::invalid_argument& e) {
    return Error<AdminReply>(STATUS_NOT_FOUND, e.what());
  }
  AdminReply reply;
  reply.status(STATUS_OK);
  reply.active_result_id(restored);
  try {  // the rollback is committed: a failing read only leaves previous_result_id 0
    if (auto served = Served(reader, context, "rollback")) {
      reply.previous_result_id(served->previous_result_id.value_or(0));
    }
  } catch (const std::exception& e) {
    Log(std::string("previous result of a rollback unknown: ") + e.what());
  }
  Log("rolled back " + std::string(storage::ToString(slot.kind)) + " to result " +
      std::to_string(restored) + " (" + actor + ")");
  Republish("a rollback");
  return reply;
}

}  // namespace colocate::server
