// ProfileSubscription and DeviceStateSubscription against a real state writer (StateWriterQos:
// RELIABLE, TRANSIENT_LOCAL, one sample per key) on another participant: a late subscriber gets
// the current profile at once, falls back to the user's application-independent profile until
// the application's own appears, sees updates, and never sees other users or workbenches.
#include "clients/lib/profile_subscription.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <future>
#include <limits>
#include <map>
#include <thread>

#include "clients/lib/device_state_subscription.hpp"
#include "idl/dds/qos.hpp"
#include "idl/dds/topics.hpp"
#include "tests/clients/lib/service_test_support.hpp"
#include "tests/clients/lib/state_test_messages.hpp"

namespace colocate::client {
namespace {

using namespace std::chrono_literals;
using testing::TestConnectionOptions;

// The publishing side: a participant of its own with the server's state writers.
struct StatePublisher {
  explicit StatePublisher(int domain)
      : participant(dds::testing::TestParticipantOptions(domain, "state-publisher")),
        profiles(participant, dds::kUserProfileTopic, dds::StateWriterQos()),
        devices(participant, dds::kDeviceStateTopic, dds::StateWriterQos()) {}
  dds::Participant participant;
  // Unbounded writers: they may write what no server would (an oversized profile).
  dds::Writer<UserProfilePubSubType> profiles;
  dds::Writer<DeviceStatePubSubType> devices;
};

UserProfile WithLeftEye(UserProfile p, double x_mm) {
  p.left_eye(testing::Eye(Eigen::Vector3d(x_mm, -42.0, 24.0), 100 + p.revision()));
  return p;
}

// Revisions as the server gives them: one counter for every key (server/core/state_publisher).
TEST(ProfileSubscriptionTest, ALateSubscriberFallsBackToTheUsersProfileThenSwitches) {
  const int domain = dds::testing::TestDomainId();
  StatePublisher publisher(domain);
  publisher.profiles.Write(WithLeftEye(testing::ProfileMessage("alice", "", 1), -31.0));
  publisher.profiles.Write(WithLeftEye(testing::ProfileMessage("bob", "", 2), -99.0));
  publisher.profiles.Write(WithLeftEye(testing::ProfileMessage("bob", "sculpt", 3), -98.0));

  Connection connection(TestConnectionOptions(domain));
  std::mutex seen_mutex;
  std::vector<Profile> seen;
  ProfileSubscription subscription(connection, "alice", "sculpt", [&](const Profile& p) {
    std::lock_guard<std::mutex> lock(seen_mutex);
    seen.push_back(p);
  });
  // Published before the subscription existed: delivered at once (TRANSIENT_LOCAL). No key of
  // its own and no defaults for sculpt: alice's own profile, under the application's name.
  const auto first = subscription.WaitFor(10s);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->user, "alice");
  EXPECT_EQ(first->application, "sculpt");
  EXPECT_EQ(first->revision, 1);
  EXPECT_DOUBLE_EQ(first->left_eye->p_receiver_eye.x(), -31.0);

  // The pair's own profile appears: the subscription switches to it.
  publisher.profiles.Write(WithLeftEye(testing::ProfileMessage("alice", "sculpt", 4), -32.0));
  const auto specific = subscription.WaitForChange(*first, 10s);
  ASSERT_TRUE(specific.has_value());
  EXPECT_EQ(specific->application, "sculpt");
  EXPECT_EQ(specific->revision, 4);
  EXPECT_DOUBLE_EQ(specific->left_eye->p_receiver_eye.x(), -32.0);

  // A newer application-independent profile no longer replaces it; a newer specific one does.
  publisher.profiles.Write(WithLeftEye(testing::ProfileMessage("alice", "", 5), -33.0));
  publisher.profiles.Write(WithLeftEye(testing::ProfileMessage("alice", "sculpt", 6), -34.0));
  const auto update = subscription.WaitForChange(*specific, 10s);
  ASSERT_TRUE(update.has_value());
  EXPECT_EQ(update->application, "sculpt");
  EXPECT_EQ(update->revision, 6);
  EXPECT_DOUBLE_EQ(update->left_eye->p_receiver_eye.x(), -34.0);

  std::lock_guard<std::mutex> lock(seen_mutex);
  ASSERT_EQ(seen.size(), 3u);  // fallback, switch, update: nothing for bob, nothing redundant
  for (const auto& p : seen) EXPECT_EQ(p.user, "alice");
  EXPECT_EQ(seen[0].revision, 1);
  EXPECT_EQ(seen[1].revision, 4);
  EXPECT_EQ(seen[2].revision, 6);
}

// A pair without a key of its own: the user's profile and the application's defaults, key
// ("", application), composed; a change of either is an update.
TEST(ProfileSubscriptionTest, APairWithoutAKeyComposesTheUsersProfileWithTheApplicationsDefaults) {
  const int domain = dds::testing::TestDomainId();
  StatePublisher publisher(domain);
  auto world = [](double x_mm, std::int64_t result_id) {
    LocalFrameMsg frame;
    frame.present(true);
    frame.p_screen_origin_mm({x_mm, 0.0, 0.0});
    frame.R_screen_local({1, 0, 0, 0, 1, 0, 0, 0, 1});
    frame.result_id(result_id);
    return frame;
  };
  auto ref = [](ResultKindCode kind, ScopeCode source, std::int64_t id) {
    ResultRefMsg r;
    r.kind(kind);
    r.source(source);
    r.result_id(id);
    return r;
  };
  UserProfile defaults =
      testing::ProfileMessage("", "sculpt", 1);  // written first, as the server does
  defaults.world_frame(world(250.0, 20));
  defaults.results().push_back(ref(RESULT_WORLD, SCOPE_APPLICATION, 20));
  publisher.profiles.Write(defaults);
  UserProfile other = testing::ProfileMessage("", "paint", 2);  // another application's
  other.world_frame(world(-1.0, 21));
  other.results().push_back(ref(RESULT_WORLD, SCOPE_APPLICATION, 21));
  publisher.profiles.Write(other);
  UserProfile alice = WithLeftEye(testing::ProfileMessage("alice", "", 3), -31.0);
  alice.results().push_back(ref(RESULT_VIEW, SCOPE_USER, 100 + 3));
  alice.results().back().has_eye(true);
  alice.results().back().eye(EYE_LEFT);
  publisher.profiles.Write(alice);

  Connection connection(TestConnectionOptions(domain));
  ProfileSubscription subscription(connection, "alice", "sculpt");
  const auto first = subscription.WaitFor(10s);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->user, "alice");
  EXPECT_EQ(first->application, "sculpt");
  EXPECT_DOUBLE_EQ(first->left_eye->p_receiver_eye.x(), -31.0);  // alice's own
  ASSERT_TRUE(first->world_frame.has_value()) << "the application's defaults were not composed";
  EXPECT_DOUBLE_EQ(first->world_frame->X_screen_local.translation().x(), 250.0);
  EXPECT_EQ(first->revision, 3);

  // The application's world frame is recalibrated: the composed profile follows.
  defaults.world_frame(world(260.0, 22));
  defaults.results()[0].result_id(22);
  defaults.revision(4);
  defaults.updated_us(defaults.updated_us() + 3);
  publisher.profiles.Write(defaults);
  const auto update = subscription.WaitForChange(*first, 10s);
  ASSERT_TRUE(update.has_value());
  EXPECT_EQ(update->revision, 4);
  EXPECT_DOUBLE_EQ(update->world_frame->X_screen_local.translation().x(), 260.0);
  EXPECT_DOUBLE_EQ(update->left_eye->p_receiver_eye.x(), -31.0);
}

// Samples of several keys are not taken in the order written (Fast DDS takes available samples
// by instance; a repaired burst often comes out of order): the user's own key, listing the
// application's defaults, may come first, and even with the larger revision.
TEST(ProfileSubscriptionTest, TheUsersKeyArrivingBeforeTheDefaultsWaitsForThemAndThenUpdates) {
  const int domain = dds::testing::TestDomainId();
  StatePublisher publisher(domain);
  UserProfile alice = WithLeftEye(testing::ProfileMessage("alice", "", 5), -31.0);
  alice.application_defaults({"sculpt"});
  publisher.profiles.Write(alice);

  Connection connection(TestConnectionOptions(domain));
  ProfileSubscription subscription(connection, "alice", "sculpt");
  auto first = std::async(std::launch::async, [&] { return subscription.WaitFor(20s); });
  // alice's own key is here (Current composes it alone); the defaults are not yet written.
  for (int i = 0; i < 400 && !subscription.Current(); ++i) std::this_thread::sleep_for(25ms);
  const auto partial = subscription.Current();
  ASSERT_TRUE(partial.has_value());
  EXPECT_FALSE(partial->world_frame.has_value());

  UserProfile defaults = testing::ProfileMessage("", "sculpt", 4);  // an older revision
  LocalFrameMsg frame;
  frame.present(true);
  frame.p_screen_origin_mm({250.0, 0.0, 0.0});
  frame.R_screen_local({1, 0, 0, 0, 1, 0, 0, 0, 1});
  frame.result_id(20);
  defaults.world_frame(frame);
  ResultRefMsg ref;
  ref.kind(RESULT_WORLD);
  ref.source(SCOPE_APPLICATION);
  ref.result_id(20);
  defaults.results().push_back(ref);
  publisher.profiles.Write(defaults);

  const auto got = first.get();
  ASSERT_TRUE(got.has_value());
  ASSERT_TRUE(got->world_frame.has_value()) << "WaitFor served the user's key without the "
                                               "application's defaults it lists";
  EXPECT_EQ(got->revision, 5);  // the larger of the two
  EXPECT_EQ(got->defaults_revision, 4);
  // The same arrival seen as an update: a change of the defaults is one, although the larger
  // revision stayed 5.
  const auto update = subscription.WaitForChange(*partial, 10s);
  ASSERT_TRUE(update.has_value()) << "the defaults' arrival was not an update";
  EXPECT_TRUE(update->world_frame.has_value());
}

// A superseded sample that arrives after its key's newer one (Fast DDS 2.9 can deliver a
// writer's superseded history to late joiners: server/core/state_publisher.cpp) does not
// replace it; a sample of a restarted server (revisions from 1 again, but newer) does.
TEST(ProfileSubscriptionTest, ASupersededRevisionArrivingLateIsIgnoredARestartedServersIsNot) {
  const int domain = dds::testing::TestDomainId();
  StatePublisher publisher(domain);
  Connection connection(TestConnectionOptions(domain));
  ProfileSubscription subscription(connection, "erin", "");
  ASSERT_TRUE(subscription.WaitForServer(10s));
  UserProfile newer = WithLeftEye(testing::ProfileMessage("erin", "", 3), -33.0);
  UserProfile older = WithLeftEye(testing::ProfileMessage("erin", "", 2), -32.0);
  ASSERT_LT(older.updated_us(), newer.updated_us());
  publisher.profiles.Write(newer);
  const auto first = subscription.WaitFor(10s);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->revision, 3);
  publisher.profiles.Write(older);
  ASSERT_TRUE(publisher.profiles.WaitForAcknowledgments(10s));  // the subscriber has it
  EXPECT_EQ(subscription.Current()->revision, 3);
  UserProfile restarted = WithLeftEye(testing::ProfileMessage("erin", "", 1), -34.0);
  restarted.updated_us(newer.updated_us() + 1'000'000);
  publisher.profiles.Write(restarted);
  const auto after = subscription.WaitForChange(*first, 10s);
  ASSERT_TRUE(after.has_value());
  EXPECT_EQ(after->revision, 1) << "the restarted server's profile";
  EXPECT_DOUBLE_EQ(after->left_eye->p_receiver_eye.x(), -34.0);
  EXPECT_EQ(subscription.rejected_messages(), 0u);
}

TEST(ProfileSubscriptionTest, AMalformedPublicationIsRefusedAndTheLastGoodOneKept) {
  const int domain = dds::testing::TestDomainId();
  StatePublisher publisher(domain);
  Connection connection(TestConnectionOptions(domain));
  ProfileSubscription subscription(connection, "carol", "");
  ASSERT_TRUE(subscription.WaitForServer(10s));
  publisher.profiles.Write(WithLeftEye(testing::ProfileMessage("carol", "", 1), -30.0));
  const auto good = subscription.WaitFor(10s);
  ASSERT_TRUE(good.has_value());
  UserProfile bad = WithLeftEye(testing::ProfileMessage("carol", "", 2), -30.0);
  bad.eye_separation_mm(std::numeric_limits<double>::infinity());
  bad.has_head_frame(true);
  publisher.profiles.Write(bad);
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (subscription.rejected_messages() == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(subscription.rejected_messages(), 1u);
  EXPECT_NE(subscription.last_error().find("eye_separation_mm"), std::string::npos)
      << subscription.last_error();
  EXPECT_EQ(subscription.Current()->revision, 1);
}

// Two workbenches' servers on one domain and partition publish the same keys (the key is user +
// application). A subscription naming its workbench reads that one's samples alone; one that
// names none refuses to serve either rather than compose one workbench's user profile with the
// other's application defaults.
TEST(ProfileSubscriptionTest, TwoWorkbenchesOnOneDomainAreNeverMixed) {
  const int domain = dds::testing::TestDomainId();
  StatePublisher bench_a(domain), bench_b(domain);
  auto on = [](UserProfile p, const char* workbench) {
    p.workbench(workbench);
    return p;
  };
  bench_a.profiles.Write(
      on(WithLeftEye(testing::ProfileMessage("alice", "", 1), -31.0), "bench-a"));
  bench_b.profiles.Write(
      on(WithLeftEye(testing::ProfileMessage("alice", "", 1), -77.0), "bench-b"));
  bench_a.profiles.Write(on(testing::ProfileMessage("", "sculpt", 2), "bench-a"));
  bench_b.profiles.Write(on(testing::ProfileMessage("", "sculpt", 2), "bench-b"));

  Connection connection(TestConnectionOptions(domain));
  for (const auto& [workbench, x_mm] :
       std::vector<std::pair<std::string, double>>{{"bench-a", -31.0}, {"bench-b", -77.0}}) {
    for (const char* application : {"", "sculpt"}) {
      ProfileSubscription subscription(connection, "alice", application, {}, workbench);
      const auto profile = subscription.WaitFor(10s);
      ASSERT_TRUE(profile.has_value()) << workbench << " " << application;
      EXPECT_EQ(profile->workbench, workbench);
      ASSERT_TRUE(profile->left_eye.has_value());
      EXPECT_DOUBLE_EQ(profile->left_eye->p_receiver_eye.x(), x_mm) << workbench;
      std::this_thread::sleep_for(300ms);  // the other workbench's samples have arrived by now
      EXPECT_EQ(subscription.Current()->workbench, workbench)
          << "another workbench's sample served";
    }
  }

  ProfileSubscription unnamed(connection, "alice", "sculpt");
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (unnamed.last_error().empty() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_FALSE(unnamed.WaitFor(1s).has_value()) << "a profile served from two workbenches";
  EXPECT_NE(unnamed.last_error().find("bench-a"), std::string::npos) << unnamed.last_error();
  EXPECT_NE(unnamed.last_error().find("bench-b"), std::string::npos) << unnamed.last_error();
  EXPECT_NE(unnamed.last_error().find("name the workbench"), std::string::npos);
  EXPECT_THROW(ProfileSubscription(connection, "alice", "", {}, std::string(65, 'w')),
               std::invalid_argument);
}

TEST(ProfileSubscriptionTest, NoPublisherMeansNoProfileWithinTheTimeout) {
  const int domain = dds::testing::TestDomainId();
  Connection connection(TestConnectionOptions(domain));
  ProfileSubscription subscription(connection, "dave", "sculpt");
  EXPECT_FALSE(subscription.WaitForServer(200ms));
  EXPECT_FALSE(subscription.WaitFor(100ms).has_value());
  EXPECT_THROW(ProfileSubscription(connection, "", "sculpt"), std::invalid_argument);
}

// A profile above dds::kMaxUserProfileBytes (no server writes one: a peer crafted it) is dropped
// by the subscription's reader before it is deserialised, without an exception, and a normal
// profile of the same key arrives after it.
TEST(ProfileSubscriptionTest, AnOversizedProfileIsDroppedUnreadAndTheNextOneArrives) {
  const int domain = dds::testing::TestDomainId();
  StatePublisher publisher(domain);
  UserProfile oversized = WithLeftEye(testing::ProfileMessage("alice", "", 1), -31.0);
  oversized.predicted_colocation().missing(std::string(dds::kMaxUserProfileBytes, 'x'));
  publisher.profiles.Write(oversized);

  Connection connection(TestConnectionOptions(domain));
  std::atomic<int> updates{0};
  ProfileSubscription subscription(connection, "alice", "", [&](const Profile&) { ++updates; });
  ASSERT_TRUE(subscription.WaitForServer(10s)) << "the publisher's writer never matched";
  const auto early = subscription.WaitFor(2s);
  EXPECT_FALSE(early.has_value()) << "the oversized profile (revision " << early->revision
                                  << ") was deserialised and delivered";
  publisher.profiles.Write(WithLeftEye(testing::ProfileMessage("alice", "", 2), -32.0));
  const auto profile = subscription.WaitFor(10s);
  ASSERT_TRUE(profile.has_value()) << "the profile after the oversized one never arrived";
  EXPECT_EQ(profile->revision, 2);
  EXPECT_DOUBLE_EQ(profile->left_eye->p_receiver_eye.x(), -32.0);
  EXPECT_EQ(updates.load(), 1);
}

TEST(DeviceStateSubscriptionTest, GetsItsWorkbenchOnlyDecodedIntoCalibValues) {
  const int domain = dds::testing::TestDomainId();
  StatePublisher publisher(domain);
  calib::PhantomModel model;
  model.table = calib::Phantom30LNominalJointRows();
  DeviceState other;
  other.workbench("bench-2");
  other.revision(9);
  publisher.devices.Write(other);
  DeviceState mine;
  mine.workbench("bench-1");
  mine.revision(4);
  mine.phantom(testing::PhantomTable(model, 11));
  ScreenRegistrationMsg screen;
  screen.present(true);
  Eigen::Isometry3d X_screen_phantom = Eigen::Isometry3d::Identity();
  X_screen_phantom.translation() = Eigen::Vector3d(40, 180, 650);
  screen.X_screen_phantom(testing::Pose(X_screen_phantom));
  screen.width_mm(1200);
  screen.height_mm(900);
  screen.result_id(12);
  mine.screen_registration(screen);
  publisher.devices.Write(mine);

  Connection connection(TestConnectionOptions(domain));
  std::atomic<int> updates{0};
  DeviceStateSubscription subscription(connection, "bench-1", [&](const DeviceCalibration& d) {
    EXPECT_EQ(d.workbench, "bench-1");
    ++updates;
  });
  const auto state = subscription.WaitFor(10s);
  ASSERT_NE(state, nullptr);
  EXPECT_EQ(state->revision, 4);
  ASSERT_TRUE(state->phantom.has_value());
  EXPECT_EQ(state->phantom->table, model.table);
  ASSERT_TRUE(state->screen.has_value());
  EXPECT_LT((state->screen->X_screen_phantom.matrix() - X_screen_phantom.matrix()).norm(), 1e-12);
  EXPECT_FALSE(state->tracker_registration.has_value());

  mine.revision(5);
  mine.screen_registration().width_mm(1300);
  publisher.devices.Write(mine);
  const auto next = subscription.WaitForRevisionOtherThan(4, 10s);
  ASSERT_NE(next, nullptr);
  EXPECT_DOUBLE_EQ(next->screen->width_mm, 1300);
  EXPECT_DOUBLE_EQ(state->screen->width_mm, 1200);  // a snapshot stays as it was
  EXPECT_EQ(updates.load(), 2);
}

}  // namespace
}  // namespace colocate::client
