// A republication that fails is tried again without waiting for the next change (issue 13: "a
// failed republish is retried"). The server runs in this process, on its real SQLite file and
// a loopback participant; ServerOptions::before_republish makes its republications fail while
// the test says so, standing for a database read or DDS write that failed.
#include <atomic>
#include <stdexcept>

#include "server/core/calibration_server.hpp"
#include "tests/server/core/profile_watcher.hpp"
#include "tests/server/core/server_test_support.hpp"

namespace colocate::server::testing {
namespace {

class RepublishRetryTest : public ::testing::Test {
 protected:
  RepublishRetryTest() : dir_(TestDir()), domain_(dds::testing::TestDomainId()) {}
  ~RepublishRetryTest() override { std::filesystem::remove_all(dir_); }

  dds::ParticipantOptions Options(const std::string& name) const {
    return dds::testing::TestParticipantOptions(domain_, name);
  }
  ServerOptions Server(int retry_ms) {
    ServerOptions o;
    o.db_path = (dir_ / "colocate.db").string();
    o.participant = Options("server");
    o.republish_retry_ms = retry_ms;
    o.republish_retry_max_ms = 4 * retry_ms;
    o.before_republish = [this] {
      ++attempts_;
      if (failing_.load()) throw std::runtime_error("injected: database is locked");
    };
    return o;
  }

  std::filesystem::path dir_;
  int domain_;
  std::atomic<bool> failing_{false};
  std::atomic<int> attempts_{0};
};

TEST_F(RepublishRetryTest, AResultStoredWhileRepublishingFailedReachesApplicationsWithoutAChange) {
  CalibrationServer server(Server(200));
  Clients c(Options("measure"));
  dds::Participant application(Options("application"));
  ProfileWatcher watcher(application);

  const auto left = SimulatedEye(11, sim::EyeSide::kLeft);
  const auto ack = c.ingest.Call(
      Batch(Header("alice-left", storage::MeasurementKind::kEyeAlignment, "screen", "alice"),
            EyeMeasurements(left, storage::Eye::kLeft)),
      20s);
  ASSERT_TRUE(ack.has_value());
  ASSERT_EQ(ack->status(), STATUS_OK) << ack->message();

  failing_ = true;
  const auto solved =
      c.solve.Call(SolveOf(storage::ResultKind::kView, {"alice-left"}, "alice"), 60s);
  ASSERT_TRUE(solved.has_value());
  ASSERT_EQ(solved->status(), STATUS_OK) << solved->message();
  ASSERT_EQ(solved->lifecycle(), LIFECYCLE_ACTIVE);
  auto has_eye = [](const UserProfile& p) { return p.left_eye().present(); };
  // While it fails, nothing reaches the application (the fault is real), and it is retried.
  EXPECT_FALSE(watcher.WaitFor({"alice", ""}, 1500ms, has_eye).has_value())
      << "the republication did not fail: the test injects nothing";
  const int attempts_while_failing = attempts_.load();
  EXPECT_GE(attempts_while_failing, 2) << "the failed republication was not retried";

  failing_ = false;  // the fault clears; no request is sent from now on
  const auto profile = watcher.WaitFor({"alice", ""}, 10s, has_eye);
  ASSERT_TRUE(profile.has_value()) << "the stored result never reached the application";
  EXPECT_LT((Eigen::Vector3d(profile->left_eye().p_receiver_eye_mm()[0],
                             profile->left_eye().p_receiver_eye_mm()[1],
                             profile->left_eye().p_receiver_eye_mm()[2]) -
             left.p_receiver_eye)
                .norm(),
            2.0);
  // Once it succeeded the retries stop.
  const int after_success = attempts_.load();
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(attempts_.load(), after_success) << "retried after a republication succeeded";
  server.Stop();
}

TEST(RepublishRetryOptionsTest, ARetryPeriodOutOfRangeIsRefusedByName) {
  ServerOptions o;
  o.db_path = "unused.db";
  o.republish_retry_ms = 0;
  try {
    CalibrationServer server(o);
    FAIL() << "a retry period of 0 ms was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("republish_retry_ms"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace colocate::server::testing
