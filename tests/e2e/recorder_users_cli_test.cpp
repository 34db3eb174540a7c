// A recorder tied to users (`colocate-server --recorder-users FILE`), end to end: a real secured
// colocate-server and `colocate` processes, each with its own pki.sh identity. The recorder
// alice-pc, tied to alice, stores alice's session and solves from it; its batch of bob's
// session is refused naming the user and the identity and nothing of it is stored; it cannot
// solve from bob's session either; the admin keeps full rights; the server keeps running.
#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "storage/reader.hpp"
#include "tests/clients/cli/cli_test_fixture.hpp"
#include "tests/server/core/server_test_support.hpp"

namespace colocate {
namespace {

using json = nlohmann::json;

class RecorderUsersCliTest : public testing::CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    ASSERT_EQ(std::system(("'" + std::string(COLOCATE_PKI_SCRIPT) + "' '" + Path("pki") +
                           "' server:server admin:admin alice-pc:recorder > /dev/null")
                              .c_str()),
              0);
    Write("users.txt",
          "# recorder identities tied to users\n"
          "CN=alice-pc,OU=recorder,O=Colocate: alice\n");
    domain_ = dds::testing::TestDomainId();
    partition_ = dds::testing::TestPartition();
    ASSERT_EQ(Run("db init --db colocate.db"), 0);
    server_ = std::make_unique<server::testing::ServerProcess>(
        Path("colocate.db"), domain_, partition_, "bench-1",
        std::vector<std::string>{"--security", Path("pki/server"), "--recorder-users",
                                 Path("users.txt")});
    server_->Start();
  }
  void TearDown() override {
    server_.reset();
    CliTest::TearDown();
  }
  int As(const std::string& identity, const std::string& arguments, std::string* out) const {
    return Run(arguments + " --domain " + std::to_string(domain_) + " --partition " + partition_ +
                   " --timeout-s 20 --security " + Path("pki/" + identity),
               out);
  }
  std::string Record(const std::string& identity, const std::string& user,
                     const std::string& session, int* status) const {
    std::string out;
    *status = As(identity,
                 "record --kind pivot --simulate --seed 7 --session " + session + " --user " + user,
                 &out);
    return out;
  }

  int domain_ = 0;
  std::string partition_;
  std::unique_ptr<server::testing::ServerProcess> server_;
};

TEST_F(RecorderUsersCliTest, ARecorderTiedToAliceStoresAliceButNotBobAndTheAdminKeepsFullRights) {
  int status = -1;
  std::string out = Record("alice-pc", "alice", "alice-pivot", &status);
  ASSERT_EQ(status, 0) << out;
  out = Record("alice-pc", "bob", "bob-pivot", &status);
  EXPECT_NE(status, 0) << out;
  EXPECT_NE(out.find("not-authorized"), std::string::npos) << out;
  EXPECT_NE(out.find("of user 'bob'"), std::string::npos) << out;
  EXPECT_NE(out.find("'CN=alice-pc,OU=recorder,O=Colocate' may write and solve only sessions of "
                     "'alice'"),
            std::string::npos)
      << out;
  // The admin records bob's session; alice-pc may not solve from it, but from alice's.
  out = Record("admin", "bob", "bob-by-admin", &status);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(As("alice-pc", "solve --kind pivot --user bob --session bob-by-admin", &out), 0) << out;
  EXPECT_NE(out.find("not-authorized"), std::string::npos) << out;
  EXPECT_NE(out.find("session 'bob-by-admin' is of user 'bob'"), std::string::npos) << out;
  EXPECT_EQ(As("alice-pc", "solve --kind pivot --user alice --session alice-pivot", &out), 0)
      << out;
  EXPECT_EQ(As("admin", "solve --kind pivot --user bob --session bob-by-admin", &out), 0) << out;

  storage::Reader reader(Path("colocate.db"));
  EXPECT_FALSE(reader.FindSession("bob-pivot").has_value()) << "bob's refused session was stored";
  const auto alice = reader.FindSession("alice-pivot");
  ASSERT_TRUE(alice.has_value());
  EXPECT_GT(alice->sample_count, 0);
  EXPECT_EQ(reader.History(storage::HistoryFilter{}).results.size(), 2u);
  // The server is still serving alice-pc.
  out = Record("alice-pc", "alice", "alice-pivot-2", &status);
  EXPECT_EQ(status, 0) << out;
}

// colocate-server with `arguments` after --db and --domain: its exit status and output.
int RunServer(const std::string& arguments, std::string* output) {
  output->clear();
  FILE* pipe = ::popen(
      (std::string("'") + COLOCATE_SERVER_BINARY + "' " + arguments + " 2>&1 < /dev/null").c_str(),
      "r");
  if (pipe == nullptr) return -1;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) *output += buffer;
  return ::pclose(pipe);
}

TEST_F(RecorderUsersCliTest, TheServerRefusesAnAdminInTheFileAndTheFileWithoutSecurity) {
  Write("bad.txt", "CN=admin,OU=admin,O=Colocate: alice\n");
  const std::string common = "--db '" + Path("other.db") + "' --domain " + std::to_string(domain_) +
                             " --partition " + partition_;
  std::string out;
  EXPECT_NE(RunServer(common + " --security '" + Path("pki/server") + "' --recorder-users '" +
                          Path("bad.txt") + "'",
                      &out),
            0);
  EXPECT_NE(out.find("line 1: 'CN=admin,OU=admin,O=Colocate' is an admin identity"),
            std::string::npos)
      << out;
  EXPECT_NE(RunServer(common + " --recorder-users '" + Path("users.txt") + "'", &out), 0);
  EXPECT_NE(out.find("--recorder-users needs --security"), std::string::npos) << out;
}

}  // namespace
}  // namespace colocate
