// `colocate acquire --kind phantom-grid` with the simulated user following the guidance live:
// this test reads acquire's JSON events and moves the simulated arm (over loopback TCP) to the
// point each one names. Then a cut stream and its resumption (the journal), and the chain on
// from the acquired PHANToM: the screen and the world frame acquired from the arm too.
#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <map>
#include <optional>
#include <random>

#include "calib/geometry/error_metrics.hpp"
#include "calib/phantom/acceptance.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/sim/phantom/joint_stream_sim.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"
#include "clients/sim/workbench/raw_stage_sim.hpp"
#include "idl/estimates/phantom_estimates.hpp"
#include "tests/e2e/acquire_arm_support.hpp"

namespace colocate {
namespace {

using namespace testing_arm;  // NOLINT

// What the second-grid test checks of one guided run with the default gate: the guidance
// moved the user to grid 2 with grid 1 complete and above the gate (naming the weakest
// direction), the stage ended by itself below 100 before --max-samples, solved and active.
struct GridGuidedRunCheck {
  double one_grid = 0.0, two_grids = 0.0, rms_mm = 0.0;
  std::size_t samples = 0;
  int grid1_points = 0;
};

class AcquireGridCliTest : public AcquireArmCliTest {
 protected:
  void SetUp() override {
    AcquireArmCliTest::SetUp();
    sim::PhantomSimulatorOptions options;
    options.seed = 1;
    Scene(options);
  }
  // The simulated workbench and its files: GRIDS.csv (both grids), MODEL.json.
  void Scene(const sim::PhantomSimulatorOptions& options) {
    phantom_ = std::make_unique<sim::PhantomSimulator>(options);
    user_ = std::make_unique<GuidedGridUser>(*phantom_);
    io::CsvWriter grids({"grid", "qx_mm", "qy_mm", "qz_mm"});
    for (const auto& s : data().samples) {
      grids.AddRow({static_cast<double>(s.grid), s.p_grid.x(), s.p_grid.y(), s.p_grid.z()});
    }
    grids.WriteFile(Path("GRIDS.csv"));
    Write("MODEL.json", estimates::PhantomModelToJson(data().model).dump());
  }
  const sim::SimulatedPhantomData& data() const { return phantom_->data(); }

  // Runs `acquire --kind phantom-grid ARGUMENTS` with the simulated user following its guidance
  // (GuidedGridUser: stop_after, wrong_at).
  GuidedGridRun Guided(const std::string& arguments, std::size_t stop_after = 0,
                       std::size_t wrong_at = 0) {
    return user_->Run(
        Command("acquire --kind phantom-grid --auto --json --still-s 0.1 --grid " +
                Path("GRIDS.csv") + " --model " + Path("MODEL.json") + " " + arguments),
        Path("acquire.err"), stop_after, wrong_at);
  }
  const std::map<int, int>& touches() const { return user_->touches(); }

  double TruthRms(const json& solved) const {
    const json result = ClientJson("result get " + std::to_string(solved.value("result_id", 0)));
    const calib::PhantomModel model =
        estimates::ParsePhantomModel(estimates::Json::parse(result["estimate"].dump()), "estimate");
    return calib::ComputeErrorMetrics(phantom_->TruthDistances(model.table, 200, 7)).rms_mm;
  }

  GridGuidedRunCheck CheckSecondGrid(const GuidedGridRun& run) const;

  std::unique_ptr<sim::PhantomSimulator> phantom_;
  std::unique_ptr<GuidedGridUser> user_;
};

std::vector<double> Conditions(const std::vector<json>& samples) {
  std::vector<double> out;
  for (const auto& e : samples) {
    if (!e["condition_number"].is_null()) out.push_back(e["condition_number"].get<double>());
  }
  return out;
}

GridGuidedRunCheck AcquireGridCliTest::CheckSecondGrid(const GuidedGridRun& run) const {
  GridGuidedRunCheck check;
  EXPECT_EQ(run.code, 0) << run.out;
  int grid1 = 0;
  for (const auto& s : data().samples) grid1 += s.grid == 1 ? 1 : 0;
  check.grid1_points = grid1;
  // The guidance that sends the user to grid 2: right after grid 1's last point, with grid 1's
  // own condition number above the gate and its weakest direction named.
  const auto guidance = OfType(run.events, "guidance");
  const auto move = std::find_if(guidance.begin(), guidance.end(), [](const json& g) {
    return g["move_to_grid"].is_number() && g["move_to_grid"].get<int>() == 2;
  });
  EXPECT_NE(move, guidance.end()) << "the guidance never sent the user to grid 2:\n" << run.out;
  if (move != guidance.end()) {
    EXPECT_EQ(move->value("touched", -1), grid1) << move->dump();
    EXPECT_EQ(move->value("next_grid", -1), 2) << move->dump();
    const std::string message = move->value("message", "");
    EXPECT_NE(message.find("grid 1 alone cannot reach the gate of 100"), std::string::npos)
        << message;
    EXPECT_NE(message.find("Move to grid 2"), std::string::npos) << message;
    EXPECT_NE(message.find("weakest direction"), std::string::npos) << message;
    std::printf("guidance: %s\n", message.c_str());
    check.one_grid = move->value("one_grid_condition", 0.0);
  }
  EXPECT_GT(check.one_grid, 100.0);
  const auto samples = OfType(run.events, "sample");
  check.samples = samples.size();
  EXPECT_LT(samples.size(), 3 * data().samples.size()) << "ended by itself, before --max-samples";
  if (!samples.empty()) {
    const json& last = samples.back();
    EXPECT_EQ(last.value("remaining", -1), 0) << last.dump();
    check.two_grids =
        last["gate_condition_number"].is_number() ? last.value("gate_condition_number", 0.0) : 1e9;
    EXPECT_EQ(last.value("one_grid_condition", 0.0), check.one_grid) << last.dump();
  }
  EXPECT_LT(check.two_grids, 100.0);
  const auto solved = OfType(run.events, "solved");
  EXPECT_EQ(solved.size(), 1u) << run.out;
  if (!solved.empty()) {
    EXPECT_EQ(solved[0].value("lifecycle", ""), "active") << solved[0].dump();
    check.rms_mm = TruthRms(solved[0]);
    EXPECT_LT(check.rms_mm, 1.0);
  }
  return check;
}

// Every point touched and the requirement met (the default options: the activation gate's
// limits): the stage ends by itself, before --max-samples (3 x the points), solved, active and
// accurate against the simulator's truth; a wrong point touched is refused. (With the paper's
// 100 this scene, the default bench, runs to --max-samples: the test below.)
TEST_F(AcquireGridCliTest, FollowingTheGuidanceIsSolvedActiveAndAccurate) {
  const GuidedGridRun run = Guided("--session grid", 0, 30);
  ASSERT_EQ(run.code, 0) << run.out;
  const auto samples = OfType(run.events, "sample");
  const auto solved = OfType(run.events, "solved");
  ASSERT_EQ(solved.size(), 1u);
  EXPECT_EQ(solved[0].value("lifecycle", ""), "active") << solved[0].dump();
  const json& last = samples.back();
  EXPECT_EQ(last.value("remaining", -1), 0) << last.dump();
  EXPECT_EQ(touches().size(), data().samples.size());
  EXPECT_LT(samples.size(), 3 * data().samples.size());
  const std::vector<double> conditions = Conditions(samples);
  ASSERT_FALSE(conditions.empty());
  EXPECT_LE(last.value("gate_condition_number", 1e9), last.value("max_condition", 0.0))
      << last.dump();
  EXPECT_LT(conditions.back(), conditions.front() / 2) << "the guidance lowered it";
  EXPECT_FALSE(last["weakest"].empty()) << last.dump();
  // The wrong point touched after 30 samples was refused, naming the point asked for.
  const auto refused = OfType(run.events, "refused");
  ASSERT_EQ(refused.size(), 1u) << run.out;
  EXPECT_NE(refused[0].value("reason", "").find("mm from grid point"), std::string::npos)
      << refused[0].dump();
  const double rms = TruthRms(solved[0]);
  std::printf(
      "phantom-grid guided: %zu samples for %zu points, condition number %.0f -> %.0f, tip error "
      "%.2f mm RMS (nominal %.1f mm)\n",
      samples.size(), data().samples.size(), conditions.front(), conditions.back(), rms,
      calib::ComputeErrorMetrics(phantom_->TruthDistances(data().model.table, 200, 7)).rms_mm);
  EXPECT_LT(rms, 1.0);
}

// With an explicit gate of 100 (the paper's rule of thumb), which this scene (the default bench)
// never reaches even with both grids, the stage does not end by itself: the guidance still moves
// the user to grid 2 once grid 1 is done (grid 1 alone is above the gate), then it runs to
// --max-samples (3 x the points by default), proposing the re-touch that lowers the number most,
// and then solves (active: the server's refusal is at 200).
TEST_F(AcquireGridCliTest, AGateNeverReachedRunsToMaxSamplesAndStillSolves) {
  const GuidedGridRun run = Guided("--session grid100 --max-condition 100");
  ASSERT_EQ(run.code, 0) << run.out;
  const auto samples = OfType(run.events, "sample");
  EXPECT_EQ(samples.size(), 3 * data().samples.size());
  const std::vector<double> conditions = Conditions(samples);
  ASSERT_FALSE(conditions.empty());
  EXPECT_GT(conditions.back(), 100.0);
  const json& last = samples.back();
  ASSERT_TRUE(last["one_grid_condition"].is_number()) << last.dump();
  EXPECT_GT(last.value("one_grid_condition", 0.0), 150.0) << "the paper: above 150";
  const auto solved = OfType(run.events, "solved");
  ASSERT_EQ(solved.size(), 1u) << run.out;
  EXPECT_EQ(solved[0].value("lifecycle", ""), "active") << solved[0].dump();
  std::printf(
      "gate 100, default bench: condition number %.0f with grid 1 alone, %.0f with both grids "
      "after %zu samples\n",
      last.value("one_grid_condition", 0.0), conditions.back(), samples.size());
}

// A grid file with one grid only (--grid-id 1): once every point is touched and the condition
// number is still above the gate, the guidance asks for a second grid nearly perpendicular to
// the bench, naming the weakest direction, and goes on with re-touches meanwhile; at
// --max-samples it solves, and the server keeps the result as a candidate (exit 3: its
// condition number is above the acceptance limit of 200), saying the same.
TEST_F(AcquireGridCliTest, OneGridAloneAsksForASecondGrid) {
  int grid1 = 0;
  for (const auto& s : data().samples) grid1 += s.grid == 1 ? 1 : 0;
  const GuidedGridRun run =
      Guided("--session one --grid-id 1 --max-samples " + std::to_string(grid1 + 2));
  EXPECT_EQ(run.code, 3) << run.out;
  const auto solved = OfType(run.events, "solved");
  ASSERT_EQ(solved.size(), 1u) << run.out;
  EXPECT_EQ(solved[0].value("lifecycle", ""), "candidate") << solved[0].dump();
  EXPECT_NE(solved[0].value("lifecycle_reason", "").find("second grid"), std::string::npos)
      << solved[0].dump();
  const auto guidance = OfType(run.events, "guidance");
  const auto ask = std::find_if(guidance.begin(), guidance.end(),
                                [](const json& g) { return g.value("needs_second_grid", false); });
  ASSERT_NE(ask, guidance.end()) << run.out;
  EXPECT_EQ(ask->value("touched", -1), grid1) << ask->dump();
  const std::string message = ask->value("message", "");
  EXPECT_NE(message.find("Place a second grid nearly perpendicular to the bench"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("weakest direction"), std::string::npos) << message;
  EXPECT_EQ(OfType(run.events, "sample").size(), static_cast<std::size_t>(grid1 + 2));
  std::printf("one grid only: %s\n", message.c_str());
}

// The paper's remedy (section 6), guided: with the paper's gate of 100, the bench grid alone
// (every point touched) stays above it, the guidance says so, names the weakest direction and
// sends the user to the second grid, nearly perpendicular to the bench; with both grids the
// stage ends by itself below 100, before --max-samples, solved, active and accurate against the
// simulator's truth (its own forward model). The scene is NearBenchScene: with the default bench
// both grids stay above 100 (the test above).
TEST_F(AcquireGridCliTest, TheBenchGridAloneFallsShortAndTheSecondGridReachesTheGate) {
  Scene(NearBenchScene(1));
  const GridGuidedRunCheck check = CheckSecondGrid(Guided("--session near --max-condition 100"));
  std::printf(
      "phantom-grid, gate 100: condition number %.0f with grid 1 alone (%d points), %.0f with "
      "both grids; %zu samples for %zu points; tip error %.2f mm RMS against the truth\n",
      check.one_grid, check.grid1_points, check.two_grids, check.samples, data().samples.size(),
      check.rms_mm);
}

// What one guided run with the default options ended on: the samples, the predicted tip sigma
// and the gated condition number of its last sample event, the solved result's tip sigma and its
// tip error against the simulator's truth (its own forward model, 200 poses).
struct EndedOn {
  std::size_t samples = 0;
  double predicted_tip_mm = 0.0, gate_condition = 0.0, solved_tip_mm = 0.0, truth_rms_mm = 0.0;
};

// The requirement is the activation gate's, judged before the solve: on the default bench with
// the default options (condition number at most 200, the predicted tip sigma at most 0.8 of
// 1 mm) the stage ends by itself once every point of both grids is touched, well before
// --max-samples (the old stop on a condition number of 100 ran to 171 samples), the result is
// active, its solved tip sigma is what was predicted (within 30%), and its tip error against the
// simulator's truth is what that sigma says (below 3 x the predicted sigma-RMS).
TEST_F(AcquireGridCliTest, TheDefaultBenchEndsByItselfOnThePredictedTipSigma) {
  const GuidedGridRun run = Guided("--session sigma");
  ASSERT_EQ(run.code, 0) << run.out;
  const auto samples = OfType(run.events, "sample");
  ASSERT_FALSE(samples.empty()) << run.out;
  const json& last = samples.back();
  EndedOn ended;
  ended.samples = samples.size();
  EXPECT_EQ(last.value("remaining", -1), 0) << last.dump();
  EXPECT_LT(ended.samples, 3 * data().samples.size()) << "ended by itself, before --max-samples";
  ASSERT_TRUE(last["predicted_tip_stddev_mm"].is_number()) << last.dump();
  ended.predicted_tip_mm = last.value("predicted_tip_stddev_mm", 0.0);
  ended.gate_condition = last.value("gate_condition_number", 0.0);
  EXPECT_LE(ended.predicted_tip_mm, 0.8 * calib::PhantomAcceptanceOptions{}.max_tip_std_dev_mm);
  EXPECT_LE(ended.gate_condition, calib::PhantomAcceptanceOptions{}.condition_limit);
  EXPECT_EQ(last.value("max_condition", 0.0), calib::PhantomAcceptanceOptions{}.condition_limit);
  const auto guidance = OfType(run.events, "guidance");
  ASSERT_FALSE(guidance.empty());
  EXPECT_EQ(guidance.back().value("message", ""), "requirement met") << guidance.back().dump();
  EXPECT_NE(run.out.find("predicted tip sigma"), std::string::npos) << "the progress line says it";
  const auto solved = OfType(run.events, "solved");
  ASSERT_EQ(solved.size(), 1u) << run.out;
  EXPECT_EQ(solved[0].value("lifecycle", ""), "active") << solved[0].dump();
  ended.solved_tip_mm = solved[0]["metrics"].value("tip_std_dev_mm", 0.0);
  EXPECT_NEAR(ended.solved_tip_mm, ended.predicted_tip_mm, 0.3 * ended.predicted_tip_mm)
      << solved[0].dump();
  ended.truth_rms_mm = TruthRms(solved[0]);
  EXPECT_LT(ended.truth_rms_mm, 3.0 * ended.predicted_tip_mm);
  std::printf(
      "default bench, default options: ended by itself after %zu samples (%zu points; the old "
      "stop on a condition number of 100 ran to --max-samples, %zu); condition number %.0f as the "
      "server fits it; predicted tip sigma %.2f mm, solved %.2f mm; tip error %.2f mm RMS against "
      "the truth\n",
      ended.samples, data().samples.size(), 3 * data().samples.size(), ended.gate_condition,
      ended.predicted_tip_mm, ended.solved_tip_mm, ended.truth_rms_mm);
}

// The tip sigma is a requirement of its own: with --max-tip-stddev-mm 0.4 (the stage ends at 0.32
// mm) every point touched once is not enough, the guidance asks for re-touches, saying the
// predicted tip sigma is above its gate, and the stage ends by itself once the prediction meets
// it, before --max-samples; the server's solved sigma is below the 0.4 mm asked for.
TEST_F(AcquireGridCliTest, ATighterTipSigmaTakesMoreSamplesUntilThePredictionMeetsIt) {
  const GuidedGridRun run = Guided("--session tight --max-tip-stddev-mm 0.4");
  ASSERT_EQ(run.code, 0) << run.out;
  const auto samples = OfType(run.events, "sample");
  ASSERT_FALSE(samples.empty()) << run.out;
  const json& last = samples.back();
  EXPECT_GT(samples.size(), data().samples.size()) << "every point once was not enough";
  EXPECT_LT(samples.size(), 3 * data().samples.size()) << "ended by itself, before --max-samples";
  EXPECT_NEAR(last.value("tip_stddev_gate_mm", 0.0), 0.32, 1e-12) << last.dump();
  EXPECT_LE(last.value("predicted_tip_stddev_mm", 1e9), last.value("tip_stddev_gate_mm", 0.0))
      << last.dump();
  const auto guidance = OfType(run.events, "guidance");
  EXPECT_TRUE(std::any_of(guidance.begin(), guidance.end(), [](const json& g) {
    return g.value("message", "").find("the predicted tip sigma is above its gate") !=
           std::string::npos;
  })) << run.out;
  const auto solved = OfType(run.events, "solved");
  ASSERT_EQ(solved.size(), 1u) << run.out;
  const double solved_tip = solved[0]["metrics"].value("tip_std_dev_mm", 0.0);
  EXPECT_LT(solved_tip, 0.4) << solved[0].dump();
  std::printf(
      "--max-tip-stddev-mm 0.4: %zu samples for %zu points; predicted %.3f mm, solved %.3f mm\n",
      samples.size(), data().samples.size(), last.value("predicted_tip_stddev_mm", 0.0),
      solved_tip);
}

// The arm's stream closes after 20 samples: they are kept (exit 1, "run the same command
// again"); the rerun with the same --journal resumes numbering at 20 with the guidance knowing
// the 20 points touched (it never names one of them again before the others), and ends active.
// Then the chain on from the acquired PHANToM: the screen's markers and the world frame,
// acquired from the arm as well.
TEST_F(AcquireGridCliTest, ACutStreamResumesWithItsJournalAndTheChainGoesOn) {
  const std::string arguments =
      "--session grid --device-timeout-s 1 --journal " + Path("JOURNAL.csv");
  const GuidedGridRun cut = Guided(arguments, 20);
  EXPECT_EQ(cut.code, 1) << cut.out;
  EXPECT_NE(cut.out.find("run the same command again to resume"), std::string::npos) << cut.out;
  const auto first = OfType(cut.events, "sample");
  ASSERT_EQ(first.size(), 20u) << cut.out;
  std::map<int, int> before = touches();
  const GuidedGridRun rest = Guided(arguments);
  ASSERT_EQ(rest.code, 0) << rest.out;
  EXPECT_EQ(OfType(rest.events, "start")[0].value("resumed_from_seq", -1), 20);
  const auto guidance = OfType(rest.events, "guidance");
  ASSERT_FALSE(guidance.empty());
  EXPECT_EQ(guidance[0].value("touched", -1), 20) << guidance[0].dump();
  const auto samples = OfType(rest.events, "sample");
  ASSERT_FALSE(samples.empty());
  EXPECT_EQ(samples[0].value("seq", -1), 20);
  const std::size_t points = data().samples.size();
  for (std::size_t i = 0; i + 20 < points && i < samples.size(); ++i) {
    EXPECT_EQ(before.count(samples[i].value("point", -1)), 0u)
        << "a point touched before the cut named again: " << samples[i].dump();
  }
  const auto solved = OfType(rest.events, "solved");
  ASSERT_EQ(solved.size(), 1u) << rest.out;
  EXPECT_EQ(solved[0].value("lifecycle", ""), "active") << solved[0].dump();
  EXPECT_LT(TruthRms(solved[0]), 1.0);

  // The screen from the acquired PHANToM, then the world frame from both.
  sim::RawWorkbenchTruth truth;
  truth.X_phantom_screen = sim::BenchScreenPose(sim::PhantomSimulatorOptions{});
  const auto touches = sim::SimulateRawScreen(*phantom_, truth);
  std::vector<calib::JointAngles> poses;
  for (const auto& t : touches) poses.push_back(t.psi_rad);
  std::string out;
  {
    auto stream = sim::SimulatedArmStream::ListenLoopback(HoldEach(poses), {});
    // The markers are the simulation's 4 x 3 over 600 x 400 mm: given as a file of sx_mm,sy_mm.
    io::CsvWriter markers({"sx_mm", "sy_mm"});
    for (const auto& t : touches) markers.AddRow({t.p_screen_mm.x(), t.p_screen_mm.y()});
    markers.WriteFile(Path("MARKERS.csv"));
    ASSERT_EQ(Client("acquire --kind screen --session screen --auto --json --still-s 0.1 "
                     "--markers " +
                         Path("MARKERS.csv") +
                         " --phantom tcp:127.0.0.1:" + std::to_string(stream->port()),
                     &out),
              0)
        << out;
    EXPECT_EQ(OfType(Events(out), "solved")[0].value("lifecycle", ""), "active") << out;
  }
  sim::RawWorldSimOptions world_options;
  world_options.X_screen_world.translation() = Eigen::Vector3d(-60.0, 25.0, 0.0);
  const sim::RawWorldTouches world = sim::SimulateRawWorld(*phantom_, truth, world_options);
  auto stream = sim::SimulatedArmStream::ListenLoopback(
      HoldEach({world.psi_origin_rad, world.psi_x_rad, world.psi_y_rad}), {});
  ASSERT_EQ(Client("acquire --kind world --session world --app lab --auto --json --still-s 0.1 "
                   "--phantom tcp:127.0.0.1:" +
                       std::to_string(stream->port()),
                   &out),
            0)
      << out;
  const auto solved_world = OfType(Events(out), "solved");
  ASSERT_EQ(solved_world.size(), 1u) << out;
  EXPECT_EQ(solved_world[0].value("lifecycle", ""), "active") << out;
  const json result =
      ClientJson("result get " + std::to_string(solved_world[0].value("result_id", 0)));
  const Eigen::Isometry3d X = Matrix(result["estimate"]["matrix_parent_local"]);
  const double origin_error = (X.translation() - world_options.X_screen_world.translation()).norm();
  std::printf("chain from the acquired PHANToM: world origin %.2f mm from the truth\n",
              origin_error);
  EXPECT_LT(origin_error, 2.0);
}

}  // namespace
}  // namespace colocate
