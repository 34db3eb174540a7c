// The request log: a state-changing request recorded in the transaction of its change (so a
// resend after a restart is answered, never run again), a solve's results stored all or nothing,
// and durable counters.
#include <gtest/gtest.h>

#include "storage/errors.hpp"
#include "storage/reader.hpp"
#include "storage/store.hpp"
#include "tests/storage/storage_test_support.hpp"

namespace colocate::storage {
namespace {

using testing::AddWorkbench;
using testing::TempDir;

ResultRecord UserResult(const std::string& user, double value) {
  ResultRecord r;
  r.slot.kind = ResultKind::kTouch;
  r.slot.scope = Scope::kUser;
  r.slot.user = user;
  r.estimate = {{"value_mm", value}};
  r.requested_by = "client-a";
  r.status = ResultStatus::kActive;
  return r;
}

RequestMark Mark(std::int64_t id, const std::string& service = "solve") {
  RequestMark mark;
  mark.requester = "client-a-123-ff";
  mark.request_id = id;
  mark.service = service;
  mark.outcome = {{"status", 0}, {"message", "fine"}};
  return mark;
}

class RequestLogTest : public ::testing::Test {
 protected:
  void SetUp() override { AddWorkbench(store_); }
  TempDir dir_;
  std::string path_ = dir_.File("requests.db");
  Store store_{path_};
};

TEST_F(RequestLogTest, ARecordedSolveIsFoundAfterReopeningAndRefusedASecondTime) {
  const auto ids =
      store_.StoreResults({UserResult("ana", 1), UserResult("ben", 2)}, "server", Mark(7));
  ASSERT_EQ(ids.size(), 2u);
  {
    Reader reader(path_);
    const auto record = reader.FindRequest("client-a-123-ff", 7, "solve");
    ASSERT_TRUE(record.has_value());
    EXPECT_EQ(record->result_ids, ids);
    EXPECT_EQ(record->mark.outcome["message"], "fine");
    EXPECT_FALSE(record->previous_result_id.has_value());
    EXPECT_FALSE(reader.FindRequest("client-a-123-ff", 8, "solve").has_value());
    EXPECT_FALSE(reader.FindRequest("client-a-123-ff", 7, "activate").has_value());
    EXPECT_FALSE(reader.FindRequest("client-b", 7, "solve").has_value());
  }
  // The same request again changes nothing.
  EXPECT_THROW(store_.StoreResults({UserResult("ana", 3)}, "server", Mark(7)),
               DuplicateRequestError);
  Reader reader(path_);
  EXPECT_EQ(reader.History({}).results.size(), 2u);
}

TEST_F(RequestLogTest, ActivationAndRollbackRecordWhatTheyMadeActiveAndRetired) {
  const auto a = store_.StoreResults({UserResult("ana", 1)}, "server").front();
  const auto b = store_.StoreResults({UserResult("ana", 2)}, "server").front();
  const auto restored =
      store_.Rollback(UserResult("ana", 0).slot, "admin", "", Mark(1, "rollback"));
  EXPECT_EQ(restored, a);
  const auto previous = store_.Activate(b, "admin", "", Mark(2, "activate"));
  EXPECT_EQ(previous, a);
  Reader reader(path_);
  const auto rollback = reader.FindRequest("client-a-123-ff", 1, "rollback");
  ASSERT_TRUE(rollback.has_value());
  EXPECT_EQ(rollback->result_ids, std::vector<std::int64_t>{a});
  EXPECT_EQ(rollback->previous_result_id, b);
  const auto activate = reader.FindRequest("client-a-123-ff", 2, "activate");
  ASSERT_TRUE(activate.has_value());
  EXPECT_EQ(activate->result_ids, std::vector<std::int64_t>{b});
  EXPECT_EQ(activate->previous_result_id, a);
  // A resent rollback is refused before it changes anything: b stays active.
  EXPECT_THROW(store_.Rollback(UserResult("ana", 0).slot, "admin", "", Mark(1, "rollback")),
               DuplicateRequestError);
  EXPECT_EQ(reader.GetResult(b)->status, ResultStatus::kActive);
}

TEST_F(RequestLogTest, ASolveStoresAllItsResultsOrNone) {
  ResultRecord bad = UserResult("ana", 2);
  bad.source_sessions = {"no-such-session"};
  EXPECT_THROW(store_.StoreResults({UserResult("ana", 1), bad}, "server", Mark(3)),
               std::invalid_argument);
  Reader reader(path_);
  EXPECT_TRUE(reader.History({}).results.empty()) << "the first result was kept alone";
  EXPECT_FALSE(reader.FindRequest("client-a-123-ff", 3, "solve").has_value());
}

TEST_F(RequestLogTest, MalformedMarksAreRefusedNamingTheField) {
  RequestMark mark = Mark(0);
  try {
    store_.StoreResults({UserResult("ana", 1)}, "server", mark);
    FAIL() << "request_id 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("request.request_id"), std::string::npos) << e.what();
  }
  mark = Mark(1, "erase");
  EXPECT_THROW(store_.StoreResults({UserResult("ana", 1)}, "server", mark), std::invalid_argument);
  mark = Mark(1);
  mark.requester = "";
  EXPECT_THROW(store_.StoreResults({UserResult("ana", 1)}, "server", mark), std::invalid_argument);
  Reader reader(path_);
  EXPECT_TRUE(reader.History({}).results.empty());
}

TEST_F(RequestLogTest, CountersAdvanceByOneAndSurviveReopening) {
  EXPECT_EQ(store_.NextCounter("publication_epoch"), 1);
  EXPECT_EQ(store_.NextCounter("publication_epoch"), 2);
  EXPECT_EQ(store_.NextCounter("other"), 1);
  Store reopened(dir_.File("requests.db"));
  EXPECT_EQ(reopened.NextCounter("publication_epoch"), 3);
}

}  // namespace
}  // namespace colocate::storage
