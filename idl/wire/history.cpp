// History queries, result summaries and rollback slots between storage and the IDL.
#include <algorithm>

#include "idl/wire/wire.hpp"
#include "storage/names.hpp"

namespace colocate::wire {
namespace {

std::optional<std::string> OptionalName(const std::string& value, const std::string& field) {
  CheckName(value, field, /*allow_empty=*/true);
  if (value.empty()) return std::nullopt;
  return value;
}

void RequireNonNegative(std::int64_t value, const std::string& field, const char* unit) {
  if (value < 0) {
    throw WireError(field,
                    "must be >= 0 (" + std::string(unit) + "), got " + std::to_string(value));
  }
}

}  // namespace

storage::HistoryFilter FromWire(const HistoryRequest& request) {
  CheckName(request.client_id(), "client_id");
  storage::HistoryFilter filter;
  filter.user = OptionalName(request.user(), "user");
  filter.application = OptionalName(request.application(), "application");
  filter.device = OptionalName(request.device(), "device");
  if (request.has_kind()) filter.kind = FromWire(request.kind(), "kind");
  if (request.has_lifecycle()) filter.status = FromWire(request.lifecycle(), "lifecycle");
  RequireNonNegative(request.from_us(), "from_us", "microseconds since the Unix epoch; 0: none");
  RequireNonNegative(request.to_us(), "to_us", "microseconds since the Unix epoch; 0: none");
  if (request.from_us() != 0) filter.from_us = request.from_us();
  if (request.to_us() != 0) filter.to_us = request.to_us();
  if (filter.from_us && filter.to_us && *filter.from_us > *filter.to_us) {
    throw WireError("to_us", std::to_string(request.to_us()) + " is before from_us " +
                                 std::to_string(request.from_us()));
  }
  RequireNonNegative(request.before_id(), "before_id", "a result id; 0: from the newest");
  if (request.before_id() != 0) filter.before_id = request.before_id();
  if (request.limit() < 1 || request.limit() > kMaxHistoryLimit) {
    throw WireError("limit", "must be 1.." + std::to_string(kMaxHistoryLimit) + ", got " +
                                 std::to_string(request.limit()));
  }
  filter.limit = request.limit();
  return filter;
}

ResultSummaryMsg ToWireSummary(const storage::ResultRecord& record) {
  ResultSummaryMsg msg;
  msg.result_id(record.id);
  msg.kind(ToWire(record.slot.kind));
  msg.scope(ToWire(record.slot.scope));
  msg.workbench(record.slot.workbench);
  msg.device(record.slot.device);
  msg.user(record.slot.user);
  msg.application(record.slot.application);
  msg.has_eye(record.slot.eye.has_value());
  msg.eye(ToWire(record.slot.eye.value_or(storage::Eye::kLeft)));
  msg.lifecycle(ToWire(record.status));
  msg.lifecycle_reason(TruncateText(record.status_reason, kMaxWireMessageChars));
  msg.has_rms(record.rms_mm.has_value());
  msg.rms_mm(record.rms_mm.value_or(0.0));
  msg.sample_count(record.sample_count);
  // The IDL bounds the list at 32 (kMaxSolveSessions): a result solved from more lists the
  // first 32; the full list is in the database and its export.
  std::vector<std::string> sessions(
      record.source_sessions.begin(),
      record.source_sessions.begin() +
          static_cast<std::ptrdiff_t>(std::min(record.source_sessions.size(), kMaxSolveSessions)));
  msg.source_sessions(std::move(sessions));
  msg.requested_by(record.requested_by);
  msg.created_us(record.created_us);
  msg.replaced_id(record.replaced_id.value_or(0));
  msg.metrics_json(record.metrics.dump());
  for (const auto& [kind, id] : record.inputs) {
    ResultInputMsg input;
    input.kind(ToWire(kind));
    input.result_id(id);
    msg.inputs().push_back(input);
  }
  msg.stale(record.stale);
  msg.solver_options_json(record.solver_options.dump());
  msg.lifecycle_actor(TruncateText(record.lifecycle_actor, kMaxWireMessageChars));
  return msg;
}

std::int64_t ResultIdFromWire(const ActivateRequest& request) {
  if (request.result_id() <= 0) {
    throw WireError("result_id", "must be > 0, got " + std::to_string(request.result_id()));
  }
  CheckName(request.actor(), "actor", /*allow_empty=*/true);
  CheckText(request.reason(), "reason", kMaxWireMessageChars);
  return request.result_id();
}

storage::ResultSlot SlotFromWire(const RollbackRequest& request) {
  CheckName(request.client_id(), "client_id");
  CheckName(request.actor(), "actor", /*allow_empty=*/true);
  CheckText(request.reason(), "reason", kMaxWireMessageChars);
  storage::ResultSlot slot;
  slot.kind = FromWire(request.kind(), "kind");
  slot.scope = FromWire(request.scope(), "scope");
  CheckName(request.workbench(), "workbench", /*allow_empty=*/true);
  CheckName(request.device(), "device", /*allow_empty=*/true);
  CheckName(request.user(), "user", /*allow_empty=*/true);
  CheckName(request.application(), "application", /*allow_empty=*/true);
  slot.workbench = request.workbench();
  slot.device = request.device();
  slot.user = request.user();
  slot.application = request.application();

  const bool device_scope = slot.scope == storage::Scope::kDevice;
  const bool needs_user =
      slot.scope == storage::Scope::kUser || slot.scope == storage::Scope::kUserApplication;
  const bool needs_application =
      slot.scope == storage::Scope::kApplication || slot.scope == storage::Scope::kUserApplication;
  const std::string scope_name = storage::ToString(slot.scope);
  auto require = [&](const std::string& value, bool needed, const char* field) {
    if (needed && value.empty()) {
      throw WireError(field, "required for scope '" + scope_name + "'");
    }
    if (!needed && !value.empty()) {
      throw WireError(field, "must be empty for scope '" + scope_name + "'");
    }
  };
  require(slot.workbench, device_scope, "workbench");
  require(slot.device, device_scope, "device");
  require(slot.user, needs_user, "user");
  require(slot.application, needs_application, "application");
  if (request.has_eye()) {
    if (slot.kind != storage::ResultKind::kView) {
      throw WireError("has_eye", std::string("an eye applies to view results only, not '") +
                                     storage::ToString(slot.kind) + "'");
    }
    slot.eye = FromWire(request.eye(), "eye");
  }
  return slot;
}

}  // namespace colocate::wire
