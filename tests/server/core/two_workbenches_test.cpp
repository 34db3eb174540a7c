// Two workbenches on one domain and partition (issue 13): each request names its workbench and
// only that workbench's server answers or acts. Before, the other server's quick refusal ("this
// server serves workbench ...") raced the right server's answer, and an activation by result id
// ran on both servers, each on its own result of that id.
#include <thread>

#include "storage/reader.hpp"
#include "tests/server/core/server_test_support.hpp"

namespace colocate::server::testing {
namespace {

class TwoWorkbenchesTest : public ::testing::Test {
 protected:
  TwoWorkbenchesTest()
      : dir_(TestDir()),
        domain_(dds::testing::TestDomainId()),
        partition_(dds::testing::TestPartition()),
        a_((dir_ / "a.db").string(), domain_, partition_, "bench-a"),
        b_((dir_ / "b.db").string(), domain_, partition_, "bench-b") {}
  ~TwoWorkbenchesTest() override { std::filesystem::remove_all(dir_); }

  // The pivot results of one server's file, newest first.
  std::vector<storage::ResultRecord> Results(const std::string& db) {
    storage::Reader reader(db);
    return reader.History(storage::HistoryFilter{}).results;
  }
  std::int64_t Active(const std::string& db) {
    for (const auto& r : Results(db)) {
      if (r.status == storage::ResultStatus::kActive) return r.id;
    }
    return 0;
  }

  std::filesystem::path dir_;
  int domain_;
  std::string partition_;
  ServerProcess a_, b_;
};

TEST_F(TwoWorkbenchesTest, OnlyTheNamedWorkbenchsServerAnswersAndActs) {
  a_.Start();
  b_.Start();
  Clients c(dds::testing::TestParticipantOptions(domain_, "two-benches"));
  // Both servers match every client: wait until both have, so the other one could answer.
  ASSERT_TRUE(c.ingest.WaitForServers(2, 20s));
  ASSERT_TRUE(c.solve.WaitForServers(2, 20s));
  ASSERT_TRUE(c.history.WaitForServers(2, 20s));
  ASSERT_TRUE(c.activate.WaitForServers(2, 20s));
  ASSERT_TRUE(c.rollback.WaitForServers(2, 20s));

  // Each workbench records and solves twice: two results on each, the second active.
  for (const std::string bench : {"bench-a", "bench-b"}) {
    for (const char* session : {"p1", "p2"}) {
      const auto ack = c.ingest.Call(
          Batch(Header(session, storage::MeasurementKind::kPivot, "tracker", "", "", bench),
                PivotMeasurements(SimulatedPivot(static_cast<unsigned>(session[1])))),
          20s);
      ASSERT_TRUE(ack.has_value()) << bench;
      ASSERT_EQ(ack->status(), STATUS_OK) << bench << ": " << ack->message();
      SolveRequest solve = SolveOf(storage::ResultKind::kPivot, {session});
      solve.workbench(bench);
      const auto reply = c.solve.Call(solve, 30s);
      ASSERT_TRUE(reply.has_value()) << bench;
      ASSERT_EQ(reply->status(), STATUS_OK) << bench << ": " << reply->message();
    }
  }
  const std::string db_a = (dir_ / "a.db").string(), db_b = (dir_ / "b.db").string();
  ASSERT_EQ(Results(db_a).size(), 2u);
  ASSERT_EQ(Results(db_b).size(), 2u);
  const std::int64_t b_active = Active(db_b);

  // Activating result 1 of bench-a: bench-b, which has a result 1 of its own, does nothing.
  ActivateRequest activate;
  activate.result_id(Results(db_a).back().id);
  activate.server_workbench("bench-a");
  const auto activated = c.activate.Call(activate, 20s);
  ASSERT_TRUE(activated.has_value());
  EXPECT_EQ(activated->status(), STATUS_OK) << activated->message();
  EXPECT_EQ(Active(db_a), Results(db_a).back().id);
  std::this_thread::sleep_for(500ms);  // time for a wrong server to act
  EXPECT_EQ(Active(db_b), b_active) << "bench-b's server activated a result meant for bench-a";

  // A request that names no workbench is refused by each server, naming itself; none acts.
  const std::int64_t a_active = Active(db_a);
  RollbackRequest rollback;
  rollback.kind(RESULT_PIVOT);
  rollback.scope(SCOPE_DEVICE);
  rollback.workbench("bench-b");
  rollback.device("tracker");
  const auto unnamed = c.rollback.Call(rollback, 20s);
  ASSERT_TRUE(unnamed.has_value());
  EXPECT_EQ(unnamed->status(), STATUS_INVALID_ARGUMENT) << unnamed->message();
  EXPECT_NE(unnamed->message().find("server_workbench: empty"), std::string::npos)
      << unnamed->message();
  EXPECT_TRUE(unnamed->message().find("this server serves 'bench-a'") != std::string::npos ||
              unnamed->message().find("this server serves 'bench-b'") != std::string::npos)
      << unnamed->message();
  std::this_thread::sleep_for(500ms);  // time for a wrong server to act
  EXPECT_EQ(Active(db_a), a_active) << "a request naming no workbench rolled back bench-a";
  EXPECT_EQ(Active(db_b), b_active) << "a request naming no workbench rolled back bench-b";

  // Rolling back bench-b's tracker pivot leaves bench-a's.
  rollback.server_workbench("bench-b");
  const auto rolled = c.rollback.Call(rollback, 20s);
  ASSERT_TRUE(rolled.has_value());
  EXPECT_EQ(rolled->status(), STATUS_OK) << rolled->message();
  EXPECT_NE(Active(db_b), b_active);
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(Active(db_a), a_active) << "bench-a's server rolled back bench-b's slot";

  // The history of each names only its own results, every time (no race between the two).
  for (int round = 0; round < 5; ++round) {
    for (const std::string bench : {"bench-a", "bench-b"}) {
      HistoryRequest history;
      history.limit(100);
      history.server_workbench(bench);
      const auto reply = c.history.Call(history, 20s);
      ASSERT_TRUE(reply.has_value());
      ASSERT_EQ(reply->status(), STATUS_OK) << reply->message();
      ASSERT_EQ(reply->results().size(), 2u);
      for (const auto& r : reply->results()) EXPECT_EQ(r.workbench(), bench);
    }
  }
}

}  // namespace
}  // namespace colocate::server::testing
