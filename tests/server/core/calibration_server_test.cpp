// colocate-server as a real process on loopback, driven by DDS clients in the test process:
// durable acknowledgements, profiles for late joiners and updates, world frames per
// application, concurrent solves, SIGKILL during a recording, bad requests, clean stop.
#include <atomic>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "clients/sim/tracker/tracker_sim.hpp"
#include "server/publish/state_messages.hpp"
#include "storage/reader.hpp"
#include "tests/server/core/profile_watcher.hpp"
#include "tests/server/core/server_test_support.hpp"

namespace colocate::server::testing {
namespace {

class ServerTest : public ::testing::Test {
 protected:
  ServerTest()
      : dir_(TestDir()),
        db_((dir_ / "colocate.db").string()),
        domain_(dds::testing::TestDomainId()),
        server_(db_, domain_, dds::testing::TestPartition()) {}
  ~ServerTest() override { std::filesystem::remove_all(dir_); }

  dds::ParticipantOptions Options(const std::string& name) const {
    return dds::testing::TestParticipantOptions(domain_, name);
  }

  // Records `measurements` as one batch and expects every sample acknowledged.
  IngestAck Record(Clients& c, const SessionHeader& header,
                   const std::vector<storage::Measurement>& measurements) {
    auto ack = c.ingest.Call(Batch(header, measurements), 20s);
    EXPECT_TRUE(ack.has_value()) << "no ack for " << header.session();
    if (!ack) return IngestAck();
    EXPECT_EQ(ack->status(), STATUS_OK) << ack->message();
    EXPECT_EQ(ack->durable_seqs().size(), measurements.size());
    return *ack;
  }
  SolveReply Solve(Clients& c, const SolveRequest& request) {
    auto reply = c.solve.Call(request, 60s);
    EXPECT_TRUE(reply.has_value()) << "no solve reply";
    return reply ? *reply : SolveReply();
  }

  std::filesystem::path dir_;
  std::string db_;
  int domain_;
  ServerProcess server_;
};

Eigen::Vector3d Vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

// The n-th revision of a key published by the first start of a server on a fresh database:
// the start count (1) in the high 32 bits.
constexpr long long FirstStartRevision(long long n) { return (1LL << 32) + n; }

TEST_F(ServerTest, AcknowledgesOnlyDurableSamplesAndStoresARetransmissionOnce) {
  server_.Start();
  Clients c(Options("ingest"));
  const auto pivot = PivotMeasurements(SimulatedPivot(3));
  const SessionHeader header = Header("pivot-1", storage::MeasurementKind::kPivot, "tracker");

  const IngestAck first = Record(c, header, pivot);
  EXPECT_EQ(first.stored_count(), pivot.size());
  EXPECT_EQ(first.max_durable_seq(), static_cast<long long>(pivot.size()) - 1);
  {  // acknowledged means readable by another connection, i.e. committed
    storage::Reader reader(db_);
    const auto session = reader.FindSession("pivot-1");
    ASSERT_TRUE(session.has_value());
    EXPECT_EQ(session->sample_count, static_cast<std::int64_t>(pivot.size()));
  }
  const IngestAck again = Record(c, header, pivot);
  EXPECT_EQ(again.stored_count(), 0u);
  EXPECT_EQ(again.duplicate_count(), pivot.size());
  // An empty batch asks where to resume.
  const auto resume = c.ingest.Call(Batch(header, {}), 20s);
  ASSERT_TRUE(resume.has_value());
  EXPECT_EQ(resume->max_durable_seq(), static_cast<long long>(pivot.size()) - 1);
  storage::Reader reader(db_);
  EXPECT_EQ(reader.FindSession("pivot-1")->sample_count, static_cast<std::int64_t>(pivot.size()));
}

TEST_F(ServerTest, LateJoiningApplicationGetsTheProfileAndLaterUpdates) {
  server_.Start();
  Clients c(Options("measure"));
  const auto left = SimulatedEye(11, sim::EyeSide::kLeft);
  Record(c, Header("alice-left", storage::MeasurementKind::kEyeAlignment, "screen", "alice"),
         EyeMeasurements(left, storage::Eye::kLeft));
  const SolveReply solved = Solve(c, SolveOf(storage::ResultKind::kView, {"alice-left"}, "alice"));
  ASSERT_EQ(solved.status(), STATUS_OK) << solved.message();
  EXPECT_EQ(solved.lifecycle(), LIFECYCLE_ACTIVE);

  // An application starting now, after the profile was published.
  dds::Participant application(Options("application"));
  ProfileWatcher watcher(application);
  const auto profile = watcher.WaitFor({"alice", ""}, 20s);
  ASSERT_TRUE(profile.has_value()) << "the late joiner got no profile";
  ASSERT_TRUE(profile->left_eye().present());
  EXPECT_FALSE(profile->right_eye().present());  // one eye calibrated so far
  EXPECT_LT((Vec(profile->left_eye().p_receiver_eye_mm()) - left.p_receiver_eye).norm(), 2.0);

  // The second eye: the subscribed application sees the update.
  const auto right = SimulatedEye(12, sim::EyeSide::kRight);
  Record(c, Header("alice-right", storage::MeasurementKind::kEyeAlignment, "screen", "alice"),
         EyeMeasurements(right, storage::Eye::kRight));
  const SolveReply second = Solve(c, SolveOf(storage::ResultKind::kView, {"alice-right"}, "alice"));
  ASSERT_EQ(second.status(), STATUS_OK) << second.message();
  const auto updated = watcher.WaitFor({"alice", ""}, 20s, [](const UserProfile& p) {
    return p.right_eye().present() && p.has_head_frame();
  });
  ASSERT_TRUE(updated.has_value()) << "the update did not reach the subscriber";
  EXPECT_GT(updated->revision(), profile->revision());
  EXPECT_LT((Vec(updated->right_eye().p_receiver_eye_mm()) - right.p_receiver_eye).norm(), 2.0);
  const double true_separation = (right.p_receiver_eye - left.p_receiver_eye).norm();
  EXPECT_NEAR(updated->eye_separation_mm(), true_separation, 2.0);
}

// Every profile revision a participant's reader receives, by "user/application" (an
// application's defaults are "/application"). KEEP_ALL: every sample the server's history
// hands over is seen, not only the last of each key.
class RevisionLog {
 public:
  using Revisions = std::map<std::string, std::vector<long long>>;
  explicit RevisionLog(dds::Participant& participant)
      : reader_(participant, dds::kUserProfileTopic, KeepAll(),
                [this](const UserProfile& p, const eprosima::fastdds::dds::SampleInfo&) {
                  std::lock_guard<std::mutex> lock(mutex_);
                  revisions_[p.user() + "/" + p.application()].push_back(p.revision());
                }) {}
  Revisions Get() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return revisions_;
  }

 private:
  static eprosima::fastdds::dds::DataReaderQos KeepAll() {
    auto qos = dds::StateReaderQos();
    qos.history().kind = eprosima::fastdds::dds::KEEP_ALL_HISTORY_QOS;
    qos.resource_limits().max_samples_per_instance = 100;
    qos.resource_limits().max_instances = 100;
    qos.resource_limits().max_samples = 10000;
    return qos;
  }
  mutable std::mutex mutex_;
  Revisions revisions_;
  dds::Reader<UserProfilePubSubType> reader_;  // last: destroyed first
};

// What a participant joining now receives within 2 s.
RevisionLog::Revisions RevisionsALateJoinerGets(const dds::ParticipantOptions& options) {
  dds::Participant application(options);
  RevisionLog log(application);
  std::this_thread::sleep_for(2s);
  return log.Get();
}

TEST_F(ServerTest, LateJoinerGetsOnlyTheLatestRevisionOfEveryKey) {
  server_.Start();
  Clients c(Options("measure"));
  for (const char* user : {"alice", "bob", "carol"}) {
    Record(c,
           Header(std::string(user) + "-left", storage::MeasurementKind::kEyeAlignment, "screen",
                  user),
           EyeMeasurements(SimulatedEye(7, sim::EyeSide::kLeft), storage::Eye::kLeft));
  }
  for (int i = 0; i < 3; ++i) {  // each solve replaces the device hotspot: a new revision
    const std::string session = "stylus-" + std::to_string(i);
    Record(c, Header(session, storage::MeasurementKind::kPivot, "tracker"),
           PivotMeasurements(SimulatedPivot(30 + i)));
    ASSERT_EQ(Solve(c, SolveOf(storage::ResultKind::kPivot, {session})).status(), STATUS_OK);
  }
  const auto revisions = RevisionsALateJoinerGets(Options("application"));
  ASSERT_EQ(revisions.size(), 3u);
  // One counter for every key: each solve rewrote the three keys (1-3, 4-6, 7-9); a late joiner
  // gets only the last three.
  long long expected = FirstStartRevision(7);
  for (const auto& [key, received] : revisions) {  // alice, bob, carol: the order written
    EXPECT_EQ(received, std::vector<long long>{expected++})
        << key << ": superseded revisions delivered";
  }
}

// The demo's order of publications (found by `colocate demo`: alice's late-joining application
// processes got a superseded revision of her application-independent profile, without the
// application in its list, and settled for it): users' eyes, then two applications' world
// frames, each republishing every key. Fast DDS 2.9 keeps some superseded samples in such a
// writer's history; the server replaces the history, so a late joiner gets exactly the newest
// revision of every key.
TEST_F(ServerTest, ALateJoinerAfterManyRepublicationsGetsOnlyTheNewestOfEveryKey) {
  server_.Start();
  Clients c(Options("measure"));
  for (const char* user : {"alice", "bob"}) {
    for (const auto side : {sim::EyeSide::kLeft, sim::EyeSide::kRight}) {
      const bool left = side == sim::EyeSide::kLeft;
      const std::string session = std::string(user) + (left ? "-left" : "-right");
      Record(c, Header(session, storage::MeasurementKind::kEyeAlignment, "screen", user),
             EyeMeasurements(SimulatedEye(left ? 3 : 4, side),
                             left ? storage::Eye::kLeft : storage::Eye::kRight));
    }
    const SolveReply r =
        Solve(c, SolveOf(storage::ResultKind::kView,
                         {std::string(user) + "-left", std::string(user) + "-right"}, user));
    ASSERT_EQ(r.status(), STATUS_OK) << r.message();
  }
  for (const char* app : {"viewer", "trainer"}) {
    const std::string session = std::string(app) + "-world";
    Record(c, Header(session, storage::MeasurementKind::kWorld, "screen", "", app),
           {WorldMeasurement(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                             Eigen::Vector3d::UnitY())});
    const SolveReply r = Solve(c, SolveOf(storage::ResultKind::kWorld, {session}, "", app));
    ASSERT_EQ(r.status(), STATUS_OK) << r.message();
  }
  auto revisions = RevisionsALateJoinerGets(Options("application"));
  // Two users' own profiles and two applications' defaults: no key per user x application
  // (no pair has a result of its own).
  ASSERT_EQ(revisions.size(), 4u);
  for (const auto& [key, received] : revisions) {
    EXPECT_EQ(received.size(), 1u) << key << ": superseded revisions delivered";
  }
  // One counter: eyes 1 (alice) and 2 (bob); viewer's defaults 3, then each user's own profile
  // (it lists the applications with defaults) 4 and 5; trainer's 6, then 7 and 8.
  EXPECT_EQ(revisions["alice/"], std::vector<long long>{FirstStartRevision(7)});
  EXPECT_EQ(revisions["bob/"], std::vector<long long>{FirstStartRevision(8)});
  EXPECT_EQ(revisions["/viewer"], std::vector<long long>{FirstStartRevision(3)});
  EXPECT_EQ(revisions["/trainer"], std::vector<long long>{FirstStartRevision(6)});
}

// A solve that changes one user's profile sends subscribers that key alone: the server writes
// only the keys whose content changed (before, every change rewrote every key to every
// subscriber: 40 applications waited over 40 s for their own key behind 1-3k others).
TEST_F(ServerTest, AChangeToOneUsersProfileSendsSubscribersThatKeyAlone) {
  server_.Start();
  Clients c(Options("measure"));
  constexpr int kUsers = 10;
  auto user = [](int i) { return "user-" + std::to_string(i); };
  for (int i = 0; i < kUsers; ++i) {
    Record(c, Header(user(i) + "-left", storage::MeasurementKind::kEyeAlignment, "screen", user(i)),
           EyeMeasurements(SimulatedEye(20 + i, sim::EyeSide::kLeft), storage::Eye::kLeft));
  }
  ASSERT_EQ(Solve(c, SolveOf(storage::ResultKind::kView, {user(0) + "-left"}, user(0))).status(),
            STATUS_OK);

  dds::Participant application(Options("application"));
  RevisionLog log(application);
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (log.Get().size() < kUsers) {
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "the subscriber never got every key";
    std::this_thread::sleep_for(20ms);
  }
  const RevisionLog::Revisions before = log.Get();

  ASSERT_EQ(Solve(c, SolveOf(storage::ResultKind::kView, {user(1) + "-left"}, user(1))).status(),
            STATUS_OK);
  std::this_thread::sleep_for(2s);  // anything else the refresh wrote arrives by now
  RevisionLog::Revisions revisions = log.Get();
  for (int i = 0; i < kUsers; ++i) {
    const std::string key = user(i) + "/";
    const std::size_t received = revisions[key].size() - before.at(key).size();
    EXPECT_EQ(received, i == 1 ? 1u : 0u) << key << ": samples received after the solve";
  }
  EXPECT_GT(revisions[user(1) + "/"].back(), before.at(user(1) + "/").back());
}

// A restarted server's revisions exceed every earlier one (its start count is the high half), so
// an application waiting for a revision newer than the one it holds never misses a change.
TEST_F(ServerTest, RevisionsKeepGrowingAcrossARestart) {
  server_.Start();
  Clients c(Options("measure"));
  Record(c, Header("dana-left", storage::MeasurementKind::kEyeAlignment, "screen", "dana"),
         EyeMeasurements(SimulatedEye(7, sim::EyeSide::kLeft), storage::Eye::kLeft));
  for (int i = 0; i < 3; ++i) {
    const std::string session = "stylus-" + std::to_string(i);
    Record(c, Header(session, storage::MeasurementKind::kPivot, "tracker"),
           PivotMeasurements(SimulatedPivot(40 + i)));
    ASSERT_EQ(Solve(c, SolveOf(storage::ResultKind::kPivot, {session})).status(), STATUS_OK);
  }
  const auto before = RevisionsALateJoinerGets(Options("application"));
  ASSERT_EQ(before.at("dana/"), std::vector<long long>{FirstStartRevision(3)});
  ASSERT_EQ(server_.Terminate(), 0);
  server_.Start();
  const auto after = RevisionsALateJoinerGets(Options("application-2"));
  ASSERT_EQ(after.at("dana/").size(), 1u);
  EXPECT_GT(after.at("dana/").front(), before.at("dana/").front());
  EXPECT_EQ(after.at("dana/").front(), (2LL << 32) + 1) << "the second start's first revision";
}

TEST_F(ServerTest, TwoApplicationsSeeTheirOwnWorldFrames) {
  server_.Start();
  Clients c(Options("measure"));
  Record(c, Header("alice-left", storage::MeasurementKind::kEyeAlignment, "screen", "alice"),
         EyeMeasurements(SimulatedEye(5, sim::EyeSide::kLeft), storage::Eye::kLeft));
  const double angle = 30.0 * M_PI / 180.0;
  const Eigen::Vector3d origin_b(200.0, 0.0, 0.0);
  const Eigen::Vector3d x_b(std::cos(angle), std::sin(angle), 0.0);
  const Eigen::Vector3d y_b(-std::sin(angle), std::cos(angle), 0.0);
  Record(c, Header("viewer-world", storage::MeasurementKind::kWorld, "screen", "", "viewer"),
         {WorldMeasurement(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                           Eigen::Vector3d::UnitY())});
  Record(c, Header("trainer-world", storage::MeasurementKind::kWorld, "screen", "", "trainer"),
         {WorldMeasurement(origin_b, x_b, y_b)});
  for (const auto& [session, app] : {std::pair<std::string, std::string>{"viewer-world", "viewer"},
                                     {"trainer-world", "trainer"}}) {
    const SolveReply r = Solve(c, SolveOf(storage::ResultKind::kWorld, {session}, "", app));
    ASSERT_EQ(r.status(), STATUS_OK) << r.message();
  }
  dds::Participant application(Options("application"));
  ProfileWatcher watcher(application);
  auto has_world = [](const UserProfile& p) { return p.world_frame().present(); };
  // Each application's world frame is in its defaults, key ("", application); the client
  // library composes them with alice's own profile (ProfileCompositionTest, and the demo).
  const auto viewer = watcher.WaitFor({"", "viewer"}, 20s, has_world);
  const auto trainer = watcher.WaitFor({"", "trainer"}, 20s, has_world);
  ASSERT_TRUE(viewer && trainer);
  EXPECT_LT(Vec(viewer->world_frame().p_screen_origin_mm()).norm(), 1e-9);
  EXPECT_LT((Vec(trainer->world_frame().p_screen_origin_mm()) - origin_b).norm(), 1e-9);
  // R_screen_local's first column is the local x axis (row-major storage).
  const auto& R = trainer->world_frame().R_screen_local();
  EXPECT_LT((Eigen::Vector3d(R[0], R[3], R[6]) - x_b).norm(), 1e-9);
  EXPECT_NEAR(viewer->world_frame().R_screen_local()[0], 1.0, 1e-12);
  // The user's own profile has no world frame: no application, no local frame.
  const auto own = watcher.WaitFor({"alice", ""}, 20s);
  ASSERT_TRUE(own.has_value());
  EXPECT_FALSE(own->world_frame().present());
  // Three keys, not one per user x application.
  std::vector<std::string> keys;
  for (const auto& [key, revisions] : RevisionsALateJoinerGets(Options("late"))) {
    keys.push_back(key);
  }
  EXPECT_EQ(keys, (std::vector<std::string>{"/trainer", "/viewer", "alice/"}));
}

TEST_F(ServerTest, ConcurrentSolvesFromSeveralClientsEachGetTheirOwnReply) {
  server_.Start();
  constexpr int kClients = 4;
  std::vector<sim::PivotSimulation> truth;
  {
    Clients c(Options("measure"));
    for (int i = 0; i < kClients; ++i) {
      truth.push_back(SimulatedPivot(100 + i));
      // Each stylus differs: its own tip offset.
      sim::PivotSimulationOptions options;
      options.seed = 100 + i;
      options.p_receiver_tip += Eigen::Vector3d(3.0 * i, -2.0 * i, 5.0 * i);
      truth.back() = sim::SimulatePivoting(options);
      Record(c,
             Header("stylus-" + std::to_string(i), storage::MeasurementKind::kPivot,
                    "stylus-" + std::to_string(i)),
             PivotMeasurements(truth.back()));
    }
  }
  std::vector<std::optional<SolveReply>> replies(kClients);
  std::vector<std::uint64_t> foreign(kClients, 0);
  std::vector<std::thread> threads;
  for (int i = 0; i < kClients; ++i) {
    threads.emplace_back([&, i] {
      Clients c(Options("solver-" + std::to_string(i)), "solver" + std::to_string(i));
      replies[i] =
          c.solve.Call(SolveOf(storage::ResultKind::kPivot, {"stylus-" + std::to_string(i)}), 60s);
      foreign[i] = c.solve.foreign_replies();
    });
  }
  for (auto& t : threads) t.join();
  std::set<long long> ids;
  for (int i = 0; i < kClients; ++i) {
    ASSERT_TRUE(replies[i].has_value()) << "client " << i << " got no reply";
    ASSERT_EQ(replies[i]->status(), STATUS_OK) << replies[i]->message();
    ids.insert(replies[i]->result_id());
    const auto estimate = nlohmann::json::parse(replies[i]->estimate_json());
    const auto tip = estimate.at("tip_offset_mm").get<std::array<double, 3>>();
    EXPECT_LT((Vec(tip) - truth[i].p_receiver_tip).norm(), 2.0) << "client " << i;
    EXPECT_EQ(foreign[i], 0u);
  }
  EXPECT_EQ(ids.size(), static_cast<std::size_t>(kClients));
}

TEST_F(ServerTest, AResentSolveRunsOnceAndGetsTheSameReply) {
  server_.Start();
  Clients c(Options("impatient"));
  // A tracker solve (5300 link samples, some 300 ms): time for many resends.
  sim::TrackerSimOptions options;
  options.seed = 2;
  std::vector<storage::Measurement> link;
  for (const auto& s : sim::SimulateTracker(options).samples) {
    link.push_back(
        storage::TrackerLinkSample{io::ToPoseRecord(s.sample.X_phantom_stylus),
                                   io::ToPoseRecord(s.sample.X_transmitter_receiver_measured)});
  }
  for (std::size_t first = 0; first < link.size(); first += 1000) {
    const std::vector<storage::Measurement> part(
        link.begin() + first, link.begin() + std::min(link.size(), first + 1000));
    const auto ack =
        c.ingest.Call(Batch(Header("link", storage::MeasurementKind::kTrackerLink, "tracker"), part,
                            static_cast<std::int64_t>(first)),
                      20s);
    ASSERT_TRUE(ack && ack->status() == STATUS_OK);
  }
  ASSERT_TRUE(c.solve.WaitForServer(20s));
  // Resent every 2 ms while the server solves: many copies of one (client id, request id).
  const std::uint64_t id = c.solve.Send(SolveOf(storage::ResultKind::kTracker, {"link"}));
  const auto reply = c.solve.Wait(id, 60s, 2ms);
  ASSERT_TRUE(reply.has_value());
  ASSERT_EQ(reply->status(), STATUS_OK) << reply->message();
  HistoryRequest all;
  all.limit(100);
  all.server_workbench("bench-1");
  const auto history = c.history.Call(all, 20s);
  ASSERT_TRUE(history.has_value());
  ASSERT_EQ(history->results().size(), 1u) << "the solve ran more than once";
  EXPECT_EQ(history->results()[0].result_id(), reply->result_id());
}

TEST_F(ServerTest, SigkillDuringARecordingLosesNoAcknowledgedSampleAndRepublishesTheSameState) {
  server_.Start();
  Clients c(Options("measure"));
  // Something to publish: alice's left eye.
  Record(c, Header("alice-left", storage::MeasurementKind::kEyeAlignment, "screen", "alice"),
         EyeMeasurements(SimulatedEye(21, sim::EyeSide::kLeft), storage::Eye::kLeft));
  ASSERT_EQ(Solve(c, SolveOf(storage::ResultKind::kView, {"alice-left"}, "alice")).status(),
            STATUS_OK);
  std::map<ProfileWatcher::Key, UserProfile> before;
  {
    dds::Participant application(Options("before"));
    ProfileWatcher watcher(application);
    ASSERT_TRUE(watcher.WaitFor({"alice", ""}, 20s,
                                [](const UserProfile& p) { return p.left_eye().present(); }));
    before = watcher.All();
  }

  // 40 batches of 50 pivot poses; the server is killed once 500 samples are acknowledged.
  const auto poses = PivotMeasurements(SimulatedPivot(9));
  const SessionHeader header =
      Header("long-recording", storage::MeasurementKind::kPivot, "tracker");
  std::atomic<std::size_t> acked{0};
  std::atomic<bool> killed{false};
  std::thread killer([&] {
    while (acked.load() < 500) std::this_thread::sleep_for(1ms);
    server_.Kill();
    killed = true;
  });
  std::set<long long> acknowledged;
  bool restarted = false;
  for (int b = 0; b < 40; ++b) {
    std::vector<storage::Measurement> batch;
    for (int i = 0; i < 50; ++i) batch.push_back(poses[(b * 50 + i) % poses.size()]);
    for (int attempt = 0;; ++attempt) {
      ASSERT_LT(attempt, 20) << "batch " << b << " never acknowledged";
      const auto ack = c.ingest.Call(Batch(header, batch, b * 50), killed ? 10s : 3s);
      if (ack && ack->status() == STATUS_OK) {
        for (const auto seq : ack->durable_seqs()) acknowledged.insert(seq);
        acked += ack->durable_seqs().size();
        break;
      }
      if (killed && !restarted) {
        killer.join();
        server_.Start();
        restarted = true;
      }
    }
  }
  if (killer.joinable()) killer.join();
  ASSERT_TRUE(restarted) << "the server was never killed";
  EXPECT_EQ(acknowledged.size(), 2000u);
  storage::Reader reader(db_);
  const auto session = reader.FindSession("long-recording");
  ASSERT_TRUE(session.has_value());
  EXPECT_EQ(session->sample_count, 2000);  // each stored once, none lost
  std::set<long long> stored;
  for (const auto& s : reader.SessionSamples(session->id)) stored.insert(s.seq);
  for (const auto seq : acknowledged) ASSERT_TRUE(stored.count(seq)) << "lost seq " << seq;

  dds::Participant application(Options("after"));
  ProfileWatcher watcher(application);
  for (const auto& [key, profile] : before) {
    const auto now = watcher.WaitFor(key, 20s);
    ASSERT_TRUE(now.has_value()) << key.first << "/" << key.second << " not republished";
    EXPECT_TRUE(SameContent(profile, *now)) << key.first << "/" << key.second;
  }
}

TEST_F(ServerTest, BadRequestsGetErrorRepliesAndTheServerStaysUp) {
  server_.Start();
  Clients c(Options("hostile"));
  // An unknown kind (any integer can arrive in an enum field).
  SolveRequest unknown_kind = SolveOf(storage::ResultKind::kPivot, {"x"});
  unknown_kind.kind(static_cast<ResultKindCode>(42));
  SolveReply r = Solve(c, unknown_kind);
  EXPECT_EQ(r.status(), STATUS_INVALID_ARGUMENT);
  EXPECT_NE(r.message().find("kind"), std::string::npos) << r.message();
  // A sequence of a million elements (6 MB, above the solve request's byte bound): dropped
  // before it is deserialised, unanswered; the server serves on (the requests below).
  SolveRequest huge = SolveOf(storage::ResultKind::kPivot, {});
  huge.sessions(std::vector<std::string>(1'000'000, "s"));
  EXPECT_FALSE(c.solve.Call(huge, 3s).has_value()) << "an oversized request was deserialised";
  // Over the IDL's bound (32 sessions) but within the byte bound: refused naming the field.
  SolveRequest many = SolveOf(storage::ResultKind::kPivot, {});
  many.sessions(std::vector<std::string>(1000, "s"));
  r = Solve(c, many);
  EXPECT_EQ(r.status(), STATUS_INVALID_ARGUMENT);
  EXPECT_NE(r.message().find("sessions"), std::string::npos) << r.message();
  // A solve that names no workbench (two servers on one domain would both run it).
  SolveRequest unnamed = SolveOf(storage::ResultKind::kPivot, {"x"});
  unnamed.workbench("");
  r = Solve(c, unnamed);
  EXPECT_EQ(r.status(), STATUS_INVALID_ARGUMENT);
  EXPECT_EQ(r.message().rfind("workbench:", 0), 0u) << r.message();
  // An unknown session and an unknown user.
  r = Solve(c, SolveOf(storage::ResultKind::kPivot, {"no-such-session"}));
  EXPECT_EQ(r.status(), STATUS_NOT_FOUND);
  EXPECT_NE(r.message().find("no-such-session"), std::string::npos) << r.message();
  HistoryRequest history;
  history.user("nobody");
  history.limit(10);
  history.server_workbench("bench-1");
  const auto h = c.history.Call(history, 20s);
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->status(), STATUS_NOT_FOUND);
  EXPECT_NE(h->message().find("nobody"), std::string::npos) << h->message();
  // Degenerate data: the stylus never rotated.
  const auto poses = PivotMeasurements(SimulatedPivot(4));
  std::vector<storage::Measurement> still(12, poses.front());
  Record(c, Header("still", storage::MeasurementKind::kPivot, "tracker"), still);
  r = Solve(c, SolveOf(storage::ResultKind::kPivot, {"still"}));
  EXPECT_EQ(r.status(), STATUS_DEGENERATE_DATA) << r.message();
  // NaN in one sample: that sample is refused by name, the others are stored.
  MeasurementBatch nan_batch =
      Batch(Header("nan", storage::MeasurementKind::kPivot, "tracker"), poses);
  nan_batch.pivot_pose_samples()[2].record().X_transmitter_receiver().p_mm()[1] = std::nan("");
  const auto ack = c.ingest.Call(nan_batch, 20s);
  ASSERT_TRUE(ack.has_value());
  EXPECT_EQ(ack->durable_seqs().size(), poses.size() - 1);
  ASSERT_EQ(ack->rejections().size(), 1u);
  EXPECT_EQ(ack->rejections()[0].seq(), 2);
  EXPECT_NE(ack->rejections()[0].message().find("p_mm"), std::string::npos)
      << ack->rejections()[0].message();
  // Issue 13: a batch whose every sample is refused creates no session (it was an empty row).
  MeasurementBatch all_bad =
      Batch(Header("all-bad", storage::MeasurementKind::kPivot, "tracker"), poses);
  for (auto& sample : all_bad.pivot_pose_samples()) {
    sample.record().X_transmitter_receiver().p_mm()[0] = std::nan("");
  }
  const auto refused = c.ingest.Call(all_bad, 20s);
  ASSERT_TRUE(refused.has_value());
  EXPECT_EQ(refused->durable_seqs().size(), 0u);
  EXPECT_EQ(refused->rejections().size(), poses.size());
  r = Solve(c, SolveOf(storage::ResultKind::kPivot, {"all-bad"}));
  EXPECT_EQ(r.status(), STATUS_NOT_FOUND) << r.message();
  EXPECT_NE(r.message().find("all-bad"), std::string::npos) << r.message();
  // A name over the 64-character contract.
  const auto long_name = c.ingest.Call(
      Batch(Header("x", storage::MeasurementKind::kPivot, "tracker", std::string(65, 'u')), poses),
      20s);
  ASSERT_TRUE(long_name.has_value());
  EXPECT_EQ(long_name->status(), STATUS_INVALID_ARGUMENT);
  EXPECT_NE(long_name->message().find("header.user"), std::string::npos) << long_name->message();

  // Still serving everyone else.
  ASSERT_TRUE(server_.Running());
  Record(c, Header("good", storage::MeasurementKind::kPivot, "tracker"), poses);
  r = Solve(c, SolveOf(storage::ResultKind::kPivot, {"good"}));
  EXPECT_EQ(r.status(), STATUS_OK) << r.message();
}

TEST_F(ServerTest, SigtermStopsCleanly) {
  server_.Start();
  EXPECT_EQ(server_.Terminate(), 0);
}

}  // namespace
}  // namespace colocate::server::testing
