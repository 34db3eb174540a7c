// `colocate demo` run as README's main command is: a real process that starts a real
// colocate-server on a fresh SQLite file and drives it over DDS (loopback), with separate
// application processes fetching the profiles.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>

#include "storage/names.hpp"
#include "storage/reader.hpp"
#include "tests/clients/cli/cli_test_fixture.hpp"

namespace colocate {
namespace {

// Per user (the demo's two): the published chain colocates far better than the nominal one
// (under a fifth of its RMS), in the demo's --json summary.
void ExpectEachUsersPublishedChainBeatsTheNominalOne(const nlohmann::json& demo) {
  std::map<std::string, std::map<std::string, double>> rms;
  for (const auto& row : demo.at("colocation")) {
    rms[row.at("user")][row.at("chain")] = row.at("rms_mm").get<double>();
  }
  ASSERT_EQ(rms.size(), 2u);
  for (auto& [user, chains] : rms) {
    EXPECT_LT(chains.at("calibrated (the published chain)"),
              chains.at("nominal (no calibration)") / 5.0)
        << user;
  }
}

class DemoCliTest : public testing::CliTest {
 protected:
  // A domain id of this test's own (1..200) so parallel test runs stay apart.
  static int Domain() {
    return 1 + static_cast<int>(std::hash<std::string>{}("demo") % 97 + ::getpid() % 100);
  }
};

// A database the demo did not make is not replaced without --force: it may be a workbench's
// history. The demo's own is (the test below runs it twice).
TEST_F(DemoCliTest, LeavesADatabaseItDidNotMakeAloneWithoutForce) {
  std::string out;
  std::filesystem::create_directories(Path("mine"));
  ASSERT_EQ(Run("db init --db mine/colocate.db", &out), 0) << out;
  const auto before = std::filesystem::file_size(Path("mine/colocate.db"));
  EXPECT_EQ(Run("demo --dir mine --domain " + std::to_string(Domain()), &out), 1) << out;
  EXPECT_NE(out.find("is not the database an earlier colocate demo left there"), std::string::npos)
      << out;
  EXPECT_NE(out.find("--force"), std::string::npos) << out;
  EXPECT_EQ(std::filesystem::file_size(Path("mine/colocate.db")), before);
  EXPECT_EQ(Run("db check --db mine/colocate.db", &out), 0) << out;
}

// A server that does not come up is explained: how it ended and what it logged, or that the
// program cannot be started at all.
TEST_F(DemoCliTest, SaysWhyTheServerDidNotStart) {
  std::string out;
  const std::string domain = " --domain " + std::to_string(Domain());
  EXPECT_EQ(Run("demo --dir a --server /bin/false" + domain, &out), 1) << out;
  EXPECT_NE(out.find("colocate-server did not start: it exited with code 1 before saying it was "
                     "ready; its log " +
                     Path("a/server.log") + " is empty"),
            std::string::npos)
      << out;
  Write("noisy.sh", "#!/bin/sh\necho 'colocate-server: error: database is locked' >&2\nexit 1\n");
  ASSERT_EQ(std::system(("chmod +x '" + Path("noisy.sh") + "'").c_str()), 0);
  EXPECT_EQ(Run("demo --dir b --server ./noisy.sh" + domain, &out), 1) << out;
  EXPECT_NE(out.find("the end of its log " + Path("b/server.log") +
                     ":\ncolocate-server: error: database is locked"),
            std::string::npos)
      << out;
  EXPECT_EQ(Run("demo --dir c --server /nonexistent/colocate-server" + domain, &out), 1) << out;
  EXPECT_NE(out.find("cannot start /nonexistent/colocate-server: No such file or directory"),
            std::string::npos)
      << out;
}

// --security PKI: the whole demo with DDS-Security, the server as PKI/server, the recording and
// solving process as PKI/recorder, the history as PKI/admin, the application processes as
// PKI/app; the server attributes every solve to the recorder's certificate.
TEST_F(DemoCliTest, RunsWholeWithDdsSecurityEachProcessWithItsRolesIdentity) {
  ASSERT_EQ(std::system(("'" COLOCATE_PKI_SCRIPT "' '" + dir_ + "/pki' > /dev/null").c_str()), 0);
  const std::string command = "cd '" + dir_ + "' && '" COLOCATE_BINARY "' demo --dir s --domain " +
                              std::to_string(Domain()) +
                              " --security pki --json > demo.json 2> progress.txt";
  ASSERT_EQ(std::system(command.c_str()), 0) << Read("progress.txt");
  const nlohmann::json demo = nlohmann::json::parse(Read("demo.json"));
  EXPECT_EQ(demo.at("results").size(), 16u);
  EXPECT_FALSE(demo.at("colocation").empty()) << demo;
  const std::string log = Read("s/server.log");
  EXPECT_NE(log.find("for CN=recorder,OU=recorder,O=Colocate"), std::string::npos) << log;
  EXPECT_EQ(log.find("solved projector for colocate-demo"), std::string::npos) << log;
  std::string out;
  EXPECT_EQ(Run("demo --dir t --domain " + std::to_string(Domain()) + " --security nowhere", &out),
            2);
  EXPECT_NE(out.find("no identity 'server'"), std::string::npos) << out;
}

// --json: the measured figures for scripts on standard output, the progress on standard error.
TEST_F(DemoCliTest, JsonGivesTheMeasuredFiguresAlone) {
  const std::string command = "cd '" + dir_ + "' && '" COLOCATE_BINARY "' demo --dir j --domain " +
                              std::to_string(Domain()) + " --json > demo.json 2> progress.txt";
  ASSERT_EQ(std::system(command.c_str()), 0) << Read("progress.txt");
  const nlohmann::json demo = nlohmann::json::parse(Read("demo.json"));
  EXPECT_NE(Read("progress.txt").find("[colocation]"), std::string::npos);
  EXPECT_EQ(demo.at("seed"), 1);
  EXPECT_EQ(demo.at("results").size(), 16u);
  // One entry per before/after line of the progress text, with both figures.
  const std::string progress = Read("progress.txt");
  std::size_t lines = 0;
  for (auto at = progress.find(" -> after "); at != std::string::npos;
       at = progress.find(" -> after ", at + 1)) {
    ++lines;
  }
  EXPECT_EQ(demo.at("stages").size(), lines);
  for (const auto& stage : demo.at("stages")) {
    EXPECT_GE(stage.at("before_mm").get<double>(), 0.0) << stage;
    EXPECT_GE(stage.at("after_mm").get<double>(), 0.0) << stage;
  }
  ExpectEachUsersPublishedChainBeatsTheNominalOne(demo);
}

// --devices simulated-serial: every stage with a device acquired by `colocate acquire` (the real
// serial path to a simulated Fastrak on a pseudo-terminal, the simulated arm's joint stream over
// loopback TCP): the screen markers and each application's world frame from the arm alone, the
// tracker link and every user's eyes from the Fastrak with the arm in step, the stylus pivot
// from the Fastrak, the PHANToM's grids from the arm with the simulated user following acquire's
// guidance; then solved as the files' samples are. Each stage's active result is
// computed from sessions `colocate acquire` recorded (the database says which client recorded
// a session), and the published chain still colocates far better than the nominal one.
// Run with DDS-Security (--security, a PKI pki.sh made), so every `colocate acquire` must
// connect as PKI/recorder: the server authenticates every participant and lets only the roles
// whose permissions grant the ingest topic write it, so an acquisition without the identity
// reaches nothing and the demo fails. One run covers both (a second, unsecured run of this
// test would double its minute or more; the unsecured stages are the default demo's).
TEST_F(DemoCliTest, SimulatedSerialDevicesAcquireEveryDeviceStage) {
  ASSERT_EQ(std::system(("'" COLOCATE_PKI_SCRIPT "' '" + dir_ + "/pki' > /dev/null").c_str()), 0);
  const std::string command =
      "cd '" + dir_ + "' && '" COLOCATE_BINARY "' demo --dir s --domain " +
      std::to_string(Domain()) +
      " --security pki --devices simulated-serial --json > demo.json 2> progress.txt";
  ASSERT_EQ(std::system(command.c_str()), 0) << Read("progress.txt");
  const std::string progress = Read("progress.txt");
  EXPECT_NE(progress.find("DDS-Security identities of pki"), std::string::npos) << progress;
  EXPECT_NE(progress.find("acquiring from a simulated Fastrak on /dev/pts/"), std::string::npos)
      << progress;
  EXPECT_NE(progress.find("20 sample(s) durable in session 'stylus-pivot'"), std::string::npos)
      << progress;
  const nlohmann::json demo = nlohmann::json::parse(Read("demo.json"));
  bool found = false;
  for (const auto& stage : demo.at("stages")) {
    if (stage.at("figure").get<std::string>().find("tip offset from its receiver (20 poses)") ==
        std::string::npos) {
      continue;
    }
    found = true;
    EXPECT_LT(stage.at("after_mm").get<double>(), 1.5) << stage;  // measured 0.75 mm
  }
  EXPECT_TRUE(found) << demo.at("stages");
  // The PHANToM's grids too, the simulated user following acquire's guidance: the bench grid,
  // then the perpendicular one when the guidance says the bench alone cannot reach the gate; the
  // stage ends by itself on the predicted tip sigma, before --max-samples (3 x the points).
  EXPECT_NE(progress.find("acquiring the grids from the simulated arm on 127.0.0.1:"),
            std::string::npos)
      << progress;
  EXPECT_NE(progress.find("grid 1 alone cannot reach the gate of "), std::string::npos) << progress;
  EXPECT_NE(progress.find("predicted tip sigma"), std::string::npos) << progress;
  EXPECT_NE(progress.find("Move to grid 2"), std::string::npos) << progress;
  // Every user's eyes too: two Fastrak stations and the arm, through `colocate acquire`; the
  // summary as the default demo's, the published chain colocating far better than the nominal.
  for (const char* eye : {"left", "right"}) {
    EXPECT_NE(
        progress.find(std::string("'s ") + eye + " eye from a simulated Fastrak on /dev/pts/"),
        std::string::npos)
        << progress;
  }
  // The tracker link (the Fastrak and the arm in step, every one of LINK.csv's 4000 holds), the
  // screen's 12 markers and each application's three points (the arm alone).
  EXPECT_NE(progress.find("acquiring the link from a simulated Fastrak on /dev/pts/"),
            std::string::npos)
      << progress;
  EXPECT_NE(progress.find("4000 sample(s) durable in session 'tracker-link'"), std::string::npos)
      << progress;
  EXPECT_NE(progress.find("acquiring the screen markers from the arm on 127.0.0.1:"),
            std::string::npos)
      << progress;
  EXPECT_NE(progress.find("12 sample(s) durable in session 'screen-markers'"), std::string::npos)
      << progress;
  for (const char* app : {"molecule-viewer", "surgery-trainer"}) {
    EXPECT_NE(progress.find(std::string("acquiring ") + app +
                            "'s origin, x and y points from the arm on 127.0.0.1:"),
              std::string::npos)
        << progress;
    EXPECT_NE(progress.find(std::string("1 sample(s) durable in session '") + app + "-world'"),
              std::string::npos)
        << progress;
  }
  const std::string link_log = Read("s/acquire-tracker-link.log");
  std::size_t durable = 0;
  for (auto at = link_log.find(" durable (held within "); at != std::string::npos;
       at = link_log.find(" durable (held within ", at + 1)) {
    ++durable;
  }
  EXPECT_EQ(durable, 4000u) << link_log.substr(0, 2000);

  // What the database says: every stage with a device has its active result(s) from sessions
  // that `colocate acquire` recorded, each with all its samples; the files' stage (the
  // projector) and the glove touches from the demo itself.
  storage::Reader reader(Path("s/colocate.db"));
  const std::map<storage::ResultKind, std::size_t> acquired = {
      {storage::ResultKind::kPhantom, 1},
      {storage::ResultKind::kTracker, 1},
      {storage::ResultKind::kScreen, 1},
      {storage::ResultKind::kWorld, 2},
      {storage::ResultKind::kPivot, 1},
      {storage::ResultKind::kView, 6},  // two users: each eye, and the head frame of both
  };
  for (const auto& [kind, count] : acquired) {
    storage::HistoryFilter active;
    active.kind = kind;
    active.status = storage::ResultStatus::kActive;
    const auto results = reader.History(active).results;
    EXPECT_EQ(results.size(), count) << storage::ToString(kind);
    for (const auto& result : results) {
      ASSERT_FALSE(result.source_sessions.empty()) << storage::ToString(kind);
      for (const std::string& name : result.source_sessions) {
        const auto session = reader.FindSession(name);
        ASSERT_TRUE(session.has_value()) << name;
        EXPECT_EQ(session->spec.client, "colocate-acquire")
            << storage::ToString(kind) << " " << name;
        EXPECT_GT(session->sample_count, 0) << name;
      }
    }
  }
  for (const char* name : {"projector-grid", "alice-glove"}) {
    const auto session = reader.FindSession(name);
    ASSERT_TRUE(session.has_value()) << name;
    EXPECT_EQ(session->spec.client, "colocate-demo") << name;
  }
  EXPECT_EQ(demo.at("results").size(), 16u);
  ExpectEachUsersPublishedChainBeatsTheNominalOne(demo);
  EXPECT_EQ(Run("demo --dir t --devices usb", nullptr), 2);
}

// The profile's predicted colocation error against what the demo measures against the truth
// (issue 12: the profile carries the predicted colocation error for that user; the demo's server
// evaluates it over the held-out frames' viewing geometry, VIEWING.json). Each user's measured
// RMS is one draw of the calibration errors (each user has one pair of calibrated eyes), so the
// check is statistical: over the users of the seeds, the mean of measured^2 / predicted^2 (the
// normalised error squared: 1 for a prediction that is right on average) lies in [0.5, 2] for
// the four seeds a test run can afford (a mean of eight ratios has a standard error of about
// 0.3), and in the issue's [0.7, 1.4] with COLOCATE_DEMO_SEEDS=25 or more (50 users, standard
// error about 0.1; some 5 minutes, beyond the hang watchdog's default 300 s):
//   COLOCATE_DEMO_SEEDS=25 COLOCATE_TEST_HANG_S=1800 ctest --test-dir build
//     -R TheProfilesPredictedColocation --timeout 1800 -V   (one command line)
// Measured: 1.11 over seeds 1-4, 0.89 over seeds 1-25 (50 users), 0.86 over seeds 1-30. (Before
// the demo gave its server VIEWING.json the prediction was evaluated over the default geometry,
// tips 130-230 mm from the screen where the demo's are 30-230 mm: 0.56 over 22 users.)
int DemoSeeds() {
  const char* text = std::getenv("COLOCATE_DEMO_SEEDS");
  if (text == nullptr || *text == '\0') return 4;
  char* end = nullptr;
  const long seeds = std::strtol(text, &end, 10);
  if (*end != '\0' || seeds < 1 || seeds > 1000) {
    ADD_FAILURE() << "COLOCATE_DEMO_SEEDS must be an integer 1..1000, got '" << text << "'";
    return 4;
  }
  return static_cast<int>(seeds);
}

TEST_F(DemoCliTest, TheProfilesPredictedColocationErrorIsWhatTheUserGets) {
  const int seeds = DemoSeeds();
  double sum = 0.0;
  int users = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    const std::string dir = "p" + std::to_string(seed);
    const std::string command = "cd '" + dir_ + "' && '" COLOCATE_BINARY "' demo --dir " + dir +
                                " --seed " + std::to_string(seed) + " --domain " +
                                std::to_string(Domain()) + " --json > " + dir + ".json 2> " + dir +
                                ".txt";
    ASSERT_EQ(std::system(command.c_str()), 0) << Read(dir + ".txt");
    std::filesystem::remove_all(std::filesystem::path(dir_) / dir);  // a demo's files: ~4 MB
    const nlohmann::json demo = nlohmann::json::parse(Read(dir + ".json"));
    std::map<std::string, std::map<std::string, nlohmann::json>> rows;
    for (const auto& row : demo.at("colocation")) rows[row.at("user")][row.at("chain")] = row;
    for (auto& [user, chains] : rows) {
      ASSERT_TRUE(chains.count("predicted by the profile")) << user << " seed " << seed;
      const nlohmann::json& predicted = chains.at("predicted by the profile");
      const double measured = chains.at("calibrated (the published chain)").at("rms_mm");
      const double rms = predicted.at("rms_mm");
      ASSERT_GT(rms, 0.0);
      // The shares are each stage's error alone: none exceeds the whole by more than the
      // Monte Carlo's few per cent.
      for (const char* share :
           {"phantom_mm", "screen_mm", "tracker_mm", "eyes_mm", "projector_mm"}) {
        EXPECT_GT(predicted.at(share).get<double>(), 0.0) << share;
        EXPECT_LT(predicted.at(share).get<double>(), 1.05 * rms) << share;
      }
      std::printf("seed %d %s: measured %.2f mm, predicted %.2f mm (95%% %.2f mm)\n", seed,
                  user.c_str(), measured, rms, predicted.at("p95_mm").get<double>());
      sum += (measured / rms) * (measured / rms);
      ++users;
    }
  }
  ASSERT_EQ(users, 2 * seeds);
  const double mean = sum / users;
  const bool issue_bound = users >= 50;
  std::printf("mean measured^2 / predicted^2 over %d users: %.2f (bound [%.1f, %.1f])\n", users,
              mean, issue_bound ? 0.7 : 0.5, issue_bound ? 1.4 : 2.0);
  EXPECT_GT(mean, issue_bound ? 0.7 : 0.5) << "the prediction is too pessimistic";
  EXPECT_LT(mean, issue_bound ? 1.4 : 2.0) << "the prediction is too optimistic";
}

TEST_F(DemoCliTest, CalibratesEveryStageAndStoresItInAFreshDatabase) {
  std::string out;
  const std::string demo = "demo --dir out --seed 1 --domain " + std::to_string(Domain());
  ASSERT_EQ(Run(demo, &out), 0) << out;
  for (const char* stage :
       {"[projector]", "[PHANToM]", "[screen]", "[tracker]", "[hotspot]", "[view]", "[world]",
        "[colocation]", "Profiles", "Calibration history"}) {
    EXPECT_NE(out.find(stage), std::string::npos) << stage << "\n" << out;
  }
  // The server predicts the profiles' colocation error where the held-out frames are (the
  // simulated workbench's VIEWING.json), not over the default geometry.
  EXPECT_NE(out.find("viewing geometry " + Path("out/workbench/VIEWING.json")), std::string::npos)
      << out;
  // The end product, per user: the published chain puts the tip where the user sees it far
  // better than the uncalibrated one (nominal: tens of mm).
  auto rms_after = [&](const std::string& label, std::size_t from) {
    const std::size_t at = out.find(label, from);
    EXPECT_NE(at, std::string::npos) << label << "\n" << out;
    return at == std::string::npos
               ? std::make_pair(0.0, at)
               : std::make_pair(std::stod(out.substr(out.find("rms", at) + 3)), at + 1);
  };
  std::size_t from = out.find("[colocation]");
  for (int user = 0; user < 2 && from != std::string::npos; ++user) {
    const auto nominal = rms_after("nominal (no calibration)", from);
    const auto calibrated = rms_after("calibrated (the published chain)", nominal.second);
    EXPECT_LT(calibrated.first, nominal.first / 10.0) << out;
    from = calibrated.second;
  }
  EXPECT_TRUE(Exists("out/workbench/TRUTH.json"));
  for (const char* file :
       {"ALIGN-bob-right.csv", "PROJECTOR.csv", "TOUCH-alice.csv", "WORLD-surgery-trainer.csv"}) {
    EXPECT_TRUE(Exists(std::string("out/workbench/") + file)) << file;
  }
  // The application processes got every user's profile, both eyes in every application, and
  // each known application its own (with its world frame), never a superseded fallback.
  EXPECT_NE(out.find("$ colocate profile get --user bob --app never-seen-before"),
            std::string::npos)
      << out;
  for (const char* user : {"alice", "bob"}) {
    for (const char* app : {"molecule-viewer", "surgery-trainer"}) {
      const std::string asked =
          std::string("$ colocate profile get --user ") + user + " --app " + app + "\n";
      const std::size_t at = out.find(asked);
      ASSERT_NE(at, std::string::npos) << asked << out;
      const std::string got =
          out.substr(at + asked.size(), out.find('\n', at + asked.size()) - (at + asked.size()));
      EXPECT_NE(got.find(std::string("for application '") + app + "'"), std::string::npos)
          << asked << got;
    }
  }
  EXPECT_NE(out.find("Server stopped cleanly"), std::string::npos) << out;
  ASSERT_TRUE(Exists("out/colocate.db"));
  EXPECT_EQ(Run("db check --db out/colocate.db", &out), 0) << out;

  storage::Reader reader(Path("out/colocate.db"));
  storage::HistoryFilter all;
  const storage::HistoryPage history = reader.History(all);
  EXPECT_EQ(history.results.size(), 16u);

  // The active PHANToM table is the full calibration, near the noise on held-out samples.
  storage::HistoryFilter phantom;
  phantom.kind = storage::ResultKind::kPhantom;
  phantom.status = storage::ResultStatus::kActive;
  const auto active = reader.History(phantom).results;
  ASSERT_EQ(active.size(), 1u);
  ASSERT_TRUE(active.front().rms_mm.has_value());
  EXPECT_LT(*active.front().rms_mm, 1.2);
  EXPECT_EQ(active.front().source_sessions, std::vector<std::string>{"phantom-grids"});

  // Every user gets both eyes in any application, and each application its own world frame.
  for (const char* user : {"alice", "bob"}) {
    const storage::Profile profile = reader.ActiveProfile({user, "surgery-trainer", "bench-1"});
    EXPECT_NE(profile.Find(storage::ResultKind::kView, storage::Eye::kLeft), nullptr) << user;
    EXPECT_NE(profile.Find(storage::ResultKind::kView, storage::Eye::kRight), nullptr) << user;
    ASSERT_NE(profile.Find(storage::ResultKind::kWorld), nullptr);
  }
  const storage::Profile in_viewer = reader.ActiveProfile({"alice", "molecule-viewer", "bench-1"});
  const storage::Profile in_trainer = reader.ActiveProfile({"alice", "surgery-trainer", "bench-1"});
  const auto* world_a = in_viewer.Find(storage::ResultKind::kWorld);
  const auto* world_b = in_trainer.Find(storage::ResultKind::kWorld);
  ASSERT_NE(world_a, nullptr);
  ASSERT_NE(world_b, nullptr);
  EXPECT_NE(world_a->result.id, world_b->result.id);

  // Running it again starts from a fresh file: the same sixteen results, not thirty-two.
  ASSERT_EQ(Run(demo, &out), 0) << out;
  EXPECT_EQ(storage::Reader(Path("out/colocate.db")).History(all).results.size(), 16u);
  // A copy put in its place is not the database the demo left: not replaced without --force.
  ASSERT_EQ(Run("db backup --db out/colocate.db --out copy.db", &out), 0) << out;
  ASSERT_EQ(std::system(("cp '" + Path("copy.db") + "' '" + Path("out/colocate.db") + "'").c_str()),
            0);
  EXPECT_EQ(Run(demo, &out), 1) << out;
  EXPECT_NE(out.find("--force"), std::string::npos) << out;
}

}  // namespace
}  // namespace colocate
