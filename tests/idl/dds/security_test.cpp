// DDS-Security with the identities deploy/pki.sh makes, between real loopback participants,
// each with an identity of its own: who matches whom, which writers each role may create,
// expired and revoked identities, re-issued permissions, a missing file named before Fast DDS's
// opaque refusal, and what a raw capture of the loopback interface shows.
#include <arpa/inet.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <fastrtps/xmlparser/XMLProfileManager.h>

#include "idl/dds/endpoint.hpp"
#include "idl/dds/participant.hpp"
#include "idl/dds/qos.hpp"
#include "idl/dds/security.hpp"
#include "idl/dds/topics.hpp"
#include "tests/idl/dds/dds_test_support.hpp"

namespace colocate::dds {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing::TestDomainId;
using testing::TestParticipantOptions;

using BatchType = IngestService::RequestType;
using ActivateType = ActivateService::RequestType;

int Sh(const std::string& command) { return std::system((command + " > /dev/null 2>&1").c_str()); }

// One PKI (the default identities) and a second, unrelated one, shared by the tests.
class SecurityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("colocate-sec-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    ASSERT_EQ(Sh(Pki() + " '" + (root_ / "pki").string() + "'"), 0);
    ASSERT_EQ(Sh(Pki() + " '" + (root_ / "other").string() + "' recorder:recorder rogue:server"),
              0);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static std::string Pki() { return std::string(COLOCATE_DEPLOY_DIR) + "/pki.sh"; }
  static std::string Dir(const std::string& name) { return (root_ / "pki" / name).string(); }

  ParticipantOptions Options(const std::string& name, const std::string& identity) const {
    ParticipantOptions options = TestParticipantOptions(domain_, name);
    options.security_identity_dir = identity;
    return options;
  }

  static fs::path root_;
  const int domain_ = TestDomainId();
};
fs::path SecurityTest::root_;

MeasurementBatch Batch(const std::string& session) {
  MeasurementBatch batch;
  batch.request_id(1);
  batch.client_id("test-client");
  batch.header().session(session);
  batch.header().workbench("bench-1");
  return batch;
}

// A reader of ingest requests that records the sessions it got.
struct IngestSink {
  explicit IngestSink(Participant& participant)
      : reader(participant, RequestTopicName<IngestService>(), MeasurementReaderQos(),
               [this, &participant](const MeasurementBatch& batch,
                                    const eprosima::fastdds::dds::SampleInfo& info) {
                 const std::lock_guard<std::mutex> lock(mutex);
                 sessions += batch.header().session() + ";";
                 senders += participant.PeerSubject(info.publication_handle) + ";";
               }) {}
  bool Got(const std::string& session, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      {
        const std::lock_guard<std::mutex> lock(mutex);
        if (sessions.find(session + ";") != std::string::npos) return true;
      }
      std::this_thread::sleep_for(20ms);
    }
    return false;
  }
  std::mutex mutex;
  std::string sessions;
  std::string senders;  // the authenticated subject of each sample's participant
  Reader<BatchType> reader;
};

TEST_F(SecurityTest, RolesTalkAndParticipantsWithoutSecurityOrFromAnotherCaMatchNothing) {
  Participant server(Options("server", Dir("server")));
  ASSERT_TRUE(server.secured());
  IngestSink sink(server);
  Writer<UserProfilePubSubType> profiles(server, kUserProfileTopic, StateWriterQos());
  UserProfile profile;
  profile.user("alice");
  profile.revision(7);
  profiles.Write(profile);

  Participant recorder(Options("recorder", Dir("recorder")));
  Writer<BatchType> batches(recorder, RequestTopicName<IngestService>(), MeasurementWriterQos());
  ASSERT_TRUE(batches.WaitForReaders(1, 15s)) << "a recorder and the server did not match";
  batches.Write(Batch("by-recorder"));
  EXPECT_TRUE(sink.Got("by-recorder", 10s));
  {
    const std::lock_guard<std::mutex> lock(sink.mutex);
    EXPECT_EQ(sink.senders, "CN=recorder,OU=recorder,O=Colocate;");
  }
  std::atomic<int> app_profiles{0};
  Participant app(Options("app", Dir("app")));
  Reader<UserProfilePubSubType> app_reader(
      app, kUserProfileTopic, StateReaderQos(),
      [&](const UserProfile& p, const eprosima::fastdds::dds::SampleInfo&) {
        if (p.revision() == 7) ++app_profiles;
      });
  const auto deadline = std::chrono::steady_clock::now() + 15s;
  while (app_profiles == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_EQ(app_profiles, 1) << "an app did not get the profile the server published";

  // The recorder's reader of acks, the app's of profiles: what strangers would forge.
  std::atomic<int> acks{0};
  Reader<IngestAckPubSubType> ack_reader(
      recorder, ReplyTopicName<IngestService>(), ReplyReaderQos(),
      [&](const IngestAck&, const eprosima::fastdds::dds::SampleInfo&) { ++acks; });
  std::atomic<int> forged_profiles{0};
  Reader<UserProfilePubSubType> forged_reader(
      app, kUserProfileTopic, StateReaderQos(),
      [&](const UserProfile& p, const eprosima::fastdds::dds::SampleInfo&) {
        if (p.revision() == 1'000'000) ++forged_profiles;
      });
  // Without security, with a recorder certificate of another CA (it sends requests) and with a
  // server certificate of another CA (it forges acks and profiles): no match at all.
  for (const std::string& identity :
       {std::string(), (root_ / "other/recorder").string(), (root_ / "other/rogue").string()}) {
    SCOPED_TRACE(identity.empty() ? std::string("no security") : identity);
    const bool requests = identity.find("rogue") == std::string::npos;
    const bool forges = identity.find("/recorder") == std::string::npos;
    Participant stranger(Options("stranger", identity));
    std::atomic<int> seen{0};
    Reader<UserProfilePubSubType> reader(
        stranger, kUserProfileTopic, StateReaderQos(),
        [&](const UserProfile& p, const eprosima::fastdds::dds::SampleInfo&) {
          if (p.revision() == 7) ++seen;  // the server's (not the stranger's own forgery)
        });
    std::unique_ptr<Writer<BatchType>> writer;
    if (requests) {
      writer = std::make_unique<Writer<BatchType>>(stranger, RequestTopicName<IngestService>(),
                                                   MeasurementWriterQos());
      EXPECT_FALSE(writer->WaitForReaders(1, 4s));
      writer->Write(Batch("by-stranger"));
      EXPECT_FALSE(sink.Got("by-stranger", 2s));
    }
    if (forges) {
      Writer<IngestAckPubSubType> fake_acks(stranger, ReplyTopicName<IngestService>(),
                                            ReplyWriterQos());
      Writer<UserProfilePubSubType> fake_profiles(stranger, kUserProfileTopic, StateWriterQos());
      std::this_thread::sleep_for(3s);
      IngestAck ack;
      ack.client_id("test-client");
      fake_acks.Write(ack);
      UserProfile forged;
      forged.user("alice");
      forged.revision(1'000'000);
      fake_profiles.Write(forged);
      std::this_thread::sleep_for(1s);
      // (The stranger's own reader may match its own writer: only the secured side counts.)
      EXPECT_EQ(ack_reader.matched_writers(), 0);
      EXPECT_EQ(forged_reader.matched_writers(), 1);  // the server's writer only
    }
    EXPECT_EQ(seen, 0);
  }
  EXPECT_EQ(acks, 0) << "a stranger's ack reached the recorder";
  EXPECT_EQ(forged_profiles, 0) << "a stranger's profile reached the app";
}

TEST_F(SecurityTest, EachRoleCreatesOnlyTheWritersAndReadersItsPermissionsGrant) {
  Participant app(Options("app", Dir("app")));
  Participant recorder(Options("recorder", Dir("recorder")));
  Participant admin(Options("admin", Dir("admin")));
  const auto writes = [](Participant& p, const std::string& topic) {
    try {
      if (topic == kUserProfileTopic) {
        Writer<UserProfilePubSubType> w(p, topic, StateWriterQos());
      } else if (topic.find("Ingest") != std::string::npos) {
        Writer<BatchType> w(p, topic, MeasurementWriterQos());
      } else if (topic.rfind("rr/", 0) == 0) {
        Writer<AdminReplyPubSubType> w(p, topic, ReplyWriterQos());
      } else {
        Writer<ActivateType> w(p, topic, RequestWriterQos());
      }
      return true;
    } catch (const std::runtime_error&) {
      return false;
    }
  };
  const std::string ingest = RequestTopicName<IngestService>();
  const std::string activate = RequestTopicName<ActivateService>();
  const std::string rollback = RequestTopicName<RollbackService>();
  const std::string history = RequestTopicName<HistoryService>();
  EXPECT_FALSE(writes(app, ingest));
  EXPECT_FALSE(writes(app, activate));
  EXPECT_FALSE(writes(app, rollback));
  EXPECT_FALSE(writes(app, history));
  EXPECT_TRUE(writes(recorder, ingest));
  EXPECT_FALSE(writes(recorder, activate));
  EXPECT_FALSE(writes(recorder, rollback));
  EXPECT_TRUE(writes(admin, activate));
  EXPECT_TRUE(writes(admin, rollback));
  EXPECT_TRUE(writes(admin, ingest));
  // Replies, acks and state are the server's alone.
  for (Participant* p : {&app, &recorder, &admin}) {
    EXPECT_FALSE(writes(*p, ReplyTopicName<ActivateService>()));
    EXPECT_FALSE(writes(*p, ReplyTopicName<IngestService>()));
    EXPECT_FALSE(writes(*p, kUserProfileTopic));
  }
  // Nobody but the server reads the requests of others.
  EXPECT_THROW(IngestSink{recorder}, std::runtime_error);
  EXPECT_THROW(IngestSink{app}, std::runtime_error);
}

TEST_F(SecurityTest, ExpiredAndRevokedIdentitiesAreRefused) {
  const std::string pki = (root_ / "pki").string();
  ASSERT_EQ(Sh(Pki() + " --not-before 20200101000000Z --not-after 20210101000000Z '" + pki +
               "' expired:recorder"),
            0);
  try {
    Participant expired(Options("expired", Dir("expired")));
    ADD_FAILURE() << "a participant with an expired certificate was created";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(Dir("expired")), std::string::npos) << e.what();
  }
  // A revoked recorder whose host still has the old CRL starts, but a server with the new CRL
  // does not talk to it; with the new CRL it does not start at all.
  ASSERT_EQ(Sh(Pki() + " '" + pki + "' revoked:recorder"), 0);
  const std::string stale_dir = (root_ / "revoked-stale").string();  // outside the PKI's DIR
  fs::copy(Dir("revoked"), stale_dir);
  ASSERT_EQ(Sh(Pki() + " --revoke revoked '" + pki + "'"), 0);
  Participant server(Options("server", Dir("server")));
  IngestSink sink(server);
  EXPECT_THROW(Participant(Options("revoked", Dir("revoked"))), std::runtime_error);
  Participant stale(Options("revoked", stale_dir));
  Writer<BatchType> writer(stale, RequestTopicName<IngestService>(), MeasurementWriterQos());
  EXPECT_FALSE(writer.WaitForReaders(1, 5s));
  writer.Write(Batch("by-revoked"));
  EXPECT_FALSE(sink.Got("by-revoked", 2s));
  // The same server still serves a valid recorder.
  Participant recorder(Options("recorder", Dir("recorder")));
  Writer<BatchType> good(recorder, RequestTopicName<IngestService>(), MeasurementWriterQos());
  EXPECT_TRUE(good.WaitForReaders(1, 15s));
}

TEST_F(SecurityTest, ReissuedPermissionsTakeEffectWhenTheIdentityRestartsWithThem) {
  const std::string pki = (root_ / "pki").string();
  ASSERT_EQ(Sh(Pki() + " '" + pki + "' carol:app"), 0);
  Participant server(Options("server", Dir("server")));
  IngestSink sink(server);
  {
    Participant carol(Options("carol", Dir("carol")));
    EXPECT_THROW(
        (Writer<BatchType>(carol, RequestTopicName<IngestService>(), MeasurementWriterQos())),
        std::runtime_error);
  }
  ASSERT_EQ(Sh(Pki() + " '" + pki + "' carol:recorder"), 0);
  Participant carol(Options("carol", Dir("carol")));
  Writer<BatchType> writer(carol, RequestTopicName<IngestService>(), MeasurementWriterQos());
  ASSERT_TRUE(writer.WaitForReaders(1, 15s));
  writer.Write(Batch("by-carol"));
  EXPECT_TRUE(sink.Got("by-carol", 10s));
}

// Reduced rights: Fast DDS 2.9 has no permissions CRL, so a demoted identity's old, wider
// permissions document stays signed and valid. pki.sh puts the role in the subject and revokes
// the old certificate, so neither the old document with the new certificate (another subject)
// nor the old pair (revoked) gets a participant; and an expired permissions document is
// refused even with a valid certificate.
TEST_F(SecurityTest, ADemotedIdentityCannotUseItsOldPermissionsAndExpiredPermissionsAreRefused) {
  const std::string pki = (root_ / "pki").string();
  ASSERT_EQ(Sh(Pki() + " '" + pki + "' dave:admin"), 0);
  const fs::path old_pair = root_ / "dave-old";
  fs::copy(Dir("dave"), old_pair);
  ASSERT_EQ(Sh(Pki() + " '" + pki + "' dave:app"), 0);
  const fs::path mixed = root_ / "dave-mixed";  // the new certificate, the old permissions
  fs::copy(Dir("dave"), mixed);
  fs::copy_file(old_pair / "permissions.p7s", mixed / "permissions.p7s",
                fs::copy_options::overwrite_existing);
  fs::copy_file(Dir("dave") + "/crl.pem", old_pair / "crl.pem",
                fs::copy_options::overwrite_existing);  // the CRL every host now has
  EXPECT_THROW(Participant(Options("dave", mixed.string())), std::runtime_error);
  EXPECT_THROW(Participant(Options("dave", old_pair.string())), std::runtime_error);
  {
    Participant demoted(Options("dave", Dir("dave")));
    EXPECT_THROW(
        (Writer<ActivateType>(demoted, RequestTopicName<ActivateService>(), RequestWriterQos())),
        std::runtime_error);
  }
  // A permissions document past its not_after, signed by the CA, with a valid certificate.
  const fs::path lapsed = root_ / "lapsed";
  fs::copy(Dir("app"), lapsed);
  const std::string xml = (lapsed / "permissions.xml").string();
  ASSERT_EQ(Sh("sed -i 's|<not_before>[^<]*<|<not_before>2020-01-01T00:00:00Z<|; "
               "s|<not_after>[^<]*<|<not_after>2021-01-01T00:00:00Z<|' '" +
               xml + "' && openssl smime -sign -text -in '" + xml + "' -out '" +
               (lapsed / "permissions.p7s").string() + "' -signer '" + pki +
               "/ca/ca.cert.pem' -inkey '" + pki + "/ca/ca.key.pem'"),
            0);
  EXPECT_THROW(Participant(Options("lapsed", lapsed.string())), std::runtime_error);
  EXPECT_NO_THROW(Participant(Options("app", Dir("app"))));
}

TEST_F(SecurityTest, AnIncompleteIdentityIsRefusedNamingTheMissingFile) {
  const fs::path broken = root_ / "broken";
  fs::copy(Dir("app"), broken);
  fs::remove(broken / "permissions.p7s");
  try {
    Participant p(Options("broken", broken.string()));
    ADD_FAILURE() << "created";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("permissions.p7s"), std::string::npos) << e.what();
  }
  try {
    LoadSecurityIdentity((root_ / "nowhere").string());
    ADD_FAILURE() << "loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
  const SecurityIdentity app = LoadSecurityIdentity(Dir("app"));
  EXPECT_EQ(app.role, "app");
  EXPECT_EQ(app.crl, Dir("app") + "/crl.pem");
}

// Every packet on the loopback interface while it runs (AF_PACKET: needs root).
class LoopbackCapture {
 public:
  LoopbackCapture() {
    fd_ = ::socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
    if (fd_ < 0) return;
    sockaddr_ll address{};
    address.sll_family = AF_PACKET;
    address.sll_protocol = htons(ETH_P_ALL);
    address.sll_ifindex = static_cast<int>(::if_nametoindex("lo"));
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
      ::close(fd_);
      fd_ = -1;
      return;
    }
    timeval timeout{0, 100'000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    thread_ = std::thread([this] {
      std::string packet(70000, '\0');
      while (!stop_) {
        const ssize_t n = ::recv(fd_, packet.data(), packet.size(), 0);
        if (n <= 0) continue;
        const std::lock_guard<std::mutex> lock(mutex_);
        bytes_.append(packet.data(), static_cast<std::size_t>(n));
      }
    });
  }
  ~LoopbackCapture() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (fd_ >= 0) ::close(fd_);
  }
  bool ok() const { return fd_ >= 0; }
  bool Saw(const std::string& text) {
    const std::lock_guard<std::mutex> lock(mutex_);
    return bytes_.find(text) != std::string::npos;
  }
  std::size_t size() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return bytes_.size();
  }

 private:
  int fd_ = -1;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::mutex mutex_;
  std::string bytes_;
};

// Sends an ingest batch and an activate request carrying `marker` from a client identity to a
// server identity (both empty: no security) while capturing loopback; true when the server got
// both and the capture has `marker` in it.
void SendMarked(const ParticipantOptions& server_options, const ParticipantOptions& client_options,
                const std::string& marker, bool* marker_seen) {
  LoopbackCapture capture;
  ASSERT_TRUE(capture.ok()) << "no raw socket on lo";
  Participant server(server_options);
  IngestSink sink(server);
  std::atomic<int> activations{0};
  Reader<ActivateType> activate_reader(
      server, RequestTopicName<ActivateService>(), RequestReaderQos(),
      [&](const ActivateRequest& r, const eprosima::fastdds::dds::SampleInfo&) {
        if (r.actor() == marker + "-actor") ++activations;
      });
  Participant client(client_options);
  Writer<BatchType> batches(client, RequestTopicName<IngestService>(), MeasurementWriterQos());
  Writer<ActivateType> activate(client, RequestTopicName<ActivateService>(), RequestWriterQos());
  ASSERT_TRUE(batches.WaitForReaders(1, 15s));
  ASSERT_TRUE(activate.WaitForReaders(1, 15s));
  batches.Write(Batch(marker + "-session"));
  ActivateRequest request;
  request.request_id(2);
  request.client_id("test-client");
  request.actor(marker + "-actor");
  request.reason(marker + "-reason");
  activate.Write(request);
  ASSERT_TRUE(sink.Got(marker + "-session", 10s));
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (activations == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_EQ(activations, 1);
  std::this_thread::sleep_for(200ms);
  EXPECT_GT(capture.size(), 0u);
  *marker_seen = capture.Saw(marker);
}

TEST_F(SecurityTest, OnTheWireAdminAndIngestPayloadsAreNotInClearText) {
  if (::geteuid() != 0) GTEST_SKIP() << "a raw capture of lo needs root";
  const std::string marker = "colocate-wire-marker-" + std::to_string(::getpid());
  // Participants of one process would otherwise hand samples over in memory, past the wire.
  using eprosima::fastrtps::xmlparser::XMLProfileManager;
  const auto settings = XMLProfileManager::library_settings();
  auto off = settings;
  off.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  XMLProfileManager::library_settings(off);
  struct Restore {
    eprosima::fastrtps::LibrarySettingsAttributes settings;
    ~Restore() { XMLProfileManager::library_settings(settings); }
  } restore{settings};
  // The capture works: without security the payloads are in the clear.
  bool seen = false;
  SendMarked(Options("server", ""), Options("admin", ""), marker + "-plain", &seen);
  ASSERT_TRUE(seen) << "the capture did not see an unprotected payload";
  seen = true;
  SendMarked(Options("server", Dir("server")), Options("admin", Dir("admin")), marker + "-secured",
             &seen);
  EXPECT_FALSE(seen) << "an ingest or admin payload crossed loopback in clear text";
}

}  // namespace
}  // namespace colocate::dds
