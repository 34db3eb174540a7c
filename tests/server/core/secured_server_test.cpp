// A colocate-server process with DDS-Security (`--security`, identities made by deploy/pki.sh),
// driven by participants of this process, each with an identity of its own: the reply cache and
// the at-most-once record are keyed by the authenticated identity, so another identity naming a
// victim's client id and request id neither answers for the victim nor stops its request from
// running; ServerStatus carries no file path.
#include <atomic>
#include <cstdlib>
#include <string>
#include <thread>

#include "storage/reader.hpp"
#include "tests/server/core/server_test_support.hpp"

namespace colocate::server::testing {
namespace {

class SecuredServerTest : public ::testing::Test {
 protected:
  SecuredServerTest()
      : dir_(TestDir()),
        db_((dir_ / "colocate.db").string()),
        pki_((dir_ / "pki").string()),
        domain_(dds::testing::TestDomainId()),
        server_(db_, domain_, dds::testing::TestPartition(), "bench-1",
                {"--security", pki_ + "/server"}) {}
  ~SecuredServerTest() override { std::filesystem::remove_all(dir_); }

  void SetUp() override {
    ASSERT_EQ(std::system(("'" + std::string(COLOCATE_PKI_SCRIPT) + "' '" + pki_ +
                           "' server:server alice-pc:recorder mallory:recorder app:app > /dev/null")
                              .c_str()),
              0);
    server_.Start();
  }
  dds::ParticipantOptions As(const std::string& identity) const {
    auto options = dds::testing::TestParticipantOptions(domain_, identity);
    options.security_identity_dir = pki_ + "/" + identity;
    return options;
  }
  std::vector<storage::ResultRecord> Results() const {
    storage::Reader reader(db_);
    return reader.History(storage::HistoryFilter{}).results;
  }

  std::filesystem::path dir_;
  std::string db_;
  std::string pki_;
  int domain_;
  ServerProcess server_;
};

TEST_F(SecuredServerTest, AnotherIdentityNamingTheVictimsClientIdCannotAnswerForIt) {
  dds::Participant alice(As("alice-pc"));
  dds::ServiceClient<dds::IngestService> ingest(alice, "alice-ingest", dds::MeasurementWriterQos());
  for (const char* session : {"alice-pivot", "mallory-pivot"}) {
    const auto ack =
        ingest.Call(Batch(Header(session, storage::MeasurementKind::kPivot, "tracker"),
                          PivotMeasurements(SimulatedPivot(static_cast<unsigned>(session[0])))),
                    30s);
    ASSERT_TRUE(ack && ack->status() == STATUS_OK);
  }
  // Mallory, another recorder, sends a solve under Alice's client id with the request id Alice
  // will use (as if guessed), and it is served: under Mallory's identity.
  const std::string victim_id = "alice-solve-victim";
  const std::uint64_t guessed = 4242;
  {
    dds::Participant mallory(As("mallory"));
    dds::ServiceClient<dds::SolveService> forged(mallory, victim_id);
    const auto reply =
        forged.Call(SolveOf(storage::ResultKind::kPivot, {"mallory-pivot"}), 30s, guessed);
    ASSERT_TRUE(reply && reply->status() == STATUS_OK);
  }
  // Alice's own request with that id runs, and she gets her own result, not Mallory's.
  dds::ServiceClient<dds::SolveService> solve(alice, victim_id);
  const auto reply =
      solve.Call(SolveOf(storage::ResultKind::kPivot, {"alice-pivot"}), 30s, guessed);
  ASSERT_TRUE(reply.has_value());
  ASSERT_EQ(reply->status(), STATUS_OK) << reply->message();
  const auto results = Results();  // newest first
  ASSERT_EQ(results.size(), 2u) << "the victim's solve did not run";
  EXPECT_EQ(reply->result_id(), results[0].id);
  EXPECT_EQ(results[0].source_sessions, std::vector<std::string>{"alice-pivot"});
  EXPECT_EQ(results[0].requested_by.rfind("CN=alice-pc,OU=recorder,O=Colocate", 0), 0u)
      << results[0].requested_by;
  EXPECT_EQ(results[1].requested_by.rfind("CN=mallory,OU=recorder,O=Colocate", 0), 0u)
      << results[1].requested_by;
  // Alice's resend of the same request is answered from the cache, not run again.
  const auto again =
      solve.Call(SolveOf(storage::ResultKind::kPivot, {"alice-pivot"}), 30s, guessed);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->result_id(), reply->result_id());
  EXPECT_EQ(Results().size(), 2u);
}

TEST_F(SecuredServerTest, ServerStatusCarriesNoFilePath) {
  dds::Participant app(As("app"));
  std::atomic<int> seen{0};
  std::string path = "unset";
  std::mutex mutex;
  dds::Reader<ServerStatusPubSubType> status(
      app, dds::kServerStatusTopic, dds::StateReaderQos(),
      [&](const ServerStatus& s, const eprosima::fastdds::dds::SampleInfo&) {
        const std::lock_guard<std::mutex> lock(mutex);
        path = s.database_path();
        ++seen;
      });
  for (int i = 0; i < 300 && seen == 0; ++i) std::this_thread::sleep_for(50ms);
  ASSERT_GT(seen, 0) << "no ServerStatus reached the app";
  const std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(path, "");
}

}  // namespace
}  // namespace colocate::server::testing
