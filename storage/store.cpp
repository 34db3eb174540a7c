#include "storage/store.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <unordered_map>

#include "storage/errors.hpp"
#include "storage/measurement_rows.hpp"
#include "storage/names.hpp"
#include "storage/schema.hpp"
#include "storage/sqlite.hpp"

namespace colocate::storage {
namespace {

using detail::MeasurementRow;
using detail::TableOf;

// The resolved ids of a result slot.
struct SlotIds {
  std::string kind;
  std::string scope;
  std::optional<std::int64_t> device_id, user_id, application_id;
  std::optional<std::string> eye;
};

constexpr const char* kSelectActiveInSlot =
    "SELECT id FROM results WHERE status = 'active' AND kind = ?1 AND scope = ?2 "
    "AND ifnull(device_id, 0) = ifnull(?3, 0) AND ifnull(user_id, 0) = ifnull(?4, 0) "
    "AND ifnull(application_id, 0) = ifnull(?5, 0) AND ifnull(eye, '') = ifnull(?6, '')";

std::int64_t OrNow(std::int64_t now_us) { return now_us != 0 ? now_us : NowMicroseconds(); }

}  // namespace

std::int64_t NowMicroseconds() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

struct Store::Impl {
  Connection db;
  int version_before;  // set by Configure(), which runs before the statements are prepared
  Statement insert_workbench{db, "INSERT INTO workbenches (name, created_us) VALUES (?1, ?2)"};
  Statement select_workbench{db, "SELECT id FROM workbenches WHERE name = ?1"};
  Statement insert_device{
      db, "INSERT INTO devices (workbench_id, kind, name, created_us) VALUES (?1, ?2, ?3, ?4)"};
  Statement select_device{db, "SELECT id, kind FROM devices WHERE workbench_id = ?1 AND name = ?2"};
  Statement insert_user{db, "INSERT INTO users (name, created_us) VALUES (?1, ?2)"};
  Statement select_user{db, "SELECT id FROM users WHERE name = ?1"};
  Statement insert_application{db, "INSERT INTO applications (name, created_us) VALUES (?1, ?2)"};
  Statement select_application{db, "SELECT id FROM applications WHERE name = ?1"};
  Statement insert_session{
      db,
      "INSERT INTO sessions (name, kind, device_id, user_id, application_id, client, started_us)"
      " VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)"};
  Statement select_session{db,
                           "SELECT id, kind, device_id, user_id, application_id, client, "
                           "started_us FROM sessions WHERE name = ?1"};
  Statement select_session_kind{db, "SELECT kind FROM sessions WHERE id = ?1"};
  Statement end_session{db, "UPDATE sessions SET ended_us = ?2 WHERE id = ?1"};
  Statement insert_result{
      db,
      "INSERT INTO results (kind, scope, device_id, user_id, application_id, eye, status, "
      "estimate_json, uncertainty_json, metrics_json, solver_options_json, rms_mm, "
      "sample_count, requested_by, created_us, status_reason) VALUES "
      "(?1, ?2, ?3, ?4, ?5, ?6, 'candidate', ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15)"};
  Statement insert_result_session{
      db, "INSERT OR IGNORE INTO result_sessions (result_id, session_id) VALUES (?1, ?2)"};
  Statement select_result_slot{db,
                               "SELECT kind, scope, device_id, user_id, application_id, eye, "
                               "status, replaced_id FROM results WHERE id = ?1"};
  Statement select_active{db, kSelectActiveInSlot};
  Statement set_status{db, "UPDATE results SET status = ?2, status_reason = ?3 WHERE id = ?1"};
  Statement set_active{db,
                       "UPDATE results SET status = 'active', replaced_id = ?2, "
                       "status_reason = ?3 WHERE id = ?1"};
  Statement insert_audit{db,
                         "INSERT INTO audit_log (at_us, actor, action, result_id, "
                         "previous_result_id, reason) VALUES (?1, ?2, ?3, ?4, ?5, ?6)"};
  std::vector<std::unique_ptr<Statement>> insert_sample, select_sample;
  std::unordered_map<std::int64_t, MeasurementKind> session_kinds;

  Impl(const std::string& path, const StoreOptions& options)
      : db(path, options.create ? Connection::Mode::kReadWriteCreate : Connection::Mode::kReadWrite,
           options.busy_timeout_ms),
        version_before(Configure(db, options)) {
    for (int k = 0; k < kMeasurementKindCount; ++k) {
      const auto& table = TableOf(static_cast<MeasurementKind>(k));
      insert_sample.push_back(std::make_unique<Statement>(db, table.insert_sql));
      select_sample.push_back(std::make_unique<Statement>(db, table.select_one_sql));
    }
  }

  // Refuses foreign or too-new files before changing anything, then configures the connection
  // for durability and migrates.
  static int Configure(Connection& db, const StoreOptions& options) {
    const std::string& path = db.path();
    const int version = ReadSchemaVersion(db);
    {
      Statement wal(db, "PRAGMA journal_mode = WAL");
      if (!wal.Step() || wal.Text(0) != "wal") {
        throw StorageError(path + ": cannot switch to WAL journaling");
      }
    }
    db.Execute("PRAGMA synchronous = FULL", "setting synchronous=FULL");
    db.Execute("PRAGMA foreign_keys = ON", "enabling foreign keys");
    if (version < LatestSchemaVersion()) {
      if (!options.migrate && version > 0) {
        throw StorageError(path + ": schema version " + std::to_string(version) +
                           " is older than " + std::to_string(LatestSchemaVersion()) +
                           " and migration is off (run 'colocate db init')");
      }
      Migrate(db);
    }
    return version;
  }

  // Returns the id of `name` in a name registry table, inserting it when `create`.
  std::optional<std::int64_t> Lookup(Statement& select, Statement* insert, const std::string& name,
                                     std::int64_t now_us) {
    select.Reset();
    select.Bind(1, std::string_view(name));
    if (select.Step()) return select.Int(0);
    if (insert == nullptr) return std::nullopt;
    insert->Reset();
    insert->Bind(1, std::string_view(name)).Bind(2, OrNow(now_us)).Run();
    return db.LastInsertId();
  }

  std::int64_t UserId(const std::string& name, bool create, std::int64_t now_us = 0) {
    ValidateName(name, "user");
    const auto id = Lookup(select_user, create ? &insert_user : nullptr, name, now_us);
    if (!id) throw std::invalid_argument("user: unknown user '" + name + "'");
    return *id;
  }

  std::int64_t ApplicationId(const std::string& name, bool create, std::int64_t now_us = 0) {
    ValidateName(name, "application");
    const auto id =
        Lookup(select_application, create ? &insert_application : nullptr, name, now_us);
    if (!id) throw std::invalid_argument("application: unknown application '" + name + "'");
    return *id;
  }

  std::int64_t DeviceId(const std::string& workbench, const std::string& device) {
    ValidateName(workbench, "workbench");
    ValidateName(device, "device");
    const auto bench = Lookup(select_workbench, nullptr, workbench, 0);
    if (!bench) throw std::invalid_argument("workbench: unknown workbench '" + workbench + "'");
    select_device.Reset();
    select_device.Bind(1, *bench).Bind(2, std::string_view(device));
    if (!select_device.Step()) {
      throw std::invalid_argument("device: unknown device '" + device + "' on workbench '" +
                                  workbench + "'");
    }
    return select_device.Int(0);
  }

  SlotIds ResolveSlot(const ResultSlot& slot, bool create) {
    const bool device = slot.scope == Scope::kDevice;
    const bool user = slot.scope == Scope::kUser || slot.scope == Scope::kUserApplication;
    const bool app = slot.scope == Scope::kApplication || slot.scope == Scope::kUserApplication;
    const std::string scope = ToString(slot.scope);
    auto require = [&](bool wanted, const std::string& value, const char* field) {
      if (wanted && value.empty()) {
        throw std::invalid_argument(std::string("slot.") + field + ": required for scope " + scope);
      }
      if (!wanted && !value.empty()) {
        throw std::invalid_argument(std::string("slot.") + field + ": must be empty for scope " +
                                    scope);
      }
    };
    require(device, slot.workbench, "workbench");
    require(device, slot.device, "device");
    require(user, slot.user, "user");
    require(app, slot.application, "application");
    if (slot.eye && slot.kind != ResultKind::kView) {
      throw std::invalid_argument(std::string("slot.eye: only view results have an eye, not ") +
                                  ToString(slot.kind));
    }
    SlotIds ids{ToString(slot.kind), scope, std::nullopt, std::nullopt, std::nullopt, std::nullopt};
    if (device) ids.device_id = DeviceId(slot.workbench, slot.device);
    if (user) ids.user_id = UserId(slot.user, create);
    if (app) ids.application_id = ApplicationId(slot.application, create);
    if (slot.eye) ids.eye = ToString(*slot.eye);
    return ids;
  }

  std::optional<std::int64_t> ActiveInSlot(const SlotIds& ids) {
    select_active.Reset();
    select_active.Bind(1, std::string_view(ids.kind))
        .Bind(2, std::string_view(ids.scope))
        .Bind(3, ids.device_id)
        .Bind(4, ids.user_id)
        .Bind(5, ids.application_id)
        .Bind(6, ids.eye);
    if (select_active.Step()) return select_active.Int(0);
    return std::nullopt;
  }

  SlotIds SlotOfResult(std::int64_t result_id, std::string& status,
                       std::optional<std::int64_t>& replaced_id) {
    Statement& s = select_result_slot;
    s.Reset();
    s.Bind(1, result_id);
    if (!s.Step()) {
      throw std::invalid_argument("result: unknown result id " + std::to_string(result_id));
    }
    SlotIds ids{s.Text(0),        s.Text(1),        s.OptionalInt(2),
                s.OptionalInt(3), s.OptionalInt(4), s.OptionalText(5)};
    status = s.Text(6);
    replaced_id = s.OptionalInt(7);
    return ids;
  }

  void SetStatus(std::int64_t id, const char* status, const std::string& reason) {
    set_status.Reset();
    set_status.Bind(1, id).Bind(2, std::string_view(status)).Bind(3, std::string_view(reason));
    set_status.Run();
  }

  void Audit(const std::string& actor, const char* action, std::int64_t result_id,
             std::optional<std::int64_t> previous_id, const std::string& reason) {
    insert_audit.Reset();
    insert_audit.Bind(1, NowMicroseconds())
        .Bind(2, std::string_view(actor))
        .Bind(3, std::string_view(action))
        .Bind(4, result_id)
        .Bind(5, previous_id)
        .Bind(6, std::string_view(reason));
    insert_audit.Run();
  }

  // Activation inside an open transaction: retire the slot's active result, activate this one.
  void ActivateLocked(std::int64_t result_id, const std::string& actor, const std::string& reason) {
    std::string status;
    std::optional<std::int64_t> replaced;
    const SlotIds ids = SlotOfResult(result_id, status, replaced);
    if (status == "active") return;
    const auto previous = ActiveInSlot(ids);
    if (previous)
      SetStatus(*previous, "retired", "replaced by result " + std::to_string(result_id));
    set_active.Reset();
    set_active.Bind(1, result_id).Bind(2, previous).Bind(3, std::string_view(reason));
    set_active.Run();
    Audit(actor, "activate", result_id, previous, reason);
  }

  MeasurementKind SessionKind(std::int64_t session_id, std::size_t index) {
    if (const auto it = session_kinds.find(session_id); it != session_kinds.end()) {
      return it->second;
    }
    select_session_kind.Reset();
    select_session_kind.Bind(1, session_id);
    if (!select_session_kind.Step()) {
      throw std::invalid_argument("sample " + std::to_string(index) + ": unknown session id " +
                                  std::to_string(session_id));
    }
    const auto kind = ParseMeasurementKind(select_session_kind.Text(0), "sessions.kind");
    session_kinds.emplace(session_id, kind);
    return kind;
  }
};

Store::Store(const std::string& path, const StoreOptions& options)
    : impl_(std::make_unique<Impl>(path, options)) {}

Store::~Store() = default;

const std::string& Store::path() const { return impl_->db.path(); }

int Store::opened_schema_version() const { return impl_->version_before; }

std::int64_t Store::AddWorkbench(const std::string& name, std::int64_t now_us) {
  std::lock_guard lock(mutex_);
  ValidateName(name, "workbench");
  Transaction transaction(impl_->db, Transaction::Kind::kImmediate);
  const auto id = impl_->Lookup(impl_->select_workbench, &impl_->insert_workbench, name, now_us);
  transaction.Commit();
  return *id;
}

std::int64_t Store::AddDevice(const std::string& workbench, DeviceKind kind,
                              const std::string& name, std::int64_t now_us) {
  std::lock_guard lock(mutex_);
  ValidateName(workbench, "workbench");
  ValidateName(name, "device");
  Impl& m = *impl_;
  Transaction transaction(m.db, Transaction::Kind::kImmediate);
  const auto bench = m.Lookup(m.select_workbench, nullptr, workbench, 0);
  if (!bench) throw std::invalid_argument("workbench: unknown workbench '" + workbench + "'");
  m.select_device.Reset();
  m.select_device.Bind(1, *bench).Bind(2, std::string_view(name));
  if (m.select_device.Step()) {
    if (m.select_device.Text(1) != ToString(kind)) {
      throw std::invalid_argument("device '" + name + "': exists as a " + m.select_device.Text(1) +
                                  ", not a " + ToString(kind));
    }
    return m.select_device.Int(0);
  }
  m.insert_device.Reset();
  m.insert_device.Bind(1, *bench)
      .Bind(2, std::string_view(ToString(kind)))
      .Bind(3, std::string_view(name))
      .Bind(4, OrNow(now_us))
      .Run();
  const auto id = m.db.LastInsertId();
  transaction.Commit();
  return id;
}

std::int64_t Store::AddUser(const std::string& name, std::int64_t now_us) {
  std::lock_guard lock(mutex_);
  Transaction transaction(impl_->db, Transaction::Kind::kImmediate);
  const auto id = impl_->UserId(name, true, now_us);
  transaction.Commit();
  return id;
}

std::int64_t Store::AddApplication(const std::string& name, std::int64_t now_us) {
  std::lock_guard lock(mutex_);
  Transaction transaction(impl_->db, Transaction::Kind::kImmediate);
  const auto id = impl_->ApplicationId(name, true, now_us);
  transaction.Commit();
  return id;
}

std::int64_t Store::OpenSession(const SessionSpec& spec) {
  std::lock_guard lock(mutex_);
  ValidateName(spec.name, "session");
  ValidateName(spec.client, "session.client");
  Impl& m = *impl_;
  Transaction transaction(m.db, Transaction::Kind::kImmediate);
  const std::int64_t device_id = m.DeviceId(spec.workbench, spec.device);
  std::optional<std::int64_t> user_id, app_id;
  if (spec.user) user_id = m.UserId(*spec.user, true);
  if (spec.application) app_id = m.ApplicationId(*spec.application, true);
  m.select_session.Reset();
  m.select_session.Bind(1, std::string_view(spec.name));
  if (m.select_session.Step()) {
    const Statement& s = m.select_session;
    auto differs = [&](const char* field) {
      return std::invalid_argument("session '" + spec.name + "': exists with another " + field);
    };
    if (s.Text(1) != ToString(spec.kind)) throw differs("kind");
    if (s.Int(2) != device_id) throw differs("device");
    if (s.OptionalInt(3) != user_id) throw differs("user");
    if (s.OptionalInt(4) != app_id) throw differs("application");
    if (s.Text(5) != spec.client) throw differs("client");
    return s.Int(0);
  }
  m.insert_session.Reset();
  m.insert_session.Bind(1, std::string_view(spec.name))
      .Bind(2, std::string_view(ToString(spec.kind)))
      .Bind(3, device_id)
      .Bind(4, user_id)
      .Bind(5, app_id)
      .Bind(6, std::string_view(spec.client))
      .Bind(7, OrNow(spec.started_us))
      .Run();
  const auto id = m.db.LastInsertId();
  transaction.Commit();
  m.session_kinds.emplace(id, spec.kind);
  return id;
}

void Store::EndSession(std::int64_t session_id, std::int64_t ended_us) {
  std::lock_guard lock(mutex_);
  Transaction transaction(impl_->db, Transaction::Kind::kImmediate);
  impl_->end_session.Reset();
  impl_->end_session.Bind(1, session_id).Bind(2, OrNow(ended_us)).Run();
  if (impl_->db.Changes() != 1) {
    throw std::invalid_argument("session: unknown session id " + std::to_string(session_id));
  }
  transaction.Commit();
}

BatchReport Store::RecordBatch(const std::vector<Sample>& samples) {
  std::lock_guard lock(mutex_);
  Impl& m = *impl_;
  BatchReport report;
  if (samples.empty()) return report;
  std::vector<MeasurementRow> rows;
  rows.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    // Messages are built only on failure: this loop runs for every ingested sample.
    auto what = [i] { return "sample " + std::to_string(i); };
    if (s.seq < 0) throw std::invalid_argument(what() + ".seq: must be >= 0");
    const MeasurementKind kind = m.SessionKind(s.session_id, i);
    if (KindOf(s.data) != kind) {
      throw std::invalid_argument(what() + ": a " + ToString(KindOf(s.data)) +
                                  " measurement for a " + ToString(kind) + " session");
    }
    try {
      ValidateMeasurementFields(s.data);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(what() + "." + e.what());
    }
    rows.push_back(detail::ToRow(s.data));
  }
  report.outcomes.resize(samples.size());
  Transaction transaction(m.db, Transaction::Kind::kImmediate);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    const auto kind_index = static_cast<std::size_t>(KindOf(s.data));
    Statement& insert = *m.insert_sample[kind_index];
    insert.Reset();
    detail::BindRow(insert, s, rows[i]);
    insert.Run();
    if (m.db.Changes() == 1) {
      ++report.stored;
      continue;
    }
    Statement& select = *m.select_sample[kind_index];
    select.Reset();
    select.Bind(1, s.session_id).Bind(2, s.seq);
    if (!select.Step()) throw StorageError(m.db.path() + ": insert ignored but no row found");
    const MeasurementRow stored = detail::ReadRow(select, KindOf(s.data), 1);
    SampleOutcome& outcome = report.outcomes[i];
    if (select.Int(0) == s.recorded_us && stored == rows[i]) {
      outcome.status = SampleOutcome::Status::kDuplicate;
      ++report.duplicates;
    } else {
      outcome.status = SampleOutcome::Status::kConflict;
      outcome.message = "session " + std::to_string(s.session_id) + " seq " +
                        std::to_string(s.seq) + ": retransmitted with different contents (" +
                        (select.Int(0) != s.recorded_us
                             ? "recorded_us: stored " + std::to_string(select.Int(0)) +
                                   ", received " + std::to_string(s.recorded_us)
                             : detail::DescribeDifference(KindOf(s.data), stored, rows[i])) +
                        ")";
      ++report.conflicts;
    }
  }
  transaction.Commit();
  return report;
}

std::int64_t Store::StoreResult(const ResultRecord& r, const std::string& actor) {
  std::lock_guard lock(mutex_);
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
  const std::array<std::string, 4> json = {
      SerializeJson(r.estimate, "result.estimate"),
      SerializeJson(r.uncertainty, "result.uncertainty"),
      SerializeJson(r.metrics, "result.metrics"),
      SerializeJson(r.solver_options, "result.solver_options")};
  Impl& m = *impl_;
  Transaction transaction(m.db, Transaction::Kind::kImmediate);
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
      .Bind(15, std::string_view(r.status_reason));
  s.Run();
  const std::int64_t id = m.db.LastInsertId();
  for (const auto session_id : session_ids) {
    m.insert_result_session.Reset();
    m.insert_result_session.Bind(1, id).Bind(2, session_id).Run();
  }
  m.Audit(actor, "store", id, std::nullopt, r.status_reason);
  if (r.status == ResultStatus::kActive) m.ActivateLocked(id, actor, r.status_reason);
  transaction.Commit();
  return id;
}

void Store::Activate(std::int64_t result_id, const std::string& actor, const std::string& reason) {
  std::lock_guard lock(mutex_);
  ValidateName(actor, "actor");
  ValidateText(reason, "reason");
  Transaction transaction(impl_->db, Transaction::Kind::kImmediate);
  impl_->ActivateLocked(result_id, actor, reason);
  transaction.Commit();
}

std::int64_t Store::Rollback(const ResultSlot& slot, const std::string& actor,
                             const std::string& reason) {
  std::lock_guard lock(mutex_);
  ValidateName(actor, "actor");
  ValidateText(reason, "reason");
  Impl& m = *impl_;
  Transaction transaction(m.db, Transaction::Kind::kImmediate);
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
  transaction.Commit();
  return *replaced;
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
