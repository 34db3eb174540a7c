// ServerWriterGate (idl/dds/server_writer_gate.hpp) on a secured participant with identities
// made by deploy/pki.sh: a state sample is admitted only from a writer whose participant
// announced a verified server subject; one whose writer is not announced yet is held and decided
// once the announcement is recorded, in the order offered; a recorder's, or a forged
// announcement's, is refused and reported once. The announcements are replayed with
// Participant::RecordPeerAnnouncement from GUID prefixes the certificates' subjects give (as the
// PKI-DH handshake gives them), so the order of discovery and data is the test's to choose.
#include "idl/dds/server_writer_gate.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "idl/colocate.h"
#include "tests/idl/dds/dds_test_support.hpp"
#include "tests/idl/dds/pki_test_support.hpp"

namespace colocate::dds {
namespace {

using eprosima::fastrtps::rtps::GuidPrefix_t;
using testing::CertificateSubject;

// What the reader would report for a sample of a writer of the participant `prefix`.
eprosima::fastdds::dds::SampleInfo WrittenBy(const GuidPrefix_t& prefix) {
  eprosima::fastdds::dds::SampleInfo info;
  for (std::size_t i = 0; i < prefix.size; ++i) info.publication_handle.value[i] = prefix.value[i];
  info.publication_handle.value[15] = 3;  // an entity id: any writer of that participant
  info.valid_data = true;
  return info;
}

UserProfile Revision(long long revision) {
  UserProfile p;
  p.user("alice");
  p.revision(revision);
  return p;
}

class ServerWriterGateTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    pki_ = std::make_unique<testing::TempPki>("gate", "server:server app:app mallory:recorder");
    ASSERT_TRUE(pki_->ok());
  }
  static void TearDownTestSuite() { pki_.reset(); }
  static CertificateSubject SubjectOfIdentity(const std::string& name) {
    return testing::SubjectOfCertificate(pki_->Dir(name) + "/identity.cert.pem");
  }
  ParticipantOptions Options(const std::string& name) const {
    ParticipantOptions options = testing::TestParticipantOptions(domain_, name);
    options.security_identity_dir = pki_->Dir(name);
    return options;
  }
  std::vector<long long> Admitted() const {
    std::vector<long long> revisions;
    for (const auto& p : admitted_) revisions.push_back(p.revision());
    return revisions;
  }

  static std::unique_ptr<testing::TempPki> pki_;
  const int domain_ = testing::TestDomainId();
  Participant app_{Options("app")};
  std::vector<UserProfile> admitted_;
  ServerWriterGate<UserProfile> gate_{app_, "colocate/UserProfile",
                                      [this](const UserProfile& p) { admitted_.push_back(p); }};
};
std::unique_ptr<testing::TempPki> ServerWriterGateTest::pki_;

TEST_F(ServerWriterGateTest, ASampleOfAnUnannouncedWriterWaitsForItsServerIdentityInOrder) {
  const GuidPrefix_t server =
      testing::PrefixForSubject(SubjectOfIdentity("server"), "000000000001");
  gate_.Offer(Revision(1), WrittenBy(server));
  gate_.Offer(Revision(2), WrittenBy(server));
  EXPECT_TRUE(admitted_.empty());
  EXPECT_EQ(gate_.held(), 2u);
  // Another participant's announcement decides nothing of the server's samples.
  app_.RecordPeerAnnouncement(testing::PrefixForSubject(SubjectOfIdentity("app"), "000000000002"),
                              SubjectOfIdentity("app").oneline);
  EXPECT_EQ(gate_.held(), 2u);

  app_.RecordPeerAnnouncement(server, SubjectOfIdentity("server").oneline);
  EXPECT_EQ(Admitted(), (std::vector<long long>{1, 2}));
  EXPECT_EQ(gate_.held(), 0u);
  gate_.Offer(Revision(3), WrittenBy(server));  // announced now: admitted at once
  EXPECT_EQ(Admitted(), (std::vector<long long>{1, 2, 3}));
  EXPECT_EQ(gate_.refused(), 0u);
}

TEST_F(ServerWriterGateTest, ARecordersOrAForgedServerAnnouncementsSamplesAreRefusedReportedOnce) {
  const GuidPrefix_t mallory =
      testing::PrefixForSubject(SubjectOfIdentity("mallory"), "000000000003");
  app_.RecordPeerAnnouncement(mallory, SubjectOfIdentity("mallory").oneline);
  // The server's subject announced from a prefix its certificate does not give.
  const GuidPrefix_t forger =
      testing::PrefixForSubject(SubjectOfIdentity("mallory"), "000000000004");
  ::testing::internal::CaptureStderr();
  gate_.Offer(Revision(7), WrittenBy(mallory));
  gate_.Offer(Revision(8), WrittenBy(forger));  // held: not announced yet
  EXPECT_EQ(gate_.held(), 1u);
  app_.RecordPeerAnnouncement(forger, SubjectOfIdentity("server").oneline);
  gate_.Offer(Revision(9), WrittenBy(mallory));
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_TRUE(admitted_.empty());
  EXPECT_EQ(gate_.refused(), 3u);
  EXPECT_EQ(gate_.held(), 0u);
  const std::string said =
      "a 'colocate/UserProfile' sample from 'CN=mallory,OU=recorder,O=Colocate', which is not a "
      "server identity (OU=server), was dropped (reported once)";
  EXPECT_NE(log.find(said), std::string::npos) << log;
  EXPECT_EQ(log.find("was dropped", log.find(said) + said.size()), std::string::npos) << log;
}

TEST_F(ServerWriterGateTest, AtMostItsBoundIsHeldTheOldestGoingFirst) {
  const GuidPrefix_t server =
      testing::PrefixForSubject(SubjectOfIdentity("server"), "000000000005");
  const long long offered = ServerWriterGate<UserProfile>::kMaxHeld + 2;
  for (long long r = 1; r <= offered; ++r) gate_.Offer(Revision(r), WrittenBy(server));
  EXPECT_EQ(gate_.held(), ServerWriterGate<UserProfile>::kMaxHeld);
  app_.RecordPeerAnnouncement(server, SubjectOfIdentity("server").oneline);
  ASSERT_EQ(admitted_.size(), ServerWriterGate<UserProfile>::kMaxHeld);
  EXPECT_EQ(admitted_.front().revision(), 3);
  EXPECT_EQ(admitted_.back().revision(), offered);
  EXPECT_EQ(gate_.forgotten(), 2u);  // counted, not silent
}

TEST_F(ServerWriterGateTest, AHeldSampleWhoseAdmissionThrowsCostsNotTheOnesBehindIt) {
  std::vector<long long> admitted;
  ServerWriterGate<UserProfile> gate(app_, "colocate/UserProfile", [&](const UserProfile& p) {
    if (p.revision() == 1) throw std::runtime_error("a callback failed");
    admitted.push_back(p.revision());
  });
  const GuidPrefix_t server =
      testing::PrefixForSubject(SubjectOfIdentity("server"), "000000000006");
  gate.Offer(Revision(1), WrittenBy(server));
  gate.Offer(Revision(2), WrittenBy(server));
  ::testing::internal::CaptureStderr();
  app_.RecordPeerAnnouncement(server, SubjectOfIdentity("server").oneline);
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(admitted, (std::vector<long long>{2}));
  EXPECT_NE(log.find("a callback failed"), std::string::npos) << log;
}

TEST(ServerWriterGateWithoutSecurity, EverySampleIsAdmittedAsOffered) {
  Participant plain(testing::TestParticipantOptions(testing::TestDomainId(), "plain"));
  std::vector<long long> admitted;
  ServerWriterGate<UserProfile> gate(plain, "colocate/UserProfile", [&](const UserProfile& p) {
    admitted.push_back(p.revision());
  });
  gate.Offer(Revision(4), WrittenBy(GuidPrefix_t()));
  EXPECT_EQ(admitted, (std::vector<long long>{4}));
  EXPECT_EQ(gate.held(), 0u);
}

}  // namespace
}  // namespace colocate::dds
