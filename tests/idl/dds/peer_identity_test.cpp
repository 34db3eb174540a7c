// The announced certificate subject checked against the GUID prefix the PKI-DH handshake binds
// to the certificate (idl/dds/peer_identity.hpp), with certificates made by deploy/pki.sh and
// real secured participants: the true subject of each identity is accepted, another identity's
// subject announced from its GUID prefix is refused naming both, a participant cannot set its
// own token subject through its properties, and a forged announcement reaches no handler as a
// name.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "idl/dds/participant.hpp"
#include "idl/dds/peer_identity.hpp"
#include "idl/dds/request_reply.hpp"
#include "idl/dds/topics.hpp"
#include "tests/idl/dds/dds_test_support.hpp"
#include "tests/idl/dds/pki_test_support.hpp"

namespace colocate::dds {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using eprosima::fastrtps::rtps::GuidPrefix_t;

// Runs `command`, its output (stdout and stderr) into *output.
int ShOutput(const std::string& command, std::string* output) {
  output->clear();
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return -1;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) *output += buffer;
  return ::pclose(pipe);
}

using Subject = testing::CertificateSubject;
using testing::PrefixOfHex;
using testing::SubjectOfCertificate;

class PeerIdentityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("colocate-peer-id-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    ASSERT_EQ(testing::QuietShell(std::string(COLOCATE_DEPLOY_DIR) + "/pki.sh '" +
                                  (root_ / "pki").string() +
                                  "' server:server admin:admin alice-pc:recorder mallory:recorder"),
              0);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static std::string Dir(const std::string& name) { return (root_ / "pki" / name).string(); }
  static Subject SubjectOfIdentity(const std::string& name) {
    return SubjectOfCertificate(root_ / "pki" / name / "identity.cert.pem");
  }
  ParticipantOptions Options(const std::string& name) const {
    ParticipantOptions options = testing::TestParticipantOptions(domain_, name);
    options.security_identity_dir = Dir(name);
    return options;
  }
  // Waits until `observer` has seen the identity token of `prefix`.
  static PeerIdentity WaitForPeer(const Participant& observer, const GuidPrefix_t& prefix) {
    for (int i = 0; i < 400; ++i) {
      const PeerIdentity peer = observer.Peer(prefix);
      if (peer.announced) return peer;
      std::this_thread::sleep_for(50ms);
    }
    return {};
  }

  static fs::path root_;
  const int domain_ = testing::TestDomainId();
};
fs::path PeerIdentityTest::root_;

TEST_F(PeerIdentityTest, EachRealCertificatesSubjectGivesTheGuidPrefixOfItsSecuredParticipant) {
  for (const char* name : {"server", "admin", "alice-pc"}) {
    SCOPED_TRACE(name);
    const Subject subject = SubjectOfIdentity(name);
    ASSERT_FALSE(subject.der.empty());
    Participant participant(Options(name));
    const GuidPrefix_t prefix = participant.get()->guid().guidPrefix;
    // Fast DDS derived the participant's GUID prefix from the certificate: its first six bytes
    // are what this unit computes from the DER subject.
    EXPECT_EQ(GuidPrefixHex(prefix).substr(0, 12), SubjectPrefixHex(subject.der));
    const AnnouncedSubjectCheck check = CheckAnnouncedSubject(subject.oneline, prefix);
    EXPECT_TRUE(check.verified) << check.reason;
    EXPECT_EQ(check.reason, "");
  }
}

TEST_F(PeerIdentityTest, AnotherIdentitysSubjectAnnouncedFromARealGuidPrefixIsRefused) {
  Participant mallory(Options("mallory"));
  const GuidPrefix_t prefix = mallory.get()->guid().guidPrefix;
  ASSERT_TRUE(CheckAnnouncedSubject(SubjectOfIdentity("mallory").oneline, prefix).verified);
  for (const char* claimed : {"admin", "alice-pc", "server"}) {
    const std::string forged = SubjectOfIdentity(claimed).oneline;
    const AnnouncedSubjectCheck check = CheckAnnouncedSubject(forged, prefix);
    EXPECT_FALSE(check.verified) << forged;
    EXPECT_NE(check.reason.find("'" + forged + "'"), std::string::npos) << check.reason;
    EXPECT_NE(check.reason.find(GuidPrefixHex(prefix)), std::string::npos) << check.reason;
    EXPECT_NE(check.reason.find("is not the subject of the certificate"), std::string::npos)
        << check.reason;
  }
  // One character off, reordered parts, an unparsable form: refused too.
  for (const std::string& forged :
       {std::string("/O=Colocate/OU=recorder/CN=mallorY"),
        std::string("/CN=mallory/OU=recorder/O=Colocate"),
        std::string("CN=mallory,OU=recorder,O=Colocate"),
        std::string("/O=Colocate/OU=rec/order/CN=mallory"),
        std::string("/O=Colocate/OU=recorder/CN=mall\\C3\\B6ry"), std::string()}) {
    const AnnouncedSubjectCheck check = CheckAnnouncedSubject(forged, prefix);
    EXPECT_FALSE(check.verified) << forged;
    EXPECT_FALSE(check.reason.empty()) << forged;
  }
}

TEST_F(PeerIdentityTest, APrintableStringSubjectFromAnotherIssuerIsRebuiltToo) {
  // openssl req with string_mask=default encodes printable values as PrintableString, not
  // UTF8String: a different DER for the same text.
  const fs::path dir = root_ / "printable";
  fs::create_directories(dir);
  const std::string cnf = (dir / "req.cnf").string();
  std::ofstream(cnf) << "[req]\ndistinguished_name=dn\nstring_mask=default\nprompt=no\n"
                        "[dn]\nC=DE\nO=Other Lab\nCN=bench 2\n";
  std::string output;
  ASSERT_EQ(ShOutput("openssl req -x509 -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 "
                     "-nodes -config '" +
                         cnf + "' -keyout '" + (dir / "k.pem").string() + "' -out '" +
                         (dir / "c.pem").string() + "' -days 1",
                     &output),
            0)
      << output;
  const Subject subject = SubjectOfCertificate(dir / "c.pem");
  ASSERT_EQ(subject.oneline, "/C=DE/O=Other Lab/CN=bench 2");
  ASSERT_NE(subject.der.find('\x13'), std::string::npos);  // a PrintableString tag
  const GuidPrefix_t prefix = PrefixOfHex(SubjectPrefixHex(subject.der) + "0123456789ab");
  EXPECT_TRUE(CheckAnnouncedSubject(subject.oneline, prefix).verified);
  EXPECT_FALSE(CheckAnnouncedSubject("/C=DE/O=Other Lab/CN=bench 3", prefix).verified);
}

TEST_F(PeerIdentityTest, DiscoveryRecordsTheVerifiedSubjectAndAForgedAnnouncementOnlyARefusal) {
  Participant server(Options("server"));
  Participant alice(Options("alice-pc"));
  const GuidPrefix_t prefix = alice.get()->guid().guidPrefix;
  const PeerIdentity seen = WaitForPeer(server, prefix);
  ASSERT_TRUE(seen.announced) << "the server never discovered alice-pc";
  EXPECT_EQ(seen.subject, "CN=alice-pc,OU=recorder,O=Colocate");
  EXPECT_EQ(seen.refusal, "");
  // What a modified peer holding alice-pc's certificate would announce to be audited as admin.
  server.RecordPeerAnnouncement(prefix, SubjectOfIdentity("admin").oneline);
  const PeerIdentity forged = server.Peer(prefix);
  EXPECT_TRUE(forged.announced);
  EXPECT_EQ(forged.subject, "");
  EXPECT_EQ(server.PeerSubject(prefix), "");
  EXPECT_NE(forged.refusal.find("/O=Colocate/OU=admin/CN=admin"), std::string::npos)
      << forged.refusal;

  // A request from that participant reaches the handler with no subject and the refusal.
  std::mutex mutex;
  RequestContext got;
  std::atomic<int> calls{0};
  ServiceServer<SolveService> solve(server, [&](const SolveRequest&, const RequestContext& c) {
    const std::lock_guard<std::mutex> lock(mutex);
    got = c;
    ++calls;
  });
  ServiceClient<SolveService> client(alice, "alice-client");
  SolveRequest request;
  request.workbench("bench-1");
  // Secured matching (handshake, then endpoint discovery) can take seconds on a loaded
  // machine: the request is sent again until one arrives, for up to 30 s (the handler never
  // replies, so each Call ends at its own 2 s).
  const auto give_up = std::chrono::steady_clock::now() + 30s;
  while (calls.load() == 0 && std::chrono::steady_clock::now() < give_up) {
    (void)client.Call(request, 2s);
  }
  ASSERT_GT(calls.load(), 0) << "the request never reached the server in 30 s";
  const std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(got.subject, "");
  EXPECT_EQ(got.refusal, forged.refusal);
  EXPECT_EQ(got.requester, "unverified:" + GuidPrefixHex(prefix) + "|alice-client");
}

TEST_F(PeerIdentityTest, AParticipantCannotSetItsOwnTokenSubjectThroughItsProperties) {
  Participant server(Options("server"));
  // mallory's QoS with a `dds.cert.sn` property naming the admin (propagated, as the token's
  // own properties are): Fast DDS builds the token from the certificate and ignores it.
  auto qos = LoopbackParticipantQos(Options("mallory"));
  eprosima::fastrtps::rtps::Property forged;
  forged.name("dds.cert.sn");
  forged.value(SubjectOfIdentity("admin").oneline);
  forged.propagate(true);
  qos.properties().properties().push_back(forged);
  auto* factory = eprosima::fastdds::dds::DomainParticipantFactory::get_instance();
  auto* mallory = factory->create_participant(domain_, qos);
  ASSERT_NE(mallory, nullptr);
  const PeerIdentity seen = WaitForPeer(server, mallory->guid().guidPrefix);
  factory->delete_participant(mallory);
  ASSERT_TRUE(seen.announced) << "the server never discovered mallory";
  EXPECT_EQ(seen.subject, "CN=mallory,OU=recorder,O=Colocate");
}

}  // namespace
}  // namespace colocate::dds
