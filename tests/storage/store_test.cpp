// Ingest: sessions, group-committed batches, idempotent retransmission, validation, readers.
#include "storage/store.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <thread>

#include "storage/names.hpp"
#include "storage/reader.hpp"
#include "tests/storage/storage_test_support.hpp"

namespace colocate::storage {
namespace {

using testing::AddWorkbench;
using testing::GridSampleFor;
using testing::Pose;
using testing::Spec;
using testing::TempDir;

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override { AddWorkbench(store_); }
  TempDir dir_;
  std::string path_ = dir_.File("colocate.db");
  Store store_{path_};
};

// A kind's default device name cannot be taken by another kind: one tracker-link session
// recorded with --device phantom used to register "phantom" as a tracker for good, and every
// PHANToM recording failed after it.
TEST_F(StoreTest, AKindsDefaultDeviceNameCannotBeSquattedByAnotherKind) {
  try {
    store_.AddDevice("bench-1", DeviceKind::kTracker, "phantom");
    FAIL() << "a tracker named 'phantom' was registered";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("device 'phantom': the default name of the phantom"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(store_.AddDevice("bench-1", DeviceKind::kPhantom, "phantom"));
  EXPECT_NO_THROW(store_.AddDevice("bench-1", DeviceKind::kTracker, "tracker"));
  EXPECT_THROW(store_.AddDevice("bench-1", DeviceKind::kScreen, "projector"),
               std::invalid_argument);
  // Own names are free to choose; once chosen, the kind sticks.
  EXPECT_NO_THROW(store_.AddDevice("bench-1", DeviceKind::kTracker, "fastrak"));
  EXPECT_THROW(store_.AddDevice("bench-1", DeviceKind::kPhantom, "fastrak"), std::invalid_argument);
}

// Every profile lists every application, in a sequence bounded at kMaxApplications: the store
// refuses the application past it (naming the limit) rather than let every profile fail.
TEST_F(StoreTest, ApplicationsStopAtTheNumberAProfileCanList) {
  for (std::size_t i = 0; i < kMaxApplications; ++i)
    store_.AddApplication("app" + std::to_string(i));
  EXPECT_NO_THROW(store_.AddApplication("app0"));  // a known one is found, not added
  try {
    store_.AddApplication("one-more");
    FAIL() << "application " << kMaxApplications + 1 << " was added";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("application 'one-more': the database already holds 1000"),
              std::string::npos)
        << e.what();
  }
}

// "Durable" rests on these two settings: read back from SQLite on the open connection.
TEST_F(StoreTest, TheConnectionJournalsInWalAndSyncsEveryCommit) {
  const Store::Durability durability = store_.durability();
  EXPECT_EQ(durability.journal_mode, "wal");
  EXPECT_EQ(durability.synchronous, "full");
}

TEST_F(StoreTest, RetransmittedSamplesAreStoredOnce) {
  const auto session = store_.OpenSession(Spec("grid-a", MeasurementKind::kPhantomGrid));
  std::vector<Sample> batch;
  for (int seq = 0; seq < 50; ++seq) batch.push_back(GridSampleFor(session, seq));
  const BatchReport first = store_.RecordBatch(batch);
  EXPECT_EQ(first.stored, 50u);
  EXPECT_EQ(first.duplicates, 0u);

  // The client lost the acknowledgement and resends samples 40..59.
  std::vector<Sample> resend;
  for (int seq = 40; seq < 60; ++seq) resend.push_back(GridSampleFor(session, seq));
  const BatchReport second = store_.RecordBatch(resend);
  EXPECT_EQ(second.stored, 10u);
  EXPECT_EQ(second.duplicates, 10u);
  EXPECT_EQ(second.conflicts, 0u);
  EXPECT_EQ(second.outcomes[0].status, SampleOutcome::Status::kDuplicate);
  EXPECT_EQ(second.outcomes[19].status, SampleOutcome::Status::kStored);

  Reader reader(path_);
  const auto samples = reader.SessionSamples(session);
  ASSERT_EQ(samples.size(), 60u);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(samples[i].seq, static_cast<std::int64_t>(i));
    const auto expected = GridSampleFor(session, samples[i].seq);
    EXPECT_EQ(samples[i].recorded_us, expected.recorded_us);
    const Measurement& got = samples[i].data;
    const Measurement& want = expected.data;
    EXPECT_TRUE(testing::Same(got, want));  // bit-exact round trip of doubles
  }
  const auto info = reader.FindSession("grid-a");
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->sample_count, 60);
  EXPECT_EQ(info->max_seq, 59);
}

// The same measurement taken at another time (a file recorded again from a copy, whose
// modification time is the recorded time) is the same sample: a duplicate, its first time kept.
TEST_F(StoreTest, TheSameContentWithAnotherRecordedTimeIsADuplicate) {
  const auto session = store_.OpenSession(Spec("grid-t", MeasurementKind::kPhantomGrid));
  store_.RecordBatch({GridSampleFor(session, 3)});
  Sample later = GridSampleFor(session, 3);
  later.recorded_us += 86'400'000'000;
  const BatchReport report = store_.RecordBatch({later});
  EXPECT_EQ(report.duplicates, 1u);
  EXPECT_EQ(report.conflicts, 0u);
  EXPECT_EQ(Reader(path_).SessionSamples(session).at(0).recorded_us,
            GridSampleFor(session, 3).recorded_us);
}

TEST_F(StoreTest, RetransmissionWithOtherContentsIsAConflictTheCallerSees) {
  const auto session = store_.OpenSession(Spec("grid-b", MeasurementKind::kPhantomGrid));
  store_.RecordBatch({GridSampleFor(session, 7)});
  Sample changed = GridSampleFor(session, 7);
  std::get<PhantomGridSample>(changed.data).psi_rad[2] += 1e-9;
  const BatchReport report = store_.RecordBatch({GridSampleFor(session, 8), changed});
  EXPECT_EQ(report.stored, 1u);
  EXPECT_EQ(report.conflicts, 1u);
  ASSERT_EQ(report.outcomes[1].status, SampleOutcome::Status::kConflict);
  EXPECT_NE(report.outcomes[1].message.find("psi3_rad"), std::string::npos)
      << report.outcomes[1].message;
  EXPECT_NE(report.outcomes[1].message.find("seq 7"), std::string::npos);

  Reader reader(path_);
  const auto samples = reader.SessionSamples(session);
  ASSERT_EQ(samples.size(), 2u);  // 7 kept its first contents, 8 was stored
  EXPECT_EQ(std::get<PhantomGridSample>(samples[0].data).psi_rad,
            std::get<PhantomGridSample>(GridSampleFor(session, 7).data).psi_rad);
}

TEST_F(StoreTest, EveryKindRoundTripsThroughItsTypedColumns) {
  const std::vector<std::pair<MeasurementKind, Measurement>> cases = {
      {MeasurementKind::kPhantomGrid, testing::GridSample(3)},
      {MeasurementKind::kTrackerLink, TrackerLinkSample{Pose(1), Pose(2)}},
      // The raw form: joint readings instead of a stylus pose.
      {MeasurementKind::kTrackerLink,
       TrackerLinkSample{PoseRecord{}, Pose(2), true, {0.1, -0.2, 0.3, -0.4, 0.5, -0.6}}},
      {MeasurementKind::kPivot, PivotPose{Pose(3)}},
      {MeasurementKind::kTouch, TouchPoint{Pose(4), {1.5, -2.5, 3.5}}},
      {MeasurementKind::kEyeAlignment, EyeAlignment{Eye::kRight, Pose(5), {1, 2, 3}, {4, 5, 6}}},
      // Raw forms: readings as the tracker reports them, points as joint readings.
      {MeasurementKind::kPivot, PivotPose{Pose(3), true}},
      {MeasurementKind::kTouch,
       TouchPoint{Pose(4), {0, 0, 0}, true, true, {0.6, -0.5, 0.4, -0.3, 0.2, -0.1}}},
      {MeasurementKind::kTouch, TouchPoint{Pose(4), {7.5, 8.25, -9.0}, true, false, {}}},
      {MeasurementKind::kEyeAlignment, EyeAlignment{Eye::kLeft,
                                                    Pose(5),
                                                    {-120.5, 80.25, 0.0},
                                                    {0, 0, 0},
                                                    true,
                                                    {0.1, 0.2, 0.3, 0.4, 0.5, 0.6}}},
      {MeasurementKind::kScreen,
       ScreenPoint{2, {0, 0, 0}, {-200.0, 150.0}, true, {0.3, 0.2, 0.1, -0.1, -0.2, -0.3}}},
      {MeasurementKind::kWorld, WorldPoints{{1, 2, 3}, {1, 0, 0}, {0, 1, 0}, false, true}},
      {MeasurementKind::kWorld, WorldPoints{{0, 0, 0},
                                            {0, 0, 0},
                                            {0, 0, 0},
                                            true,
                                            false,
                                            true,
                                            {0.1, 0.2, 0.3, 0.4, 0.5, 0.6},
                                            {0.7, 0.8, 0.9, 1.0, 1.1, 1.2},
                                            {-0.1, -0.2, -0.3, -0.4, -0.5, -0.6}}},
      {MeasurementKind::kScreen, ScreenPoint{3, {100.25, 200.5, -3.75}, {1200.0, 900.0}}},
      {MeasurementKind::kScreen,
       ScreenPoint{4, {1.0, 2.0, 3.0}, {-10.0, 20.0}, false, {}, {1210.5, 905.25}}},
      {MeasurementKind::kProjectorGrid, ProjectorGridPoint{{-599.5, 449.75}, {-600.0, 450.0}}},
  };
  Reader reader(path_);
  int index = 0;
  for (const auto& [kind, data] : cases) {
    const std::string name = std::string("session-") + ToString(kind) + std::to_string(index++);
    const auto session = store_.OpenSession(Spec(name, kind));
    ASSERT_EQ(store_.RecordBatch({Sample{session, 1, 42, data}}).stored, 1u) << name;
    // A second identical send is a duplicate for every kind.
    ASSERT_EQ(store_.RecordBatch({Sample{session, 1, 42, data}}).duplicates, 1u) << name;
    const auto samples = reader.SessionSamples(session);
    ASSERT_EQ(samples.size(), 1u);
    EXPECT_EQ(samples[0].data.index(), data.index());
    EXPECT_EQ(samples[0].recorded_us, 42);
    EXPECT_TRUE(testing::Same(samples[0].data, data)) << name;
  }
}

TEST_F(StoreTest, MalformedBatchesAreRefusedBeforeAnythingIsWritten) {
  const auto session = store_.OpenSession(Spec("grid-c", MeasurementKind::kPhantomGrid));
  const auto pivot = store_.OpenSession(Spec("pivot-c", MeasurementKind::kPivot, "tracker-1"));
  auto expect_refused = [&](const std::vector<Sample>& batch, const std::string& needle) {
    try {
      store_.RecordBatch(batch);
      ADD_FAILURE() << "expected an error mentioning " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  Sample nan = GridSampleFor(session, 1);
  std::get<PhantomGridSample>(nan.data).psi_rad[4] = std::numeric_limits<double>::quiet_NaN();
  expect_refused({GridSampleFor(session, 0), nan}, "sample 1.psi_rad[4]: not a finite number");

  Sample bad_quaternion{pivot, 0, 0, PivotPose{Pose(1)}};
  std::get<PivotPose>(bad_quaternion.data).X_transmitter_receiver.q_wxyz = {1.0, 0.1, 0.0, 0.0};
  expect_refused({bad_quaternion}, "X_transmitter_receiver.q_wxyz: quaternion is not unit");

  expect_refused({Sample{pivot, 0, 0, testing::GridSample(0)}},
                 "a phantom-grid measurement for a pivot session");
  expect_refused({GridSampleFor(987654, 0)}, "unknown session id 987654");
  Sample negative = GridSampleFor(session, -1);
  expect_refused({negative}, "seq: must be >= 0");

  const auto touch = store_.OpenSession(Spec("touch-c", MeasurementKind::kTouch, "tracker-1"));
  Sample joints_without_raw{touch, 0, 0, TouchPoint{Pose(1), {}, false, true, {}}};
  expect_refused({joints_without_raw}, "has_joints: joint readings need the raw form");
  const auto eye = store_.OpenSession(Spec("eye-c", MeasurementKind::kEyeAlignment, "tracker-1"));
  Sample marker_off_screen{eye, 0, 0, EyeAlignment{Eye::kLeft, Pose(1), {1, 2, 3}, {}, true, {}}};
  expect_refused({marker_off_screen},
                 "p_marker_mm[2]: a raw alignment's marker lies on the screen");
  const auto screen = store_.OpenSession(Spec("screen-c", MeasurementKind::kScreen, "screen-1"));
  ScreenPoint half_a_size{0, {}, {}};
  half_a_size.screen_size_mm = {1200.0, 0.0};
  expect_refused({Sample{screen, 0, 0, half_a_size}},
                 "screen_size_mm: width and height must both be positive, or both 0");
  const auto projector =
      store_.OpenSession(Spec("projector-c", MeasurementKind::kProjectorGrid, "screen-1"));
  Sample grid_nan{projector, 0, 0, ProjectorGridPoint{{0.0, 1.0}, {2.0, 0.0}}};
  std::get<ProjectorGridPoint>(grid_nan.data).p_ideal_mm[1] =
      std::numeric_limits<double>::quiet_NaN();
  expect_refused({grid_nan}, "p_ideal_mm[1]: not a finite number");

  Reader reader(path_);
  EXPECT_TRUE(reader.SessionSamples(session).empty());  // sample 0 of the NaN batch is not kept
  EXPECT_TRUE(reader.SessionSamples(pivot).empty());
}

TEST_F(StoreTest, ReopeningASessionIsIdempotentAndOtherAttributesAreRefused) {
  auto spec = Spec("eye-1", MeasurementKind::kEyeAlignment, "tracker-1");
  spec.user = "alice";
  spec.application = "surgery";
  const auto id = store_.OpenSession(spec);
  EXPECT_EQ(store_.OpenSession(spec), id);  // the client resumes after a restart
  auto other = spec;
  other.user = "bob";
  EXPECT_THROW(store_.OpenSession(other), std::invalid_argument);
  other = spec;
  other.kind = MeasurementKind::kPivot;
  try {
    store_.OpenSession(other);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("another kind"), std::string::npos) << e.what();
  }
  other = spec;
  other.device = "no-such-device";
  EXPECT_THROW(store_.OpenSession(other), std::invalid_argument);
  store_.EndSession(id, 1'700'000'100'000'000);
  Reader reader(path_);
  const auto info = reader.FindSession("eye-1");
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->ended_us, 1'700'000'100'000'000);
  EXPECT_EQ(info->spec.user, "alice");
  EXPECT_EQ(reader.Users(), std::vector<std::string>{"alice"});
}

TEST_F(StoreTest, AReaderHoldingASnapshotNeverBlocksIngest) {
  const auto session = store_.OpenSession(Spec("grid-d", MeasurementKind::kPhantomGrid));
  store_.RecordBatch({GridSampleFor(session, 0)});
  Reader reader(path_);
  reader.BeginSnapshot();
  EXPECT_EQ(reader.SessionSamples(session).size(), 1u);
  // The writer commits (durably) while the reader's transaction is open...
  std::vector<Sample> batch;
  for (int seq = 1; seq < 100; ++seq) batch.push_back(GridSampleFor(session, seq));
  EXPECT_EQ(store_.RecordBatch(batch).stored, 99u);
  // ...the reader keeps its consistent view until it ends the snapshot, then sees the new rows.
  EXPECT_EQ(reader.SessionSamples(session).size(), 1u);
  reader.EndSnapshot();
  EXPECT_EQ(reader.SessionSamples(session).size(), 100u);
  // A second reader opened meanwhile sees the latest committed state at once.
  Reader other(path_);
  EXPECT_EQ(other.SessionSamples(session).size(), 100u);
}

TEST_F(StoreTest, TheSameSampleTwiceInOneBatchIsStoredOnce) {
  const auto session = store_.OpenSession(Spec("grid-f", MeasurementKind::kPhantomGrid));
  Sample changed = GridSampleFor(session, 3);
  std::get<PhantomGridSample>(changed.data).grid = 7;
  const BatchReport report = store_.RecordBatch(
      {GridSampleFor(session, 3), GridSampleFor(session, 3), changed, GridSampleFor(session, 4)});
  EXPECT_EQ(report.stored, 2u);
  EXPECT_EQ(report.duplicates, 1u);
  ASSERT_EQ(report.conflicts, 1u);
  EXPECT_NE(report.outcomes[2].message.find("grid: stored 2, received 7"), std::string::npos)
      << report.outcomes[2].message;
}

TEST_F(StoreTest, ThreadsSharingTheStoreAreSerialised) {
  std::vector<std::int64_t> sessions;
  for (int t = 0; t < 4; ++t) {
    sessions.push_back(
        store_.OpenSession(Spec("thread-" + std::to_string(t), MeasurementKind::kPhantomGrid)));
  }
  std::vector<std::thread> threads;
  for (const auto session : sessions) {
    threads.emplace_back([this, session] {
      for (int b = 0; b < 10; ++b) {
        std::vector<Sample> batch;
        for (int k = 0; k < 25; ++k) batch.push_back(GridSampleFor(session, b * 25 + k));
        store_.RecordBatch(batch);
      }
    });
  }
  for (auto& thread : threads) thread.join();
  Reader reader(path_);
  for (const auto session : sessions) EXPECT_EQ(reader.SessionSamples(session).size(), 250u);
}

TEST_F(StoreTest, AStoreIsDurableAcrossReopening) {
  const auto session = store_.OpenSession(Spec("grid-e", MeasurementKind::kPhantomGrid));
  store_.RecordBatch({GridSampleFor(session, 0), GridSampleFor(session, 1)});
  Store reopened(path_);  // a second writer connection on the same file waits its turn
  EXPECT_EQ(reopened.OpenSession(Spec("grid-e", MeasurementKind::kPhantomGrid)), session);
  EXPECT_EQ(reopened.RecordBatch({GridSampleFor(session, 1)}).duplicates, 1u);
}

}  // namespace
}  // namespace colocate::storage

namespace colocate::storage {
namespace {

// Ingest of one session stays linear (issue 13: 10^6 rows took 223 s when every acknowledgement
// counted the session's rows). What the server runs for each batch (AddDevice, OpenSession,
// RecordBatch, then Reader::MaxSeq for the acknowledgement's max_durable_seq) must cost the same
// work at 50,000 stored rows of the session as at 1,000. Counted in SQLite VM steps, not time
// (deterministic on a shared machine): the count the server used to run adds steps per row,
// while EXPLAIN QUERY PLAN shows that count as "SEARCH ... USING PRIMARY KEY (session_id=?)",
// exactly as max(seq), so a plan check could not tell the quadratic ingest from the linear one.
TEST_F(StoreTest, OneBatchOfIngestCostsTheSameAt1kAnd50kRowsOfItsSession) {
  const SessionSpec spec = Spec("pivot", MeasurementKind::kPivot, "tracker-1");
  const std::int64_t session = store_.OpenSession(spec);
  Reader reader(path_);
  std::int64_t next = 0;
  auto sample = [&] { return Sample{session, next, 1000 + next, PivotPose{Pose(next % 50)}}; };
  auto fill_to = [&](std::int64_t rows) {
    std::vector<Sample> batch;
    for (; next < rows; ++next) batch.push_back(sample());
    store_.RecordBatch(batch);
  };
  auto one_batch = [&] {
    const std::int64_t store_before = store_.vm_steps(), reader_before = reader.vm_steps();
    std::vector<Sample> batch;
    for (int k = 0; k < 100; ++k, ++next) batch.push_back(sample());
    store_.AddDevice("bench-1", DeviceKind::kTracker, "tracker-1");
    store_.OpenSession(spec);
    EXPECT_EQ(store_.RecordBatch(batch).stored, 100);
    EXPECT_EQ(reader.MaxSeq("pivot"), next - 1);
    return (store_.vm_steps() - store_before) + (reader.vm_steps() - reader_before);
  };
  fill_to(1'000);
  const std::int64_t at_1k = one_batch();
  fill_to(50'000);
  const std::int64_t at_50k = one_batch();
  EXPECT_GT(at_1k, 100);  // the counter counts (at least a step per inserted row)
  // Flat: within 10 % (a B-tree one level deeper costs no extra VM step; a scan costs 49,000).
  EXPECT_LE(at_50k, at_1k + at_1k / 10)
      << "one batch took " << at_1k << " VM steps at 1,000 rows and " << at_50k
      << " at 50,000: a statement of the ingest path scans the session's rows";
}

}  // namespace
}  // namespace colocate::storage
