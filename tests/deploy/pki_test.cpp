// deploy/pki.sh, checked with openssl as a user would check it: the files of the documented
// layout exist, the certificates verify against the CA, the governance and every permissions
// document carry a valid S/MIME signature of the CA, each role's grant allows what the role may
// do and nothing else, a re-run keeps the CA, --rotate and --revoke put the old certificate in
// the CRL, --days sets the validity. (Fast DDS only says "Cannot create participant due to
// initialization error" when any of this is wrong, so the script is tested on its own.)
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "tests/deploy/deploy_test_support.hpp"

namespace colocate {
namespace {

namespace fs = std::filesystem;

using deploy_testing::Read;

struct Outcome {
  int code = -1;
  std::string output;  // stdout and stderr
};

Outcome Shell(const std::string& command) {
  Outcome run;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return run;
  char chunk[4096];
  std::size_t n = 0;
  while ((n = std::fread(chunk, 1, sizeof chunk, pipe)) > 0) run.output.append(chunk, n);
  const int status = ::pclose(pipe);
  run.output.erase(std::remove(run.output.begin(), run.output.end(), '\r'), run.output.end());
  run.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

// The topics of one <publish> or <subscribe> element of a permissions document.
std::set<std::string> Topics(const std::string& xml, const std::string& element) {
  std::set<std::string> out;
  const auto begin = xml.find("<" + element + ">");
  if (begin == std::string::npos) return out;
  const auto end = xml.find("</" + element + ">", begin);
  const std::string part = xml.substr(begin, end - begin);
  const std::regex topic("<topic>([^<]*)</topic>");
  for (std::sregex_iterator it(part.begin(), part.end(), topic), last; it != last; ++it) {
    out.insert((*it)[1]);
  }
  return out;
}

class PkiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("colocate-pki-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Outcome Pki(const std::string& arguments) {
    return Shell(std::string("'") + COLOCATE_PKI_SCRIPT + "' " + arguments);
  }
  std::string D() const { return "'" + dir_.string() + "'"; }
  std::string Id(const std::string& name, const std::string& file) const {
    return "'" + (dir_ / name / file).string() + "'";
  }
  // openssl verify of NAME's certificate against the CA, with the CRL when asked.
  Outcome Verify(const std::string& name, bool crl) const {
    return Shell("openssl verify -CAfile " + Id(name, "ca.cert.pem") +
                 (crl ? " -crl_check -CRLfile " + Id(name, "crl.pem") : "") + " " +
                 Id(name, "identity.cert.pem"));
  }
  std::string Serial(const std::string& name) const {
    return Shell("openssl x509 -noout -serial -in " + Id(name, "identity.cert.pem")).output;
  }

  fs::path dir_;
};

TEST_F(PkiTest, DefaultIdentitiesHaveTheDocumentedFilesAndVerifyAgainstTheCa) {
  const Outcome run = Pki(D());
  ASSERT_EQ(run.code, 0) << run.output;
  for (const char* file :
       {"ca/ca.cert.pem", "ca/ca.key.pem", "ca/crl.pem", "governance.xml", "governance.p7s"}) {
    EXPECT_TRUE(fs::is_regular_file(dir_ / file)) << file;
  }
  EXPECT_EQ(fs::status(dir_ / "ca/ca.key.pem").permissions() & fs::perms::others_read,
            fs::perms::none);
  for (const std::string name : {"server", "admin", "recorder", "app"}) {
    SCOPED_TRACE(name);
    for (const char* file :
         {"identity.key.pem", "identity.cert.pem", "ca.cert.pem", "governance.p7s",
          "permissions.xml", "permissions.p7s", "crl.pem", "role"}) {
      EXPECT_TRUE(fs::is_regular_file(dir_ / name / file)) << file;
    }
    EXPECT_EQ(Read(dir_ / name / "role"), name + "\n");
    const Outcome verify = Verify(name, /*crl=*/true);
    EXPECT_EQ(verify.code, 0) << verify.output;
    // The S/MIME documents verify with the CA and say what the plain XML says.
    const Outcome permissions = Shell("openssl smime -verify -in " + Id(name, "permissions.p7s") +
                                      " -CAfile " + Id(name, "ca.cert.pem"));
    ASSERT_EQ(permissions.code, 0) << permissions.output;
    EXPECT_NE(permissions.output.find(Read(dir_ / name / "permissions.xml")), std::string::npos);
    // The grant names the certificate's subject in RFC 2253 order, CN first.
    const std::string subject = "CN=" + name + ",OU=" + name + ",O=Colocate";
    EXPECT_NE(
        Shell("openssl x509 -noout -subject -nameopt RFC2253 -in " + Id(name, "identity.cert.pem"))
            .output.find("subject=" + subject),
        std::string::npos);
    EXPECT_NE(
        Read(dir_ / name / "permissions.xml").find("<subject_name>" + subject + "</subject_name>"),
        std::string::npos);
  }
  const Outcome governance = Shell("openssl smime -verify -in " + D() + "/governance.p7s -CAfile " +
                                   D() + "/ca/ca.cert.pem -out " + D() + "/verified.xml");
  ASSERT_EQ(governance.code, 0) << governance.output;
  const std::string xml = Read(dir_ / "governance.xml");
  std::string verified = Read(dir_ / "verified.xml");
  verified.erase(std::remove(verified.begin(), verified.end(), '\r'), verified.end());
  EXPECT_TRUE(verified == "Content-Type: text/plain\n\n" + xml)
      << "the signed governance does not say what governance.xml says";
  EXPECT_NE(xml.find("<discovery_protection_kind>ENCRYPT</discovery_protection_kind>"),
            std::string::npos);
  EXPECT_NE(xml.find("<liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>"),
            std::string::npos);
  EXPECT_NE(xml.find("<allow_unauthenticated_participants>false"), std::string::npos);
  // Admin and ingest data encrypted, profiles signed.
  for (const std::string topic : {"rq/IngestRequest", "rr/IngestReply", "rq/ActivateRequest",
                                  "rq/RollbackRequest", "rq/HistoryRequest", "rr/SolveReply"}) {
    EXPECT_TRUE(std::regex_search(
        xml, std::regex("<topic_expression>" + topic +
                        "</topic_expression>(?:(?!</topic_rule>)[\\s\\S])*<data_protection_"
                        "kind>ENCRYPT</data_protection_kind>")))
        << topic;
  }
  EXPECT_TRUE(std::regex_search(
      xml, std::regex("<topic_expression>colocate/UserProfile</topic_expression>(?:(?!</"
                      "topic_rule>)[\\s\\S])*<data_protection_kind>SIGN</data_protection_kind>")));
  // A certificate from another CA does not verify against this one.
  ASSERT_EQ(Pki("'" + (dir_ / "other").string() + "' stranger:admin").code, 0);
  EXPECT_NE(Shell("openssl verify -CAfile " + D() + "/ca/ca.cert.pem '" +
                  (dir_ / "other/stranger/identity.cert.pem").string() + "'")
                .code,
            0);
}

TEST_F(PkiTest, EachRoleIsGrantedItsTopicsOnly) {
  ASSERT_EQ(Pki(D()).code, 0);
  const auto grant = [&](const std::string& name, const std::string& element) {
    return Topics(Read(dir_ / name / "permissions.xml"), element);
  };
  using Set = std::set<std::string>;
  const Set state = {"colocate/UserProfile", "colocate/DeviceState", "colocate/ServerStatus"};
  EXPECT_EQ(grant("app", "publish"), Set{});
  EXPECT_EQ(grant("app", "subscribe"), state);
  EXPECT_EQ(grant("recorder", "publish"), (Set{"rq/IngestRequest", "rq/SolveRequest"}));
  Set recorder_reads = state;
  recorder_reads.insert({"rr/IngestReply", "rr/SolveReply"});
  EXPECT_EQ(grant("recorder", "subscribe"), recorder_reads);
  EXPECT_EQ(grant("admin", "publish"),
            (Set{"rq/IngestRequest", "rq/SolveRequest", "rq/HistoryRequest", "rq/ResultGetRequest",
                 "rq/ActivateRequest", "rq/RollbackRequest"}));
  Set admin_reads = recorder_reads;
  admin_reads.insert(
      {"rr/HistoryReply", "rr/ResultGetReply", "rr/ActivateReply", "rr/RollbackReply"});
  EXPECT_EQ(grant("admin", "subscribe"), admin_reads);
  // Only the server writes replies, acks, state and status.
  EXPECT_EQ(grant("server", "publish"),
            (Set{"rr/*", "colocate/UserProfile", "colocate/DeviceState", "colocate/ServerStatus"}));
  Set server_reads = state;
  server_reads.insert("rq/*");
  EXPECT_EQ(grant("server", "subscribe"), server_reads);
  for (const std::string name : {"server", "admin", "recorder", "app"}) {
    const std::string xml = Read(dir_ / name / "permissions.xml");
    EXPECT_NE(xml.find("<default>DENY</default>"), std::string::npos) << name;
    EXPECT_NE(xml.find("<partition>*</partition>"), std::string::npos) << name;
  }
}

TEST_F(PkiTest, ARerunKeepsTheCaAndTheIdentitiesAndAddsNewOnes) {
  ASSERT_EQ(Pki(D()).code, 0);
  const std::string ca = Read(dir_ / "ca/ca.cert.pem");
  const std::string admin = Read(dir_ / "admin/identity.cert.pem");
  const Outcome again = Pki(D() + " admin:admin bench-pc:recorder");
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_EQ(Read(dir_ / "ca/ca.cert.pem"), ca);
  EXPECT_EQ(Read(dir_ / "admin/identity.cert.pem"), admin);
  EXPECT_EQ(Read(dir_ / "bench-pc/role"), "recorder\n");
  const Outcome verify = Verify("bench-pc", true);
  EXPECT_EQ(verify.code, 0) << verify.output;
  EXPECT_EQ(Verify("admin", true).code, 0);
}

TEST_F(PkiTest, RotateIssuesANewKeyAndRevokesTheOldCertificate) {
  ASSERT_EQ(Pki(D()).code, 0);
  const std::string old_key = Read(dir_ / "recorder/identity.key.pem");
  const std::string old_serial = Serial("recorder");
  fs::copy_file(dir_ / "recorder/identity.cert.pem", dir_ / "old.pem");
  const Outcome rotate = Pki(D() + " --rotate recorder");
  ASSERT_EQ(rotate.code, 0) << rotate.output;
  EXPECT_NE(Read(dir_ / "recorder/identity.key.pem"), old_key);
  EXPECT_NE(Serial("recorder"), old_serial);
  EXPECT_EQ(Read(dir_ / "recorder/role"), "recorder\n");
  EXPECT_EQ(Verify("recorder", true).code, 0);
  const Outcome old = Shell("openssl verify -crl_check -CAfile " + D() +
                            "/ca/ca.cert.pem -CRLfile " + D() + "/ca/crl.pem " + D() + "/old.pem");
  EXPECT_NE(old.code, 0);
  EXPECT_NE(old.output.find("revoked"), std::string::npos) << old.output;
  // Every identity directory has the new CRL.
  EXPECT_EQ(Read(dir_ / "app/crl.pem"), Read(dir_ / "ca/crl.pem"));
}

TEST_F(PkiTest, RevokePutsTheCertificateInEveryCopyOfTheCrl) {
  ASSERT_EQ(Pki(D()).code, 0);
  EXPECT_EQ(Verify("app", true).code, 0);
  const Outcome revoke = Pki(D() + " --revoke app");
  ASSERT_EQ(revoke.code, 0) << revoke.output;
  const Outcome verify = Verify("app", true);
  EXPECT_NE(verify.code, 0);
  EXPECT_NE(verify.output.find("revoked"), std::string::npos) << verify.output;
  for (const std::string name : {"server", "admin", "recorder", "app"}) {
    EXPECT_EQ(Read(dir_ / name / "crl.pem"), Read(dir_ / "ca/crl.pem")) << name;
  }
  EXPECT_EQ(Verify("admin", true).code, 0);
}

// Revoking keeps openssl's messages in a file of mktemp's (in $TMPDIR), never at a name another
// user of the host can predict and plant a link at (the script's pid in /tmp, as it once did):
// such a link to a file of the user's is not written through, and no file is left behind,
// neither after a revocation nor after openssl refused one (its message is shown).
TEST_F(PkiTest, RevokingNeverWritesThroughAPredictableTemporaryPath) {
  ASSERT_EQ(Pki(D()).code, 0);
  const fs::path tmp = dir_ / "tmp";
  fs::create_directories(tmp);
  const fs::path victim = dir_ / "victim.txt";
  std::ofstream(victim) << "precious\n";
  // `exec` keeps the shell's pid: the link is at the very /tmp/pki-revoke.$$ the script sees.
  const Outcome revoke = Shell("TMPDIR='" + tmp.string() +
                               "' bash -c 'echo pid $$; ln -s \"$1\" /tmp/pki-revoke.$$ && "
                               "exec \"$2\" \"$3\" --revoke app' _ '" +
                               victim.string() + "' '" + COLOCATE_PKI_SCRIPT + "' " + D());
  const std::string pid = revoke.output.substr(4, revoke.output.find('\n') - 4);
  fs::remove(fs::path("/tmp/pki-revoke." + pid));
  ASSERT_EQ(revoke.code, 0) << revoke.output;
  EXPECT_EQ(Read(victim), "precious\n");
  EXPECT_NE(Verify("app", true).output.find("revoked"), std::string::npos);
  EXPECT_TRUE(fs::is_empty(tmp));
  // Again: openssl says "Already revoked", which is no error.
  const Outcome again =
      Shell("TMPDIR='" + tmp.string() + "' '" + COLOCATE_PKI_SCRIPT + "' " + D() + " --revoke app");
  EXPECT_EQ(again.code, 0) << again.output;
  EXPECT_TRUE(fs::is_empty(tmp));
  // openssl refuses (not a certificate): its message, exit 1, and still nothing left behind.
  std::ofstream(dir_ / "admin/identity.cert.pem") << "not a certificate\n";
  const Outcome refused = Shell("TMPDIR='" + tmp.string() + "' '" + COLOCATE_PKI_SCRIPT + "' " +
                                D() + " --revoke admin");
  EXPECT_EQ(refused.code, 1) << refused.output;
  EXPECT_NE(refused.output.find("certificate"), std::string::npos) << refused.output;
  EXPECT_TRUE(fs::is_empty(tmp));
}

TEST_F(PkiTest, ANewRoleRevokesTheCertificateOfTheOldOne) {
  ASSERT_EQ(Pki(D() + " bob:admin").code, 0);
  fs::copy_file(dir_ / "bob/identity.cert.pem", dir_ / "old.pem");
  ASSERT_EQ(Pki(D() + " bob:app").code, 0);
  EXPECT_EQ(Read(dir_ / "bob/role"), "app\n");
  EXPECT_EQ(Topics(Read(dir_ / "bob/permissions.xml"), "publish"), std::set<std::string>{});
  EXPECT_NE(Read(dir_ / "bob/permissions.xml").find("CN=bob,OU=app,O=Colocate"), std::string::npos);
  EXPECT_NE(Shell("openssl verify -crl_check -CAfile " + D() + "/ca/ca.cert.pem -CRLfile " + D() +
                  "/ca/crl.pem " + D() + "/old.pem")
                .code,
            0);
}

TEST_F(PkiTest, DaysAndExplicitDatesSetTheValidity) {
  ASSERT_EQ(Pki("--days 10 " + D() + " shortlived:app").code, 0);
  const std::string cert = Id("shortlived", "identity.cert.pem");
  EXPECT_EQ(Shell("openssl x509 -noout -checkend 777600 -in " + cert).code, 0);  // 9 days
  EXPECT_NE(Shell("openssl x509 -noout -checkend 950400 -in " + cert).code, 0);  // 11 days
  ASSERT_EQ(
      Pki("--not-before 20200101000000Z --not-after 20200201000000Z " + D() + " old:app").code, 0);
  const Outcome expired = Verify("old", false);
  EXPECT_NE(expired.code, 0);
  EXPECT_NE(expired.output.find("expired"), std::string::npos) << expired.output;
  EXPECT_NE(Read(dir_ / "old/permissions.xml").find("<not_after>2020-02-01T00:00:00Z"),
            std::string::npos);
}

TEST_F(PkiTest, BadArgumentsAreRefusedNamingThem) {
  Outcome run = Pki(D() + " alice:superuser");
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.output.find("role 'superuser' of 'alice'"), std::string::npos) << run.output;
  run = Pki(D() + " alice");
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.output.find("'alice' is not NAME:ROLE"), std::string::npos) << run.output;
  run = Pki("--days zero " + D());
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.output.find("--days"), std::string::npos) << run.output;
  run = Pki(D() + " --revoke nobody");
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.output.find("no CA"), std::string::npos) << run.output;
  ASSERT_EQ(Pki(D() + " a:app").code, 0);
  run = Pki(D() + " --revoke nobody");
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.output.find("no identity 'nobody'"), std::string::npos) << run.output;
  EXPECT_EQ(Pki("--help").code, 0);
}

}  // namespace
}  // namespace colocate
