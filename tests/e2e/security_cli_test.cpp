// DDS-Security end to end: a real colocate-server with the `server` identity deploy/pki.sh made,
// and every client a separate `colocate` process with an identity of its own role. A recorder
// records and solves but cannot activate or roll back; an admin can, and the audit and the
// history name the certificate that did it, not the name the request gave; an app cannot
// record; a client without security or with a certificate of another CA gets no answer at all.
#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "tests/clients/cli/cli_test_fixture.hpp"
#include "tests/server/core/server_test_support.hpp"

namespace colocate {
namespace {

using json = nlohmann::json;

constexpr const char* kAdminSubject = "CN=admin,OU=admin,O=Colocate";
constexpr const char* kRecorderSubject = "CN=recorder,OU=recorder,O=Colocate";

class SecureServiceCliTest : public testing::CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    const std::string pki = std::string(COLOCATE_PKI_SCRIPT);
    ASSERT_EQ(std::system(("'" + pki + "' '" + Path("pki") + "' > /dev/null").c_str()), 0);
    ASSERT_EQ(
        std::system(("'" + pki + "' '" + Path("other") + "' admin:admin > /dev/null").c_str()), 0);
    domain_ = dds::testing::TestDomainId();
    partition_ = dds::testing::TestPartition();
    ASSERT_EQ(Run("db init --db colocate.db"), 0);
    server_ = std::make_unique<server::testing::ServerProcess>(
        Path("colocate.db"), domain_, partition_, "bench-1",
        std::vector<std::string>{"--security", Path("pki/server")});
    server_->Start();
  }
  void TearDown() override {
    server_.reset();
    CliTest::TearDown();
  }
  // `colocate <arguments>` as `identity` (a directory under pki/, or "" for no security).
  int As(const std::string& identity, const std::string& arguments, std::string* out,
         int timeout_s = 20, std::string* err = nullptr) const {
    return Run(arguments + " --domain " + std::to_string(domain_) + " --partition " + partition_ +
                   " --timeout-s " + std::to_string(timeout_s) +
                   (identity.empty() ? "" : " --security " + Path(identity)),
               out, err);
  }
  // The --json output, stdout alone: Fast DDS's security log lines (at a secured participant's
  // teardown, e.g. "Cannot encrypt ACKNACK submessage") go to stderr and are not the answer.
  json AsJson(const std::string& identity, const std::string& arguments) const {
    std::string out, err;
    EXPECT_EQ(As(identity, arguments + " --json", &out, 20, &err), 0) << arguments << "\n"
                                                                      << out << err;
    try {
      return json::parse(out);
    } catch (const std::exception& e) {
      ADD_FAILURE() << arguments << ": not JSON: " << e.what() << "\n"
                    << out << "\nstderr:\n"
                    << err;
      return json();
    }
  }

  int domain_ = 0;
  std::string partition_;
  std::unique_ptr<server::testing::ServerProcess> server_;
};

TEST_F(SecureServiceCliTest, RecorderRecordsAndSolvesAdminActivatesAndTheAuditNamesTheCertificate) {
  std::string out;
  std::set<long long> ids;
  for (int i = 0; i < 2; ++i) {
    const std::string session = "stylus-" + std::to_string(i);
    ASSERT_EQ(As("pki/recorder",
                 "record --kind pivot --simulate --seed " + std::to_string(10 + i) + " --session " +
                     session,
                 &out),
              0)
        << out;
    const json solved = AsJson("pki/recorder", "solve --kind pivot --session " + session);
    ASSERT_EQ(solved.value("status", ""), "ok") << solved;
    ids.insert(solved.at("result_id").get<long long>());
  }
  ASSERT_EQ(ids.size(), 2u);
  // An app may not record.
  EXPECT_NE(As("pki/app", "record --kind pivot --simulate --seed 3 --session by-app", &out), 0);
  EXPECT_NE(out.find("do not allow publishing"), std::string::npos) << out;
  // A recorder may neither activate nor roll back (its writers are refused).
  const long long first = *ids.begin();
  EXPECT_NE(As("pki/recorder", "activate " + std::to_string(first), &out), 0);
  EXPECT_NE(out.find("do not allow publishing"), std::string::npos) << out;
  EXPECT_NE(As("pki/recorder", "rollback --kind pivot", &out), 0);
  EXPECT_NE(out.find("do not allow publishing"), std::string::npos) << out;
  EXPECT_NE(As("pki/app", "activate " + std::to_string(first), &out), 0);
  // The admin can; the audit names its certificate, with the actor it claimed beside it.
  const json activated =
      AsJson("pki/admin", "activate " + std::to_string(first) + " --actor mallory");
  EXPECT_EQ(activated.at("active_result_id"), first) << activated;
  const json rolled_back = AsJson("pki/admin", "rollback --kind pivot");
  EXPECT_EQ(rolled_back.at("previous_result_id"), first) << rolled_back;
  const json result = AsJson("pki/admin", "result get " + std::to_string(first));
  // The client names itself by its client id unless told otherwise ("(as 'solve-...')").
  const auto by = [](const json& value, const char* subject) {
    return value.get<std::string>().rfind(std::string(subject) + " (as '", 0) == 0;
  };
  int by_admin = 0, by_recorder = 0, as_mallory = 0;
  for (const auto& entry : result.at("audit")) {
    by_admin += by(entry.at("actor"), kAdminSubject);
    by_recorder += by(entry.at("actor"), kRecorderSubject);
    as_mallory += entry.at("actor") == std::string(kAdminSubject) + " (as 'mallory')";
  }
  EXPECT_EQ(as_mallory, 1) << result.at("audit");
  EXPECT_GE(by_admin, 2) << result.at("audit");     // the activation and the rollback
  EXPECT_GE(by_recorder, 1) << result.at("audit");  // the solve that stored it
  const json history = AsJson("pki/admin", "history --kind pivot");
  ASSERT_EQ(history.at("results").size(), 2u) << history;
  for (const auto& r : history.at("results")) {
    EXPECT_TRUE(by(r.at("requested_by"), kRecorderSubject)) << r;
    // The rollback changed both last: the history names the admin's certificate as who did it.
    EXPECT_TRUE(by(r.at("lifecycle_actor"), kAdminSubject)) << r;
  }
  // A recorder may not read the history (admin topics).
  EXPECT_NE(As("pki/recorder", "history --kind pivot", &out), 0);
}

TEST_F(SecureServiceCliTest, ClientsWithoutSecurityOrFromAnotherCaGetNoAnswer) {
  std::string out;
  EXPECT_EQ(As("", "history", &out, 4), 1);
  EXPECT_NE(out.find("no Colocate server answered"), std::string::npos) << out;
  EXPECT_EQ(As("other/admin", "history", &out, 4), 1);
  EXPECT_NE(out.find("no Colocate server answered"), std::string::npos) << out;
  EXPECT_NE(As("", "record --kind pivot --simulate --seed 1 --session s", &out, 4), 0);
  // The server still serves its own admin afterwards.
  EXPECT_EQ(As("pki/admin", "history", &out), 0) << out;
}

}  // namespace
}  // namespace colocate
