// A real publish/subscribe exchange between two processes on loopback: the state QoS class
// delivers the current value of every key to a reader that joins after the samples were
// written (TRANSIENT_LOCAL, KEEP_LAST 1 per key).
#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include <fastrtps/xmlparser/XMLProfileManager.h>

#include "idl/dds/endpoint.hpp"
#include "idl/dds/participant.hpp"
#include "idl/dds/qos.hpp"
#include "idl/dds/topics.hpp"
#include "tests/idl/dds/dds_test_support.hpp"
#include "tests/idl/dds/sample_values.hpp"

namespace colocate::dds {
namespace {

using namespace std::chrono_literals;

ParticipantOptions TestOptions(int domain) {
  return testing::TestParticipantOptions(domain, "pubsub_test");
}

// Collects profiles by key; lets the test wait for a count.
class ProfileInbox {
 public:
  void Add(const UserProfile& p) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++received_;
      latest_[p.user() + "/" + p.application()] = p;
    }
    changed_.notify_all();
  }
  bool WaitForKeys(std::size_t n, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, timeout, [&] { return latest_.size() >= n; });
  }
  std::map<std::string, UserProfile> latest() {
    std::lock_guard<std::mutex> lock(mutex_);
    return latest_;
  }
  int received() {
    std::lock_guard<std::mutex> lock(mutex_);
    return received_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<std::string, UserProfile> latest_;
  int received_ = 0;
};

TEST(PubSub, LateJoinerInAnotherProcessGetsTheCurrentProfileOfEveryKey) {
  const int domain = testing::TestDomainId();
  constexpr int kProfiles = 5;
  testing::ChildProcess publisher({COLOCATE_DDS_PEER, "publish-profiles", std::to_string(domain),
                                   testing::TestPartition(), std::to_string(kProfiles)});
  std::string line;
  ASSERT_TRUE(publisher.ReadLine(&line, 10s)) << "the publisher never reported";
  ASSERT_EQ(line, "published");

  // Only now does the reader exist: everything it gets comes from the writer's durable history.
  Participant participant(TestOptions(domain));
  ProfileInbox inbox;
  {
    Reader<UserProfilePubSubType> reader(participant, kUserProfileTopic, StateReaderQos(),
                                         [&](const UserProfile& p, const auto&) { inbox.Add(p); });
    ASSERT_TRUE(inbox.WaitForKeys(kProfiles, 8s)) << "got " << inbox.received() << " samples";
    std::this_thread::sleep_for(200ms);  // anything beyond one sample per key would arrive now
    const auto latest = inbox.latest();
    ASSERT_EQ(latest.size(), static_cast<std::size_t>(kProfiles));
    for (int i = 0; i < kProfiles; ++i) {
      const auto it = latest.find("user" + std::to_string(i) + "/app");
      ASSERT_NE(it, latest.end()) << "user" << i;
      EXPECT_TRUE(it->second == testing::ProfileFor(i, 2))
          << "user" << i << " is not the current (revision 2) profile, all fields compared";
    }
    EXPECT_EQ(inbox.received(), kProfiles) << "KEEP_LAST 1: the superseded revision 1 of each "
                                              "key must not reach a late joiner";
  }
  publisher.CloseStdin();
  EXPECT_EQ(publisher.WaitExit(5s), 0) << "the publisher did not shut down cleanly";
}

// The server's order of profile writes (found by `colocate demo`: a late-joining application
// got a superseded revision of alice's profile, without an application in its list, and
// settled for it): each key written again after keys of another shape. With KEEP_LAST 1 and
// nothing else (no history replacement), a late joiner gets exactly the newest sample of each.
TEST(PubSub, ALateJoinerGetsOneSamplePerKeyWhateverTheOrderOfWrites) {
  const int domain = testing::TestDomainId();
  Participant server(TestOptions(domain));
  Writer<UserProfilePubSubType> writer(server, kUserProfileTopic, StateWriterQos());
  const std::vector<std::pair<std::string, std::string>> order = {
      {"alice", ""},   {"bob", ""},   {"", "viewer"},  {"alice", ""}, {"bob", ""},
      {"", "trainer"}, {"alice", ""}, {"x", "viewer"}, {"alice", ""}, {"bob", ""}};
  std::map<std::string, long long> newest;
  long long revision = 0;
  for (const auto& [user, application] : order) {
    UserProfile p;
    p.user(user);
    p.application(application);
    p.workbench("bench-1");
    p.revision(++revision);
    writer.Write(p);
    newest[user + "/" + application] = revision;
  }

  Participant application(TestOptions(domain));
  std::mutex mutex;
  std::map<std::string, std::vector<long long>> received;
  Reader<UserProfilePubSubType> reader(
      application, kUserProfileTopic, StateReaderQos(), [&](const UserProfile& p, const auto&) {
        std::lock_guard<std::mutex> lock(mutex);
        received[p.user() + "/" + p.application()].push_back(p.revision());
      });
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (received.size() == newest.size()) break;
    }
    std::this_thread::sleep_for(20ms);
  }
  std::this_thread::sleep_for(500ms);  // anything beyond one sample per key would arrive now
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(received.size(), newest.size());
  for (const auto& [key, revision_of_key] : newest) {
    EXPECT_EQ(received[key], std::vector<long long>{revision_of_key})
        << key << ": a superseded sample reached a late joiner";
  }
}

TEST(PubSub, LargeDeviceStateReachesALateJoinerInAnotherProcessIntact) {
  // 8000 correction nodes: ~0.5 MB, far beyond one UDP datagram (fragmented and reassembled).
  constexpr int kNodes = 8000;
  const int domain = testing::TestDomainId();
  testing::ChildProcess publisher({COLOCATE_DDS_PEER, "publish-device-state",
                                   std::to_string(domain), testing::TestPartition(),
                                   std::to_string(kNodes)});
  std::string line;
  ASSERT_TRUE(publisher.ReadLine(&line, 10s)) << "the publisher never reported";
  ASSERT_EQ(line, "published");
  Participant participant(TestOptions(domain));
  std::mutex mutex;
  std::condition_variable arrived;
  std::optional<DeviceState> got;
  {
    Reader<DeviceStatePubSubType> reader(participant, kDeviceStateTopic, StateReaderQos(),
                                         [&](const DeviceState& d, const auto&) {
                                           std::lock_guard<std::mutex> lock(mutex);
                                           got = d;
                                           arrived.notify_all();
                                         });
    std::unique_lock<std::mutex> lock(mutex);
    ASSERT_TRUE(arrived.wait_for(lock, 8s, [&] { return got.has_value(); }));
    EXPECT_EQ(got->tracker_correction().nodes().size(), static_cast<std::size_t>(kNodes));
    EXPECT_TRUE(*got == testing::LargeDeviceState(kNodes)) << "all fields compared";
  }
  publisher.CloseStdin();
  EXPECT_EQ(publisher.WaitExit(5s), 0);
}

TEST(PubSub, WriterAndReaderInOneProcessMatchAndExchangeDeviceState) {
  const int domain = testing::TestDomainId();
  Participant participant(TestOptions(domain));
  std::mutex mutex;
  std::condition_variable arrived;
  std::optional<DeviceState> got;
  testing::Values values;
  const DeviceState sent = testing::MakeDeviceState(values);
  Writer<DeviceStatePubSubType> writer(participant, kDeviceStateTopic, StateWriterQos());
  Reader<DeviceStatePubSubType> reader(participant, kDeviceStateTopic, StateReaderQos(),
                                       [&](const DeviceState& d, const auto&) {
                                         std::lock_guard<std::mutex> lock(mutex);
                                         got = d;
                                         arrived.notify_all();
                                       });
  ASSERT_TRUE(writer.WaitForReaders(1, 5s));
  writer.Write(sent);
  std::unique_lock<std::mutex> lock(mutex);
  ASSERT_TRUE(arrived.wait_for(lock, 5s, [&] { return got.has_value(); }));
  EXPECT_TRUE(*got == sent);
}

// The measurement class: KEEP_ALL with a small bound. While the reader cannot keep up the
// writer's history fills and Write fails loudly (WriteError) instead of dropping samples; once
// the reader drains, every sample whose Write succeeded arrives exactly once, in order.
TEST(PubSub, MeasurementWritesFailLoudlyWhenTheBoundIsReachedAndNothingIsLost) {
  // Intraprocess delivery would run the reader's callback inside Write on this thread; the two
  // participants must talk over loopback UDP as two processes do.
  using eprosima::fastrtps::xmlparser::XMLProfileManager;
  const auto saved_settings = XMLProfileManager::library_settings();
  auto settings = saved_settings;
  settings.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  XMLProfileManager::library_settings(settings);
  struct Restore {
    eprosima::fastrtps::LibrarySettingsAttributes saved;
    ~Restore() { XMLProfileManager::library_settings(saved); }
  } restore{saved_settings};

  const int domain = testing::TestDomainId();
  Participant writer_side(TestOptions(domain));
  Participant reader_side(TestOptions(domain));
  MeasurementQosOptions bounded;
  bounded.max_samples = 4;
  bounded.max_blocking_time_ms = 50;
  bounded.heartbeat_period_ms = 20;

  std::mutex mutex;
  std::condition_variable changed;
  bool blocked = true;
  std::vector<long long> received;
  Reader<PhantomGridSamplePubSubType> reader(
      reader_side, "test/Measurements", MeasurementReaderQos(bounded),
      [&](const PhantomGridSample& s, const auto&) {
        std::unique_lock<std::mutex> lock(mutex);
        changed.wait_for(lock, 8s, [&] { return !blocked; });  // a stalled consumer
        received.push_back(s.seq());
        changed.notify_all();
      });
  Writer<PhantomGridSamplePubSubType> writer(writer_side, "test/Measurements",
                                             MeasurementWriterQos(bounded));
  ASSERT_TRUE(writer.WaitForReaders(1, 5s));
  ASSERT_TRUE(reader.WaitForWriters(1, 5s));

  testing::Values values;
  PhantomGridSample sample = testing::MakePhantomGridSample(values);
  std::vector<long long> written;
  int refused = 0;
  for (long long seq = 0; seq < 200 && refused == 0; ++seq) {
    sample.seq(seq);
    try {
      writer.Write(sample);
      written.push_back(seq);
    } catch (const WriteError&) {
      ++refused;
    }
  }
  ASSERT_EQ(refused, 1) << "the bounded KEEP_ALL history never filled";
  EXPECT_LT(written.size(), 200u);
  {
    std::lock_guard<std::mutex> lock(mutex);
    blocked = false;
  }
  changed.notify_all();
  // After the stall the caller retries refused writes (as the recording client will) until the
  // acknowledgements free the history.
  const auto give_up = std::chrono::steady_clock::now() + 8s;
  for (long long seq = 1000; seq < 1020; ++seq) {
    sample.seq(seq);
    bool sent = false;
    while (!sent && std::chrono::steady_clock::now() < give_up) {
      try {
        writer.Write(sample);
        sent = true;
      } catch (const WriteError&) {
        ++refused;
      }
    }
    ASSERT_TRUE(sent) << "the history never drained after the stall, at seq " << seq;
    written.push_back(seq);
  }
  std::unique_lock<std::mutex> lock(mutex);
  ASSERT_TRUE(changed.wait_for(lock, 8s, [&] { return received.size() >= written.size(); }))
      << received.size() << " of " << written.size();
  EXPECT_EQ(received, written) << "every accepted sample exactly once, in order";
}

}  // namespace
}  // namespace colocate::dds
