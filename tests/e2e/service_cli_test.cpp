// The whole service as its users run it: a real colocate-server process and every client a
// separate `colocate` process (record, solve, profile get, history, activate, rollback), on
// loopback with a domain and partition of the test's own.
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "clients/io/csv_table.hpp"
#include "clients/sim/tracker/raw_link_sim.hpp"
#include "tests/e2e/service_cli_fixture.hpp"

namespace colocate {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

TEST_F(ServiceCliTest, RecordSolveFetchAndAdministerFromSeparateProcesses) {
  // Two users' eyes and a stylus, each recorded by its own process.
  for (const char* user : {"alice", "bob"}) {
    for (const char* eye : {"left", "right"}) {
      Record(std::string("--kind eye-alignment --simulate --seed ") +
             (std::string(user) == "alice" ? "1" : "2") + " --session " + user + "-" + eye +
             " --user " + user + " --eye " + eye);
    }
  }
  for (int i = 0; i < 4; ++i) {
    Record("--kind pivot --simulate --seed " + std::to_string(10 + i) + " --session stylus-" +
           std::to_string(i));
  }

  // Concurrent solves from four client processes: each gets its own reply.
  std::vector<json> replies(4);
  std::vector<std::thread> solvers;
  for (int i = 0; i < 4; ++i) {
    solvers.emplace_back([&, i] {
      replies[i] = ClientJson("solve --kind pivot --session stylus-" + std::to_string(i));
    });
  }
  for (auto& t : solvers) t.join();
  std::set<long long> ids;
  for (const auto& r : replies) {
    ASSERT_TRUE(r.is_object()) << r;
    EXPECT_EQ(r.at("status"), "ok") << r;
    ids.insert(r.at("result_id").get<long long>());
  }
  EXPECT_EQ(ids.size(), 4u);

  for (const char* user : {"alice", "bob"}) {
    for (const char* eye : {"left", "right"}) {
      const json r = ClientJson(std::string("solve --kind view --user ") + user + " --session " +
                                user + "-" + eye);
      EXPECT_EQ(r.value("status", ""), "ok") << r;
    }
  }
  // An application never seen before gets each user's application-independent parameters.
  const json alice = ClientJson("profile get --user alice --app never-seen-before");
  ASSERT_TRUE(alice.is_object());
  EXPECT_TRUE(alice.at("left_eye").is_object()) << alice;
  EXPECT_TRUE(alice.at("right_eye").is_object()) << alice;
  EXPECT_GT(alice.at("eye_separation_mm").get<double>(), 50.0) << alice;
  const json bob = ClientJson("profile get --user bob --app never-seen-before");
  EXPECT_NE(alice.at("left_eye").at("p_receiver_eye_mm"),
            bob.at("left_eye").at("p_receiver_eye_mm"));

  // The administrator: history, re-activating the first stylus result, rolling it back.
  const json history = ClientJson("history --kind pivot");
  ASSERT_TRUE(history.is_object() || history.is_array()) << history;
  const json& results = history.is_array() ? history : history.at("results");
  EXPECT_EQ(results.size(), 4u) << history;
  // Which result is active, by the history (exactly one).
  auto active_pivot = [&]() {
    const json now = ClientJson("history --kind pivot");
    long long active = 0;
    int count = 0;
    for (const auto& r : now.at("results")) {
      if (r.at("lifecycle") != "active") continue;
      active = r.at("result_id").get<long long>();
      ++count;
    }
    EXPECT_EQ(count, 1) << now;
    return active;
  };
  const long long before = active_pivot();
  ASSERT_TRUE(ids.count(before)) << before;
  const long long other = *ids.begin() != before ? *ids.begin() : *ids.rbegin();
  // Activation makes the named result active and says which one it replaced...
  const json activated = ClientJson("activate " + std::to_string(other));
  EXPECT_EQ(activated.at("active_result_id"), other) << activated;
  EXPECT_EQ(activated.at("previous_result_id"), before) << activated;
  EXPECT_EQ(active_pivot(), other);
  // ...and the rollback goes back to exactly that one.
  const json rolled_back = ClientJson("rollback --kind pivot");
  EXPECT_EQ(rolled_back.at("active_result_id"), before) << rolled_back;
  EXPECT_EQ(rolled_back.at("previous_result_id"), other) << rolled_back;
  EXPECT_EQ(active_pivot(), before);
}

TEST_F(ServiceCliTest, RefusalsExitNonZeroWithTheServersReason) {
  std::string out;
  EXPECT_NE(Client("solve --kind pivot --session no-such-session", &out), 0);
  EXPECT_NE(out.find("no-such-session"), std::string::npos) << out;
  EXPECT_NE(Client("history --user nobody", &out), 0);
  EXPECT_NE(out.find("nobody"), std::string::npos) << out;
  EXPECT_NE(Client("activate 999999", &out), 0);
  EXPECT_NE(out.find("999999"), std::string::npos) << out;
  // The server is still there for everyone else.
  Record("--kind pivot --simulate --seed 3 --session fine");
  EXPECT_EQ(Client("solve --kind pivot --session fine", &out), 0) << out;
}

// The chain as a workbench produces it: the tracker link recorded in raw form (joint readings
// and tracker reports), refused until the PHANToM is calibrated, then chained through it; a new
// PHANToM result makes the tracker stale in `colocate chain` until the old one is active again.
TEST_F(ServiceCliTest, RawTrackerLinkIsChainedThroughThePhantomAndGoesStaleWithIt) {
  sim::PhantomSimulatorOptions phantom_options;
  phantom_options.seed = 1;  // what `record --kind phantom-grid --simulate --seed 1` records
  const sim::PhantomSimulator phantom(phantom_options);
  const sim::RawLinkSimulation link = sim::SimulateRawLink(phantom, phantom_options);
  io::CsvWriter csv({"psi1_rad", "psi2_rad", "psi3_rad", "psi4_rad", "psi5_rad", "psi6_rad",
                     "tracker_x_mm", "tracker_y_mm", "tracker_z_mm", "tracker_qw", "tracker_qx",
                     "tracker_qy", "tracker_qz"});
  for (const auto& s : link.samples) {
    const Eigen::Isometry3d& X = s.X_transmitter_receiver_measured;
    const Eigen::Quaterniond q(X.linear());
    std::vector<double> row(s.psi_rad.begin(), s.psi_rad.end());
    for (const double v : {X.translation().x(), X.translation().y(), X.translation().z(), q.w(),
                           q.x(), q.y(), q.z()}) {
      row.push_back(v);
    }
    csv.AddRow(row);
  }
  csv.WriteFile(Path("RAW-LINK.csv"));
  std::string out;
  ASSERT_EQ(
      Client("record --kind tracker-link --samples " + Path("RAW-LINK.csv") + " --session raw-link",
             &out),
      0)
      << out;
  EXPECT_NE(out.find("tracker-link in raw form"), std::string::npos) << out;
  EXPECT_EQ(Client("solve --kind tracker --session raw-link", &out), 1) << out;
  EXPECT_NE(out.find("calibrate the PHANToM first (colocate solve --kind phantom)"),
            std::string::npos)
      << out;

  Record("--kind phantom-grid --simulate --seed 1 --session grids --out-model " +
         Path("MODEL.json"));
  const std::string solve_phantom =
      "solve --kind phantom --session grids --mode full --model " + Path("MODEL.json");
  const json phantom_result = ClientJson(solve_phantom);
  ASSERT_EQ(phantom_result.value("status", ""), "ok") << phantom_result;
  const long long phantom_id = phantom_result.at("result_id").get<long long>();
  const json tracker_result = ClientJson("solve --kind tracker --session raw-link");
  ASSERT_EQ(tracker_result.value("status", ""), "ok") << tracker_result;
  const long long tracker_id = tracker_result.at("result_id").get<long long>();

  auto tracker_stage = [&] {
    const json chain = ClientJson("chain");
    for (const auto& stage : chain.at("stages")) {
      if (stage.at("stage") == "tracker") return stage;
    }
    ADD_FAILURE() << "no tracker stage: " << chain;
    return json();
  };
  json tracker = tracker_stage();
  EXPECT_EQ(tracker.at("result_id"), tracker_id) << tracker;
  EXPECT_EQ(tracker.at("inputs").at("phantom"), phantom_id) << tracker;
  EXPECT_EQ(tracker.at("state"), "current") << tracker;

  // A new PHANToM calibration replaces the one the tracker was computed with.
  const json again = ClientJson(solve_phantom);
  ASSERT_EQ(again.value("status", ""), "ok") << again;
  tracker = tracker_stage();
  EXPECT_EQ(tracker.at("state"), "stale") << tracker;
  EXPECT_EQ(tracker.at("superseded_inputs"), json::array({"phantom " + std::to_string(phantom_id)}))
      << tracker;
  const json history = ClientJson("history --kind tracker");
  EXPECT_EQ(history.at("results").at(0).at("stale"), true) << history;

  ASSERT_EQ(Client("activate " + std::to_string(phantom_id), &out), 0) << out;
  EXPECT_EQ(tracker_stage().at("state"), "current");

  // Back to the new PHANToM result: stale again, until rederive re-solves the tracker from its
  // stored session with the active PHANToM, as a new result through the normal activation.
  const long long new_phantom_id = again.at("result_id").get<long long>();
  ASSERT_EQ(Client("activate " + std::to_string(new_phantom_id), &out), 0) << out;
  EXPECT_EQ(tracker_stage().at("state"), "stale");
  const json rederived = ClientJson("rederive");
  ASSERT_EQ(rederived.at("rederived").size(), 1u) << rederived;
  EXPECT_EQ(rederived.at("rederived").at(0).at("stale_result_id"), tracker_id) << rederived;
  EXPECT_EQ(rederived.at("rederived").at(0).at("lifecycle"), "active") << rederived;
  tracker = tracker_stage();
  EXPECT_EQ(tracker.at("state"), "current") << tracker;
  EXPECT_NE(tracker.at("result_id"), tracker_id) << tracker;
  EXPECT_EQ(tracker.at("inputs").at("phantom"), new_phantom_id) << tracker;
  // With the same accuracy: the second PHANToM result was solved from the same grids, so the
  // re-solved tracker must fit as the first did (ChainSolveTest shows a worse table shows).
  const json trackers = ClientJson("history --kind tracker").at("results");
  ASSERT_EQ(trackers.size(), 2u) << trackers;
  const double first_fit = trackers.at(1).at("metrics").at("fit_after_position_rms_mm");
  const double rederived_fit = trackers.at(0).at("metrics").at("fit_after_position_rms_mm");
  std::cout << "tracker fit after correction: first " << first_fit << " mm, rederived "
            << rederived_fit << " mm\n";
  EXPECT_NEAR(rederived_fit, first_fit, 0.1 * first_fit);
  EXPECT_EQ(ClientJson("rederive").at("rederived").size(), 0u);  // nothing left stale
}

// A file recorded again from a copy (another modification time, so other recorded_us) into the
// same session is the same samples: acknowledged as duplicates, exit 0 (issue 15).
TEST_F(ServiceCliTest, RecordingACopiedFileAgainIsAResumeNotAConflict) {
  std::string out;
  ASSERT_EQ(Run("workbench simulate --seed 2 --readings 1 --out wb", &out), 0) << out;
  Record("--kind pivot --samples " + Path("wb/PIVOT.csv") + " --session copied");
  ASSERT_EQ(std::system(("cp '" + Path("wb/PIVOT.csv") + "' '" + Path("COPY.csv") +
                         "' && touch -d '2020-01-01 00:00' '" + Path("COPY.csv") + "'")
                            .c_str()),
            0);
  ASSERT_EQ(Client("record --kind pivot --samples " + Path("COPY.csv") + " --session copied", &out),
            0)
      << out;
  EXPECT_NE(out.find("40 durable (0 newly stored, 40 already stored), 0 rejected"),
            std::string::npos)
      << out;
}

// Both programs say which version they are (the project's), and exit 0.
TEST(VersionTest, BothProgramsPrintTheProjectVersion) {
  for (const std::string program : {COLOCATE_BINARY, COLOCATE_SERVER_BINARY}) {
    FILE* pipe = popen(("'" + program + "' --version 2>&1").c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    char buffer[256] = {};
    const std::string line = std::fgets(buffer, sizeof buffer, pipe) ? buffer : "";
    const int status = pclose(pipe);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << program;
    const std::string name = program.substr(program.rfind('/') + 1);
    EXPECT_EQ(line, name + " " + COLOCATE_VERSION + "\n") << program;
  }
}

// The server's domain range is the clients': 232 is a usage error, not a failed start.
TEST(ServerUsageTest, ADomainWhosePortsDoNotFitIsAUsageError) {
  FILE* pipe =
      popen(("'" COLOCATE_SERVER_BINARY "' --db /nonexistent/x.db --domain 232 2>&1"), "r");
  ASSERT_NE(pipe, nullptr);
  std::string text;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe)) text += buffer;
  const int status = pclose(pipe);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << text;
  EXPECT_NE(text.find("--domain must be 0..231"), std::string::npos) << text;
}

TEST_F(ServiceCliTest, NoServerOnTheDomainIsAClearError) {
  std::string out;
  const int other = (domain_ + 101) % 200 + 1;
  EXPECT_NE(Run("history --domain " + std::to_string(other) + " --partition " + partition_ +
                    " --timeout-s 1",
                &out),
            0);
  EXPECT_NE(out.find("no Colocate server answered on domain " + std::to_string(other)),
            std::string::npos)
      << out;
}

}  // namespace
}  // namespace colocate

namespace colocate {
namespace {

// Exit codes of a solve: 0 active, 3 stored only as a candidate (the reason printed), 1 with
// --require-active, the candidate still stored.
TEST_F(ServiceCliTest, ACandidateExitsThreeWithItsReason) {
  Record("--kind phantom-grid --simulate --seed 1 --session grids --out-model " +
         Path("MODEL.json"));
  const std::string offsets =
      "solve --kind phantom --session grids --mode offsets --model " + Path("MODEL.json");
  std::string out;
  EXPECT_EQ(Client(offsets, &out), 3) << out;
  EXPECT_NE(out.find("was kept as a candidate: heldout_rms_mm"), std::string::npos) << out;
  EXPECT_EQ(Client(offsets + " --require-active", &out), 1) << out;
  EXPECT_EQ(Client("solve --kind phantom --session grids --mode full --model " + Path("MODEL.json"),
                   &out),
            0)
      << out;
}

}  // namespace
}  // namespace colocate
