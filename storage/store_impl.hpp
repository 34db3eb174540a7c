#pragma once

// Internal to storage/: the state of a Store (its connection and prepared statements) and the
// helpers its methods share. store.cpp holds registry, sessions and ingest; store_results.cpp
// the result lifecycle.
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <unordered_map>

#include "storage/errors.hpp"
#include "storage/measurement_rows.hpp"
#include "storage/names.hpp"
#include "storage/schema.hpp"
#include "storage/sqlite.hpp"
#include "storage/store.hpp"

namespace colocate::storage {
namespace detail {

// The resolved ids of a result slot.
struct SlotIds {
  std::string kind;
  std::string scope;
  std::optional<std::int64_t> device_id, user_id, application_id;
  std::optional<std::string> eye;
};

inline constexpr const char* kSelectActiveInSlot =
    "SELECT id FROM results WHERE status = 'active' AND kind = ?1 AND scope = ?2 "
    "AND ifnull(device_id, 0) = ifnull(?3, 0) AND ifnull(user_id, 0) = ifnull(?4, 0) "
    "AND ifnull(application_id, 0) = ifnull(?5, 0) AND ifnull(eye, '') = ifnull(?6, '')";

// The connection's journal mode and synchronous level, read back from SQLite.
inline Store::Durability ReadDurability(Connection& db) {
  Store::Durability out;
  Statement mode(db, "PRAGMA journal_mode");
  if (mode.Step()) out.journal_mode = mode.Text(0);
  const std::int64_t level = db.QueryInt("PRAGMA synchronous", "reading synchronous");
  out.synchronous = level == 0   ? "off"
                    : level == 1 ? "normal"
                    : level == 2 ? "full"
                    : level == 3 ? "extra"
                                 : "unknown (" + std::to_string(level) + ")";
  return out;
}

inline std::int64_t OrNow(std::int64_t now_us) { return now_us != 0 ? now_us : NowMicroseconds(); }

}  // namespace detail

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
  Statement count_applications{db, "SELECT COUNT(*) FROM applications"};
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
  Statement insert_result_input{
      db, "INSERT INTO result_inputs (result_id, input_kind, input_result_id) VALUES (?1, ?2, ?3)"};
  Statement select_result_input{db,
                                "SELECT r.kind, r.status, w.name FROM results r "
                                "LEFT JOIN devices d ON d.id = r.device_id "
                                "LEFT JOIN workbenches w ON w.id = d.workbench_id WHERE r.id = ?1"};
  Statement select_result_slot{db,
                               "SELECT kind, scope, device_id, user_id, application_id, eye, "
                               "status, replaced_id FROM results WHERE id = ?1"};
  Statement select_active{db, detail::kSelectActiveInSlot};
  Statement set_status{db, "UPDATE results SET status = ?2, status_reason = ?3 WHERE id = ?1"};
  Statement set_active{db,
                       "UPDATE results SET status = 'active', replaced_id = ?2, "
                       "status_reason = ?3 WHERE id = ?1"};
  Statement insert_audit{db,
                         "INSERT INTO audit_log (at_us, actor, action, result_id, "
                         "previous_result_id, reason) VALUES (?1, ?2, ?3, ?4, ?5, ?6)"};
  Statement insert_request{db,
                           "INSERT INTO request_log (requester, request_id, service, at_us, "
                           "result_ids_json, previous_result_id, outcome_json) VALUES "
                           "(?1, ?2, ?3, ?4, ?5, ?6, ?7)"};
  Statement select_request{
      db, "SELECT 1 FROM request_log WHERE requester = ?1 AND request_id = ?2 AND service = ?3"};
  Statement prune_requests{db, "DELETE FROM request_log WHERE at_us < ?1"};
  Statement bump_counter{db,
                         "INSERT INTO counters (name, value) VALUES (?1, 1) "
                         "ON CONFLICT (name) DO UPDATE SET value = value + 1 RETURNING value"};
  std::vector<std::unique_ptr<Statement>> insert_sample, select_sample;
  std::unordered_map<std::int64_t, MeasurementKind> session_kinds;

  Impl(const std::string& path, const StoreOptions& options)
      : db(path, options.create ? Connection::Mode::kReadWriteCreate : Connection::Mode::kReadWrite,
           options.busy_timeout_ms),
        version_before(Configure(db, options)) {
    for (int k = 0; k < kMeasurementKindCount; ++k) {
      const auto& table = detail::TableOf(static_cast<MeasurementKind>(k));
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
    // Read both back: nothing is acknowledged by a connection that would not fsync it.
    if (detail::ReadDurability(db).synchronous != "full") {
      throw StorageError(path + ": synchronous=FULL did not take effect");
    }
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
    insert->Bind(1, std::string_view(name)).Bind(2, detail::OrNow(now_us)).Run();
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
    if (create && !Lookup(select_application, nullptr, name, now_us)) {
      count_applications.Reset();
      count_applications.Step();
      if (static_cast<std::size_t>(count_applications.Int(0)) >= kMaxApplications) {
        throw std::invalid_argument("application '" + name + "': the database already holds " +
                                    std::to_string(kMaxApplications) +
                                    " applications, the most a profile can list");
      }
    }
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

  detail::SlotIds ResolveSlot(const ResultSlot& slot, bool create) {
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
    detail::SlotIds ids{ToString(slot.kind), scope,        std::nullopt,
                        std::nullopt,        std::nullopt, std::nullopt};
    if (device) ids.device_id = DeviceId(slot.workbench, slot.device);
    if (user) ids.user_id = UserId(slot.user, create);
    if (app) ids.application_id = ApplicationId(slot.application, create);
    if (slot.eye) ids.eye = ToString(*slot.eye);
    return ids;
  }

  std::optional<std::int64_t> ActiveInSlot(const detail::SlotIds& ids) {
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

  detail::SlotIds SlotOfResult(std::int64_t result_id, std::string& status,
                               std::optional<std::int64_t>& replaced_id) {
    Statement& s = select_result_slot;
    s.Reset();
    s.Bind(1, result_id);
    if (!s.Step()) {
      throw std::invalid_argument("result: unknown result id " + std::to_string(result_id));
    }
    detail::SlotIds ids{s.Text(0),        s.Text(1),        s.OptionalInt(2),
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

  // Inside an open transaction (store_results.cpp).
  std::int64_t InsertResult(const ResultRecord& r, const std::string& actor);

  // Refuses a request already recorded (before anything is changed): DuplicateRequestError.
  void RefuseRecordedRequest(const std::optional<RequestMark>& request) {
    if (!request) return;
    ValidateName(request->requester, "request.requester");
    if (request->request_id <= 0) throw std::invalid_argument("request.request_id: must be > 0");
    if (request->service != "solve" && request->service != "activate" &&
        request->service != "rollback") {
      throw std::invalid_argument("request.service: unknown service '" + request->service + "'");
    }
    if (!request->outcome.is_object()) {
      throw std::invalid_argument("request.outcome: must be a JSON object");
    }
    select_request.Reset();
    select_request.Bind(1, std::string_view(request->requester))
        .Bind(2, request->request_id)
        .Bind(3, std::string_view(request->service));
    if (select_request.Step()) {
      throw DuplicateRequestError("request " + std::to_string(request->request_id) + " of '" +
                                  request->requester + "' (" + request->service +
                                  ") was served already");
    }
  }

  // Records a request with what it did, inside the transaction of its change; forgets requests
  // older than kRequestRetentionUs.
  void RecordRequest(const std::optional<RequestMark>& request,
                     const std::vector<std::int64_t>& result_ids,
                     std::optional<std::int64_t> previous_result_id) {
    if (!request) return;
    const std::int64_t now_us = NowMicroseconds();
    prune_requests.Reset();
    prune_requests.Bind(1, now_us - kRequestRetentionUs).Run();
    const std::string ids = Json(result_ids).dump();
    const std::string outcome = SerializeJson(request->outcome, "request.outcome");
    insert_request.Reset();
    insert_request.Bind(1, std::string_view(request->requester))
        .Bind(2, request->request_id)
        .Bind(3, std::string_view(request->service))
        .Bind(4, now_us)
        .Bind(5, std::string_view(ids))
        .Bind(6, previous_result_id)
        .Bind(7, std::string_view(outcome));
    insert_request.Run();
  }

  // Activation inside an open transaction: retire the slot's active result, activate this one.
  // Returns the result it retired.
  std::optional<std::int64_t> ActivateLocked(std::int64_t result_id, const std::string& actor,
                                             const std::string& reason) {
    std::string status;
    std::optional<std::int64_t> replaced;
    const detail::SlotIds ids = SlotOfResult(result_id, status, replaced);
    if (status == "active") return replaced;  // nothing changes: the one it replaced back then
    const auto previous = ActiveInSlot(ids);
    if (previous)
      SetStatus(*previous, "retired", "replaced by result " + std::to_string(result_id));
    set_active.Reset();
    set_active.Bind(1, result_id).Bind(2, previous).Bind(3, std::string_view(reason));
    set_active.Run();
    Audit(actor, "activate", result_id, previous, reason);
    return previous;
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

}  // namespace colocate::storage
