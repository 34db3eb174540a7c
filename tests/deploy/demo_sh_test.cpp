// deploy/demo.sh --security DIR, really run (its install-and-build step skipped: this build is
// the one it would make): with no PKI in DIR it makes one with deploy/pki.sh, then runs the
// whole demo with DDS-Security, each process with its role's identity; with a PKI already there
// it keeps it (the CA unchanged). The summary is checked as a user would read it.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tests/deploy/deploy_test_support.hpp"

namespace colocate {
namespace {

namespace fs = std::filesystem;

using deploy_testing::Read;

// Runs `command` with sh; its exit code (-1 when it did not exit).
int Shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class DemoShTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("colocate-demo-sh-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // deploy/demo.sh --security <dir>/pki --dir <dir>/<run> --json, on a domain of its own.
  int Demo(const std::string& run) const {
    const int domain =
        1 + static_cast<int>((std::hash<std::string>{}("demo.sh") + ::getpid()) % 200);
    return Shell("cd '" + dir_.string() + "' && COLOCATE_DEMO_NO_BUILD=1 COLOCATE_BUILD_DIR='" +
                 COLOCATE_BUILD_DIR + "' '" + COLOCATE_DEMO_SCRIPT + "' --security pki --dir " +
                 run + " --domain " + std::to_string(domain) + " --json > " + run + ".json 2> " +
                 run + ".err");
  }
  fs::path dir_;
};

TEST_F(DemoShTest, SecuredDemoMakesItsPkiFirstRunsEveryRoleAndKeepsThePkiOnARerun) {
  const auto started = std::chrono::steady_clock::now();
  ASSERT_EQ(Demo("first"), 0) << Read(dir_ / "first.err");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::cout << "deploy/demo.sh --security (with pki.sh): " << seconds << " s" << std::endl;
  // pki.sh ran: the CA and the four identities the demo uses.
  EXPECT_NE(Read(dir_ / "first.err").find("pki.sh: new CA"), std::string::npos)
      << Read(dir_ / "first.err");
  for (const char* identity : {"server", "admin", "recorder", "app"}) {
    EXPECT_TRUE(fs::exists(dir_ / "pki" / identity / "identity.cert.pem")) << identity;
  }
  const nlohmann::json summary = nlohmann::json::parse(Read(dir_ / "first.json"));
  EXPECT_EQ(summary.at("results").size(), 16u) << summary;
  EXPECT_FALSE(summary.at("colocation").empty()) << summary;
  EXPECT_FALSE(summary.at("stages").empty()) << summary;
  // Every solve was attributed to the recorder's certificate, none to a payload name.
  const std::string log = Read(dir_ / "first" / "server.log");
  int solved = 0, by_recorder = 0;
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);) {
    if (line.find("colocate-server: solved ") != 0) continue;
    ++solved;
    by_recorder += line.find(" for CN=recorder,OU=recorder,O=Colocate (as ") != std::string::npos;
  }
  EXPECT_GT(solved, 0) << log;
  EXPECT_EQ(by_recorder, solved) << log;

  // A rerun on the same DIR keeps its PKI.
  const std::string ca = Read(dir_ / "pki" / "ca" / "ca.cert.pem");
  ASSERT_EQ(Demo("second"), 0) << Read(dir_ / "second.err");
  EXPECT_EQ(Read(dir_ / "second.err").find("pki.sh"), std::string::npos)
      << Read(dir_ / "second.err");
  EXPECT_EQ(Read(dir_ / "pki" / "ca" / "ca.cert.pem"), ca);
  EXPECT_EQ(nlohmann::json::parse(Read(dir_ / "second.json")).at("results").size(), 16u);
}

}  // namespace
}  // namespace colocate
