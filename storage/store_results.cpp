// The result lifecycle of a Store: store, activate, roll back, retire; every change audited.
#include "storage/store.hpp"
#include "storage/store_impl.hpp"

namespace colocate::storage {

using detail::OrNow;
using detail::SlotIds;

namespace {

// The checks of a result that need no database, made before any transaction.
void ValidateResult(const ResultRecord& r, const std::string& actor) {
  ValidateName(actor, "actor");
  ValidateName(r.requested_by, "result.requested_by");
  ValidateText(r.status_reason, "result.status_reason");
  if (r.status == ResultStatus::kRetired) {
    throw std::invalid_argument("result.status: a new result is a candidate or active");
  }
  if (r.sample_count < 0) throw std::invalid_argument("result.sample_count: must be >= 0");
  if (r.rms_mm && !(std::isfinite(*r.rms_mm) && *r.rms_mm >= 0.0)) {
    throw std::invalid_argument("result.rms_mm: must be finite and >= 0");
  }
}

}  // namespace

// Inside an open transaction: the result, its sessions and inputs, audited, activated when asked.
std::int64_t Store::Impl::InsertResult(const ResultRecord& r, const std::string& actor) {
  const std::array<std::string, 4> json = {
      SerializeJson(r.estimate, "result.estimate"),
      SerializeJson(r.uncertainty, "result.uncertainty"),
      SerializeJson(r.metrics, "result.metrics"),
      SerializeJson(r.solver_options, "result.solver_options")};
  Impl& m = *this;
  const SlotIds ids = m.ResolveSlot(r.slot, /*create=*/true);
  std::vector<std::int64_t> session_ids;
  for (const auto& name : r.source_sessions) {
    ValidateName(name, "result.source_sessions");
    m.select_session.Reset();
    m.select_session.Bind(1, std::string_view(name));
    if (!m.select_session.Step()) {
      throw std::invalid_argument("result.source_sessions: unknown session '" + name + "'");
    }
    session_ids.push_back(m.select_session.Int(0));
  }
  // Provenance: every input exists, is of its kind, comes earlier in the chain, belongs to the
  // result's workbench; one superseded while the result was solved keeps it a candidate.
  bool activate = r.status == ResultStatus::kActive;
  std::string status_reason = r.status_reason;
  for (const auto& [kind, input_id] : r.inputs) {
    m.select_result_input.Reset();
    m.select_result_input.Bind(1, input_id);
    const std::string where = "result.inputs." + std::string(ToString(kind));
    if (!m.select_result_input.Step()) {
      throw std::invalid_argument(where + ": no result " + std::to_string(input_id));
    }
    const std::string input_kind = m.select_result_input.Text(0);
    if (input_kind != ToString(kind)) {
      throw std::invalid_argument(where + ": result " + std::to_string(input_id) + " is a " +
                                  input_kind + " result");
    }
    if (ChainOrder(kind) >= ChainOrder(r.slot.kind)) {
      throw std::invalid_argument(where + ": a " + std::string(ToString(r.slot.kind)) +
                                  " result cannot be computed from a " + input_kind + " result");
    }
    const std::optional<std::string> input_workbench = m.select_result_input.OptionalText(2);
    if (input_workbench && !r.slot.workbench.empty() && *input_workbench != r.slot.workbench) {
      throw std::invalid_argument(where + ": result " + std::to_string(input_id) +
                                  " belongs to workbench '" + *input_workbench + "', not '" +
                                  r.slot.workbench + "'");
    }
    if (activate && m.select_result_input.Text(1) != "active") {
      activate = false;
      status_reason = "input " + input_kind + " result " + std::to_string(input_id) +
                      " is no longer active (superseded while this result was solved)";
    }
  }
  Statement& s = m.insert_result;
  s.Reset();
  s.Bind(1, std::string_view(ids.kind))
      .Bind(2, std::string_view(ids.scope))
      .Bind(3, ids.device_id)
      .Bind(4, ids.user_id)
      .Bind(5, ids.application_id)
      .Bind(6, ids.eye);
  for (int i = 0; i < 4; ++i) s.Bind(7 + i, std::string_view(json[i]));
  if (r.rms_mm) {
    s.Bind(11, *r.rms_mm);
  } else {
    s.BindNull(11);
  }
  s.Bind(12, r.sample_count)
      .Bind(13, std::string_view(r.requested_by))
      .Bind(14, OrNow(r.created_us))
      .Bind(15, std::string_view(status_reason));
  s.Run();
  const std::int64_t id = m.db.LastInsertId();
  for (const auto session_id : session_ids) {
    m.insert_result_session.Reset();
    m.insert_result_session.Bind(1, id).Bind(2, session_id).Run();
  }
  for (const auto& [kind, input_id] : r.inputs) {
    m.insert_result_input.Reset();
    m.insert_result_input.Bind(1, id).Bind(2, std::string_view(ToString(kind))).Bind(3, input_id);
    m.insert_result_input.Run();
  }
  m.Audit(actor, "store", id, std::nullopt, status_reason);
  if (activate) m.ActivateLocked(id, actor, status_reason);
  return id;
}

std::int64_t Store::StoreResult(const ResultRecord& r, const std::string& actor) {
  return StoreResults({r}, actor).front();
}

std::vector<std::int64_t> Store::StoreResults(const std::vector<ResultRecord>& results,
                                              const std::string& actor,
                                              const std::optional<RequestMark>& request) {
  std::lock_guard lock(mutex_);
  if (results.empty()) throw std::invalid_argument("results: nothing to store");
  for (const ResultRecord& r : results) ValidateResult(r, actor);
  Impl& m = *impl_;
  Transaction transaction(m.db, Transaction::Kind::kImmediate);
  m.RefuseRecordedRequest(request);
  std::vector<std::int64_t> ids;
  for (const ResultRecord& r : results) ids.push_back(m.InsertResult(r, actor));
  m.RecordRequest(request, ids, std::nullopt);
  transaction.Commit();
  return ids;
}

std::optional<std::int64_t> Store::Activate(std::int64_t result_id, const std::string& actor,
                                            const std::string& reason,
                                            const std::optional<RequestMark>& request) {
  std::lock_guard lock(mutex_);
  ValidateName(actor, "actor");
  ValidateText(reason, "reason");
  Transaction transaction(impl_->db, Transaction::Kind::kImmediate);
  impl_->RefuseRecordedRequest(request);
  const std::optional<std::int64_t> previous = impl_->ActivateLocked(result_id, actor, reason);
  impl_->RecordRequest(request, {result_id}, previous);
  transaction.Commit();
  return previous;
}

std::int64_t Store::Rollback(const ResultSlot& slot, const std::string& actor,
                             const std::string& reason, const std::optional<RequestMark>& request) {
  std::lock_guard lock(mutex_);
  ValidateName(actor, "actor");
  ValidateText(reason, "reason");
  Impl& m = *impl_;
  Transaction transaction(m.db, Transaction::Kind::kImmediate);
  m.RefuseRecordedRequest(request);
  const SlotIds ids = m.ResolveSlot(slot, /*create=*/false);
  const auto active = m.ActiveInSlot(ids);
  if (!active) {
    throw std::invalid_argument(std::string("rollback: no active ") + ToString(slot.kind) +
                                " result for this " + ToString(slot.scope) + " slot");
  }
  std::string status;
  std::optional<std::int64_t> replaced;
  m.SlotOfResult(*active, status, replaced);
  if (!replaced) {
    throw std::invalid_argument("rollback: active result " + std::to_string(*active) +
                                " replaced no earlier result; retire it instead");
  }
  m.SetStatus(*active, "retired", "rolled back: " + reason);
  m.SetStatus(*replaced, "active", "restored by rollback: " + reason);
  m.Audit(actor, "rollback", *replaced, *active, reason);
  m.RecordRequest(request, {*replaced}, *active);
  transaction.Commit();
  return *replaced;
}

std::int64_t Store::NextCounter(const std::string& name) {
  std::lock_guard lock(mutex_);
  ValidateName(name, "counter");
  Impl& m = *impl_;
  Transaction transaction(m.db, Transaction::Kind::kImmediate);
  m.bump_counter.Reset();
  m.bump_counter.Bind(1, std::string_view(name));
  if (!m.bump_counter.Step()) throw StorageError(m.db.path() + ": counter '" + name + "' not set");
  const std::int64_t value = m.bump_counter.Int(0);
  m.bump_counter.Reset();
  transaction.Commit();
  return value;
}

void Store::Retire(std::int64_t result_id, const std::string& actor, const std::string& reason) {
  std::lock_guard lock(mutex_);
  ValidateName(actor, "actor");
  ValidateText(reason, "reason");
  Impl& m = *impl_;
  Transaction transaction(m.db, Transaction::Kind::kImmediate);
  std::string status;
  std::optional<std::int64_t> replaced;
  m.SlotOfResult(result_id, status, replaced);
  if (status == "retired") return;
  m.SetStatus(result_id, "retired", reason);
  m.Audit(actor, "retire", result_id, std::nullopt, reason);
  transaction.Commit();
}

}  // namespace colocate::storage
