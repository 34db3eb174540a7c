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

// A line matches the identity whichever way its subject is written: OpenSSL's one-line form
// as `openssl x509 -subject` prints it (the reverse order of RFC 2253, spaces around '='),
// spaces after the commas, lower-case or long attribute names, the X509_NAME_oneline form.
// Matched as strings, these lines once matched nobody and the identity kept a recorder's full
// rights.
TEST(RecorderUsers, ASubjectMatchesInAnyOfItsWrittenForms) {
  for (const std::string subject :
       {"O = Colocate, OU = recorder, CN = alice-pc", "CN=alice-pc, OU=recorder, O=Colocate",
        "  cn = alice-pc ,ou=recorder,  o=Colocate", "commonName=alice-pc,OU=recorder,O=Colocate",
        "/O=Colocate/OU=recorder/CN=alice-pc"}) {
    const std::string path = Write("# as openssl prints it\n" + subject + ": alice\n");
    const RecorderUsers users = RecorderUsers::Load(path);
    fs::remove(path);
    EXPECT_EQ(users.Refusal(kAlicePc, "alice", "x"), std::nullopt) << subject;
    const auto bob = users.Refusal(kAlicePc, "bob", "the ingest batch of session 'b'");
    ASSERT_TRUE(bob.has_value()) << subject;
    EXPECT_NE(bob->find("the identity 'CN=alice-pc,OU=recorder,O=Colocate' may write and solve "
                        "only sessions of 'alice'"),
              std::string::npos)
        << *bob;
    // Another identity is still another: values are compared whole.
    EXPECT_EQ(users.Refusal("CN=alice-pc2,OU=recorder,O=Colocate", "bob", "x"), std::nullopt)
        << subject;
    EXPECT_EQ(users.Refusal("CN=alice-pc,OU=recorder,O=Other", "bob", "x"), std::nullopt)
        << subject;
  }
  // One identity in two forms is one identity listed twice.
  EXPECT_NE(LoadError("CN=a,OU=recorder,O=Colocate: alice\nO = Colocate, OU = recorder, CN = a: "
                      "bob\n")
                .find("line 2: 'O = Colocate, OU = recorder, CN = a' is listed twice"),
            std::string::npos);
}

// A line that is not a recorder's subject stops the server at start, naming the file, the line
// and why, instead of silently never matching.
TEST(RecorderUsers, ASubjectThatDoesNotParseOrIsNotARecordersIsRefused) {
  const std::string path = Write("CN=ok,OU=recorder,O=Colocate: alice\nalice-pc: alice\n");
  try {
    RecorderUsers::Load(path);
    ADD_FAILURE() << "a subject without '=' was loaded";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "--recorder-users '" + path +
                  "' line 2: 'alice-pc' is not a certificate subject (ATTRIBUTE=VALUE, ...): "
                  "'alice-pc' is not ATTRIBUTE=VALUE");
  }
  fs::remove(path);
  EXPECT_NE(LoadError("CN=alice-pc OU=recorder O=Colocate: alice\n")
                .find("line 1: 'CN=alice-pc OU=recorder O=Colocate' is not a certificate subject "
                      "(ATTRIBUTE=VALUE, ...): 'CN=alice-pc OU=recorder O=Colocate' has a second "
                      "'=' (a missing ','?)"),
            std::string::npos);
  EXPECT_NE(LoadError("CN=a,,OU=recorder: alice\n").find("'' is not ATTRIBUTE=VALUE"),
            std::string::npos);
  EXPECT_NE(LoadError("CN=a,OU=recorder,: alice\n").find("'' is not ATTRIBUTE=VALUE"),
            std::string::npos);
  EXPECT_NE(LoadError("CN=,OU=recorder: alice\n").find("has an empty attribute or value"),
            std::string::npos);
  EXPECT_NE(LoadError("CN=a\\,b,OU=recorder: alice\n").find("escapes"), std::string::npos);
  EXPECT_NE(LoadError("CN=a+UID=b,OU=recorder: alice\n").find("multi-valued"), std::string::npos);
  EXPECT_NE(LoadError("C N=a,OU=recorder: alice\n").find("'C N' is not an attribute name"),
            std::string::npos);
  for (const std::string other : {"CN=app,OU=app,O=Colocate", "CN=srv,OU=server,O=Colocate",
                                  "CN=a,O=Colocate", "CN=a,O=recorder,O=Colocate"}) {
    const std::string error = LoadError(other + ": alice\n");
    EXPECT_NE(error.find("line 1: '" + other + "' is not a recorder identity (no OU=recorder)"),
              std::string::npos)
        << error;
  }
  EXPECT_NE(LoadError("O = Colocate, ou = admin, CN = root: alice\n").find("is an admin identity"),
            std::string::npos);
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
