// Two trackers on one workbench, each with its own device pivot (issue 13, audit). Before, the
// second device pivot stopped every profile of the workbench from updating: the server logged
// "profile of user 'alice' application '' not published: profile: two device defaults for pivot
// (bench-1/tracker and bench-1/tracker-2); name the workbench" and alice's profile kept its old
// revision, her own pivot never reaching her applications. Now a profile carries one hotspot per
// tool, the fallback chain applied per tool.
#include <map>

#include "tests/server/core/profile_watcher.hpp"
#include "tests/server/core/server_test_support.hpp"

namespace colocate::server::testing {
namespace {

class TwoTrackersTest : public ::testing::Test {
 protected:
  TwoTrackersTest()
      : dir_(TestDir()),
        db_((dir_ / "colocate.db").string()),
        domain_(dds::testing::TestDomainId()),
        server_(db_, domain_, dds::testing::TestPartition()) {}
  ~TwoTrackersTest() override { std::filesystem::remove_all(dir_); }

  dds::ParticipantOptions Options(const std::string& name) const {
    return dds::testing::TestParticipantOptions(domain_, name);
  }
  // Records a pivot session of `device` (for `user` when not empty).
  void Record(Clients& c, const std::string& session, const std::string& device,
              const std::string& user, unsigned seed) {
    const auto ack =
        c.ingest.Call(Batch(Header(session, storage::MeasurementKind::kPivot, device, user),
                            PivotMeasurements(SimulatedPivot(seed))),
                      20s);
    ASSERT_TRUE(ack.has_value()) << session << ": no ack";
    ASSERT_EQ(ack->status(), STATUS_OK) << session << ": " << ack->message();
  }
  // Solves a pivot session; returns the active result's id (0 on failure).
  std::int64_t Solve(Clients& c, const std::string& session, const std::string& user) {
    const auto reply = c.solve.Call(SolveOf(storage::ResultKind::kPivot, {session}, user), 60s);
    EXPECT_TRUE(reply.has_value()) << session << ": no solve reply";
    if (!reply) return 0;
    EXPECT_EQ(reply->status(), STATUS_OK) << session << ": " << reply->message();
    EXPECT_EQ(reply->lifecycle(), LIFECYCLE_ACTIVE) << session;
    return reply->result_id();
  }

  std::filesystem::path dir_;
  std::string db_;
  int domain_;
  ServerProcess server_;
};

// tool -> result id of a published profile's pivot hotspots.
std::map<std::string, std::int64_t> PivotTips(const UserProfile& p) {
  std::map<std::string, std::int64_t> tips;
  for (const HotspotMsg& h : p.hotspots()) {
    if (h.method() == RESULT_PIVOT) tips[h.tool()] = h.result_id();
  }
  return tips;
}

// The audit's reproduction: pivot sessions s1 (--device tracker), s2 (--device tracker-2), s3
// (--user alice, tracker's tool), each solved.
TEST_F(TwoTrackersTest, AUsersProfileStillUpdatesWithTwoTrackersDevicePivots) {
  server_.Start();
  Clients c(Options("measure"));
  dds::Participant application(Options("application"));
  ProfileWatcher watcher(application);
  Record(c, "s1", "tracker", "", 41);
  Record(c, "s2", "tracker-2", "", 42);
  Record(c, "s3", "tracker", "alice", 43);
  Record(c, "bob-pivot", "tracker", "bob", 44);  // bob: registered, no result of his own

  const std::int64_t s1 = Solve(c, "s1", "");
  const auto before = watcher.WaitFor({"alice", ""}, 20s, [&](const UserProfile& p) {
    return PivotTips(p) == std::map<std::string, std::int64_t>{{"tracker", s1}};
  });
  ASSERT_TRUE(before.has_value()) << "alice's profile never held tracker's device pivot";

  const std::int64_t s2 = Solve(c, "s2", "");
  const std::int64_t s3 = Solve(c, "s3", "alice");
  ASSERT_NE(s2, 0);
  ASSERT_NE(s3, 0);
  // alice's own pivot for tracker's tool outranks that tool's default; tracker-2 keeps its own.
  const std::map<std::string, std::int64_t> expected{{"tracker", s3}, {"tracker-2", s2}};
  const auto after = watcher.WaitFor(
      {"alice", ""}, 20s, [&](const UserProfile& p) { return PivotTips(p) == expected; });
  ASSERT_TRUE(after.has_value()) << "alice's profile did not update: it holds "
                                 << watcher.All()[{"alice", ""}].hotspots().size()
                                 << " hotspot(s) at revision "
                                 << watcher.All()[{"alice", ""}].revision()
                                 << " (before: " << before->revision() << ")";
  EXPECT_GT(after->revision(), before->revision());
  // Everyone else's: both tools' device pivots.
  const std::map<std::string, std::int64_t> defaults{{"tracker", s1}, {"tracker-2", s2}};
  EXPECT_TRUE(
      watcher
          .WaitFor({"bob", ""}, 20s, [&](const UserProfile& p) { return PivotTips(p) == defaults; })
          .has_value())
      << "bob's profile does not hold both trackers' device pivots";
}

}  // namespace
}  // namespace colocate::server::testing
