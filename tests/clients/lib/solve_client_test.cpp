// SolveClient and AdminClient against real Solve / History / Activate / Rollback service
// endpoints in this process: each of several concurrent callers gets its own reply, refusals
// come back with the server's status and message, and no server is a clear error.
#include "clients/lib/solve_client.hpp"

#include <gtest/gtest.h>

#include <future>
#include <thread>

#include "clients/lib/admin_client.hpp"
#include "tests/clients/lib/service_test_support.hpp"

namespace colocate::client {
namespace {

using namespace std::chrono_literals;
using testing::TestConnectionOptions;

// Answers "solved <first session>" with result id = 1000 + the number of sessions, metrics
// and a warning; refuses the session "missing" as the real server refuses unknown sessions.
std::optional<SolveReply> AnswerSolve(const SolveRequest& request) {
  SolveReply reply;
  if (request.sessions().front() == "missing") {
    reply.status(STATUS_NOT_FOUND);
    reply.message("sessions[0]: unknown session 'missing'");
    return reply;
  }
  reply.status(STATUS_OK);
  reply.message("solved " + request.sessions().front() + " for " + request.user());
  reply.result_id(1000 + static_cast<std::int64_t>(request.sessions().size()));
  reply.lifecycle(request.kind() == RESULT_VIEW ? LIFECYCLE_ACTIVE : LIFECYCLE_CANDIDATE);
  reply.lifecycle_reason(request.kind() == RESULT_VIEW ? "" : "rms_mm 2.5 > 1.0");
  MetricMsg metric;
  metric.name("rms_mm");
  metric.value(0.25);
  reply.metrics().push_back(metric);
  reply.warnings().push_back("only " + std::to_string(request.sessions().size()) + " session");
  reply.estimate_json("{\"p_receiver_eye_mm\": [1, 2, 3]}");
  return reply;
}

TEST(SolveClientTest, ConcurrentSolvesEachGetTheirOwnReply) {
  const int domain = dds::testing::TestDomainId();
  testing::TestService<dds::SolveService> server(domain, AnswerSolve);
  Connection connection(TestConnectionOptions(domain));
  SolveClient client(connection);
  std::vector<std::future<SolveOutcome>> replies;
  for (int i = 0; i < 8; ++i) {
    replies.push_back(std::async(std::launch::async, [&client, i] {
      SolveSpec spec;
      spec.kind = storage::ResultKind::kView;
      spec.user = "user" + std::to_string(i);
      spec.sessions.assign(static_cast<std::size_t>(i % 3 + 1), "eye-" + std::to_string(i));
      return client.Solve(spec, 10s);
    }));
  }
  for (int i = 0; i < 8; ++i) {
    const SolveOutcome o = replies[static_cast<std::size_t>(i)].get();
    EXPECT_TRUE(o.ok());
    EXPECT_EQ(o.message, "solved eye-" + std::to_string(i) + " for user" + std::to_string(i));
    EXPECT_EQ(o.result_id, 1000 + i % 3 + 1);
    EXPECT_EQ(o.lifecycle, LIFECYCLE_ACTIVE);
    ASSERT_EQ(o.metrics.size(), 1u);
    EXPECT_EQ(o.metrics[0].first, "rms_mm");
    EXPECT_DOUBLE_EQ(o.metrics[0].second, 0.25);
  }
  EXPECT_EQ(server.requests(), 8);
}

TEST(SolveClientTest, ACandidateSaysWhyAndARefusalCarriesTheServersMessage) {
  const int domain = dds::testing::TestDomainId();
  testing::TestService<dds::SolveService> server(domain, AnswerSolve);
  Connection connection(TestConnectionOptions(domain));
  SolveClient client(connection);
  SolveSpec spec;
  spec.kind = storage::ResultKind::kPivot;
  spec.sessions = {"pivot-1"};
  const SolveOutcome candidate = client.Solve(spec, 10s);
  EXPECT_TRUE(candidate.ok());
  EXPECT_EQ(candidate.lifecycle, LIFECYCLE_CANDIDATE);
  EXPECT_NE(candidate.ToString().find("candidate: rms_mm 2.5 > 1.0"), std::string::npos)
      << candidate.ToString();
  spec.sessions = {"missing"};
  const SolveOutcome refused = client.Solve(spec, 10s);
  EXPECT_FALSE(refused.ok());
  EXPECT_EQ(refused.status, STATUS_NOT_FOUND);
  EXPECT_EQ(refused.message, "sessions[0]: unknown session 'missing'");
}

TEST(SolveClientTest, BadSpecsAreRefusedBeforeSendingAndNoServerIsAClearError) {
  const int domain = dds::testing::TestDomainId();
  Connection connection(TestConnectionOptions(domain));
  SolveClient client(connection);
  SolveSpec spec;
  EXPECT_THROW(client.Solve(spec, 100ms), std::invalid_argument);  // no session
  spec.sessions.assign(33, "s");
  EXPECT_THROW(client.Solve(spec, 100ms), std::invalid_argument);  // more than 32
  spec.sessions = {std::string(65, 'x')};
  EXPECT_THROW(client.Solve(spec, 100ms), wire::WireError);
  spec.sessions = {"s"};
  try {
    client.Solve(spec, 250ms);
    FAIL() << "expected NoServerError";
  } catch (const NoServerError& e) {
    EXPECT_EQ(std::string(e.what()),
              "no Colocate server answered on domain " + std::to_string(domain) + " within 0.25 s");
  }
}

TEST(AdminClientTest, HistoryActivateAndRollbackReachTheirServices) {
  const int domain = dds::testing::TestDomainId();
  testing::TestService<dds::HistoryService> history(
      domain, [](const HistoryRequest& r) -> std::optional<HistoryReply> {
        HistoryReply reply;
        reply.status(STATUS_OK);
        for (int i = 0; i < 3; ++i) {
          ResultSummaryMsg s;
          s.result_id(30 - i);
          s.user(r.user());
          s.kind(r.has_kind() ? r.kind() : RESULT_PHANTOM);
          reply.results().push_back(s);
        }
        reply.next_before_id(r.limit() == 3 ? 28 : 0);
        return reply;
      });
  testing::TestService<dds::ActivateService> activate(
      domain, [](const ActivateRequest& r) -> std::optional<AdminReply> {
        AdminReply reply;
        reply.status(r.result_id() == 99 ? STATUS_NOT_FOUND : STATUS_OK);
        reply.message(r.result_id() == 99 ? "result 99 does not exist"
                                          : "by " + r.actor() + " for " + r.server_workbench());
        reply.active_result_id(r.result_id());
        reply.previous_result_id(r.result_id() - 1);
        return reply;
      });
  testing::TestService<dds::RollbackService> rollback(
      domain, [](const RollbackRequest& r) -> std::optional<AdminReply> {
        AdminReply reply;
        const bool ok = r.kind() == RESULT_VIEW && r.has_eye() && r.eye() == EYE_LEFT &&
                        r.scope() == SCOPE_USER && r.user() == "alice";
        reply.status(ok ? STATUS_OK : STATUS_INVALID_ARGUMENT);
        reply.active_result_id(ok ? 7 : 0);
        reply.previous_result_id(ok ? 9 : 0);
        return reply;
      });
  Connection connection(TestConnectionOptions(domain));
  AdminClient admin(connection, "admin-alice");
  // No request may leave without naming the workbench whose server is to answer.
  EXPECT_THROW(AdminClient(connection, "admin-alice", ""), std::invalid_argument);

  HistoryQuery query;
  query.user = "alice";
  query.kind = storage::ResultKind::kView;
  query.limit = 3;
  const HistoryOutcome h = admin.History(query, 10s);
  ASSERT_TRUE(h.ok());
  ASSERT_EQ(h.results.size(), 3u);
  EXPECT_EQ(h.results[0].result_id(), 30);
  EXPECT_EQ(h.results[0].user(), "alice");
  EXPECT_EQ(h.results[0].kind(), RESULT_VIEW);
  EXPECT_EQ(h.next_before_id, 28);
  query.limit = 0;
  EXPECT_THROW(admin.History(query, 1s), std::invalid_argument);

  const AdminOutcome a = admin.Activate(12, "better rms", 10s);
  EXPECT_TRUE(a.ok());
  EXPECT_EQ(a.message, "by admin-alice for bench-1");  // the default workbench is named
  EXPECT_EQ(a.active_result_id, 12);
  EXPECT_EQ(a.previous_result_id, 11);
  const AdminOutcome missing = admin.Activate(99, "", 10s);
  EXPECT_EQ(missing.status, STATUS_NOT_FOUND);
  EXPECT_EQ(missing.message, "result 99 does not exist");
  EXPECT_THROW(admin.Activate(0, "", 1s), std::invalid_argument);

  RollbackSpec spec;
  spec.kind = storage::ResultKind::kView;
  spec.scope = storage::Scope::kUser;
  spec.user = "alice";
  spec.eye = storage::Eye::kLeft;
  const AdminOutcome r = admin.Rollback(spec, 10s);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.active_result_id, 7);
  spec.eye.reset();
  EXPECT_EQ(admin.Rollback(spec, 10s).status, STATUS_INVALID_ARGUMENT);
}

}  // namespace
}  // namespace colocate::client
