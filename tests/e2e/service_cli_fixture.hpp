#pragma once

// The fixture of the end-to-end tests: a real colocate-server process on loopback with a domain
// and partition of the test's own, and `colocate` client processes against it.
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/clients/cli/cli_test_fixture.hpp"
#include "tests/server/core/server_test_support.hpp"

namespace colocate {

class ServiceCliTest : public testing::CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    domain_ = dds::testing::TestDomainId();
    partition_ = dds::testing::TestPartition();
    server_ =
        std::make_unique<server::testing::ServerProcess>(Path("colocate.db"), domain_, partition_);
    server_->Start();
  }
  // The server stops before its directory goes.
  void TearDown() override {
    server_.reset();
    CliTest::TearDown();
  }
  // `colocate <command> <arguments>` against this test's server.
  // With `err` given, stdout alone in *out and stderr in *err (as CliTest::Run).
  int Client(const std::string& arguments, std::string* out, std::string* err = nullptr) const {
    return Run(arguments + " --domain " + std::to_string(domain_) + " --partition " + partition_ +
                   " --timeout-s 20",
               out, err);
  }
  // The command's --json output (stdout alone: what a script reads).
  nlohmann::json ClientJson(const std::string& arguments) const {
    std::string out, err;
    EXPECT_EQ(Client(arguments + " --json", &out, &err), 0) << arguments << "\n" << out << err;
    try {
      return nlohmann::json::parse(out);
    } catch (const std::exception& e) {
      ADD_FAILURE() << arguments << ": not JSON: " << e.what() << "\n"
                    << out << "\nstderr:\n"
                    << err;
      return nlohmann::json();
    }
  }
  void Record(const std::string& arguments) const {
    std::string out;
    ASSERT_EQ(Client("record " + arguments, &out), 0) << arguments << "\n" << out;
  }

  int domain_ = 0;
  std::string partition_;
  std::unique_ptr<server::testing::ServerProcess> server_;
};

}  // namespace colocate
