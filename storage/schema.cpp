#include "storage/schema.hpp"

#include <sqlite3.h>

#include <string>

#include "storage/errors.hpp"

namespace colocate::storage {
namespace {

// Version 1: the base schema. Times are integer microseconds since the Unix epoch (UTC);
// lengths millimetres, angles radians. Measurement tables are WITHOUT ROWID keyed by
// (session_id, seq): one b-tree per kind and a retransmitted sample maps to the same key.
constexpr const char* kSchemaV1 = R"sql(
PRAGMA application_id = 1131367535;

CREATE TABLE workbenches (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  created_us INTEGER NOT NULL
);

CREATE TABLE devices (
  id INTEGER PRIMARY KEY,
  workbench_id INTEGER NOT NULL REFERENCES workbenches (id),
  kind TEXT NOT NULL CHECK (kind IN ('phantom', 'tracker', 'screen')),
  name TEXT NOT NULL,
  created_us INTEGER NOT NULL,
  UNIQUE (workbench_id, name)
);

CREATE TABLE users (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  created_us INTEGER NOT NULL
);

CREATE TABLE applications (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  created_us INTEGER NOT NULL
);

CREATE TABLE sessions (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  kind TEXT NOT NULL CHECK (kind IN ('phantom-grid', 'tracker-link', 'pivot', 'touch',
                                     'eye-alignment', 'world', 'screen')),
  device_id INTEGER NOT NULL REFERENCES devices (id),
  user_id INTEGER REFERENCES users (id),
  application_id INTEGER REFERENCES applications (id),
  client TEXT NOT NULL,
  started_us INTEGER NOT NULL,
  ended_us INTEGER
);
CREATE INDEX sessions_by_user ON sessions (user_id);
CREATE INDEX sessions_by_application ON sessions (application_id);

CREATE TABLE phantom_grid_samples (
  session_id INTEGER NOT NULL REFERENCES sessions (id),
  seq INTEGER NOT NULL CHECK (seq >= 0),
  recorded_us INTEGER NOT NULL,
  grid INTEGER NOT NULL CHECK (grid >= 1),
  q_x_mm REAL NOT NULL, q_y_mm REAL NOT NULL, q_z_mm REAL NOT NULL,
  psi1_rad REAL NOT NULL, psi2_rad REAL NOT NULL, psi3_rad REAL NOT NULL,
  psi4_rad REAL NOT NULL, psi5_rad REAL NOT NULL, psi6_rad REAL NOT NULL,
  PRIMARY KEY (session_id, seq)
) WITHOUT ROWID;

CREATE TABLE tracker_link_samples (
  session_id INTEGER NOT NULL REFERENCES sessions (id),
  seq INTEGER NOT NULL CHECK (seq >= 0),
  recorded_us INTEGER NOT NULL,
  stylus_x_mm REAL NOT NULL, stylus_y_mm REAL NOT NULL, stylus_z_mm REAL NOT NULL,
  stylus_qw REAL NOT NULL, stylus_qx REAL NOT NULL, stylus_qy REAL NOT NULL,
  stylus_qz REAL NOT NULL,
  tracker_x_mm REAL NOT NULL, tracker_y_mm REAL NOT NULL, tracker_z_mm REAL NOT NULL,
  tracker_qw REAL NOT NULL, tracker_qx REAL NOT NULL, tracker_qy REAL NOT NULL,
  tracker_qz REAL NOT NULL,
  PRIMARY KEY (session_id, seq)
) WITHOUT ROWID;

CREATE TABLE pivot_poses (
  session_id INTEGER NOT NULL REFERENCES sessions (id),
  seq INTEGER NOT NULL CHECK (seq >= 0),
  recorded_us INTEGER NOT NULL,
  receiver_x_mm REAL NOT NULL, receiver_y_mm REAL NOT NULL, receiver_z_mm REAL NOT NULL,
  receiver_qw REAL NOT NULL, receiver_qx REAL NOT NULL, receiver_qy REAL NOT NULL,
  receiver_qz REAL NOT NULL,
  PRIMARY KEY (session_id, seq)
) WITHOUT ROWID;

CREATE TABLE touch_points (
  session_id INTEGER NOT NULL REFERENCES sessions (id),
  seq INTEGER NOT NULL CHECK (seq >= 0),
  recorded_us INTEGER NOT NULL,
  receiver_x_mm REAL NOT NULL, receiver_y_mm REAL NOT NULL, receiver_z_mm REAL NOT NULL,
  receiver_qw REAL NOT NULL, receiver_qx REAL NOT NULL, receiver_qy REAL NOT NULL,
  receiver_qz REAL NOT NULL,
  touched_x_mm REAL NOT NULL, touched_y_mm REAL NOT NULL, touched_z_mm REAL NOT NULL,
  PRIMARY KEY (session_id, seq)
) WITHOUT ROWID;

CREATE TABLE eye_alignments (
  session_id INTEGER NOT NULL REFERENCES sessions (id),
  seq INTEGER NOT NULL CHECK (seq >= 0),
  recorded_us INTEGER NOT NULL,
  eye TEXT NOT NULL CHECK (eye IN ('left', 'right')),
  head_x_mm REAL NOT NULL, head_y_mm REAL NOT NULL, head_z_mm REAL NOT NULL,
  head_qw REAL NOT NULL, head_qx REAL NOT NULL, head_qy REAL NOT NULL, head_qz REAL NOT NULL,
  marker_x_mm REAL NOT NULL, marker_y_mm REAL NOT NULL, marker_z_mm REAL NOT NULL,
  tip_x_mm REAL NOT NULL, tip_y_mm REAL NOT NULL, tip_z_mm REAL NOT NULL,
  PRIMARY KEY (session_id, seq)
) WITHOUT ROWID;

CREATE TABLE world_points (
  session_id INTEGER NOT NULL REFERENCES sessions (id),
  seq INTEGER NOT NULL CHECK (seq >= 0),
  recorded_us INTEGER NOT NULL,
  axes_are_points INTEGER NOT NULL CHECK (axes_are_points IN (0, 1)),
  left_handed INTEGER NOT NULL CHECK (left_handed IN (0, 1)),
  origin_x_mm REAL NOT NULL, origin_y_mm REAL NOT NULL, origin_z_mm REAL NOT NULL,
  x_axis_x REAL NOT NULL, x_axis_y REAL NOT NULL, x_axis_z REAL NOT NULL,
  y_axis_x REAL NOT NULL, y_axis_y REAL NOT NULL, y_axis_z REAL NOT NULL,
  PRIMARY KEY (session_id, seq)
) WITHOUT ROWID;

CREATE TABLE screen_points (
  session_id INTEGER NOT NULL REFERENCES sessions (id),
  seq INTEGER NOT NULL CHECK (seq >= 0),
  recorded_us INTEGER NOT NULL,
  point_index INTEGER NOT NULL CHECK (point_index >= 0),
  phantom_x_mm REAL NOT NULL, phantom_y_mm REAL NOT NULL, phantom_z_mm REAL NOT NULL,
  screen_x_mm REAL NOT NULL, screen_y_mm REAL NOT NULL,
  PRIMARY KEY (session_id, seq)
) WITHOUT ROWID;

CREATE TABLE results (
  id INTEGER PRIMARY KEY,
  kind TEXT NOT NULL CHECK (kind IN ('phantom', 'tracker', 'pivot', 'touch', 'view', 'world',
                                     'screen')),
  scope TEXT NOT NULL CHECK (scope IN ('device', 'user', 'application', 'user+application')),
  device_id INTEGER REFERENCES devices (id),
  user_id INTEGER REFERENCES users (id),
  application_id INTEGER REFERENCES applications (id),
  eye TEXT CHECK (eye IN ('left', 'right')),
  status TEXT NOT NULL CHECK (status IN ('candidate', 'active', 'retired')),
  estimate_json TEXT NOT NULL,
  uncertainty_json TEXT NOT NULL,
  metrics_json TEXT NOT NULL,
  solver_options_json TEXT NOT NULL,
  rms_mm REAL,
  sample_count INTEGER NOT NULL CHECK (sample_count >= 0),
  requested_by TEXT NOT NULL,
  created_us INTEGER NOT NULL,
  replaced_id INTEGER REFERENCES results (id),
  CHECK ((scope = 'device') = (device_id IS NOT NULL)),
  CHECK ((scope IN ('user', 'user+application')) = (user_id IS NOT NULL)),
  CHECK ((scope IN ('application', 'user+application')) = (application_id IS NOT NULL)),
  CHECK (eye IS NULL OR kind = 'view')
);
-- Exactly one active result per slot: the database refuses a second one.
CREATE UNIQUE INDEX results_one_active_per_slot ON results (
  kind, scope, ifnull(device_id, 0), ifnull(user_id, 0), ifnull(application_id, 0),
  ifnull(eye, '')) WHERE status = 'active';
CREATE INDEX results_by_user ON results (user_id, kind);
CREATE INDEX results_by_application ON results (application_id, kind);

CREATE TABLE result_sessions (
  result_id INTEGER NOT NULL REFERENCES results (id),
  session_id INTEGER NOT NULL REFERENCES sessions (id),
  PRIMARY KEY (result_id, session_id)
) WITHOUT ROWID;

CREATE TABLE audit_log (
  id INTEGER PRIMARY KEY,
  at_us INTEGER NOT NULL,
  actor TEXT NOT NULL,
  action TEXT NOT NULL CHECK (action IN ('store', 'activate', 'rollback', 'retire')),
  result_id INTEGER NOT NULL REFERENCES results (id),
  previous_result_id INTEGER REFERENCES results (id),
  reason TEXT NOT NULL
);

PRAGMA user_version = 1;
)sql";

// Version 2: why a result is a candidate or was retired (the server keeps a result that fails
// its validation thresholds as a candidate and says why), and indexes for time-range history
// queries and per-result audit lookups.
constexpr const char* kSchemaV2 = R"sql(
ALTER TABLE results ADD COLUMN status_reason TEXT NOT NULL DEFAULT '';
CREATE INDEX results_by_created ON results (created_us);
CREATE INDEX audit_by_result ON audit_log (result_id);
PRAGMA user_version = 2;
)sql";

// Version 3: the calibration chain. Provenance of each result (the upstream results it was
// computed with), and tracker-link samples in raw form (joint readings instead of a stylus pose).
constexpr const char* kSchemaV3 = R"sql(
CREATE TABLE result_inputs (
  result_id INTEGER NOT NULL REFERENCES results (id),
  input_kind TEXT NOT NULL,
  input_result_id INTEGER NOT NULL REFERENCES results (id),
  PRIMARY KEY (result_id, input_kind)
) WITHOUT ROWID;
CREATE INDEX result_inputs_by_input ON result_inputs (input_result_id);
ALTER TABLE tracker_link_samples ADD COLUMN has_joints INTEGER NOT NULL DEFAULT 0;
ALTER TABLE tracker_link_samples ADD COLUMN psi1_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE tracker_link_samples ADD COLUMN psi2_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE tracker_link_samples ADD COLUMN psi3_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE tracker_link_samples ADD COLUMN psi4_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE tracker_link_samples ADD COLUMN psi5_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE tracker_link_samples ADD COLUMN psi6_rad REAL NOT NULL DEFAULT 0;
PRAGMA user_version = 3;
)sql";

// Version 4: pivot, touch, eye-alignment and screen samples in raw form (tracker readings as
// reported, joint readings instead of Cartesian points), which the server chains through the active
// upstream results.
constexpr const char* kSchemaV4 = R"sql(
ALTER TABLE pivot_poses ADD COLUMN raw INTEGER NOT NULL DEFAULT 0;
ALTER TABLE touch_points ADD COLUMN raw INTEGER NOT NULL DEFAULT 0;
ALTER TABLE touch_points ADD COLUMN has_joints INTEGER NOT NULL DEFAULT 0;
ALTER TABLE touch_points ADD COLUMN psi1_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE touch_points ADD COLUMN psi2_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE touch_points ADD COLUMN psi3_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE touch_points ADD COLUMN psi4_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE touch_points ADD COLUMN psi5_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE touch_points ADD COLUMN psi6_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE eye_alignments ADD COLUMN raw INTEGER NOT NULL DEFAULT 0;
ALTER TABLE eye_alignments ADD COLUMN psi1_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE eye_alignments ADD COLUMN psi2_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE eye_alignments ADD COLUMN psi3_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE eye_alignments ADD COLUMN psi4_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE eye_alignments ADD COLUMN psi5_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE eye_alignments ADD COLUMN psi6_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE screen_points ADD COLUMN has_joints INTEGER NOT NULL DEFAULT 0;
ALTER TABLE screen_points ADD COLUMN psi1_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE screen_points ADD COLUMN psi2_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE screen_points ADD COLUMN psi3_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE screen_points ADD COLUMN psi4_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE screen_points ADD COLUMN psi5_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE screen_points ADD COLUMN psi6_rad REAL NOT NULL DEFAULT 0;
PRAGMA user_version = 4;
)sql";

// Version 5: world points in raw form (the three touched points as joint readings).
constexpr const char* kSchemaV5 = R"sql(
ALTER TABLE world_points ADD COLUMN has_joints INTEGER NOT NULL DEFAULT 0;
ALTER TABLE world_points ADD COLUMN origin_psi1_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE world_points ADD COLUMN origin_psi2_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE world_points ADD COLUMN origin_psi3_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE world_points ADD COLUMN origin_psi4_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE world_points ADD COLUMN origin_psi5_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE world_points ADD COLUMN origin_psi6_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE world_points ADD COLUMN x_psi1_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE world_points ADD COLUMN x_psi2_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE world_points ADD COLUMN x_psi3_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE world_points ADD COLUMN x_psi4_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE world_points ADD COLUMN x_psi5_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE world_points ADD COLUMN x_psi6_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE world_points ADD COLUMN y_psi1_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE world_points ADD COLUMN y_psi2_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE world_points ADD COLUMN y_psi3_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE world_points ADD COLUMN y_psi4_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE world_points ADD COLUMN y_psi5_rad REAL NOT NULL DEFAULT 0;
ALTER TABLE world_points ADD COLUMN y_psi6_rad REAL NOT NULL DEFAULT 0;
PRAGMA user_version = 5;
)sql";

// Version 6: projector linearisation as a stage (record kind projector-grid, result kind
// projector, device kind projector); the CHECKs of devices, sessions and results are widened
// by WidenKindChecksForProjector first. Screen points carry the screen's size as measured when
// recording (0 when not given).
constexpr const char* kSchemaV6 = R"sql(
CREATE TABLE projector_grid_points (
  session_id INTEGER NOT NULL REFERENCES sessions (id),
  seq INTEGER NOT NULL CHECK (seq >= 0),
  recorded_us INTEGER NOT NULL,
  measured_x_mm REAL NOT NULL, measured_y_mm REAL NOT NULL,
  ideal_x_mm REAL NOT NULL, ideal_y_mm REAL NOT NULL,
  PRIMARY KEY (session_id, seq)
) WITHOUT ROWID;
ALTER TABLE screen_points ADD COLUMN screen_width_mm REAL NOT NULL DEFAULT 0;
ALTER TABLE screen_points ADD COLUMN screen_height_mm REAL NOT NULL DEFAULT 0;
PRAGMA user_version = 6;
)sql";

// Version 7: the record of every state-changing request, written in the transaction of its
// change (at-most-once across restarts), and durable counters (the server's publication epoch).
constexpr const char* kSchemaV7 = R"sql(
CREATE TABLE request_log (
  requester TEXT NOT NULL,
  request_id INTEGER NOT NULL CHECK (request_id > 0),
  service TEXT NOT NULL CHECK (service IN ('solve', 'activate', 'rollback')),
  at_us INTEGER NOT NULL,
  result_ids_json TEXT NOT NULL,
  previous_result_id INTEGER,
  outcome_json TEXT NOT NULL,
  PRIMARY KEY (requester, request_id, service)
) WITHOUT ROWID;
CREATE INDEX request_log_by_time ON request_log (at_us);
CREATE TABLE counters (
  name TEXT PRIMARY KEY,
  value INTEGER NOT NULL
) WITHOUT ROWID;
PRAGMA user_version = 7;
)sql";

// Version 8: who last changed each result (the history names the actor of the newest audit entry
// that touched a result; an activation's or a rollback's entry names the result it retired as
// previous_result_id, so that column is looked up too).
constexpr const char* kSchemaV8 = R"sql(
CREATE INDEX audit_by_previous_result ON audit_log (previous_result_id);
PRAGMA user_version = 8;
)sql";

// SQLite cannot ALTER a CHECK constraint. Adding a name to an IN list only relaxes it (every
// stored row still satisfies it), the kind of change SQLite documents as safe to make by editing
// the table's text in sqlite_schema and bumping schema_version
// (https://sqlite.org/lang_altertable.html#otheralter); copying the tables instead would have to
// drop tables that others reference by foreign key. Runs inside the migration's transaction.
void WidenKindChecksForProjector(Connection& connection) {
  struct Edit {
    const char* table;
    const char* before;
    const char* after;
  };
  const Edit edits[] = {
      {"devices", "'screen'))", "'screen', 'projector'))"},
      {"sessions", "'screen'))", "'screen', 'projector-grid'))"},
      {"results", "'screen'))", "'screen', 'projector'))"},
  };
  const std::int64_t schema_version =
      connection.QueryInt("PRAGMA schema_version", "reading the schema cookie");
  // The connection is defensive (no writable schema) except for the length of this edit.
  struct DefensiveOff {
    sqlite3* db;
    explicit DefensiveOff(sqlite3* handle) : db(handle) {
      sqlite3_db_config(db, SQLITE_DBCONFIG_DEFENSIVE, 0, nullptr);
    }
    ~DefensiveOff() {
      sqlite3_exec(db, "PRAGMA writable_schema = OFF", nullptr, nullptr, nullptr);
      sqlite3_db_config(db, SQLITE_DBCONFIG_DEFENSIVE, 1, nullptr);
    }
  } defensive_off(connection.handle());
  connection.Execute("PRAGMA writable_schema = ON", "allowing the kind constraints to be widened");
  for (const Edit& edit : edits) {
    Statement update(connection,
                     "UPDATE sqlite_schema SET sql = replace(sql, ?1, ?2) "
                     "WHERE type = 'table' AND name = ?3 AND instr(sql, ?1) > 0");
    update.Bind(1, std::string_view(edit.before))
        .Bind(2, std::string_view(edit.after))
        .Bind(3, std::string_view(edit.table));
    update.Run();
    if (sqlite3_changes(connection.handle()) != 1) {
      throw StorageError(connection.path() + ": table " + edit.table +
                         ": its kind constraint is not the one schema version 5 defines; "
                         "refusing to edit it");
    }
  }
  const std::string bump = "PRAGMA schema_version = " + std::to_string(schema_version + 1);
  connection.Execute(bump.c_str(), "bumping the schema cookie");
}

}  // namespace

const std::vector<Migration>& Migrations() {
  static const std::vector<Migration> migrations = {
      {1, "base schema", kSchemaV1},
      {2, "result status reason, time and audit indexes", kSchemaV2},
      {3, "result provenance, raw tracker-link samples", kSchemaV3},
      {4, "raw pivot, touch, eye-alignment and screen samples", kSchemaV4},
      {5, "raw world points", kSchemaV5},
      {6, "projector linearisation stage", kSchemaV6, WidenKindChecksForProjector},
      {7, "request log (at-most-once across restarts), counters", kSchemaV7},
      {8, "audit index by the result a change retired", kSchemaV8},
  };
  return migrations;
}

int LatestSchemaVersion() { return static_cast<int>(Migrations().size()); }

int ReadSchemaVersion(Connection& connection) {
  // The first read of the header reports a non-database or corrupt file.
  const std::int64_t application_id =
      connection.QueryInt("PRAGMA application_id", "reading the application id");
  const std::int64_t version = connection.QueryInt("PRAGMA user_version", "reading the version");
  const std::int64_t objects =
      connection.QueryInt("SELECT count(*) FROM sqlite_schema", "reading the schema");
  if (application_id == 0 && version == 0 && objects == 0) return 0;
  if (application_id != kApplicationId) {
    throw StorageError(connection.path() + ": not a Colocate database (application_id " +
                       std::to_string(application_id) + ", " + std::to_string(objects) +
                       " schema objects); refusing to touch another program's file");
  }
  if (version > LatestSchemaVersion()) {
    throw StorageError(connection.path() + ": schema version " + std::to_string(version) +
                       " is newer than this program knows (" +
                       std::to_string(LatestSchemaVersion()) + "); use a newer Colocate");
  }
  if (version < 1) {
    throw StorageError(connection.path() + ": Colocate database without a schema version");
  }
  return static_cast<int>(version);
}

int Migrate(Connection& connection, int target_version) {
  if (target_version < 0) target_version = LatestSchemaVersion();
  if (target_version > LatestSchemaVersion()) {
    throw std::invalid_argument("target schema version " + std::to_string(target_version) +
                                " is unknown (latest " + std::to_string(LatestSchemaVersion()) +
                                ")");
  }
  const int before = ReadSchemaVersion(connection);
  for (const Migration& migration : Migrations()) {
    if (migration.version > target_version) break;
    Transaction transaction(connection, Transaction::Kind::kImmediate);
    // Re-read inside the write lock: another process may have migrated meanwhile.
    if (ReadSchemaVersion(connection) >= migration.version) continue;
    const std::string context = "applying migration " + std::to_string(migration.version) + " (" +
                                migration.description + ")";
    if (migration.prepare != nullptr) migration.prepare(connection);
    connection.Execute(migration.sql, context.c_str());
    if (connection.QueryInt("PRAGMA user_version", "checking the migration") != migration.version) {
      throw StorageError(connection.path() + ": " + context + " did not set the version");
    }
    transaction.Commit();
  }
  return before;
}

}  // namespace colocate::storage
