// `colocate acquire --kind phantom-grid` with the simulated user following the guidance live:
// this test reads acquire's JSON events and moves the simulated arm (over loopback TCP) to the
// point each one names. Then a cut stream and its resumption (the journal), and the chain on
// from the acquired PHANToM: the screen and the world frame acquired from the arm too.
#include <Eigen/Geometry>
#include <cstdio>
#include <map>
#include <optional>
#include <random>

#include "calib/geometry/error_metrics.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/sim/phantom/joint_stream_sim.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"
#include "clients/sim/workbench/raw_stage_sim.hpp"
#include "idl/estimates/phantom_estimates.hpp"
#include "tests/e2e/acquire_arm_support.hpp"

namespace colocate {
namespace {

using namespace testing_arm;  // NOLINT

class AcquireGridCliTest : public AcquireArmCliTest {
 protected:
  void SetUp() override {
    AcquireArmCliTest::SetUp();
    sim::PhantomSimulatorOptions options;
    options.seed = 1;
    phantom_ = std::make_unique<sim::PhantomSimulator>(options);
    io::CsvWriter grids({"grid", "qx_mm", "qy_mm", "qz_mm"});
    for (const auto& s : data().samples) {
      grids.AddRow({static_cast<double>(s.grid), s.p_grid.x(), s.p_grid.y(), s.p_grid.z()});
    }
    grids.WriteFile(Path("GRIDS.csv"));
    Write("MODEL.json", estimates::PhantomModelToJson(data().model).dump());
  }
  const sim::SimulatedPhantomData& data() const { return phantom_->data(); }

  struct Run {
    int code = -1;
    std::string out;
    std::vector<json> events;
  };
  // Runs `acquire --kind phantom-grid ARGUMENTS --phantom tcp:...` and, as the user, moves the
  // arm to every point a guidance event names and holds it there: the first touch of a point is
  // the simulator's own sample of it (its placement error included), a later one another reach
  // with the stylus turned otherwise. With stop_after > 0 the arm's stream closes after that
  // many samples. With wrong_at > 0 the user first touches another grid point after that many
  // samples, and the right one once acquire refuses it.
  Run Guided(const std::string& arguments, std::size_t stop_after = 0, std::size_t wrong_at = 0) {
    calib::JointAngles current = data().samples[0].psi_rad, target = current;
    auto arm = std::make_unique<sim::DrivenArmStream>(
        [&](std::uint64_t frame) {
          sim::ArmSample a;
          a.psi_rad = target;
          const std::uint64_t in = frame % (kHold + kMove);
          if (in < kMove) {
            const double t = static_cast<double>(in + 1) / (kMove + 1);
            for (std::size_t j = 0; j < 6; ++j) {
              a.psi_rad[j] = current[j] + t * (target[j] - current[j]);
            }
          }
          return a;
        },
        sim::ArmStreamOptions{});
    LiveClient acquire(
        Command("acquire --kind phantom-grid --auto --json --still-s 0.1 --grid " +
                Path("GRIDS.csv") + " --model " + Path("MODEL.json") + " " + arguments +
                " --phantom tcp:127.0.0.1:" + std::to_string(arm->port())),
        Path("acquire.err"));
    std::size_t samples = 0;
    int guided = 0;
    std::optional<calib::JointAngles> right;  // where the user should have gone
    const auto move_to = [&](const calib::JointAngles& psi) {
      current = target;
      target = psi;
      for (std::uint64_t f = 0; f < kHold + kMove; ++f) arm->Send(k_++);
    };
    while (auto e = acquire.Next()) {
      const std::string name = e->value("event", "");
      if (name == "sample" && ++samples == stop_after) break;
      if (name == "refused" && right) {
        move_to(*right);
        right.reset();
        continue;
      }
      if (name != "guidance" || e->value("message", "") == "requirement met") continue;
      const int point = e->value("next_point", -1), grid = e->value("next_grid", 0);
      const auto q = (*e)["next_q_mm"].get<std::array<double, 3>>();
      const Eigen::Vector3d p_grid(q[0], q[1], q[2]);
      calib::JointAngles psi{};
      bool found = false;
      for (const auto& s : data().samples) {
        if (!touches_[point] && s.grid == grid && (s.p_grid - p_grid).norm() < 1e-6) {
          psi = s.psi_rad, found = true;
        }
      }
      const Eigen::Isometry3d& X = data().true_grid_poses.at(grid);
      std::normal_distribution<double> noise(0.0, 0.3);
      for (int attempt = 0; attempt < 20 && !found; ++attempt) {
        const Eigen::Vector3d p =
            X * p_grid + Eigen::Vector3d(noise(rng_), noise(rng_), noise(rng_));
        if (const auto reached = phantom_->Reach(p, X.linear().col(2), rng_)) {
          psi = phantom_->DeviceReadings(*reached), found = true;
        }
      }
      EXPECT_TRUE(found) << "cannot reach point " << point;
      ++touches_[point];
      if (wrong_at > 0 && samples == wrong_at) {
        // The simulator's touch of the next point in its list instead (127 mm or more away).
        std::size_t i = 0;
        while ((data().samples[i].p_grid - p_grid).norm() > 1e-6 || data().samples[i].grid != grid)
          ++i;
        right = psi;
        psi = data().samples[(i + 1) % data().samples.size()].psi_rad;
        wrong_at = 0;
      }
      move_to(psi);
      if (++guided > 400) break;
    }
    arm.reset();  // the stream closes
    Run run;
    run.code = acquire.Wait();
    run.out = acquire.output() + Read("acquire.err");
    run.events = Events(acquire.output());
    return run;
  }

  double TruthRms(const json& solved) const {
    const json result = ClientJson("result get " + std::to_string(solved.value("result_id", 0)));
    const calib::PhantomModel model =
        estimates::ParsePhantomModel(estimates::Json::parse(result["estimate"].dump()), "estimate");
    return calib::ComputeErrorMetrics(phantom_->TruthDistances(model.table, 200, 7)).rms_mm;
  }

  std::unique_ptr<sim::PhantomSimulator> phantom_;
  std::map<int, int> touches_;
  std::mt19937 rng_{5};
  std::uint64_t k_ = 0;
};

std::vector<double> Conditions(const std::vector<json>& samples) {
  std::vector<double> out;
  for (const auto& e : samples) {
    if (!e["condition_number"].is_null()) out.push_back(e["condition_number"].get<double>());
  }
  return out;
}

// Every point touched and the condition number below the gate: the stage ends by itself, before
// --max-samples (3 x the points), solved, active and accurate against the simulator's truth.
// The gate is 120 here, not the paper's 100: this scene (the simulator's bench tilted 40
// degrees against axis 1) keeps d0 and d1 close to one direction, the weakest, at about 115
// however often the points are touched again (with 100 the stage runs to --max-samples and
// still solves).
TEST_F(AcquireGridCliTest, FollowingTheGuidanceIsSolvedActiveAndAccurate) {
  const Run run = Guided("--session grid --max-condition 120", 0, 30);
  ASSERT_EQ(run.code, 0) << run.out;
  const auto samples = OfType(run.events, "sample");
  const auto solved = OfType(run.events, "solved");
  ASSERT_EQ(solved.size(), 1u);
  EXPECT_EQ(solved[0].value("lifecycle", ""), "active") << solved[0].dump();
  const json& last = samples.back();
  EXPECT_EQ(last.value("remaining", -1), 0) << last.dump();
  EXPECT_EQ(touches_.size(), data().samples.size());
  EXPECT_LT(samples.size(), 3 * data().samples.size());
  const std::vector<double> conditions = Conditions(samples);
  ASSERT_FALSE(conditions.empty());
  EXPECT_LT(conditions.back(), 120.0) << last.dump();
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

// With the paper's gate of 100, which this scene never reaches, the stage does not end by
// itself: it runs to --max-samples (3 x the points by default), still proposing the re-touch
// that lowers the number most, and then solves (active: the server's refusal is at 200).
TEST_F(AcquireGridCliTest, AGateNeverReachedRunsToMaxSamplesAndStillSolves) {
  const Run run = Guided("--session grid100");
  ASSERT_EQ(run.code, 0) << run.out;
  const auto samples = OfType(run.events, "sample");
  EXPECT_EQ(samples.size(), 3 * data().samples.size());
  const std::vector<double> conditions = Conditions(samples);
  ASSERT_FALSE(conditions.empty());
  EXPECT_GT(conditions.back(), 100.0);
  const auto solved = OfType(run.events, "solved");
  ASSERT_EQ(solved.size(), 1u) << run.out;
  EXPECT_EQ(solved[0].value("lifecycle", ""), "active") << solved[0].dump();
  std::printf("gate 100: %zu samples, condition number %.0f at the end\n", samples.size(),
              conditions.back());
}

// The arm's stream closes after 20 samples: they are kept (exit 1, "run the same command
// again"); the rerun with the same --journal resumes numbering at 20 with the guidance knowing
// the 20 points touched (it never names one of them again before the others), and ends active.
// Then the chain on from the acquired PHANToM: the screen's markers and the world frame,
// acquired from the arm as well.
TEST_F(AcquireGridCliTest, ACutStreamResumesWithItsJournalAndTheChainGoesOn) {
  const std::string arguments =
      "--session grid --max-condition 120 --device-timeout-s 1 --journal " + Path("JOURNAL.csv");
  const Run cut = Guided(arguments, 20);
  EXPECT_EQ(cut.code, 1) << cut.out;
  EXPECT_NE(cut.out.find("run the same command again to resume"), std::string::npos) << cut.out;
  const auto first = OfType(cut.events, "sample");
  ASSERT_EQ(first.size(), 20u) << cut.out;
  std::map<int, int> before = touches_;
  const Run rest = Guided(arguments);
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
