// Durability under power loss: everything RecordBatch acknowledged is still there after the power
// goes, modelled by a VFS that drops every write not yet synced (tests/storage/power_loss_vfs).
// The SIGKILL crash test cannot tell fsync from no fsync; this one can: a store that skipped its
// syncs loses acknowledged samples here.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include "storage/reader.hpp"
#include "storage/store.hpp"
#include "tests/storage/power_loss_vfs.hpp"
#include "tests/storage/storage_test_support.hpp"

namespace colocate::storage {
namespace {

using testing::AddWorkbench;
using testing::GridSampleFor;
using testing::PowerLossVfs;
using testing::Spec;
using testing::TempDir;

// The harness itself: a connection that never syncs (synchronous = OFF) loses its writes when
// the power goes. Without this the test below could pass with a VFS that drops nothing.
TEST(PowerLossVfsTest, WritesNeverSyncedAreGoneAfterThePowerLoss) {
  TempDir dir;
  const std::string path = dir.File("unsynced.db");
  {
    PowerLossVfs vfs;
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db,
                           "PRAGMA journal_mode = WAL; PRAGMA synchronous = OFF;"
                           "CREATE TABLE t (x INTEGER);",
                           nullptr, nullptr, nullptr),
              SQLITE_OK);
    for (int i = 0; i < 50; ++i) {
      ASSERT_EQ(sqlite3_exec(db, "INSERT INTO t VALUES (1)", nullptr, nullptr, nullptr), SQLITE_OK);
    }
    vfs.PowerLoss();
    sqlite3_close(db);
    EXPECT_GT(vfs.Revert(), 0u);
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* count = nullptr;
  const int rc = sqlite3_prepare_v2(db, "SELECT count(*) FROM t", -1, &count, nullptr);
  const int rows = rc == SQLITE_OK && sqlite3_step(count) == SQLITE_ROW
                       ? sqlite3_column_int(count, 0)
                       : -1;  // -1: not even the table survived
  sqlite3_finalize(count);
  sqlite3_close(db);
  EXPECT_LT(rows, 50) << "writes that were never synced survived the power loss";
}

// What a Store acknowledged survives the power loss, every sample with its contents.
TEST(PowerLossTest, EveryAcknowledgedSampleSurvivesThePowerGoing) {
  TempDir dir;
  const std::string path = dir.File("colocate.db");
  constexpr int kBatches = 25, kPerBatch = 40;
  std::size_t undone = 0;
  {
    PowerLossVfs vfs;
    {
      Store store(path);
      AddWorkbench(store);
      const std::int64_t session = store.OpenSession(Spec("grid", MeasurementKind::kPhantomGrid));
      const std::size_t syncs_before = vfs.syncs();
      for (int b = 0; b < kBatches; ++b) {
        std::vector<Sample> batch;
        for (int i = 0; i < kPerBatch; ++i)
          batch.push_back(GridSampleFor(session, b * kPerBatch + i));
        const BatchReport report = store.RecordBatch(batch);  // returns once durable
        ASSERT_EQ(report.outcomes.size(), batch.size());
      }
      EXPECT_GE(vfs.syncs() - syncs_before, static_cast<std::size_t>(kBatches))
          << "fewer syncs than acknowledged commits";
      vfs.PowerLoss();  // the Store's connection dies with the machine: no checkpoint, no close
    }
    undone = vfs.Revert();
  }
  std::optional<SessionInfo> session;
  std::vector<Sample> samples;
  try {
    Reader reader(path);
    session = reader.FindSession("grid");
    if (session) samples = reader.SessionSamples(session->id);
  } catch (const std::exception& e) {
    FAIL() << "the database did not survive the power loss (" << undone
           << " unsynced writes undone): " << e.what();
  }
  ASSERT_TRUE(session.has_value()) << "the session itself was lost";
  ASSERT_EQ(samples.size(), static_cast<std::size_t>(kBatches * kPerBatch))
      << "acknowledged samples lost to the power loss (" << undone << " unsynced writes undone)";
  for (const Sample& s : samples) {
    EXPECT_TRUE(testing::Same(s.data, GridSampleFor(session->id, s.seq).data)) << "seq " << s.seq;
  }
}

}  // namespace
}  // namespace colocate::storage
