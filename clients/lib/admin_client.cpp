#include "clients/lib/admin_client.hpp"

#include "idl/wire/wire.hpp"

namespace colocate::client {

AdminClient::AdminClient(Connection& connection, std::string actor, std::string workbench)
    : connection_(connection),
      actor_(actor.empty() ? connection.client_id() : std::move(actor)),
      workbench_(std::move(workbench)),
      history_(connection.participant(), connection.client_id()),
      result_get_(connection.participant(), connection.client_id()),
      activate_(connection.participant(), connection.client_id()),
      rollback_(connection.participant(), connection.client_id()) {
  wire::CheckText(actor_, "actor", wire::kMaxWireMessageChars);
  wire::CheckName(workbench_, "workbench");
}

template <class Service>
typename Service::ReplyType::type AdminClient::Call(dds::ServiceClient<Service>& client,
                                                    typename Service::RequestType::type request,
                                                    std::chrono::milliseconds timeout,
                                                    const char* what) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  if (!client.WaitForServer(timeout)) throw NoServerError(connection_.domain_id(), timeout);
  const auto id = client.Send(std::move(request));
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
      deadline - std::chrono::steady_clock::now());
  auto reply = client.Wait(id, std::max(left, std::chrono::milliseconds(0)));
  if (!reply) {
    throw RequestTimeoutError(
        "the Colocate server on domain " + std::to_string(connection_.domain_id()) +
        " serving workbench '" + workbench_ + "'" + " did not answer the " + what +
        " request within " + FormatSeconds(timeout) +
        " s (a server of another workbench does not answer: is the workbench right?)");
  }
  return std::move(*reply);
}

HistoryOutcome AdminClient::History(const HistoryQuery& query, std::chrono::milliseconds timeout) {
  wire::CheckName(query.user, "user", /*allow_empty=*/true);
  wire::CheckName(query.application, "application", /*allow_empty=*/true);
  wire::CheckName(query.device, "device", /*allow_empty=*/true);
  if (query.limit < 1 || query.limit > wire::kMaxHistoryLimit) {
    throw std::invalid_argument("limit must be 1.." + std::to_string(wire::kMaxHistoryLimit) +
                                ", got " + std::to_string(query.limit));
  }
  HistoryRequest request;
  request.user(query.user);
  request.application(query.application);
  request.device(query.device);
  request.has_kind(query.kind.has_value());
  if (query.kind) request.kind(wire::ToWire(*query.kind));
  request.has_lifecycle(query.lifecycle.has_value());
  if (query.lifecycle) request.lifecycle(wire::ToWire(*query.lifecycle));
  request.from_us(query.from_us);
  request.to_us(query.to_us);
  request.before_id(query.before_id);
  request.limit(query.limit);
  request.server_workbench(workbench_);
  const HistoryReply reply = Call(history_, std::move(request), timeout, "history");
  HistoryOutcome out;
  out.status = reply.status();
  out.message = reply.message();
  out.results = reply.results();
  out.next_before_id = reply.next_before_id();
  return out;
}

ResultGetOutcome AdminClient::GetResult(std::int64_t result_id, std::chrono::milliseconds timeout) {
  if (result_id <= 0) {
    throw std::invalid_argument("result id must be > 0, got " + std::to_string(result_id));
  }
  ResultGetRequest request;
  request.result_id(result_id);
  request.server_workbench(workbench_);
  const ResultGetReply reply = Call(result_get_, std::move(request), timeout, "result");
  ResultGetOutcome out;
  out.status = reply.status();
  out.message = reply.message();
  if (out.ok()) out.result = wire::FromWire(reply);
  return out;
}

namespace {

AdminOutcome ToOutcome(const AdminReply& reply) {
  AdminOutcome out;
  out.status = reply.status();
  out.message = reply.message();
  out.active_result_id = reply.active_result_id();
  out.previous_result_id = reply.previous_result_id();
  return out;
}

}  // namespace

AdminOutcome AdminClient::Activate(std::int64_t result_id, const std::string& reason,
                                   std::chrono::milliseconds timeout) {
  if (result_id <= 0) {
    throw std::invalid_argument("result id must be > 0, got " + std::to_string(result_id));
  }
  wire::CheckText(reason, "reason", wire::kMaxWireMessageChars);
  ActivateRequest request;
  request.server_workbench(workbench_);
  request.result_id(result_id);
  request.actor(actor_);
  request.reason(reason);
  return ToOutcome(Call(activate_, std::move(request), timeout, "activate"));
}

AdminOutcome AdminClient::Rollback(const RollbackSpec& spec, std::chrono::milliseconds timeout) {
  wire::CheckName(spec.workbench, "workbench", /*allow_empty=*/true);
  wire::CheckName(spec.device, "device", /*allow_empty=*/true);
  wire::CheckName(spec.user, "user", /*allow_empty=*/true);
  wire::CheckName(spec.application, "application", /*allow_empty=*/true);
  wire::CheckText(spec.reason, "reason", wire::kMaxWireMessageChars);
  // A device slot is the answering server's own: its workbench is this client's (empty: that).
  if (spec.scope == storage::Scope::kDevice && !spec.workbench.empty() &&
      spec.workbench != workbench_) {
    throw std::invalid_argument("workbench: the device slot's workbench '" + spec.workbench +
                                "' is not the workbench '" + workbench_ +
                                "' whose server this client asks; connect to that one");
  }
  RollbackRequest request;
  request.server_workbench(workbench_);
  request.kind(wire::ToWire(spec.kind));
  request.scope(wire::ToWire(spec.scope));
  request.workbench(spec.scope == storage::Scope::kDevice && spec.workbench.empty()
                        ? workbench_
                        : spec.workbench);
  request.device(spec.device);
  request.user(spec.user);
  request.application(spec.application);
  request.has_eye(spec.eye.has_value());
  if (spec.eye) request.eye(wire::ToWire(*spec.eye));
  request.actor(actor_);
  request.reason(spec.reason);
  // The server checks the slot's consistency (wire::SlotFromWire) and answers by name.
  return ToOutcome(Call(rollback_, std::move(request), timeout, "rollback"));
}

}  // namespace colocate::client
