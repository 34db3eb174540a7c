// At-most-once across a crash: a solve, an activation or a rollback the server committed is never
// run again when the server dies before its reply gets out and the client resends the request
// (same client id, same request id) to the restarted server. The in-memory reply cache is gone
// then; only the request's durable record, stored with the change, can answer.
#include <thread>

#include "storage/reader.hpp"
#include "tests/server/core/server_test_support.hpp"

namespace colocate::server::testing {
namespace {

class AtMostOnceTest : public ::testing::Test {
 protected:
  AtMostOnceTest()
      : dir_(TestDir()),
        db_((dir_ / "colocate.db").string()),
        domain_(dds::testing::TestDomainId()),
        server_(db_, domain_, dds::testing::TestPartition()) {}
  ~AtMostOnceTest() override { std::filesystem::remove_all(dir_); }

  std::vector<storage::ResultRecord> Results() {
    storage::Reader reader(db_);
    storage::HistoryFilter all;
    return reader.History(all).results;
  }
  std::optional<std::int64_t> ActivePivot() {
    for (const auto& r : Results()) {
      if (r.status == storage::ResultStatus::kActive) return r.id;
    }
    return std::nullopt;
  }
  // Waits until the database holds `count` results (the server committed).
  bool WaitForResults(std::size_t count) {
    for (int i = 0; i < 600; ++i) {
      if (Results().size() >= count) return true;
      std::this_thread::sleep_for(50ms);
    }
    return false;
  }
  // The server dies (SIGKILL: no reply, no clean stop) and a new one starts on the same file.
  void CrashAndRestart() {
    server_.Kill();
    server_.Start();
  }

  std::filesystem::path dir_;
  std::string db_;
  int domain_;
  ServerProcess server_;
};

TEST_F(AtMostOnceTest, ARequestCommittedBeforeACrashIsAnsweredAfterTheRestartNotRunAgain) {
  server_.Start();
  Clients c(dds::testing::TestParticipantOptions(domain_, "at-most-once"));
  for (const char* session : {"p1", "p2", "p3"}) {
    const auto ack =
        c.ingest.Call(Batch(Header(session, storage::MeasurementKind::kPivot, "tracker"),
                            PivotMeasurements(SimulatedPivot(static_cast<unsigned>(session[1])))),
                      20s);
    ASSERT_TRUE(ack && ack->status() == STATUS_OK);
  }

  // A solve is committed; its client (and the reply) is gone before the reply could be read.
  std::int64_t first = 0;
  std::uint64_t id = 0;
  {
    dds::ServiceClient<dds::SolveService> solve(c.participant, "crash-solver");
    ASSERT_TRUE(solve.WaitForServer(20s));
    id = solve.Send(SolveOf(storage::ResultKind::kPivot, {"p1"}));
    ASSERT_TRUE(WaitForResults(1));
    first = Results().front().id;
  }
  CrashAndRestart();
  {
    // The same client id and request id: the same request, resent.
    dds::ServiceClient<dds::SolveService> solve(c.participant, "crash-solver");
    const auto reply = solve.Call(SolveOf(storage::ResultKind::kPivot, {"p1"}), 30s, id);
    ASSERT_TRUE(reply.has_value());
    EXPECT_EQ(reply->status(), STATUS_OK) << reply->message();
    EXPECT_EQ(reply->result_id(), first) << "the resend got a new result";
  }
  EXPECT_EQ(Results().size(), 1u) << "the solve ran twice";

  // Two more results: p2 replaces p1, p3 replaces p2.
  for (const char* session : {"p2", "p3"}) {
    const auto reply = c.solve.Call(SolveOf(storage::ResultKind::kPivot, {session}), 30s);
    ASSERT_TRUE(reply && reply->status() == STATUS_OK);
  }
  const auto results = Results();  // newest first
  ASSERT_EQ(results.size(), 3u);
  const std::int64_t r3 = results[0].id, r2 = results[1].id;
  ASSERT_EQ(ActivePivot(), r3);

  // A rollback (r3 -> r2) is committed; the server dies before its reply gets out.
  RollbackRequest rollback;
  rollback.kind(RESULT_PIVOT);
  rollback.scope(SCOPE_DEVICE);
  rollback.workbench("bench-1");
  rollback.device("tracker");
  rollback.server_workbench("bench-1");
  {
    dds::ServiceClient<dds::RollbackService> admin(c.participant, "crash-admin");
    ASSERT_TRUE(admin.WaitForServer(20s));
    id = admin.Send(rollback);
    for (int i = 0; i < 600 && ActivePivot() != r2; ++i) std::this_thread::sleep_for(50ms);
    ASSERT_EQ(ActivePivot(), r2);
  }
  CrashAndRestart();
  {
    dds::ServiceClient<dds::RollbackService> admin(c.participant, "crash-admin");
    const auto reply = admin.Call(rollback, 30s, id);
    ASSERT_TRUE(reply.has_value());
    EXPECT_EQ(reply->status(), STATUS_OK) << reply->message();
    EXPECT_EQ(reply->active_result_id(), r2);
    EXPECT_EQ(reply->previous_result_id(), r3);
  }
  EXPECT_EQ(ActivePivot(), r2) << "the rollback went back two steps";

  // An activation (r3 again) is committed; the server dies; the resend does not run it again.
  ActivateRequest activate;
  activate.result_id(r3);
  activate.server_workbench("bench-1");
  {
    dds::ServiceClient<dds::ActivateService> admin(c.participant, "crash-activator");
    ASSERT_TRUE(admin.WaitForServer(20s));
    id = admin.Send(activate);
    for (int i = 0; i < 600 && ActivePivot() != r3; ++i) std::this_thread::sleep_for(50ms);
    ASSERT_EQ(ActivePivot(), r3);
  }
  CrashAndRestart();
  {
    dds::ServiceClient<dds::ActivateService> admin(c.participant, "crash-activator");
    const auto reply = admin.Call(activate, 30s, id);
    ASSERT_TRUE(reply.has_value());
    EXPECT_EQ(reply->status(), STATUS_OK) << reply->message();
    EXPECT_EQ(reply->active_result_id(), r3);
    EXPECT_EQ(reply->previous_result_id(), r2);
  }
  storage::Reader reader(db_);
  int activations = 0;
  for (const auto& e : reader.AuditLog(std::nullopt)) {
    activations += e.actor == "crash-activator" && e.action == "activate" ? 1 : 0;
  }
  EXPECT_EQ(activations, 1) << "the activation ran twice";
}

// A request id the server has not seen from this client is a new request, after a restart too.
TEST_F(AtMostOnceTest, ANewRequestAfterARestartRuns) {
  server_.Start();
  Clients c(dds::testing::TestParticipantOptions(domain_, "at-most-once-new"));
  for (const char* session : {"q1", "q2"}) {
    const auto ack = c.ingest.Call(
        Batch(Header(session, storage::MeasurementKind::kPivot, "tracker"),
              PivotMeasurements(SimulatedPivot(static_cast<unsigned>(session[1]) + 10))),
        20s);
    ASSERT_TRUE(ack && ack->status() == STATUS_OK);
  }
  dds::ServiceClient<dds::SolveService> solve(c.participant, "steady-solver");
  const auto one = solve.Call(SolveOf(storage::ResultKind::kPivot, {"q1"}), 30s);
  ASSERT_TRUE(one && one->status() == STATUS_OK);
  CrashAndRestart();
  const auto two = solve.Call(SolveOf(storage::ResultKind::kPivot, {"q2"}), 30s);  // request 2
  ASSERT_TRUE(two && two->status() == STATUS_OK) << (two ? two->message() : "no reply");
  EXPECT_NE(two->result_id(), one->result_id());
  EXPECT_EQ(Results().size(), 2u);
}

}  // namespace
}  // namespace colocate::server::testing
