// Administrator operations: check, online backup while the writer ingests, JSON export.
#include "storage/maintenance.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include "storage/errors.hpp"
#include "storage/export.hpp"
#include "storage/reader.hpp"
#include "storage/store.hpp"
#include "tests/storage/storage_test_support.hpp"

namespace colocate::storage {
namespace {

using testing::AddWorkbench;
using testing::GridSampleFor;
using testing::Spec;
using testing::TempDir;

TEST(MaintenanceTest, CheckCountsRowsOfAHealthyFile) {
  TempDir dir;
  const std::string path = dir.File("check.db");
  Store store(path);
  AddWorkbench(store);
  const auto session = store.OpenSession(Spec("grid", MeasurementKind::kPhantomGrid));
  store.RecordBatch({GridSampleFor(session, 0), GridSampleFor(session, 1)});
  const CheckReport report = CheckDatabase(path);  // while the Store is open
  EXPECT_TRUE(report.ok());
  EXPECT_EQ(report.row_counts.at("phantom_grid_samples"), 2);
  EXPECT_EQ(report.row_counts.at("devices"), 3);
  EXPECT_GT(report.page_count, 0);
}

TEST(MaintenanceTest, BackupWhileTheWriterIngestsGivesAConsistentCopy) {
  TempDir dir;
  const std::string path = dir.File("live.db");
  const std::string copy = dir.File("copy.db");
  Store store(path);
  AddWorkbench(store);
  const auto session = store.OpenSession(Spec("grid", MeasurementKind::kPhantomGrid));
  std::atomic<bool> stop{false};
  std::atomic<std::int64_t> committed{0};
  std::thread writer([&] {
    for (std::int64_t seq = 0; !stop; seq += 20) {
      std::vector<Sample> batch;
      for (int k = 0; k < 20; ++k) batch.push_back(GridSampleFor(session, seq + k));
      store.RecordBatch(batch);
      committed = seq + 20;
    }
  });
  while (committed < 200) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  const std::int64_t before = committed;
  BackupDatabase(path, copy);
  const std::int64_t after = committed;
  // The writer keeps committing after the copy (the backup's read transaction is over).
  while (committed < after + 40) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  stop = true;
  writer.join();

  const CheckReport report = CheckDatabase(copy);
  EXPECT_TRUE(report.ok());
  EXPECT_EQ(report.journal_mode, "delete");  // a self-contained file, no -wal needed
  Reader reader(copy);
  const auto samples = reader.SessionSamples(session);
  // A snapshot at a commit boundary: whole batches only, taken between `before` and `after`.
  EXPECT_EQ(samples.size() % 20, 0u);
  EXPECT_GE(static_cast<std::int64_t>(samples.size()), before);
  EXPECT_LE(static_cast<std::int64_t>(samples.size()), after + 20);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    ASSERT_EQ(samples[i].seq, static_cast<std::int64_t>(i));
  }
  EXPECT_THROW(BackupDatabase(path, path), std::invalid_argument);
  EXPECT_THROW(BackupDatabase(dir.File("missing.db"), copy), StorageError);
}

TEST(MaintenanceTest, ExportHoldsProfilesHistoryAuditAndSessions) {
  TempDir dir;
  const std::string path = dir.File("export.db");
  Store store(path);
  AddWorkbench(store);
  auto spec = Spec("alice-left", MeasurementKind::kEyeAlignment, "tracker-1");
  spec.user = "alice";
  const auto session = store.OpenSession(spec);
  store.RecordBatch({Sample{session, 0, 5, EyeAlignment{Eye::kLeft, testing::Pose(1), {}, {}}}});
  ResultRecord r;
  r.slot.kind = ResultKind::kView;
  r.slot.scope = Scope::kUser;
  r.slot.user = "alice";
  r.slot.eye = Eye::kLeft;
  r.estimate = {{"eye_offset_mm", {1.0, 2.0, 3.0}}};
  r.rms_mm = 0.7;
  r.sample_count = 1;
  r.source_sessions = {"alice-left"};
  r.requested_by = "client-a";
  r.created_us = 1'700'000'000'000'000;
  r.status = ResultStatus::kActive;
  const auto id = store.StoreResult(r, "server");
  store.AddUser("bob");
  store.AddApplication("surgery");

  Reader reader(path);
  const Json all = ExportJson(reader, {});
  EXPECT_EQ(all["format"], "colocate-export");
  EXPECT_EQ(all["users"], Json({"alice", "bob"}));
  // alice and bob, each for surgery and application-independently.
  ASSERT_EQ(all["profiles"].size(), 4u);
  const Json& alice_surgery = all["profiles"][0];
  EXPECT_EQ(alice_surgery["user"], "alice");
  EXPECT_EQ(alice_surgery["application"], "surgery");
  ASSERT_EQ(alice_surgery["entries"].size(), 1u);
  EXPECT_EQ(alice_surgery["entries"][0]["source"], "user");
  EXPECT_EQ(alice_surgery["entries"][0]["eye"], "left");
  EXPECT_EQ(alice_surgery["entries"][0]["estimate"]["eye_offset_mm"][2], 3.0);
  ASSERT_EQ(all["results"].size(), 1u);
  EXPECT_EQ(all["results"][0]["id"], id);
  EXPECT_EQ(all["results"][0]["created_utc"], "2023-11-14T22:13:20.000000Z");
  EXPECT_EQ(all["results"][0]["source_sessions"], Json({"alice-left"}));
  EXPECT_EQ(all["audit"].size(), 2u);  // store and activate
  ASSERT_EQ(all["sessions"].size(), 1u);
  EXPECT_EQ(all["sessions"][0]["sample_count"], 1);

  const Json bob = ExportJson(reader, {std::string("bob"), std::nullopt});
  EXPECT_TRUE(bob["results"].empty());
  EXPECT_EQ(bob["profiles"].size(), 2u);
  EXPECT_THROW(ExportJson(reader, {std::string("nobody"), std::nullopt}), std::invalid_argument);
  EXPECT_EQ(FormatUtc(-1), "1969-12-31T23:59:59.999999Z");
}

// The backup is renamed into place: it replaces a regular file or nothing, and refuses anything
// else, leaving it as it was (issue 13: `colocate db backup --out /dev/null` as root replaced the
// device with a regular file, and a symbolic link was replaced by a regular file).
TEST(MaintenanceTest, BackupNeverReplacesAFifoALinkOrADirectory) {
  TempDir dir;
  const std::string path = dir.File("live.db");
  {
    Store store(path);
    AddWorkbench(store);
  }
  auto refused = [&](const std::string& destination, const std::string& what) {
    try {
      BackupDatabase(path, destination);
      ADD_FAILURE() << "a backup to " << what << " was not refused";
    } catch (const std::invalid_argument& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find("'" + destination + "'"), std::string::npos) << message;
      EXPECT_NE(message.find(what), std::string::npos) << message;
    }
  };
  auto type_of = [](const std::string& p) { return std::filesystem::symlink_status(p).type(); };
  using std::filesystem::file_type;

  const std::string fifo = dir.File("copy.fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  refused(fifo, "a FIFO");
  EXPECT_EQ(type_of(fifo), file_type::fifo);

  const std::string target = dir.File("target.db");
  { std::ofstream(target) << "keep me"; }
  const std::string link = dir.File("link.db");
  std::filesystem::create_symlink(target, link);
  refused(link, "a symbolic link");
  EXPECT_EQ(type_of(link), file_type::symlink);
  EXPECT_EQ(std::filesystem::read_symlink(link), target);
  std::ifstream kept(target);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(kept), {}), "keep me");

  const std::string directory = dir.File("copies");
  std::filesystem::create_directory(directory);
  refused(directory, "a directory");
  EXPECT_EQ(type_of(directory), file_type::directory);
  EXPECT_TRUE(std::filesystem::is_empty(directory));

  // Nothing was left behind, and a regular file (here the old copy) is still replaced.
  for (const auto& entry : std::filesystem::directory_iterator(dir.File(""))) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
  }
  const std::string copy = dir.File("copy.db");
  { std::ofstream(copy) << "an old copy"; }
  BackupDatabase(path, copy);
  EXPECT_EQ(type_of(copy), file_type::regular);
  EXPECT_TRUE(CheckDatabase(copy).ok());
  Reader reader(copy);
  EXPECT_EQ(reader.Devices().size(), 3u);
}

}  // namespace
}  // namespace colocate::storage
