// Migrations and file classification: fresh files, a version-1 upgrade, refusal of newer,
// foreign, non-SQLite and corrupt files.
#include "storage/schema.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <fstream>

#include "storage/errors.hpp"
#include "storage/maintenance.hpp"
#include "storage/reader.hpp"
#include "storage/store.hpp"
#include "tests/storage/storage_test_support.hpp"

namespace colocate::storage {
namespace {

using testing::TempDir;

// Runs SQL on a file through the plain C API, as another program would.
void RawExecute(const std::string& path, const char* sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &error);
  EXPECT_EQ(rc, SQLITE_OK) << (error ? error : "");
  sqlite3_free(error);
  sqlite3_close(db);
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const StorageError& e) {
    return e.what();
  }
  return "no StorageError";
}

TEST(SchemaTest, MigrationsAreNumberedConsecutivelyFromOne) {
  const auto& migrations = Migrations();
  ASSERT_GE(migrations.size(), 2u);
  for (std::size_t i = 0; i < migrations.size(); ++i) {
    EXPECT_EQ(migrations[i].version, static_cast<int>(i + 1));
  }
  EXPECT_EQ(LatestSchemaVersion(), static_cast<int>(migrations.size()));
}

TEST(SchemaTest, AFreshFileGetsTheLatestSchemaWalAndOurMark) {
  TempDir dir;
  const std::string path = dir.File("fresh.db");
  { Store store(path); }
  const CheckReport report = CheckDatabase(path);
  EXPECT_EQ(report.schema_version, LatestSchemaVersion());
  EXPECT_FALSE(report.needs_migration);
  EXPECT_EQ(report.journal_mode, "wal");
  EXPECT_TRUE(report.ok());
  Connection db(path, Connection::Mode::kReadOnly, 1000);
  EXPECT_EQ(db.QueryInt("PRAGMA application_id", "test"), kApplicationId);
}

TEST(SchemaTest, AVersionOneFileIsUpgradedWithItsDataKept) {
  TempDir dir;
  const std::string path = dir.File("v1.db");
  {
    Connection db(path, Connection::Mode::kReadWriteCreate, 1000);
    EXPECT_EQ(Migrate(db, 1), 0);
    EXPECT_EQ(db.QueryInt("PRAGMA user_version", "test"), 1);
  }
  // Data as a version-1 server wrote it (no status_reason column yet).
  RawExecute(path,
             "INSERT INTO workbenches (name, created_us) VALUES ('bench-1', 1);"
             "INSERT INTO devices (workbench_id, kind, name, created_us) "
             "  VALUES (1, 'phantom', 'phantom-1', 1);"
             "INSERT INTO results (kind, scope, device_id, status, estimate_json, "
             "  uncertainty_json, metrics_json, solver_options_json, rms_mm, sample_count, "
             "  requested_by, created_us) VALUES ('phantom', 'device', 1, 'active', "
             "  '{\"d0_mm\": 1.5}', '{}', '{\"rms_mm\": 0.8}', '{}', 0.8, 57, 'lead', 1000);");
  EXPECT_NE(ErrorOf([&] { Reader reader(path); }).find("run 'colocate db init'"),
            std::string::npos);
  EXPECT_TRUE(CheckDatabase(path).needs_migration);
  StoreOptions no_migration;
  no_migration.migrate = false;
  EXPECT_NE(ErrorOf([&] { Store store(path, no_migration); }).find("older"), std::string::npos);

  { Store store(path); }  // migrates
  Reader reader(path);
  EXPECT_EQ(reader.schema_version(), LatestSchemaVersion());
  const auto result = reader.GetResult(1);
  ASSERT_TRUE(result.has_value());
  EXPECT_EQ(result->estimate["d0_mm"], 1.5);
  EXPECT_EQ(result->status, ResultStatus::kActive);
  EXPECT_EQ(result->status_reason, "");  // the column added by version 2, defaulted
  EXPECT_EQ(result->slot.device, "phantom-1");
  EXPECT_TRUE(CheckDatabase(path).ok());
}

// Version 3 (the calibration chain): a version-2 file's tracker-link samples read back as the
// pre-composed form they are, and its results have no inputs and are never stale.
TEST(SchemaTest, AVersionTwoFileKeepsItsLinkSamplesPreComposedAndItsResultsCurrent) {
  TempDir dir;
  const std::string path = dir.File("v2.db");
  {
    Connection db(path, Connection::Mode::kReadWriteCreate, 1000);
    EXPECT_EQ(Migrate(db, 2), 0);
  }
  RawExecute(path,
             "INSERT INTO workbenches (name, created_us) VALUES ('bench-1', 1);"
             "INSERT INTO devices (workbench_id, kind, name, created_us) "
             "  VALUES (1, 'tracker', 'tracker-1', 1);"
             "INSERT INTO sessions (name, kind, device_id, client, started_us) "
             "  VALUES ('link', 'tracker-link', 1, 'old', 1);"
             "INSERT INTO tracker_link_samples VALUES (1, 0, 5, 1, 2, 3, 1, 0, 0, 0, "
             "  4, 5, 6, 1, 0, 0, 0);"
             "INSERT INTO sessions (name, kind, device_id, client, started_us) "
             "  VALUES ('pivot', 'pivot', 1, 'old', 1);"
             "INSERT INTO pivot_poses VALUES (2, 0, 5, 7, 8, 9, 1, 0, 0, 0);"
             "INSERT INTO results (kind, scope, device_id, status, estimate_json, "
             "  uncertainty_json, metrics_json, solver_options_json, rms_mm, sample_count, "
             "  requested_by, created_us, status_reason) VALUES ('tracker', 'device', 1, "
             "  'active', '{}', '{}', '{}', '{}', 0.8, 1, 'lead', 1000, '');");
  { Store store(path); }  // migrates
  Reader reader(path);
  EXPECT_EQ(reader.schema_version(), LatestSchemaVersion());
  // Version 4's raw forms: an older pivot pose reads as the pre-corrected form it was.
  const std::vector<Sample> pivots = reader.SessionSamples(2);
  ASSERT_EQ(pivots.size(), 1u);
  EXPECT_FALSE(std::get<PivotPose>(pivots[0].data).raw);
  EXPECT_EQ(std::get<PivotPose>(pivots[0].data).X_transmitter_receiver.p_mm,
            (std::array<double, 3>{7, 8, 9}));
  const std::vector<Sample> samples = reader.SessionSamples(1);
  ASSERT_EQ(samples.size(), 1u);
  const auto& link = std::get<TrackerLinkSample>(samples[0].data);
  EXPECT_FALSE(link.has_joints);
  EXPECT_EQ(link.psi_rad, (std::array<double, 6>{}));
  EXPECT_EQ(link.X_phantom_stylus.p_mm, (std::array<double, 3>{1, 2, 3}));
  EXPECT_EQ(link.X_transmitter_receiver.p_mm, (std::array<double, 3>{4, 5, 6}));
  const auto result = reader.GetResult(1);
  ASSERT_TRUE(result.has_value());
  EXPECT_TRUE(result->inputs.empty());
  EXPECT_FALSE(result->stale);
  EXPECT_TRUE(CheckDatabase(path).ok());
}

// Version 6 (the projector stage) widens three CHECK constraints by editing their text: a
// version-5 file refuses a projector device, keeps its data through the migration, then takes
// projector devices, sessions, samples and results, still refuses a kind nobody knows, and
// passes SQLite's integrity check.
TEST(SchemaTest, AVersionFiveFileTakesTheProjectorStageAndKeepsItsConstraints) {
  TempDir dir;
  const std::string path = dir.File("v5.db");
  {
    Connection db(path, Connection::Mode::kReadWriteCreate, 1000);
    EXPECT_EQ(Migrate(db, 5), 0);
  }
  RawExecute(path,
             "INSERT INTO workbenches (name, created_us) VALUES ('bench-1', 1);"
             "INSERT INTO devices (workbench_id, kind, name, created_us) "
             "  VALUES (1, 'screen', 'screen-1', 1);"
             "INSERT INTO results (kind, scope, device_id, status, estimate_json, "
             "  uncertainty_json, metrics_json, solver_options_json, rms_mm, sample_count, "
             "  requested_by, created_us, status_reason) VALUES ('screen', 'device', 1, "
             "  'active', '{\"w\": 1200}', '{}', '{}', '{}', 0.4, 12, 'lead', 1000, '');");
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    EXPECT_EQ(sqlite3_exec(db,
                           "INSERT INTO devices (workbench_id, kind, name, created_us) "
                           "VALUES (1, 'projector', 'projector-1', 1)",
                           nullptr, nullptr, nullptr),
              SQLITE_CONSTRAINT)
        << "version 5 knows no projector";
    sqlite3_close(db);
  }
  {
    Store store(path);  // migrates
    store.AddDevice("bench-1", DeviceKind::kProjector, "projector-1");
    SessionSpec spec = testing::Spec("grid", MeasurementKind::kProjectorGrid);
    spec.device = "projector-1";
    const std::int64_t session = store.OpenSession(spec);
    store.RecordBatch({{session, 0, 5, ProjectorGridPoint{{1.5, -2.0}, {1.0, -2.5}}}});
  }
  Reader reader(path);
  EXPECT_EQ(reader.schema_version(), LatestSchemaVersion());
  const auto screen = reader.GetResult(1);
  ASSERT_TRUE(screen.has_value());
  EXPECT_EQ(screen->estimate["w"], 1200);
  const std::vector<Sample> samples = reader.SessionSamples(1);
  ASSERT_EQ(samples.size(), 1u);
  EXPECT_EQ(std::get<ProjectorGridPoint>(samples[0].data).p_ideal_mm,
            (std::array<double, 2>{1.0, -2.5}));
  const CheckReport report = CheckDatabase(path);
  EXPECT_TRUE(report.ok()) << (report.problems.empty() ? "" : report.problems.front());
  EXPECT_EQ(report.row_counts.at("projector_grid_points"), 1);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  EXPECT_EQ(sqlite3_exec(db,
                         "INSERT INTO results (kind, scope, device_id, status, estimate_json, "
                         "uncertainty_json, metrics_json, solver_options_json, sample_count, "
                         "requested_by, created_us) VALUES ('projector', 'device', 2, "
                         "'candidate', '{}', '{}', '{}', '{}', 1, 'lead', 2)",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  for (const char* sql : {"INSERT INTO devices (workbench_id, kind, name, created_us) "
                          "VALUES (1, 'laser', 'laser-1', 1)",
                          "INSERT INTO sessions (name, kind, device_id, client, started_us) "
                          "VALUES ('s', 'projector', 2, 'c', 1)"}) {
    EXPECT_EQ(sqlite3_exec(db, sql, nullptr, nullptr, nullptr), SQLITE_CONSTRAINT) << sql;
  }
  sqlite3_close(db);
}

TEST(SchemaTest, ANewerFileIsRefusedClearlyAndLeftAlone) {
  TempDir dir;
  const std::string path = dir.File("newer.db");
  { Store store(path); }
  RawExecute(path, "PRAGMA user_version = 99");
  const std::string before = ReadFile(path);
  const std::string message = ErrorOf([&] { Store store(path); });
  EXPECT_NE(message.find("schema version 99 is newer than this program knows"), std::string::npos)
      << message;
  EXPECT_NE(ErrorOf([&] { Reader reader(path); }).find("newer"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { CheckDatabase(path); }).find("newer"), std::string::npos);
  EXPECT_EQ(ReadFile(path), before);
}

TEST(SchemaTest, AnotherProgramsDatabaseIsRefusedAndNotModified) {
  TempDir dir;
  const std::string path = dir.File("foreign.db");
  RawExecute(path,
             "CREATE TABLE customers (id INTEGER PRIMARY KEY, name TEXT);"
             "INSERT INTO customers (name) VALUES ('x');");
  const std::string before = ReadFile(path);
  const std::string message = ErrorOf([&] { Store store(path); });
  EXPECT_NE(message.find("not a Colocate database"), std::string::npos) << message;
  EXPECT_NE(ErrorOf([&] { CheckDatabase(path); }).find("not a Colocate database"),
            std::string::npos);
  EXPECT_EQ(ReadFile(path), before);  // not switched to WAL, no tables added
}

TEST(SchemaTest, ANonSqliteFileGivesAClearError) {
  TempDir dir;
  const std::string path = dir.File("notes.db");
  std::ofstream(path) << "these are my notes, not a database\n" << std::string(5000, 'x');
  const std::string message = ErrorOf([&] { Store store(path); });
  EXPECT_NE(message.find("not an SQLite database"), std::string::npos) << message;
  EXPECT_NE(message.find(path), std::string::npos);
  EXPECT_NE(ErrorOf([&] { CheckDatabase(path); }).find("not an SQLite database"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { CheckDatabase(dir.File("missing.db")); }).find("no such database"),
            std::string::npos);
}

TEST(SchemaTest, ACorruptFileGivesAClearErrorNotACrash) {
  TempDir dir;
  const std::string path = dir.File("corrupt.db");
  {
    Store store(path);
    testing::AddWorkbench(store);
    const auto session = store.OpenSession(testing::Spec("grid", MeasurementKind::kPhantomGrid));
    std::vector<Sample> batch;
    for (int seq = 0; seq < 2000; ++seq) batch.push_back(testing::GridSampleFor(session, seq));
    store.RecordBatch(batch);
  }  // closing the last connection checkpoints the WAL into the main file
  std::string bytes = ReadFile(path);
  ASSERT_GT(bytes.size(), 20000u);
  for (std::size_t i = 4096 * 2; i < bytes.size() - 4096; i += 7) bytes[i] = static_cast<char>(i);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;

  bool reported = false;
  try {
    const CheckReport report = CheckDatabase(path);
    reported = !report.ok();
    if (reported) {
      EXPECT_NE(report.problems.front().find("integrity"), std::string::npos);
    }
  } catch (const StorageError& e) {
    reported = std::string(e.what()).find(path) != std::string::npos;
  }
  EXPECT_TRUE(reported);
  // Reading the damaged data through the normal interface throws StorageError, never crashes.
  try {
    Reader reader(path);
    const auto info = reader.FindSession("grid");
    if (info) reader.SessionSamples(info->id);
  } catch (const StorageError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  } catch (const std::invalid_argument&) {
    // A damaged text column may fail its parse: also a clear error.
  }
}

}  // namespace
}  // namespace colocate::storage
