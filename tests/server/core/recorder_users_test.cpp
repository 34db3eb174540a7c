// RecorderUsers (--recorder-users FILE): the file's format and its errors, naming the file and
// line, and the refusals naming the user and the identity.
#include "server/core/recorder_users.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace colocate::server {
namespace {

namespace fs = std::filesystem;

std::string Write(const std::string& text) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path path = fs::temp_directory_path() / (std::string("recorder-users-") + info->name() +
                                                     "-" + std::to_string(::getpid()) + ".txt");
  std::ofstream(path) << text;
  return path.string();
}

std::string LoadError(const std::string& text) {
  const std::string path = Write(text);
  try {
    RecorderUsers::Load(path);
  } catch (const std::exception& e) {
    fs::remove(path);
    return e.what();
  }
  fs::remove(path);
  return "loaded";
}

constexpr const char* kAlicePc = "CN=alice-pc,OU=recorder,O=Colocate";

TEST(RecorderUsers, ATiedRecorderMayWriteOnlyItsUsersSessionsAndOthersAreUntouched) {
  const std::string path = Write(
      "# recorder identities and their users\n\n"
      "CN=alice-pc,OU=recorder,O=Colocate: alice  carol\n"
      "  CN=lab-pc,OU=recorder,O=Colocate:bob\n");
  const RecorderUsers users = RecorderUsers::Load(path);
  fs::remove(path);
  EXPECT_FALSE(users.empty());
  EXPECT_EQ(users.Refusal(kAlicePc, "alice", "x"), std::nullopt);
  EXPECT_EQ(users.Refusal(kAlicePc, "carol", "x"), std::nullopt);
  const auto bob = users.Refusal(kAlicePc, "bob", "the ingest batch of session 'b'");
  ASSERT_TRUE(bob.has_value());
  EXPECT_EQ(*bob,
            "not authorized: the ingest batch of session 'b' is of user 'bob', and the identity "
            "'CN=alice-pc,OU=recorder,O=Colocate' may write and solve only sessions of 'alice', "
            "'carol' (--recorder-users)");
  const auto device = users.Refusal(kAlicePc, "", "the solve's session 'pivot'");
  ASSERT_TRUE(device.has_value());
  EXPECT_NE(device->find("a device session (no user)"), std::string::npos) << *device;
  EXPECT_EQ(users.Refusal("CN=lab-pc,OU=recorder,O=Colocate", "bob", "x"), std::nullopt);
  // Identities not listed (another recorder, an admin, nobody) keep their role's rights.
  EXPECT_EQ(users.Refusal("CN=recorder,OU=recorder,O=Colocate", "bob", "x"), std::nullopt);
  EXPECT_EQ(users.Refusal("CN=admin,OU=admin,O=Colocate", "bob", "x"), std::nullopt);
  EXPECT_EQ(users.Refusal("", "bob", "x"), std::nullopt);
  EXPECT_TRUE(RecorderUsers().empty());
}

TEST(RecorderUsers, AMalformedFileIsRefusedNamingTheFileTheLineAndTheReason) {
  EXPECT_NE(LoadError("CN=a,OU=recorder,O=Colocate alice\n").find("line 1: not 'SUBJECT: USER"),
            std::string::npos);
  EXPECT_NE(LoadError("\nCN=a,OU=recorder,O=Colocate:\n")
                .find("line 2: 'CN=a,OU=recorder,"
                      "O=Colocate' lists no user"),
            std::string::npos);
  EXPECT_NE(LoadError(": alice\n").find("line 1: no certificate subject"), std::string::npos);
  EXPECT_NE(LoadError("CN=admin,OU=admin,O=Colocate: alice\n").find("is an admin identity"),
            std::string::npos);
  EXPECT_NE(LoadError("CN=a,OU=recorder,O=Colocate: alice\nCN=a,OU=recorder,O=Colocate: bob\n")
                .find("line 2: 'CN=a,OU=recorder,O=Colocate' is listed twice"),
            std::string::npos);
  const std::string bad_user = LoadError("CN=a,OU=recorder,O=Colocate: al\xffice\n");
  EXPECT_NE(bad_user.find("line 1: user"), std::string::npos) << bad_user;
  EXPECT_NE(LoadError("").find("loaded"), std::string::npos);
  try {
    RecorderUsers::Load("/nonexistent/users.txt");
    ADD_FAILURE() << "a missing file was loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot read '/nonexistent/users.txt'"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace colocate::server
