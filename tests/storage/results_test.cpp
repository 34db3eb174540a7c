// Results: activation, rollback, the audit log, profile fallback and history queries.
#include <gtest/gtest.h>

#include <tuple>

#include "storage/reader.hpp"
#include "storage/store.hpp"
#include "tests/storage/storage_test_support.hpp"

namespace colocate::storage {
namespace {

using testing::AddWorkbench;
using testing::Spec;
using testing::TempDir;

ResultSlot UserSlot(ResultKind kind, const std::string& user, std::optional<Eye> eye = {}) {
  ResultSlot slot;
  slot.kind = kind;
  slot.scope = Scope::kUser;
  slot.user = user;
  slot.eye = eye;
  return slot;
}

ResultSlot DeviceSlot(ResultKind kind, const std::string& device, std::optional<Eye> eye = {}) {
  ResultSlot slot;
  slot.kind = kind;
  slot.scope = Scope::kDevice;
  slot.workbench = "bench-1";
  slot.device = device;
  slot.eye = eye;
  return slot;
}

ResultRecord Result(const ResultSlot& slot, double value, std::int64_t created_us = 0,
                    ResultStatus status = ResultStatus::kActive) {
  ResultRecord r;
  r.slot = slot;
  r.estimate = {{"value_mm", value}};
  r.uncertainty = {{"value_mm", 0.1}};
  r.metrics = {{"rms_mm", value / 10.0}};
  r.solver_options = {{"loss", "huber:1.0"}};
  r.rms_mm = value / 10.0;
  r.sample_count = 12;
  r.requested_by = "client-a";
  r.created_us = created_us;
  r.status = status;
  return r;
}

class ResultsTest : public ::testing::Test {
 protected:
  void SetUp() override { AddWorkbench(store_); }
  TempDir dir_;
  std::string path_ = dir_.File("results.db");
  Store store_{path_};
};

TEST_F(ResultsTest, ActivationRetiresThePreviousAndRollbackRestoresIt) {
  const ResultSlot slot = UserSlot(ResultKind::kView, "alice", Eye::kLeft);
  const auto first = store_.StoreResult(Result(slot, 1.0), "server");
  const auto second = store_.StoreResult(Result(slot, 2.0, 0, ResultStatus::kCandidate), "server");
  Reader reader(path_);
  EXPECT_EQ(reader.GetResult(first)->status, ResultStatus::kActive);
  EXPECT_EQ(reader.GetResult(second)->status, ResultStatus::kCandidate);

  store_.Activate(second, "admin-ann", "better validation");
  EXPECT_EQ(reader.GetResult(first)->status, ResultStatus::kRetired);
  EXPECT_EQ(reader.GetResult(second)->status, ResultStatus::kActive);
  EXPECT_EQ(reader.GetResult(second)->replaced_id, first);

  const auto restored = store_.Rollback(slot, "admin-bob", "users report drift");
  EXPECT_EQ(restored, first);
  EXPECT_EQ(reader.GetResult(first)->status, ResultStatus::kActive);
  EXPECT_EQ(reader.GetResult(second)->status, ResultStatus::kRetired);
  // Nothing earlier than the first result: a further rollback is refused, the slot unchanged.
  EXPECT_THROW(store_.Rollback(slot, "admin-bob", "again"), std::invalid_argument);
  EXPECT_EQ(reader.GetResult(first)->status, ResultStatus::kActive);

  const auto audit = reader.AuditLog(std::nullopt);  // newest first
  ASSERT_EQ(audit.size(), 5u);
  EXPECT_EQ(audit[0].action, "rollback");
  EXPECT_EQ(audit[0].actor, "admin-bob");
  EXPECT_EQ(audit[0].result_id, first);
  EXPECT_EQ(audit[0].previous_result_id, second);
  EXPECT_EQ(audit[0].reason, "users report drift");
  EXPECT_EQ(audit[1].action, "activate");
  EXPECT_EQ(audit[1].actor, "admin-ann");
  EXPECT_EQ(audit[1].previous_result_id, first);
  EXPECT_EQ(audit[2].action, "store");
  EXPECT_EQ(audit[3].action, "activate");
  EXPECT_EQ(audit[4].action, "store");
  EXPECT_EQ(reader.AuditLog(second).size(), 3u);  // store, activate, rollback (as previous)
}

TEST_F(ResultsTest, TheHistoryAndAResultReadWholeNameWhoLastChangedIt) {
  const ResultSlot slot = UserSlot(ResultKind::kView, "alice", Eye::kLeft);
  const auto first = store_.StoreResult(Result(slot, 1.0), "server");
  const auto second = store_.StoreResult(Result(slot, 2.0, 0, ResultStatus::kCandidate), "server");
  const auto other = store_.StoreResult(Result(UserSlot(ResultKind::kView, "bob"), 3.0), "server");
  Reader reader(path_);
  EXPECT_EQ(reader.GetResult(second)->lifecycle_actor, "server");

  store_.Activate(second, "admin-ann", "better validation");
  EXPECT_EQ(reader.GetResult(first)->lifecycle_actor, "admin-ann");  // it replaced the first
  EXPECT_EQ(reader.GetResult(second)->lifecycle_actor, "admin-ann");

  store_.Rollback(slot, "admin-bob", "users report drift");
  HistoryFilter filter;
  filter.user = "alice";
  const auto page = reader.History(filter);
  ASSERT_EQ(page.results.size(), 2u);
  for (const auto& r : page.results) EXPECT_EQ(r.lifecycle_actor, "admin-bob") << r.id;
  EXPECT_EQ(reader.GetResult(other)->lifecycle_actor, "server");  // untouched by either
  // Profiles need no audit lookup: the field stays empty there.
  for (const auto& r : reader.ActiveProfileResults("bench-1")) EXPECT_EQ(r.lifecycle_actor, "");
}

TEST_F(ResultsTest, TheDatabaseAllowsOnlyOneActiveResultPerSlot) {
  const ResultSlot slot = DeviceSlot(ResultKind::kPhantom, "phantom-1");
  std::vector<std::int64_t> ids;
  for (int i = 0; i < 5; ++i) ids.push_back(store_.StoreResult(Result(slot, i), "server"));
  Reader reader(path_);
  HistoryFilter active;
  active.kind = ResultKind::kPhantom;
  active.status = ResultStatus::kActive;
  const auto page = reader.History(active);
  ASSERT_EQ(page.results.size(), 1u);
  EXPECT_EQ(page.results[0].id, ids.back());
  // Retiring the active one leaves the slot empty (profiles then fall back further).
  store_.Retire(ids.back(), "admin", "bad data");
  EXPECT_TRUE(reader.History(active).results.empty());
  EXPECT_THROW(store_.Rollback(slot, "admin", "x"), std::invalid_argument);
}

TEST_F(ResultsTest, ProfilesFallBackFromUserApplicationToUserToApplicationToDevice) {
  store_.AddUser("alice");
  store_.AddUser("bob");
  store_.AddApplication("surgery");
  // Device defaults for view (both eyes) and the PHANToM.
  store_.StoreResult(Result(DeviceSlot(ResultKind::kView, "tracker-1", Eye::kLeft), 10), "lab");
  store_.StoreResult(Result(DeviceSlot(ResultKind::kView, "tracker-1", Eye::kRight), 11), "lab");
  store_.StoreResult(Result(DeviceSlot(ResultKind::kPhantom, "phantom-1"), 12), "lab");
  // The surgery application's world frame, and Alice's own world frame in surgery.
  ResultSlot app_world;
  app_world.kind = ResultKind::kWorld;
  app_world.scope = Scope::kApplication;
  app_world.application = "surgery";
  store_.StoreResult(Result(app_world, 20), "lab");
  ResultSlot alice_surgery_world = app_world;
  alice_surgery_world.scope = Scope::kUserApplication;
  alice_surgery_world.user = "alice";
  store_.StoreResult(Result(alice_surgery_world, 21), "lab");
  // Alice calibrated only her left eye so far.
  store_.StoreResult(Result(UserSlot(ResultKind::kView, "alice", Eye::kLeft), 30), "lab");

  Reader reader(path_);
  const Profile alice = reader.ActiveProfile({"alice", "surgery", "bench-1"});
  auto value = [](const Profile& p, ResultKind kind, std::optional<Eye> eye) {
    const ProfileEntry* e = p.Find(kind, eye);
    return e ? e->result.estimate["value_mm"].get<double>() : -1.0;
  };
  auto source = [](const Profile& p, ResultKind kind, std::optional<Eye> eye) {
    return p.Find(kind, eye)->source;
  };
  EXPECT_EQ(value(alice, ResultKind::kView, Eye::kLeft), 30);  // her own eye
  EXPECT_EQ(source(alice, ResultKind::kView, Eye::kLeft), Scope::kUser);
  EXPECT_EQ(value(alice, ResultKind::kView, Eye::kRight), 11);  // the workbench default
  EXPECT_EQ(source(alice, ResultKind::kView, Eye::kRight), Scope::kDevice);
  EXPECT_EQ(value(alice, ResultKind::kWorld, std::nullopt), 21);
  EXPECT_EQ(source(alice, ResultKind::kWorld, std::nullopt), Scope::kUserApplication);
  EXPECT_EQ(value(alice, ResultKind::kPhantom, std::nullopt), 12);
  EXPECT_EQ(alice.entries.size(), 4u);

  const Profile bob = reader.ActiveProfile({"bob", "surgery", std::nullopt});
  EXPECT_EQ(value(bob, ResultKind::kWorld, std::nullopt), 20);  // the application default
  EXPECT_EQ(source(bob, ResultKind::kWorld, std::nullopt), Scope::kApplication);
  EXPECT_EQ(value(bob, ResultKind::kView, Eye::kLeft), 10);

  // An application never seen before: the user's application-independent results.
  const Profile alice_new = reader.ActiveProfile({"alice", "brand-new-app", std::nullopt});
  EXPECT_EQ(value(alice_new, ResultKind::kView, Eye::kLeft), 30);
  EXPECT_EQ(alice_new.Find(ResultKind::kWorld), nullptr);

  EXPECT_THROW(reader.ActiveProfile({"carol", "surgery", std::nullopt}), std::invalid_argument);
  EXPECT_THROW(reader.ActiveProfile({"alice", "surgery", "bench-9"}), std::invalid_argument);

  // A second workbench with its own PHANToM default makes the workbench necessary.
  AddWorkbench(store_, "bench-2");
  ResultSlot other = DeviceSlot(ResultKind::kPhantom, "phantom-1");
  other.workbench = "bench-2";
  store_.StoreResult(Result(other, 13), "lab");
  EXPECT_THROW(reader.ActiveProfile({"bob", "surgery", std::nullopt}), std::invalid_argument);
  EXPECT_EQ(value(reader.ActiveProfile({"bob", "surgery", "bench-2"}), ResultKind::kPhantom,
                  std::nullopt),
            13);
}

TEST_F(ResultsTest, HistoryFiltersAndPagesNewestFirst) {
  const auto session = store_.OpenSession([] {
    auto spec = Spec("eye-alice", MeasurementKind::kEyeAlignment, "tracker-1");
    spec.user = "alice";
    return spec;
  }());
  (void)session;
  std::vector<std::int64_t> alice_ids;
  for (int i = 0; i < 25; ++i) {
    auto r = Result(UserSlot(ResultKind::kView, "alice", i % 2 ? Eye::kRight : Eye::kLeft), i,
                    1000 + i, ResultStatus::kCandidate);
    r.source_sessions = {"eye-alice"};
    alice_ids.push_back(store_.StoreResult(r, "server"));
    store_.StoreResult(Result(UserSlot(ResultKind::kTouch, "bob"), i, 1000 + i), "server");
  }
  store_.StoreResult(Result(DeviceSlot(ResultKind::kPhantom, "phantom-1"), 1, 5000), "server");
  Reader reader(path_);

  HistoryFilter filter;
  filter.user = "alice";
  filter.limit = 10;
  std::vector<std::int64_t> seen;
  int pages = 0;
  for (;;) {
    const HistoryPage page = reader.History(filter);
    ++pages;
    for (const auto& r : page.results) {
      EXPECT_EQ(r.slot.user, "alice");
      EXPECT_EQ(r.source_sessions, std::vector<std::string>{"eye-alice"});
      seen.push_back(r.id);
    }
    if (!page.next_before_id) break;
    filter.before_id = page.next_before_id;
  }
  EXPECT_EQ(pages, 3);
  EXPECT_EQ(seen, std::vector<std::int64_t>(alice_ids.rbegin(), alice_ids.rend()));

  HistoryFilter window;
  window.kind = ResultKind::kTouch;
  window.from_us = 1010;
  window.to_us = 1015;
  const auto in_window = reader.History(window).results;
  ASSERT_EQ(in_window.size(), 5u);
  for (const auto& r : in_window) {
    EXPECT_GE(r.created_us, 1010);
    EXPECT_LT(r.created_us, 1015);
    EXPECT_EQ(r.slot.user, "bob");
  }
  HistoryFilter by_device;
  by_device.device = "phantom-1";
  EXPECT_EQ(reader.History(by_device).results.size(), 1u);
  HistoryFilter active_touch;
  active_touch.kind = ResultKind::kTouch;
  active_touch.status = ResultStatus::kActive;
  EXPECT_EQ(reader.History(active_touch).results.size(), 1u);
  HistoryFilter bad;
  bad.limit = 0;
  EXPECT_THROW(reader.History(bad), std::invalid_argument);
}

TEST_F(ResultsTest, ResultsAreValidatedNamingTheField) {
  auto expect_refused = [&](const ResultRecord& r, const std::string& needle) {
    try {
      store_.StoreResult(r, "server");
      ADD_FAILURE() << "expected an error mentioning " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  auto r = Result(UserSlot(ResultKind::kView, "alice", Eye::kLeft), 1);
  r.estimate["offset_mm"] = {1.0, std::nan(""), 2.0};
  expect_refused(r, "result.estimate.offset_mm[1]: not a finite number");
  r = Result(UserSlot(ResultKind::kPhantom, "alice", Eye::kLeft), 1);
  expect_refused(r, "slot.eye: only view results have an eye");
  r = Result(UserSlot(ResultKind::kView, ""), 1);
  expect_refused(r, "slot.user: required for scope user");
  r = Result(DeviceSlot(ResultKind::kPhantom, "phantom-9"), 1);
  expect_refused(r, "unknown device 'phantom-9'");
  r = Result(UserSlot(ResultKind::kTouch, "alice"), 1);
  r.source_sessions = {"never-recorded"};
  expect_refused(r, "unknown session 'never-recorded'");
  r = Result(UserSlot(ResultKind::kTouch, "alice"), 1);
  r.status = ResultStatus::kRetired;
  expect_refused(r, "result.status");
  Reader reader(path_);
  EXPECT_TRUE(reader.History({}).results.empty());  // nothing half-stored
}

}  // namespace
}  // namespace colocate::storage

namespace colocate::storage {
namespace {

// Staleness follows the chain: a pivot computed with a tracker result that was computed with a
// PHANToM result goes stale when that PHANToM result is replaced, although its own input (the
// tracker) is still active; re-deriving the tracker leaves the pivot stale until it is re-derived.
TEST_F(ResultsTest, StalenessFollowsTheChainThroughStaleInputs) {
  const auto phantom =
      store_.StoreResult(Result(DeviceSlot(ResultKind::kPhantom, "phantom-1"), 1), "lab");
  ResultRecord tracker = Result(DeviceSlot(ResultKind::kTracker, "tracker-1"), 2);
  tracker.inputs[ResultKind::kPhantom] = phantom;
  const auto tracker_id = store_.StoreResult(tracker, "lab");
  ResultRecord pivot = Result(DeviceSlot(ResultKind::kPivot, "tracker-1"), 3);
  pivot.inputs[ResultKind::kTracker] = tracker_id;
  const auto pivot_id = store_.StoreResult(pivot, "lab");
  Reader reader(path_);
  EXPECT_FALSE(reader.GetResult(tracker_id)->stale);
  EXPECT_FALSE(reader.GetResult(pivot_id)->stale);

  const auto phantom_2 =
      store_.StoreResult(Result(DeviceSlot(ResultKind::kPhantom, "phantom-1"), 4), "lab");
  EXPECT_TRUE(reader.GetResult(tracker_id)->stale);
  EXPECT_TRUE(reader.GetResult(pivot_id)->stale);  // through the tracker

  ResultRecord tracker_2 = Result(DeviceSlot(ResultKind::kTracker, "tracker-1"), 5);
  tracker_2.inputs[ResultKind::kPhantom] = phantom_2;
  const auto tracker_2_id = store_.StoreResult(tracker_2, "lab");
  EXPECT_FALSE(reader.GetResult(tracker_2_id)->stale);
  EXPECT_TRUE(reader.GetResult(pivot_id)->stale);  // its tracker is now replaced
}

}  // namespace
}  // namespace colocate::storage

namespace colocate::storage {
namespace {

// The device state is made of every active device result, however many user results came after
// (the newest 10,000 active results of any scope left an old PHANToM table out).
TEST_F(ResultsTest, ActiveDeviceResultsIgnoreHowManyUserResultsCameLater) {
  const auto phantom =
      store_.StoreResult(Result(DeviceSlot(ResultKind::kPhantom, "phantom-1"), 1), "server");
  std::vector<ResultRecord> later;
  for (int i = 0; i < 10'050; ++i) {
    later.push_back(Result(UserSlot(ResultKind::kTouch, "user-" + std::to_string(i)), 2));
  }
  store_.StoreResults(later, "server");  // one transaction
  Reader reader(path_);
  const auto device = reader.ActiveDeviceResults("bench-1");
  ASSERT_EQ(device.size(), 1u);
  EXPECT_EQ(device.front().id, phantom);
  EXPECT_TRUE(reader.ActiveDeviceResults("bench-2").empty());
}

// One hotspot per tool (issue 13, audit): a second tracker with its own device pivot made every
// profile on the workbench fail ("two device defaults for pivot (bench-1/tracker-1 and
// bench-1/tracker-2); name the workbench"), even alice's whose own pivot outranked both.
TEST_F(ResultsTest, TwoTrackersWithDevicePivotsGiveTwoHotspotsAndAUsersPivotOutranksItsToolsOnly) {
  store_.AddDevice("bench-1", DeviceKind::kTracker, "tracker-2");
  store_.AddUser("alice");
  store_.AddUser("bob");
  const auto pivot_1 =
      store_.StoreResult(Result(DeviceSlot(ResultKind::kPivot, "tracker-1"), 150), "lab");
  const auto pivot_2 =
      store_.StoreResult(Result(DeviceSlot(ResultKind::kPivot, "tracker-2"), 160), "lab");
  // alice pivoted the tool of tracker-2: her result's tool is her session's device.
  SessionSpec spec = Spec("alice-pivot", MeasurementKind::kPivot, "tracker-2");
  spec.user = "alice";
  store_.OpenSession(spec);
  ResultRecord own = Result(UserSlot(ResultKind::kPivot, "alice"), 170);
  own.source_sessions = {"alice-pivot"};
  const auto alice_pivot = store_.StoreResult(own, "lab");

  Reader reader(path_);
  auto hotspots = [](const Profile& p) {
    std::vector<std::tuple<std::string, std::int64_t, Scope>> out;
    for (const ProfileEntry& e : p.entries) {
      if (e.result.slot.kind == ResultKind::kPivot) {
        out.emplace_back(HotspotTool(e.result), e.result.id, e.source);
      }
    }
    return out;
  };
  using Hotspots = std::vector<std::tuple<std::string, std::int64_t, Scope>>;
  // bob has no pivot of his own: both tools' defaults, by tool name.
  EXPECT_EQ(
      hotspots(reader.ActiveProfile({"bob", std::nullopt, "bench-1"})),
      (Hotspots{{"tracker-1", pivot_1, Scope::kDevice}, {"tracker-2", pivot_2, Scope::kDevice}}));
  // alice's own pivot replaces tracker-2's default only.
  const Profile alice = reader.ActiveProfile({"alice", std::nullopt, "bench-1"});
  EXPECT_EQ(hotspots(alice), (Hotspots{{"tracker-1", pivot_1, Scope::kDevice},
                                       {"tracker-2", alice_pivot, Scope::kUser}}));
  ASSERT_NE(alice.FindHotspot(ResultKind::kPivot, "tracker-2"), nullptr);
  EXPECT_EQ(alice.FindHotspot(ResultKind::kPivot, "tracker-2")->result.id, alice_pivot);
  EXPECT_EQ(alice.FindHotspot(ResultKind::kTouch, "tracker-2"), nullptr);

  // The precedence comes before the conflict check: a second workbench with a default for
  // tracker-2 makes bob's workbench-less profile ambiguous for that tool, never alice's, whose
  // own pivot for tracker-2 outranks both defaults.
  AddWorkbench(store_, "bench-2");
  store_.AddDevice("bench-2", DeviceKind::kTracker, "tracker-2");
  ResultSlot other = DeviceSlot(ResultKind::kPivot, "tracker-2");
  other.workbench = "bench-2";
  const auto pivot_2_bench_2 = store_.StoreResult(Result(other, 180), "lab");
  try {
    reader.ActiveProfile({"bob", std::nullopt, std::nullopt});
    ADD_FAILURE() << "two workbenches' defaults for tracker-2 were not refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pivot of tool 'tracker-2'"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(
      hotspots(reader.ActiveProfile({"alice", std::nullopt, std::nullopt})),
      (Hotspots{{"tracker-1", pivot_1, Scope::kDevice}, {"tracker-2", alice_pivot, Scope::kUser}}));
  // In any order: the server lists the device results first (StatePublisher).
  std::vector<ResultRecord> records;
  for (const auto id : {pivot_1, pivot_2, pivot_2_bench_2, alice_pivot}) {
    records.push_back(*reader.GetResult(id));
  }
  const std::vector<const ResultRecord*> device_first{&records[0], &records[1], &records[2],
                                                      &records[3]};
  EXPECT_EQ(
      hotspots(ComposeProfile("alice", std::nullopt, device_first)),
      (Hotspots{{"tracker-1", pivot_1, Scope::kDevice}, {"tracker-2", alice_pivot, Scope::kUser}}));
}

}  // namespace
}  // namespace colocate::storage
