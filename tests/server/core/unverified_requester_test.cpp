// A secured CalibrationServer (in this process, so that the test can replay on its participant
// what a modified peer would announce: stock Fast DDS offers no way to forge the identity
// token) facing participants with real pki.sh identities whose announced certificate subject
// is not their certificate's: their ingest, solve and administration requests are refused with
// STATUS_NOT_AUTHORIZED naming why, nothing is stored or audited under the claimed name, and
// the same identity with its true subject is served.
#include <cstdlib>
#include <string>
#include <thread>

#include "server/core/calibration_server.hpp"
#include "storage/reader.hpp"
#include "tests/server/core/server_test_support.hpp"

namespace colocate::server::testing {
namespace {

class UnverifiedRequesterTest : public ::testing::Test {
 protected:
  UnverifiedRequesterTest()
      : dir_(TestDir()),
        db_((dir_ / "colocate.db").string()),
        pki_((dir_ / "pki").string()),
        domain_(dds::testing::TestDomainId()) {}
  ~UnverifiedRequesterTest() override {
    server_.reset();
    std::filesystem::remove_all(dir_);
  }
  void SetUp() override {
    ASSERT_EQ(std::system(("'" + std::string(COLOCATE_PKI_SCRIPT) + "' '" + pki_ +
                           "' server:server admin:admin mallory:recorder > /dev/null")
                              .c_str()),
              0);
    ServerOptions options;
    options.db_path = db_;
    options.participant = As("server");
    server_ = std::make_unique<CalibrationServer>(options);
  }
  dds::ParticipantOptions As(const std::string& identity) const {
    auto options = dds::testing::TestParticipantOptions(domain_, identity);
    options.security_identity_dir = pki_ + "/" + identity;
    return options;
  }
  // Makes the server take `who`'s next announcement to be `oneline_subject`.
  void Forge(const dds::Participant& who, const std::string& oneline_subject) {
    const auto prefix = who.get()->guid().guidPrefix;
    for (int i = 0; i < 400 && !server_->participant().Peer(prefix).announced; ++i) {
      std::this_thread::sleep_for(50ms);
    }
    ASSERT_TRUE(server_->participant().Peer(prefix).announced) << "the server never saw it";
    server_->participant().RecordPeerAnnouncement(prefix, oneline_subject);
  }

  std::filesystem::path dir_;
  std::string db_;
  std::string pki_;
  int domain_;
  std::unique_ptr<CalibrationServer> server_;
};

TEST_F(UnverifiedRequesterTest, ARecorderClaimingTheAdminsSubjectIsRefusedAndNothingIsStored) {
  dds::Participant mallory(As("mallory"));
  Forge(mallory, "/O=Colocate/OU=admin/CN=admin");
  dds::ServiceClient<dds::IngestService> ingest(mallory, "mallory-ingest",
                                                dds::MeasurementWriterQos());
  const auto ack = ingest.Call(Batch(Header("m-pivot", storage::MeasurementKind::kPivot, "tracker"),
                                     PivotMeasurements(SimulatedPivot(3))),
                               30s);
  ASSERT_TRUE(ack.has_value()) << "no ack";
  EXPECT_EQ(ack->status(), STATUS_NOT_AUTHORIZED) << ack->message();
  EXPECT_NE(ack->message().find("unauthenticated"), std::string::npos) << ack->message();
  EXPECT_NE(ack->message().find("'/O=Colocate/OU=admin/CN=admin'"), std::string::npos)
      << ack->message();
  EXPECT_NE(ack->message().find("is not the subject of the certificate"), std::string::npos)
      << ack->message();
  dds::ServiceClient<dds::SolveService> solve(mallory, "mallory-solve");
  const auto reply = solve.Call(SolveOf(storage::ResultKind::kPivot, {"m-pivot"}), 30s);
  ASSERT_TRUE(reply.has_value());
  EXPECT_EQ(reply->status(), STATUS_NOT_AUTHORIZED) << reply->message();
  storage::Reader reader(db_);
  EXPECT_TRUE(reader.History(storage::HistoryFilter{}).results.empty());
  EXPECT_EQ(server_->counters().samples_stored, 0u);
}

TEST_F(UnverifiedRequesterTest, AnAdminAnnouncingAnotherNameCannotActivateAndNothingIsAudited) {
  dds::Participant admin(As("admin"));
  // With its true subject: a pivot result, stored and audited under the certificate's name.
  dds::ServiceClient<dds::IngestService> ingest(admin, "admin-ingest", dds::MeasurementWriterQos());
  const auto ack = ingest.Call(Batch(Header("a-pivot", storage::MeasurementKind::kPivot, "tracker"),
                                     PivotMeasurements(SimulatedPivot(5))),
                               30s);
  ASSERT_TRUE(ack && ack->status() == STATUS_OK);
  dds::ServiceClient<dds::SolveService> solve(admin, "admin-solve");
  const auto solved = solve.Call(SolveOf(storage::ResultKind::kPivot, {"a-pivot"}), 30s);
  ASSERT_TRUE(solved && solved->status() == STATUS_OK) << (solved ? solved->message() : "none");
  // A second solve replaces it as the active result: activating the first is a change to audit.
  const auto newer = solve.Call(SolveOf(storage::ResultKind::kPivot, {"a-pivot"}), 30s);
  ASSERT_TRUE(newer && newer->status() == STATUS_OK) << (newer ? newer->message() : "none");
  ASSERT_NE(newer->result_id(), solved->result_id());
  storage::Reader reader(db_);
  const std::size_t audited = reader.AuditLog(std::nullopt).size();
  ASSERT_GT(audited, 0u);
  EXPECT_EQ(reader.AuditLog(std::nullopt)[0].actor.rfind("CN=admin,OU=admin,O=Colocate", 0), 0u)
      << reader.AuditLog(std::nullopt)[0].actor;

  Forge(admin, "/O=Colocate/OU=admin/CN=boss");
  dds::ServiceClient<dds::ActivateService> activate(admin, "admin-activate");
  ActivateRequest request;
  request.result_id(solved->result_id());
  request.server_workbench("bench-1");
  request.actor("alice");
  const auto refused = activate.Call(request, 30s);
  ASSERT_TRUE(refused.has_value());
  EXPECT_EQ(refused->status(), STATUS_NOT_AUTHORIZED) << refused->message();
  EXPECT_NE(refused->message().find("CN=boss"), std::string::npos) << refused->message();
  EXPECT_EQ(reader.AuditLog(std::nullopt).size(), audited) << "something was audited";
  EXPECT_NE(reader.GetResult(solved->result_id())->status, storage::ResultStatus::kActive);
  for (const auto& entry : reader.AuditLog(std::nullopt)) {
    EXPECT_EQ(entry.actor.find("boss"), std::string::npos) << entry.actor;
    EXPECT_EQ(entry.actor.find("alice"), std::string::npos) << entry.actor;
  }
}

}  // namespace
}  // namespace colocate::server::testing
