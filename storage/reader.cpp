#include "storage/reader.hpp"

#include <map>
#include <set>
#include <stdexcept>

#include "storage/errors.hpp"
#include "storage/measurement_rows.hpp"
#include "storage/names.hpp"
#include "storage/schema.hpp"
#include "storage/sqlite.hpp"

namespace colocate::storage {
namespace {

// Columns 0..18 of every result query, read by ReadResult.
#define COLOCATE_RESULT_SELECT                                                                   \
  "SELECT r.id, r.kind, r.scope, w.name, d.name, u.name, a.name, r.eye, r.status, "              \
  "r.estimate_json, r.uncertainty_json, r.metrics_json, r.solver_options_json, r.rms_mm, "       \
  "r.sample_count, r.requested_by, r.created_us, r.status_reason, r.replaced_id FROM results r " \
  "LEFT JOIN devices d ON d.id = r.device_id "                                                   \
  "LEFT JOIN workbenches w ON w.id = d.workbench_id "                                            \
  "LEFT JOIN users u ON u.id = r.user_id LEFT JOIN applications a ON a.id = r.application_id "

#define COLOCATE_SESSION_SELECT                                                           \
  "SELECT s.id, s.name, s.kind, w.name, d.name, u.name, a.name, s.client, s.started_us, " \
  "s.ended_us FROM sessions s JOIN devices d ON d.id = s.device_id "                      \
  "JOIN workbenches w ON w.id = d.workbench_id LEFT JOIN users u ON u.id = s.user_id "    \
  "LEFT JOIN applications a ON a.id = s.application_id "

Json ParseStoredJson(const std::string& text, std::int64_t id, const char* column) {
  try {
    return Json::parse(text);
  } catch (const Json::exception& e) {
    throw StorageError("result " + std::to_string(id) + ": stored " + column +
                       " is not valid JSON (" + e.what() + ")");
  }
}

// Ends every statement a public method used, so a Reader outside a snapshot never keeps an
// implicit read transaction (and with it an old view of the data) open between calls.
struct Finish {
  Connection& db;
  ~Finish() { db.ResetStatements(); }
};

}  // namespace

struct Reader::Impl {
  Connection db;
  int version;
  Statement result_by_id{db, COLOCATE_RESULT_SELECT "WHERE r.id = ?1"};
  Statement request{db,
                    "SELECT at_us, result_ids_json, previous_result_id, outcome_json FROM "
                    "request_log WHERE requester = ?1 AND request_id = ?2 AND service = ?3"};
  Statement result_sessions{db,
                            "SELECT s.name, d.name FROM result_sessions rs JOIN sessions s ON "
                            "s.id = rs.session_id JOIN devices d ON d.id = s.device_id "
                            "WHERE rs.result_id = ?1 ORDER BY s.id"};
  Statement result_inputs{
      db, "SELECT input_kind, input_result_id FROM result_inputs WHERE result_id = ?1"};
  // Whether any upstream result, direct or through the inputs' own inputs, is no longer active:
  // a pivot computed with a tracker result that was itself computed with a replaced PHANToM is
  // stale too. Inputs are earlier stages (Store checks it), so the recursion ends.
  Statement result_stale{db,
                         "WITH RECURSIVE upstream(id) AS ("
                         "  SELECT input_result_id FROM result_inputs WHERE result_id = ?1"
                         "  UNION SELECT ri.input_result_id FROM result_inputs ri JOIN upstream u"
                         "  ON ri.result_id = u.id) "
                         "SELECT EXISTS (SELECT 1 FROM upstream u JOIN results r ON r.id = u.id "
                         "WHERE r.status != 'active')"};
  Statement history{db, COLOCATE_RESULT_SELECT
                    "WHERE (?1 IS NULL OR u.name = ?1) AND (?2 IS NULL OR a.name = ?2) "
                    "AND (?3 IS NULL OR d.name = ?3) AND (?4 IS NULL OR r.kind = ?4) "
                    "AND (?5 IS NULL OR r.status = ?5) AND (?6 IS NULL OR r.created_us >= ?6) "
                    "AND (?7 IS NULL OR r.created_us < ?7) AND (?8 IS NULL OR r.id < ?8) "
                    "ORDER BY r.id DESC LIMIT ?9"};
  Statement active_device{db, COLOCATE_RESULT_SELECT
                          "WHERE r.status = 'active' AND r.scope = 'device' AND w.name = ?1 "
                          "ORDER BY r.id DESC"};
  Statement profile{db, COLOCATE_RESULT_SELECT
                    "WHERE r.status = 'active' AND ("
                    "(r.scope = 'user+application' AND r.user_id = ?1 AND r.application_id = ?2)"
                    " OR (r.scope = 'user' AND r.user_id = ?1)"
                    " OR (r.scope = 'application' AND r.application_id = ?2)"
                    " OR (r.scope = 'device' AND (?3 IS NULL OR d.workbench_id = ?3)))"
                    " ORDER BY r.id"};
  // Every active result the profiles of workbench ?1 are made of (ComposeProfile's candidates).
  Statement profile_results{db, COLOCATE_RESULT_SELECT
                            "WHERE r.status = 'active' AND (r.scope != 'device' OR w.name = ?1)"
                            " ORDER BY r.id"};
  Statement user_application_pairs{
      db,
      "SELECT DISTINCT u.name, a.name FROM results r JOIN users u ON u.id = r.user_id "
      "JOIN applications a ON a.id = r.application_id WHERE r.scope = 'user+application' "
      "ORDER BY u.name, a.name"};
  Statement user_id{db, "SELECT id FROM users WHERE name = ?1"};
  Statement application_id{db, "SELECT id FROM applications WHERE name = ?1"};
  Statement workbench_id{db, "SELECT id FROM workbenches WHERE name = ?1"};
  Statement audit{db,
                  "SELECT id, at_us, actor, action, result_id, previous_result_id, reason FROM "
                  "audit_log WHERE (?1 IS NULL OR result_id = ?1 OR previous_result_id = ?1) "
                  "ORDER BY id DESC LIMIT ?2"};
  // The newest entry naming the result in either column: the greater of two max(id) lookups,
  // each answered from its index (audit_by_result, audit_by_previous_result) in O(log n), never
  // a scan of the log per listed result.
  Statement last_actor{db,
                       "SELECT actor FROM audit_log WHERE id = (SELECT max(id) FROM ("
                       "SELECT max(id) AS id FROM audit_log WHERE result_id = ?1 UNION ALL "
                       "SELECT max(id) FROM audit_log WHERE previous_result_id = ?1))"};
  Statement sessions{db, COLOCATE_SESSION_SELECT
                     "WHERE (?1 IS NULL OR u.name = ?1) AND (?2 IS NULL OR a.name = ?2) "
                     "AND (?3 IS NULL OR s.name = ?3) ORDER BY s.id"};
  Statement session_kind{db, "SELECT kind FROM sessions WHERE id = ?1"};
  Statement users{db, "SELECT name FROM users ORDER BY name"};
  Statement applications{db, "SELECT name FROM applications ORDER BY name"};
  Statement devices{db,
                    "SELECT w.name, d.name, d.kind FROM devices d JOIN workbenches w ON "
                    "w.id = d.workbench_id ORDER BY w.name, d.name"};
  std::vector<std::unique_ptr<Statement>> select_session_samples, count_samples, max_seq;
  Statement session_by_name{db, "SELECT id, kind FROM sessions WHERE name = ?1"};
  std::optional<Transaction> snapshot;

  Impl(const std::string& path, const ReaderOptions& options)
      : db(path, Connection::Mode::kReadOnly, options.busy_timeout_ms), version(CheckVersion(db)) {
    for (int k = 0; k < kMeasurementKindCount; ++k) {
      const auto& table = detail::TableOf(static_cast<MeasurementKind>(k));
      select_session_samples.push_back(std::make_unique<Statement>(db, table.select_session_sql));
      count_samples.push_back(std::make_unique<Statement>(db, table.count_sql));
      max_seq.push_back(std::make_unique<Statement>(db, table.max_seq_sql));
    }
  }

  static int CheckVersion(Connection& db) {
    const int version = ReadSchemaVersion(db);
    if (version < LatestSchemaVersion()) {
      throw StorageError(db.path() + ": schema version " + std::to_string(version) +
                         (version == 0 ? " (an empty database)" : "") +
                         ", this program reads version " + std::to_string(LatestSchemaVersion()) +
                         "; run 'colocate db init'");
    }
    return version;
  }

  std::optional<std::int64_t> IdOf(Statement& select, const std::string& name) {
    select.Reset();
    select.Bind(1, std::string_view(name));
    if (select.Step()) return select.Int(0);
    return std::nullopt;
  }

  ResultRecord ReadResult(Statement& s) {
    ResultRecord r;
    r.id = s.Int(0);
    r.slot.kind = ParseResultKind(s.Text(1), "results.kind");
    r.slot.scope = ParseScope(s.Text(2), "results.scope");
    r.slot.workbench = s.Text(3);
    r.slot.device = s.Text(4);
    r.slot.user = s.Text(5);
    r.slot.application = s.Text(6);
    if (!s.IsNull(7)) r.slot.eye = ParseEye(s.Text(7), "results.eye");
    r.status = ParseResultStatus(s.Text(8), "results.status");
    r.estimate = ParseStoredJson(s.Text(9), r.id, "estimate_json");
    r.uncertainty = ParseStoredJson(s.Text(10), r.id, "uncertainty_json");
    r.metrics = ParseStoredJson(s.Text(11), r.id, "metrics_json");
    r.solver_options = ParseStoredJson(s.Text(12), r.id, "solver_options_json");
    if (!s.IsNull(13)) r.rms_mm = s.Real(13);
    r.sample_count = s.Int(14);
    r.requested_by = s.Text(15);
    r.created_us = s.Int(16);
    r.status_reason = s.Text(17);
    r.replaced_id = s.OptionalInt(18);
    return r;
  }

  // Reads every row of a result query, then fills in the source sessions (and a hotspot's tool,
  // the device they were recorded with), the inputs and whether any input is no longer active
  // (stale).
  std::vector<ResultRecord> ReadResults(Statement& s) {
    std::vector<ResultRecord> results;
    while (s.Step()) results.push_back(ReadResult(s));
    for (auto& r : results) {
      result_sessions.Reset();
      result_sessions.Bind(1, r.id);
      std::set<std::string> session_devices;
      while (result_sessions.Step()) {
        r.source_sessions.push_back(result_sessions.Text(0));
        session_devices.insert(result_sessions.Text(1));
      }
      const bool hotspot = r.slot.kind == ResultKind::kPivot || r.slot.kind == ResultKind::kTouch;
      if (hotspot && session_devices.size() == 1) r.tool = *session_devices.begin();
      result_inputs.Reset();
      result_inputs.Bind(1, r.id);
      while (result_inputs.Step()) {
        r.inputs[ParseResultKind(result_inputs.Text(0), "result_inputs.input_kind")] =
            result_inputs.Int(1);
      }
      if (r.inputs.empty()) continue;
      result_stale.Reset();
      result_stale.Bind(1, r.id);
      r.stale = result_stale.Step() && result_stale.Int(0) != 0;
    }
    return results;
  }

  // Fills in each result's lifecycle_actor (History and GetResult only: the profile queries,
  // which compose every user's profile, need no audit lookups).
  void FillLifecycleActors(std::vector<ResultRecord>& results) {
    for (auto& r : results) {
      last_actor.Reset();
      last_actor.Bind(1, r.id);
      if (last_actor.Step()) r.lifecycle_actor = last_actor.Text(0);
    }
  }

  std::vector<SessionInfo> ReadSessions(Statement& s) {
    std::vector<SessionInfo> out;
    while (s.Step()) {
      SessionInfo info;
      info.id = s.Int(0);
      info.spec.name = s.Text(1);
      info.spec.kind = ParseMeasurementKind(s.Text(2), "sessions.kind");
      info.spec.workbench = s.Text(3);
      info.spec.device = s.Text(4);
      info.spec.user = s.OptionalText(5);
      info.spec.application = s.OptionalText(6);
      info.spec.client = s.Text(7);
      info.spec.started_us = s.Int(8);
      info.ended_us = s.OptionalInt(9);
      out.push_back(std::move(info));
    }
    for (auto& info : out) {
      Statement& count = *count_samples[static_cast<std::size_t>(info.spec.kind)];
      count.Reset();
      count.Bind(1, info.id);
      if (count.Step()) {
        info.sample_count = count.Int(0);
        info.max_seq = count.OptionalInt(1);
      }
    }
    return out;
  }
};

Reader::Reader(const std::string& path, const ReaderOptions& options)
    : impl_(std::make_unique<Impl>(path, options)) {}

Reader::~Reader() = default;

int Reader::schema_version() const { return impl_->version; }

std::int64_t Reader::vm_steps() const { return impl_->db.VmSteps(); }

void Reader::BeginSnapshot() {
  if (impl_->snapshot) throw std::logic_error("Reader::BeginSnapshot: a snapshot is open");
  impl_->snapshot.emplace(impl_->db, Transaction::Kind::kDeferred);
  // The snapshot starts with the first read.
  impl_->db.QueryInt("SELECT count(*) FROM users", "starting a snapshot");
}

void Reader::EndSnapshot() {
  if (!impl_->snapshot) return;
  impl_->snapshot->Commit();
  impl_->snapshot.reset();
}

Profile Reader::ActiveProfile(const ProfileQuery& query) {
  const Finish finish{impl_->db};
  Impl& m = *impl_;
  ValidateName(query.user, "profile.user");
  const auto user = m.IdOf(m.user_id, query.user);
  if (!user) throw std::invalid_argument("profile.user: unknown user '" + query.user + "'");
  std::optional<std::int64_t> application, workbench;
  if (query.application) {
    ValidateName(*query.application, "profile.application");
    application = m.IdOf(m.application_id, *query.application);  // unknown: no app results
  }
  if (query.workbench) {
    ValidateName(*query.workbench, "profile.workbench");
    workbench = m.IdOf(m.workbench_id, *query.workbench);
    if (!workbench) {
      throw std::invalid_argument("profile.workbench: unknown workbench '" + *query.workbench +
                                  "'");
    }
  }
  m.profile.Reset();
  m.profile.Bind(1, *user).Bind(2, application).Bind(3, workbench);
  const std::vector<ResultRecord> active = m.ReadResults(m.profile);
  std::vector<const ResultRecord*> candidates;
  for (const ResultRecord& r : active) candidates.push_back(&r);
  return ComposeProfile(query.user, query.application, candidates);
}

std::vector<ResultRecord> Reader::ActiveProfileResults(const std::string& workbench) {
  const Finish finish{impl_->db};
  ValidateName(workbench, "workbench");
  impl_->profile_results.Reset();
  impl_->profile_results.Bind(1, std::string_view(workbench));
  return impl_->ReadResults(impl_->profile_results);
}

std::vector<std::pair<std::string, std::string>> Reader::UserApplicationPairs() {
  const Finish finish{impl_->db};
  Statement& s = impl_->user_application_pairs;
  s.Reset();
  std::vector<std::pair<std::string, std::string>> pairs;
  while (s.Step()) pairs.emplace_back(s.Text(0), s.Text(1));
  return pairs;
}

HistoryPage Reader::History(const HistoryFilter& f) {
  const Finish finish{impl_->db};
  if (f.limit < 1 || f.limit > 10000) {
    throw std::invalid_argument("history.limit: " + std::to_string(f.limit) +
                                " is outside 1..10000");
  }
  if (f.from_us && f.to_us && *f.from_us > *f.to_us) {
    throw std::invalid_argument("history: from_us is after to_us");
  }
  Statement& s = impl_->history;
  s.Reset();
  s.Bind(1, f.user).Bind(2, f.application).Bind(3, f.device);
  if (f.kind) s.Bind(4, std::string_view(ToString(*f.kind)));
  if (f.status) s.Bind(5, std::string_view(ToString(*f.status)));
  s.Bind(6, f.from_us).Bind(7, f.to_us).Bind(8, f.before_id);
  s.Bind(9, static_cast<std::int64_t>(f.limit) + 1);
  HistoryPage page;
  page.results = impl_->ReadResults(s);
  if (page.results.size() > static_cast<std::size_t>(f.limit)) {
    page.results.resize(static_cast<std::size_t>(f.limit));
    page.next_before_id = page.results.back().id;
  }
  impl_->FillLifecycleActors(page.results);
  return page;
}

std::vector<ResultRecord> Reader::ActiveDeviceResults(const std::string& workbench) {
  const Finish finish{impl_->db};
  Statement& s = impl_->active_device;
  s.Reset();
  s.Bind(1, std::string_view(workbench));
  return impl_->ReadResults(s);
}

std::optional<ResultRecord> Reader::GetResult(std::int64_t id) {
  const Finish finish{impl_->db};
  Statement& s = impl_->result_by_id;
  s.Reset();
  s.Bind(1, id);
  auto results = impl_->ReadResults(s);
  if (results.empty()) return std::nullopt;
  impl_->FillLifecycleActors(results);
  return std::move(results.front());
}

std::vector<AuditEntry> Reader::AuditLog(std::optional<std::int64_t> result_id, int limit) {
  const Finish finish{impl_->db};
  Statement& s = impl_->audit;
  s.Reset();
  s.Bind(1, result_id).Bind(2, static_cast<std::int64_t>(limit));
  std::vector<AuditEntry> out;
  while (s.Step()) {
    out.push_back(AuditEntry{s.Int(0), s.Int(1), s.Text(2), s.Text(3), s.Int(4), s.OptionalInt(5),
                             s.Text(6)});
  }
  return out;
}

std::optional<RequestRecord> Reader::FindRequest(const std::string& requester,
                                                 std::int64_t request_id,
                                                 const std::string& service) {
  const Finish finish{impl_->db};
  Statement& s = impl_->request;
  s.Reset();
  s.Bind(1, std::string_view(requester)).Bind(2, request_id).Bind(3, std::string_view(service));
  if (!s.Step()) return std::nullopt;
  RequestRecord record;
  record.mark.requester = requester;
  record.mark.request_id = request_id;
  record.mark.service = service;
  record.at_us = s.Int(0);
  const std::string where = "request " + std::to_string(request_id) + " of '" + requester + "'";
  try {
    for (const Json& id : Json::parse(s.Text(1)))
      record.result_ids.push_back(id.get<std::int64_t>());
    record.mark.outcome = Json::parse(s.Text(3));
  } catch (const Json::exception& e) {
    throw StorageError(impl_->db.path() + ": " + where + ": stored record is not valid (" +
                       e.what() + ")");
  }
  record.previous_result_id = s.OptionalInt(2);
  return record;
}

std::optional<std::int64_t> Reader::MaxSeq(const std::string& session) {
  const Finish finish{impl_->db};
  Statement& s = impl_->session_by_name;
  s.Reset();
  s.Bind(1, std::string_view(session));
  if (!s.Step()) return std::nullopt;
  const std::int64_t id = s.Int(0);
  const MeasurementKind kind = ParseMeasurementKind(s.Text(1), "sessions.kind");
  Statement& max = *impl_->max_seq[static_cast<std::size_t>(kind)];
  max.Reset();
  max.Bind(1, id);
  return max.Step() ? max.OptionalInt(0) : std::nullopt;
}

std::optional<SessionInfo> Reader::FindSession(const std::string& name) {
  const Finish finish{impl_->db};
  Statement& s = impl_->sessions;
  s.Reset();
  s.BindNull(1).BindNull(2).Bind(3, std::string_view(name));
  auto sessions = impl_->ReadSessions(s);
  if (sessions.empty()) return std::nullopt;
  return std::move(sessions.front());
}

std::vector<SessionInfo> Reader::Sessions(const std::optional<std::string>& user,
                                          const std::optional<std::string>& application) {
  const Finish finish{impl_->db};
  Statement& s = impl_->sessions;
  s.Reset();
  s.Bind(1, user).Bind(2, application).BindNull(3);
  return impl_->ReadSessions(s);
}

std::vector<Sample> Reader::SessionSamples(std::int64_t session_id) {
  const Finish finish{impl_->db};
  std::optional<MeasurementKind> kind;
  impl_->session_kind.Reset();
  impl_->session_kind.Bind(1, session_id);
  if (impl_->session_kind.Step()) {
    kind = ParseMeasurementKind(impl_->session_kind.Text(0), "sessions.kind");
  }
  if (!kind) {
    throw std::invalid_argument("session: unknown session id " + std::to_string(session_id));
  }
  Statement& s = *impl_->select_session_samples[static_cast<std::size_t>(*kind)];
  s.Reset();
  s.Bind(1, session_id);
  std::vector<Sample> out;
  while (s.Step()) {
    out.push_back(Sample{session_id, s.Int(0), s.Int(1),
                         detail::FromRow(*kind, detail::ReadRow(s, *kind, 2))});
  }
  return out;
}

std::vector<std::string> Reader::Users() {
  const Finish finish{impl_->db};
  Statement& s = impl_->users;
  s.Reset();
  std::vector<std::string> out;
  while (s.Step()) out.push_back(s.Text(0));
  return out;
}

std::vector<std::string> Reader::Applications() {
  const Finish finish{impl_->db};
  Statement& s = impl_->applications;
  s.Reset();
  std::vector<std::string> out;
  while (s.Step()) out.push_back(s.Text(0));
  return out;
}

std::vector<DeviceInfo> Reader::Devices() {
  const Finish finish{impl_->db};
  Statement& s = impl_->devices;
  s.Reset();
  std::vector<DeviceInfo> out;
  while (s.Step()) {
    out.push_back(DeviceInfo{s.Text(0), s.Text(1), ParseDeviceKind(s.Text(2), "devices.kind")});
  }
  return out;
}

}  // namespace colocate::storage
