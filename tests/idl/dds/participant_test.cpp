// Participants: the loopback default (in code) and the XML profile path (deploy/
// fastdds-loopback.xml, --profiles or FASTRTPS_DEFAULT_PROFILES_FILE). Every UDP socket a
// participant opens is checked to be bound to 127.0.0.1 (from /proc/net/udp and this
// process's file descriptors).
#include <dirent.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/dds/log/Log.hpp>

#include "idl/dds/endpoint.hpp"
#include "idl/dds/participant.hpp"
#include "idl/dds/qos.hpp"
#include "idl/dds/topics.hpp"
#include "idl/dds/type_support.hpp"
#include "tests/idl/dds/dds_test_support.hpp"
#include "tests/idl/dds/sample_values.hpp"

namespace colocate::dds {
namespace {

using namespace std::chrono_literals;

const std::string kLoopbackXml = COLOCATE_DEPLOY_DIR "/fastdds-loopback.xml";

ParticipantOptions TestOptions(int domain) {
  return testing::TestParticipantOptions(domain, "participant_test");
}

// Local addresses ("0100007F:1CE8" = 127.0.0.1:7400 as /proc writes them) of this process's
// UDP sockets.
std::set<std::string> OwnUdpSocketAddresses() {
  std::set<std::string> inodes;
  if (DIR* dir = ::opendir("/proc/self/fd")) {
    while (const dirent* entry = ::readdir(dir)) {
      char target[256];
      const std::string link = std::string("/proc/self/fd/") + entry->d_name;
      const ssize_t n = ::readlink(link.c_str(), target, sizeof target - 1);
      if (n <= 0) continue;
      const std::string text(target, static_cast<std::size_t>(n));
      if (text.rfind("socket:[", 0) == 0) inodes.insert(text.substr(8, text.size() - 9));
    }
    ::closedir(dir);
  }
  std::set<std::string> addresses;
  for (const char* table : {"/proc/net/udp", "/proc/net/udp6"}) {
    std::ifstream in(table);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      std::string slot, local, remote, state, queues, timer, retransmits, uid, timeout, inode;
      fields >> slot >> local >> remote >> state >> queues >> timer >> retransmits >> uid >>
          timeout >> inode;
      if (inodes.count(inode)) addresses.insert(std::string(table) + " " + local);
    }
  }
  return addresses;
}

void ExpectOnlyLoopbackSockets(const std::set<std::string>& addresses) {
  EXPECT_FALSE(addresses.empty()) << "the participant opened no UDP socket at all?";
  for (const auto& a : addresses) {
    EXPECT_NE(a.find("/proc/net/udp 0100007F:"), std::string::npos)
        << "a socket not bound to 127.0.0.1: " << a;
  }
}

TEST(Participant, DefaultBindsOnlyLoopbackSockets) {
  Participant participant(TestOptions(testing::TestDomainId()));
  EXPECT_TRUE(participant.loopback_only());
  Writer<ServerStatusPubSubType> writer(participant, kServerStatusTopic, StateWriterQos());
  Reader<ServerStatusPubSubType> reader(participant, kServerStatusTopic, StateReaderQos(),
                                        [](const ServerStatus&, const auto&) {});
  ExpectOnlyLoopbackSockets(OwnUdpSocketAddresses());
}

// GetTopic is called from the server's solve threads and its listeners at once: threads asking
// for one name get the one topic (unguarded, two create_topic calls for one name made the second
// fail with "Fast DDS could not create topic").
TEST(Participant, GetTopicFromManyThreadsGivesOneTopicPerName) {
  Participant participant(TestOptions(testing::TestDomainId()));
  constexpr int kNames = 100;
  constexpr int kThreads = 4;
  std::vector<std::vector<eprosima::fastdds::dds::Topic*>> seen(
      kThreads, std::vector<eprosima::fastdds::dds::Topic*>(kNames, nullptr));
  std::vector<std::string> errors(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      try {
        for (int i = 0; i < kNames; ++i) {
          seen[t][i] = participant.GetTopic("colocate/test/topic" + std::to_string(i),
                                            TypeSupportOf<ServerStatusPubSubType>());
        }
      } catch (const std::exception& e) {
        errors[t] = e.what();
      }
    });
  }
  for (auto& thread : threads) thread.join();
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_EQ(errors[t], "") << "thread " << t;
    for (int i = 0; i < kNames; ++i) {
      EXPECT_NE(seen[t][i], nullptr);
      EXPECT_EQ(seen[t][i], seen[0][i]) << "thread " << t << ", topic " << i;
    }
  }
}

TEST(Participant, PartitionsKeepParticipantsOfOneDomainApart) {
  const int domain = testing::TestDomainId();
  ParticipantOptions a = TestOptions(domain), b = TestOptions(domain), c = TestOptions(domain);
  b.partition = a.partition + ".other";
  c.partition = a.partition;
  Participant pa(a), pb(b), pc(c);
  Writer<ServerStatusPubSubType> writer(pa, kServerStatusTopic, StateWriterQos());
  Reader<ServerStatusPubSubType> other(pb, kServerStatusTopic, StateReaderQos(),
                                       [](const ServerStatus&, const auto&) {});
  Reader<ServerStatusPubSubType> same(pc, kServerStatusTopic, StateReaderQos(),
                                      [](const ServerStatus&, const auto&) {});
  ASSERT_TRUE(same.WaitForWriters(1, 5s)) << "same partition: must match";
  std::this_thread::sleep_for(300ms);  // time for a wrong match to show up
  EXPECT_EQ(other.matched_writers(), 0) << "another partition must never match";
  EXPECT_EQ(writer.matched_readers(), 1);
}

TEST(Participant, LoopbackQosHasNoBuiltinTransportsAndOnlyLoopbackLocators) {
  const auto qos = LoopbackParticipantQos(TestOptions(7));
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  ASSERT_EQ(qos.transport().user_transports.size(), 1u);
  const auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
      qos.transport().user_transports[0]);
  ASSERT_NE(udp, nullptr);
  EXPECT_EQ(udp->interfaceWhiteList, std::vector<std::string>{"127.0.0.1"});
  const auto& builtin = qos.wire_protocol().builtin;
  EXPECT_TRUE(builtin.metatrafficMulticastLocatorList.empty());
  for (const auto& list : {builtin.metatrafficUnicastLocatorList, builtin.initialPeersList,
                           qos.wire_protocol().default_unicast_locator_list}) {
    ASSERT_EQ(list.size(), 1u);
    EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::toIPv4string(*list.begin()), "127.0.0.1");
  }
  EXPECT_EQ(builtin.discovery_config.initial_announcements.count, 10u);
}

TEST(Participant, RefusesDomainIdsOutsideTheUdpRange) {
  ParticipantOptions options = TestOptions(233);
  EXPECT_THROW(LoopbackParticipantQos(options), std::invalid_argument);
  options.domain_id = -1;
  EXPECT_THROW(Participant{options}, std::invalid_argument);
  options.domain_id = 232;  // Fast DDS's limit, but 64 initial peers would need port 65537
  EXPECT_THROW(LoopbackParticipantQos(options), std::invalid_argument);
  options.initial_peers_range = 4;
  EXPECT_NO_THROW(LoopbackParticipantQos(options));
  // MaxDomainId is what the command lines offer: the largest id that builds a participant.
  EXPECT_EQ(MaxDomainId(), 231);
  EXPECT_EQ(MaxDomainId(4), 232);
  options = TestOptions(MaxDomainId());
  EXPECT_NO_THROW(LoopbackParticipantQos(options));
  options.domain_id = MaxDomainId() + 1;
  EXPECT_THROW(LoopbackParticipantQos(options), std::invalid_argument);
}

// A profile whose UDP transport whitelists an address this host does not have would give a
// participant with no socket that reports ready: refused before the participant is made.
TEST(Participant, AWhitelistOfAnAddressThisHostLacksIsRefusedByName) {
  std::ifstream in(kLoopbackXml);
  std::stringstream xml;
  xml << in.rdbuf();
  std::string text = xml.str();
  const std::string loopback = "<address>127.0.0.1</address>";
  ASSERT_NE(text.find(loopback), std::string::npos);
  text.replace(text.find(loopback), loopback.size(), "<address>192.0.2.1</address>");
  const std::string path = ::testing::TempDir() + "/whitelist-elsewhere.xml";
  std::ofstream(path) << text;
  ParticipantOptions options = TestOptions(testing::TestDomainId());
  options.profiles_file = path;
  try {
    Participant participant(options);
    FAIL() << "a participant was made with a whitelist of an absent address";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("whitelists 192.0.2.1"), std::string::npos) << message;
    EXPECT_NE(message.find("would open no network socket"), std::string::npos) << message;
  }
}

TEST(Participant, LoopbackXmlProfileLoadsStaysOnLoopbackAndTalksToTheCodeDefault) {
  const int domain = testing::TestDomainId();
  ParticipantOptions xml_options = TestOptions(domain);
  xml_options.profiles_file = kLoopbackXml;
  const auto before = OwnUdpSocketAddresses();
  Participant from_xml(xml_options);
  EXPECT_FALSE(from_xml.loopback_only());
  EXPECT_EQ(from_xml.profiles_file(), kLoopbackXml);
  const auto qos = from_xml.get()->get_qos();
  EXPECT_EQ(qos.name().to_string(), "colocate_loopback_xml") << "the XML profile was not used";
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  ASSERT_EQ(qos.wire_protocol().builtin.initialPeersList.size(), 1u);
  EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::toIPv4string(
                *qos.wire_protocol().builtin.initialPeersList.begin()),
            "127.0.0.1");

  // The XML participant and a code-default participant (another process would be the same)
  // discover each other and exchange a profile.
  Participant from_code(TestOptions(domain));
  std::mutex mutex;
  std::condition_variable arrived;
  std::optional<UserProfile> got;
  Writer<UserProfilePubSubType> writer(from_xml, kUserProfileTopic, StateWriterQos());
  writer.Write(testing::ProfileFor(3, 1));
  Reader<UserProfilePubSubType> reader(from_code, kUserProfileTopic, StateReaderQos(),
                                       [&](const UserProfile& p, const auto&) {
                                         std::lock_guard<std::mutex> lock(mutex);
                                         got = p;
                                         arrived.notify_all();
                                       });
  {
    std::unique_lock<std::mutex> lock(mutex);
    ASSERT_TRUE(arrived.wait_for(lock, 8s, [&] { return got.has_value(); }));
    EXPECT_TRUE(*got == testing::ProfileFor(3, 1));
  }
  ExpectOnlyLoopbackSockets(OwnUdpSocketAddresses());
  EXPECT_GT(OwnUdpSocketAddresses().size(), before.size());
}

TEST(Participant, EnvironmentProfilesFileIsHonouredUnlessDisabled) {
  ASSERT_EQ(::setenv("FASTRTPS_DEFAULT_PROFILES_FILE", kLoopbackXml.c_str(), 1), 0);
  ParticipantOptions options = TestOptions(testing::TestDomainId());
  options.use_environment_profiles = true;
  EXPECT_EQ(SelectedProfilesFile(options), kLoopbackXml);
  {
    Participant participant(options);
    EXPECT_EQ(participant.profiles_file(), kLoopbackXml);
    EXPECT_EQ(participant.get()->get_qos().name().to_string(), "colocate_loopback_xml");
  }
  options.use_environment_profiles = false;
  EXPECT_EQ(SelectedProfilesFile(options), "");
  options.profiles_file = "/explicit.xml";  // an explicit file wins over the environment
  EXPECT_EQ(SelectedProfilesFile(options), "/explicit.xml");
  ::unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE");
}

TEST(Participant, NamedProfileIsUsedAndUnknownOnesAreRefused) {
  ParticipantOptions options = TestOptions(testing::TestDomainId());
  options.profiles_file = kLoopbackXml;
  options.profile_name = "colocate_loopback";
  {
    Participant participant(options);
    EXPECT_EQ(participant.get()->get_qos().name().to_string(), "colocate_loopback_xml");
  }
  options.profile_name = "no_such_profile";
  try {
    Participant participant(options);
    ADD_FAILURE() << "an unknown profile name was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_profile"), std::string::npos) << e.what();
  }
}

TEST(Participant, MissingProfilesFileIsAnErrorNamingIt) {
  ParticipantOptions options = TestOptions(testing::TestDomainId());
  options.profiles_file = "/nonexistent/colocate-profiles.xml";
  try {
    Participant participant(options);
    ADD_FAILURE() << "a missing profiles file was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/colocate-profiles.xml"), std::string::npos)
        << e.what();
  }
}

// Fast DDS's own log entries go to standard error, never to standard output, where a program's
// --json answer goes (its default consumer writes everything to standard output).
TEST(Participant, FastDdsLogEntriesGoToStandardErrorNotStandardOutput) {
  Participant participant(TestOptions(testing::TestDomainId()));
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  EPROSIMA_LOG_ERROR(COLOCATE_TEST, "an error entry for the participant test");
  eprosima::fastdds::dds::Log::Flush();
  const std::string out = ::testing::internal::GetCapturedStdout();
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(out.find("entry for the participant test"), std::string::npos) << out;
  EXPECT_NE(err.find("an error entry for the participant test"), std::string::npos) << err;
}

}  // namespace
}  // namespace colocate::dds
