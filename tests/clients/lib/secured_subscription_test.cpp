// ProfileSubscription and DeviceStateSubscription with DDS-Security (identities by
// deploy/pki.sh): state is read only from a server identity. An identity of the same CA whose
// permissions were (mis)issued to publish the state topics forges a profile and a device state;
// neither reaches the application, the server's own do, and the refusals are counted.
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>

#include "clients/lib/device_state_subscription.hpp"
#include "clients/lib/profile_subscription.hpp"
#include "idl/dds/qos.hpp"
#include "idl/dds/topics.hpp"
#include "tests/clients/lib/service_test_support.hpp"
#include "tests/clients/lib/state_test_messages.hpp"
#include "tests/idl/dds/pki_test_support.hpp"

namespace colocate::client {
namespace {

using namespace std::chrono_literals;

// Polls `done` every 20 ms for up to `timeout`.
template <class Done>
bool Eventually(Done done, std::chrono::milliseconds timeout) {
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > give_up) return false;
    std::this_thread::sleep_for(20ms);
  }
  return true;
}

TEST(SecuredSubscriptionTest, OnlyAServerIdentitysProfileAndDeviceStateAreRead) {
  const dds::testing::TempPki pki("secured-sub", "server:server app:app mallory:recorder");
  ASSERT_TRUE(pki.ok());
  // Mallory's permissions re-issued by the CA to publish both state topics.
  ASSERT_TRUE(
      pki.GrantRecorderPublish("mallory", {dds::kUserProfileTopic, dds::kDeviceStateTopic}));
  const int domain = dds::testing::TestDomainId();
  const auto options = [&](const std::string& name) {
    dds::ParticipantOptions o = dds::testing::TestParticipantOptions(domain, name);
    o.security_identity_dir = pki.Dir(name);
    return o;
  };
  dds::Participant server(options("server"));
  dds::Participant mallory(options("mallory"));
  dds::Writer<UserProfilePubSubType> real_profiles(server, dds::kUserProfileTopic,
                                                   dds::StateWriterQos());
  dds::Writer<UserProfilePubSubType> forged_profiles(mallory, dds::kUserProfileTopic,
                                                     dds::StateWriterQos());
  dds::Writer<DeviceStatePubSubType> forged_devices(mallory, dds::kDeviceStateTopic,
                                                    dds::StateWriterQos());
  // The forgery as the attacker wrote it: the left eye at (500, 500, 500) mm, a
  // revision no real one reaches.
  UserProfile forged = testing::ProfileMessage("alice", "", 1'000'000);
  forged.left_eye(testing::Eye(Eigen::Vector3d(500.0, 500.0, 500.0), 1));
  forged_profiles.Write(forged);
  UserProfile real = testing::ProfileMessage("alice", "", 1);
  real.left_eye(testing::Eye(Eigen::Vector3d(-31.0, -42.0, 24.0), 101));
  real_profiles.Write(real);
  DeviceState forged_state;
  forged_state.workbench("bench-1");
  forged_state.revision(1'000'000);
  forged_devices.Write(forged_state);

  ConnectionOptions app = testing::TestConnectionOptions(domain);
  app.security_identity_dir = pki.Dir("app");
  Connection connection(app);
  ProfileSubscription profile(connection, "alice", "");
  DeviceStateSubscription devices(connection, "bench-1");
  // Both writers' samples arrive (TRANSIENT_LOCAL); mallory's are refused, the server's read.
  const bool profile_refused = Eventually([&] { return profile.refused_writers() >= 1; }, 30s);
  const bool state_refused = Eventually([&] { return devices.refused_writers() >= 1; }, 30s);
  const auto got = profile.WaitFor(30s);
  ASSERT_TRUE(got.has_value()) << "no profile arrived";
  EXPECT_EQ(got->revision, 1) << "mallory's forged profile was read";
  ASSERT_TRUE(got->left_eye.has_value());
  EXPECT_DOUBLE_EQ(got->left_eye->p_receiver_eye.x(), -31.0);
  EXPECT_TRUE(devices.Current() == nullptr) << "mallory's forged device state was read";
  ASSERT_TRUE(profile_refused) << "mallory's profile was never refused";
  ASSERT_TRUE(state_refused) << "mallory's device state was never refused";
  EXPECT_EQ(profile.rejected_messages(), 0u);  // refused by identity, never decoded

  // A later forgery is refused too; the profile stays the server's.
  forged.revision(1'000'001);
  forged_profiles.Write(forged);
  ASSERT_TRUE(Eventually([&] { return profile.refused_writers() >= 2; }, 30s));
  EXPECT_EQ(profile.Current()->revision, 1);
}

}  // namespace
}  // namespace colocate::client
