// One stored result whole (service ResultGet) between storage and the IDL, checked on receipt.
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "idl/wire/wire.hpp"
#include "storage/names.hpp"

namespace colocate::wire {
namespace {

storage::Json ParseObject(const std::string& text, const std::string& field) {
  storage::Json value = storage::Json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (value.is_discarded()) throw WireError(field, "is not valid JSON");
  if (!value.is_object()) throw WireError(field, "must be a JSON object");
  return value;
}

void RequirePositive(std::int64_t value, const std::string& field) {
  if (value <= 0) throw WireError(field, "must be > 0, got " + std::to_string(value));
}

}  // namespace

ResultGetReply ToWireResult(const storage::ResultRecord& record,
                            const std::vector<storage::AuditEntry>& audit) {
  ResultGetReply reply;
  reply.status(STATUS_OK);
  reply.result().push_back(ToWireSummary(record));
  reply.estimate_json(record.estimate.dump());
  reply.uncertainty_json(record.uncertainty.dump());
  const std::size_t count = std::min(audit.size(), kMaxAuditEntries);
  for (std::size_t i = 0; i < count; ++i) {
    const storage::AuditEntry& entry = audit[i];
    AuditEntryMsg msg;
    msg.audit_id(entry.id);
    msg.at_us(entry.at_us);
    msg.actor(TruncateText(entry.actor, kMaxWireMessageChars));
    msg.action(entry.action);
    msg.result_id(entry.result_id);
    msg.previous_result_id(entry.previous_result_id.value_or(0));
    msg.reason(TruncateText(entry.reason, kMaxWireMessageChars));
    reply.audit().push_back(std::move(msg));
  }
  return reply;
}

storage::ResultRecord RecordFromWire(const ResultSummaryMsg& msg) {
  storage::ResultRecord record;
  RequirePositive(msg.result_id(), "result_id");
  record.id = msg.result_id();
  record.slot.kind = FromWire(msg.kind(), "kind");
  record.slot.scope = FromWire(msg.scope(), "scope");
  CheckName(msg.workbench(), "workbench", /*allow_empty=*/true);
  CheckName(msg.device(), "device", /*allow_empty=*/true);
  CheckName(msg.user(), "user", /*allow_empty=*/true);
  CheckName(msg.application(), "application", /*allow_empty=*/true);
  record.slot.workbench = msg.workbench();
  record.slot.device = msg.device();
  record.slot.user = msg.user();
  record.slot.application = msg.application();
  if (msg.has_eye()) record.slot.eye = FromWire(msg.eye(), "eye");
  record.status = FromWire(msg.lifecycle(), "lifecycle");
  CheckText(msg.lifecycle_reason(), "lifecycle_reason", kMaxWireMessageChars);
  record.status_reason = msg.lifecycle_reason();
  if (msg.has_rms()) {
    if (!std::isfinite(msg.rms_mm())) throw WireError("rms_mm", "not a finite number");
    record.rms_mm = msg.rms_mm();
  }
  if (msg.sample_count() < 0) {
    throw WireError("sample_count", "must be >= 0, got " + std::to_string(msg.sample_count()));
  }
  record.sample_count = msg.sample_count();
  for (std::size_t i = 0; i < msg.source_sessions().size(); ++i) {
    CheckName(msg.source_sessions()[i], "source_sessions[" + std::to_string(i) + "]");
  }
  record.source_sessions = msg.source_sessions();
  CheckText(msg.requested_by(), "requested_by", kMaxWireMessageChars);
  record.requested_by = msg.requested_by();
  CheckText(msg.lifecycle_actor(), "lifecycle_actor", kMaxWireMessageChars);
  record.lifecycle_actor = msg.lifecycle_actor();
  record.created_us = msg.created_us();
  if (msg.replaced_id() != 0) record.replaced_id = msg.replaced_id();
  CheckText(msg.metrics_json(), "metrics_json", kMaxJsonChars);
  record.metrics = ParseObject(msg.metrics_json(), "metrics_json");
  CheckText(msg.solver_options_json(), "solver_options_json", kMaxJsonChars);
  record.solver_options = ParseObject(msg.solver_options_json(), "solver_options_json");
  for (std::size_t i = 0; i < msg.inputs().size(); ++i) {
    const std::string field = "inputs[" + std::to_string(i) + "]";
    const storage::ResultKind kind = FromWire(msg.inputs()[i].kind(), field + ".kind");
    RequirePositive(msg.inputs()[i].result_id(), field + ".result_id");
    record.inputs[kind] = msg.inputs()[i].result_id();
  }
  record.stale = msg.stale();
  return record;
}

FullResult FromWire(const ResultGetReply& reply) {
  if (reply.result().size() != 1) {
    throw WireError("result",
                    "must hold one result, holds " + std::to_string(reply.result().size()));
  }
  FullResult out;
  out.record = RecordFromWire(reply.result().front());
  // The estimate of a tracker result (its correction table) is large: no character bound here
  // beyond what DDS delivered; it must still be a JSON object.
  out.record.estimate = ParseObject(reply.estimate_json(), "estimate_json");
  out.record.uncertainty = storage::Json::parse(reply.uncertainty_json(), nullptr, false);
  if (out.record.uncertainty.is_discarded()) {
    throw WireError("uncertainty_json", "is not valid JSON");
  }
  for (std::size_t i = 0; i < reply.audit().size(); ++i) {
    const AuditEntryMsg& msg = reply.audit()[i];
    const std::string field = "audit[" + std::to_string(i) + "]";
    storage::AuditEntry entry;
    entry.id = msg.audit_id();
    entry.at_us = msg.at_us();
    CheckText(msg.actor(), field + ".actor", kMaxWireMessageChars);
    entry.actor = msg.actor();
    const std::string& action = msg.action();
    if (action != "store" && action != "activate" && action != "rollback" && action != "retire") {
      throw WireError(field + ".action", "unknown action '" + TruncateText(action, 32) + "'");
    }
    entry.action = action;
    entry.result_id = msg.result_id();
    if (msg.previous_result_id() != 0) entry.previous_result_id = msg.previous_result_id();
    CheckText(msg.reason(), field + ".reason", kMaxWireMessageChars);
    entry.reason = msg.reason();
    out.audit.push_back(std::move(entry));
  }
  return out;
}

}  // namespace colocate::wire
