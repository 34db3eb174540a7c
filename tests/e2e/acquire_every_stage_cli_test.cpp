// The issue's acceptance test: the calibration chain driven through `colocate acquire` and the
// real device code paths (the simulated Fastrak on a pseudo-terminal, the simulated arm over
// loopback TCP): screen, tracker-link, pivot, the eye alignments of both eyes, an application's
// world frame; then the user's profile and the colocation error of fresh readings against the
// simulator's truth, within the predicted colocation error the profile carries. The PHANToM's
// two grids are acquired too, the simulated user following acquire's live guidance
// (testing_arm::GuidedGridUser, as tests/e2e/acquire_grid_cli_test.cpp). The projector (no
// device here) is recorded from a file.
#include <Eigen/Geometry>
#include <cstdio>
#include <random>
#include <sstream>
#include <thread>

#include "calib/geometry/error_metrics.hpp"
#include "calib/visual/colocation.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/sim/tracker/raw_link_sim.hpp"
#include "clients/sim/workbench/eye_holds_sim.hpp"
#include "clients/sim/workbench/raw_stage_sim.hpp"
#include "idl/estimates/phantom_estimates.hpp"
#include "tests/e2e/acquire_arm_support.hpp"
#include "tests/e2e/service_cli_fixture.hpp"

namespace colocate {
namespace {

using nlohmann::json;

std::vector<double> PoseCells(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  return {
      X.translation().x(), X.translation().y(), X.translation().z(), q.w(), q.x(), q.y(), q.z()};
}
const std::vector<std::string> kJoints = {"psi1_rad", "psi2_rad", "psi3_rad",
                                          "psi4_rad", "psi5_rad", "psi6_rad"};
std::vector<std::string> PoseHeader(const std::string& prefix) {
  std::vector<std::string> out;
  for (const char* s : {"x_mm", "y_mm", "z_mm", "qw", "qx", "qy", "qz"}) out.push_back(prefix + s);
  return out;
}

json Solved(const std::string& out) {
  json last;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] != '{') continue;
    const json e = json::parse(line);
    if (e.value("event", "") == "solved") last = e;
  }
  return last;
}

class AcquireEveryStageCliTest : public testing_arm::AcquireArmCliTest {};

TEST_F(AcquireEveryStageCliTest, TheChainFromTheDevicesMeetsItsPredictedColocationError) {
  sim::PhantomSimulatorOptions phantom_options;
  phantom_options.seed = 1;
  const sim::PhantomSimulator phantom(phantom_options);
  sim::RawLinkSimOptions link_options;
  link_options.distortion.far_position_mm = 5.0;
  link_options.distortion.far_orientation_rad = calib::DegToRad(0.5);
  link_options.samples = 300;
  const sim::RawLinkSimulation link = sim::SimulateRawLink(phantom, phantom_options, link_options);
  sim::RawWorkbenchTruth truth;
  truth.X_phantom_transmitter = link.truth.X_phantom_transmitter;
  truth.X_phantom_screen = sim::BenchScreenPose(phantom_options);
  truth.distortion = link_options.distortion;
  const Eigen::Isometry3d X_transmitter_screen =
      truth.X_phantom_transmitter.inverse() * truth.X_phantom_screen;

  // The projector (no device to acquire it from): recorded.
  Record("--kind projector-grid --simulate --seed 6 --session projector-grid");
  ASSERT_EQ(ClientJson("solve --kind projector --session projector-grid").value("status", ""),
            "ok");
  // The PHANToM: the probe tip on each grid point the guidance names, the bench grid and then
  // the second grid, nearly perpendicular to it. The stage ends on the activation gate's figures
  // predicted before the solve (tip sigma, condition number): by itself, before its default
  // --max-samples (3 x the points), once every point is touched.
  {
    io::CsvWriter grids({"grid", "qx_mm", "qy_mm", "qz_mm"});
    for (const auto& s : phantom.data().samples) {
      grids.AddRow({static_cast<double>(s.grid), s.p_grid.x(), s.p_grid.y(), s.p_grid.z()});
    }
    grids.WriteFile(Path("GRIDS.csv"));
    Write("MODEL.json", estimates::PhantomModelToJson(phantom.data().model).dump());
    testing_arm::GuidedGridUser user(phantom);
    const testing_arm::GuidedGridRun run = user.Run(
        Command("acquire --kind phantom-grid --session grids --auto --json --still-s 0.1 --grid " +
                Path("GRIDS.csv") + " --model " + Path("MODEL.json")),
        Path("grid.err"));
    ASSERT_EQ(run.code, 0) << run.out.substr(run.out.size() > 4000 ? run.out.size() - 4000 : 0);
    EXPECT_EQ(Solved(run.out).value("lifecycle", ""), "active") << Solved(run.out).dump();
    const auto samples = testing_arm::OfType(run.events, "sample");
    ASSERT_FALSE(samples.empty());
    // Every point of both grids touched.
    EXPECT_EQ(samples.back().value("remaining", -1), 0) << samples.back().dump();
    EXPECT_LT(samples.size(), 3 * phantom.data().samples.size()) << "ended by itself";
    std::printf(
        "phantom-grid acquired: %zu samples (%zu points), condition number %.0f with grid 1 alone, "
        "%.0f with both grids (%.0f as the server fits it), predicted tip sigma %.2f mm\n",
        samples.size(), phantom.data().samples.size(),
        samples.back().value("one_grid_condition", 0.0),
        samples.back().value("condition_number", 0.0),
        samples.back().value("gate_condition_number", 0.0),
        samples.back().value("predicted_tip_stddev_mm", 0.0));
  }
  // The screen: the probe tip held on each marker in turn, from the arm's stream alone.
  {
    io::CsvWriter markers({"sx_mm", "sy_mm"});
    std::vector<calib::JointAngles> poses;
    for (const auto& t : sim::SimulateRawScreen(phantom, truth)) {
      markers.AddRow({t.p_screen_mm.x(), t.p_screen_mm.y()});
      poses.push_back(t.psi_rad);
    }
    markers.WriteFile(Path("SCREEN-MARKERS.csv"));
    auto stream = sim::SimulatedArmStream::ListenLoopback(testing_arm::HoldEach(poses), {});
    std::string out;
    ASSERT_EQ(Client("acquire --kind screen --session screen --auto --json --still-s 0.1 "
                     "--markers " +
                         Path("SCREEN-MARKERS.csv") +
                         " --phantom tcp:127.0.0.1:" + std::to_string(stream->port()),
                     &out),
              0)
        << out;
    EXPECT_EQ(Solved(out).value("lifecycle", ""), "active") << out;
  }

  // Tracker link: the arm and the Fastrak in step, 300 holds.
  {
    constexpr std::uint64_t kHold = 40, kMove = 12, kPeriod = kHold + kMove;
    std::vector<Eigen::Isometry3d> poses;
    for (const auto& s : link.samples) poses.push_back(s.X_transmitter_receiver_true);
    sim::SimulatedFastrakOptions options;
    options.distortion = link_options.distortion;
    options.paced_by_reader = true;
    std::unique_ptr<sim::DrivenArmStream> arm;
    options.on_frame = [&arm](std::uint64_t k) { arm->Send(k); };
    const auto trajectory = [&link](std::uint64_t k) {
      const std::size_t n = link.samples.size();
      const std::uint64_t hold = k / kPeriod, in = k % kPeriod;
      sim::ArmSample a;
      a.psi_rad = link.samples[hold % n].psi_rad;
      if (in >= kHold) {
        const auto& next = link.samples[(hold + 1) % n].psi_rad;
        const double t = static_cast<double>(in - kHold + 1) / (kMove + 1);
        for (std::size_t j = 0; j < 6; ++j) a.psi_rad[j] += t * (next[j] - a.psi_rad[j]);
      }
      return a;
    };
    sim::ArmStreamOptions arm_options;
    arm_options.period_us = 8333;
    arm = std::make_unique<sim::DrivenArmStream>(trajectory, arm_options);
    sim::SimulatedFastrak fake(sim::HoldAndMove(poses, kHold, kMove), options);
    Write("TRACKER-OPTIONS.json", R"({"spacing_mm": 150})");
    std::string out;
    ASSERT_EQ(Client("acquire --kind tracker-link --session link --auto --json --still-s 0.2 "
                     "--min-samples 300 --max-samples 300 --near-mm 400 --min-near 5 "
                     "--solve-options " +
                         Path("TRACKER-OPTIONS.json") + " --tracker fastrak:" + fake.device_path() +
                         " --phantom tcp:127.0.0.1:" + std::to_string(arm->port()),
                     &out),
              0)
        << out.substr(out.size() > 4000 ? out.size() - 4000 : 0);
  }

  // The stylus pivoting in a divot, inches and binary.
  sim::RawPivotSimOptions pivot_options;
  pivot_options.p_phantom_pivot_mm =
      truth.X_phantom_transmitter *
      (truth.distortion.metal_center_mm - Eigen::Vector3d(0.0, 0.0, 215.0));
  const sim::RawPivotSimulation pivot = sim::SimulateRawPivot(truth, pivot_options);
  {
    sim::SimulatedFastrakOptions options;
    options.distortion = link_options.distortion;
    sim::SimulatedFastrak fake(sim::HoldAndMove(pivot.X_transmitter_receiver_true, 100, 40),
                               options);
    std::string out;
    ASSERT_EQ(Client("acquire --kind pivot --session stylus --auto --json --min-samples 16 "
                     "--tracker fastrak:" +
                         fake.device_path() + ",units=in,format=binary",
                     &out),
              0)
        << out;
  }

  // Both eyes: head receiver on station 2, the stylus receiver on station 1, the arm in step.
  const Eigen::Vector3d eye_truth[2] = {{-31.6, -42.0, 24.0}, {32.3, -41.2, 23.1}};
  for (int k = 0; k < 2; ++k) {
    const std::string eye = k == 0 ? "left" : "right";
    sim::RawViewSimOptions view;
    view.seed = 3 + k;
    view.alignments = 27;
    view.p_head_eye_mm = eye_truth[k];
    for (int iy = 0; iy < 3; ++iy) {  // the default markers, in their order
      for (int ix = 0; ix < 3; ++ix)
        view.marker_sequence.emplace_back(-200.0 + 200.0 * ix, -150.0 + 150.0 * iy);
    }
    std::vector<sim::EyeHold> holds;
    int i = 0;
    for (const auto& a : sim::SimulateRawView(phantom, truth, view)) {
      holds.push_back({X_transmitter_screen * a.X_screen_head_true, a.psi_rad, false, false, i++});
    }
    sim::SimulatedFastrakOptions options;
    options.seed = 21 + k;
    options.distortion = link_options.distortion;
    options.paced_by_reader = true;
    options.disconnect_after_frames = 2 * holds.size() * sim::kEyePeriod;
    std::unique_ptr<sim::DrivenArmStream> arm;
    options.on_frame = [&arm](std::uint64_t f) { arm->Send(f); };
    sim::ArmStreamOptions arm_options;
    arm_options.period_us = 16667;
    arm = std::make_unique<sim::DrivenArmStream>(sim::EyeHoldArm(holds), arm_options);
    sim::SimulatedFastrak fake(
        sim::EyeHoldTruth(holds, 2, Eigen::Isometry3d(Eigen::Translation3d(250, 0, 100))), options);
    std::string out;
    const int code = Client(
        "acquire --kind eye-alignment --eye " + eye + " --user alice --session alice-" + eye +
            " --auto --json --still-s 0.2 --max-samples 27 --tracker fastrak:" +
            fake.device_path() +
            ",station=1 --head-station 2 --phantom tcp:127.0.0.1:" + std::to_string(arm->port()),
        &out);
    ASSERT_EQ(code, 0) << out;
    EXPECT_EQ(Solved(out).value("lifecycle", ""), "active") << out;
  }

  // An application's world frame: origin, x point and y point held with the probe.
  {
    sim::RawWorldSimOptions world_options;
    world_options.X_screen_world.translation() = Eigen::Vector3d(40.0, -30.0, 0.0);
    world_options.X_screen_world.rotate(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
    const sim::RawWorldTouches world = sim::SimulateRawWorld(phantom, truth, world_options);
    auto stream = sim::SimulatedArmStream::ListenLoopback(
        testing_arm::HoldEach({world.psi_origin_rad, world.psi_x_rad, world.psi_y_rad}), {});
    std::string out;
    ASSERT_EQ(Client("acquire --kind world --session world --app lab --auto --json --still-s 0.1 "
                     "--phantom tcp:127.0.0.1:" +
                         std::to_string(stream->port()),
                     &out),
              0)
        << out;
    EXPECT_EQ(Solved(out).value("lifecycle", ""), "active") << out;
  }

  // The profile carries the predicted colocation error.
  json profile;
  for (int tries = 0; tries < 50; ++tries) {
    std::string out;
    if (Client("profile get --user alice --json", &out) == 0) {
      profile = json::parse(out);
      if (profile["predicted_colocation"].is_object()) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  ASSERT_TRUE(profile["predicted_colocation"].is_object()) << profile.dump(2);
  const double predicted_rms = profile["predicted_colocation"].value("rms_mm", 0.0);
  const double predicted_p95 = profile["predicted_colocation"].value("p95_mm", 0.0);

  // Fresh readings of the same workbench: the head and the probe somewhere in front of the user.
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<std::string> header = PoseHeader("head_");
  header.insert(header.end(), kJoints.begin(), kJoints.end());
  io::CsvWriter readings(header);
  std::vector<Eigen::Vector3d> true_left, true_right, true_tip;
  while (true_tip.size() < 40) {
    const Eigen::Vector3d p_screen_tip(150.0 * u(rng), 100.0 * u(rng), 120.0 + 80.0 * u(rng));
    const auto psi = phantom.Reach(truth.X_phantom_screen * p_screen_tip,
                                   truth.X_phantom_screen.linear().col(2), rng);
    if (!psi) continue;
    const calib::JointAngles reported = phantom.DeviceReadings(*psi);
    Eigen::Isometry3d X_screen_head = Eigen::Isometry3d::Identity();
    X_screen_head.linear() =
        Eigen::AngleAxisd(calib::DegToRad(8.0) * u(rng), Eigen::Vector3d::UnitY()).matrix();
    X_screen_head.translation() = Eigen::Vector3d(40.0 * u(rng), -150.0, 620.0);
    std::vector<double> row =
        PoseCells(sim::RawReading(truth, X_transmitter_screen * X_screen_head, rng));
    row.insert(row.end(), reported.begin(), reported.end());
    readings.AddRow(row);
    true_left.push_back(X_screen_head * eye_truth[0]);
    true_right.push_back(X_screen_head * eye_truth[1]);
    true_tip.push_back(p_screen_tip);
  }
  readings.WriteFile(Path("READINGS.csv"));
  std::string out;
  ASSERT_EQ(
      Client("apply --user alice --readings " + Path("READINGS.csv") + " --out " + Path("OUT.csv"),
             &out),
      0)
      << out;
  const io::CsvTable applied = io::CsvTable::ReadFile(Path("OUT.csv"));
  ASSERT_EQ(applied.row_count(), true_tip.size());
  const auto point = [&](std::size_t r, const std::string& prefix) {
    return Eigen::Vector3d(applied.Number(r, prefix + "x_mm"), applied.Number(r, prefix + "y_mm"),
                           applied.Number(r, prefix + "z_mm"));
  };
  std::vector<double> colocation;
  for (std::size_t r = 0; r < true_tip.size(); ++r) {
    const calib::StereoEyes modelled{point(r, "left_eye_"), point(r, "right_eye_")};
    colocation.push_back(calib::ColocationError({true_left[r], true_right[r]}, modelled,
                                                point(r, "phantom_tip_"), true_tip[r]));
  }
  const calib::ColocationSummary summary = calib::SummarizeColocation(colocation);
  std::printf(
      "every stage from the devices: colocation error %s; predicted rms %.2f mm, p95 %.2f "
      "mm\n",
      summary.ToString().c_str(), predicted_rms, predicted_p95);
  // The calibration's own error is one draw of what the prediction describes: its RMS over the
  // fresh readings lies within the prediction's 95th percentile.
  EXPECT_GT(predicted_rms, 0.0);
  EXPECT_LT(summary.metrics.rms_mm, predicted_p95) << profile["predicted_colocation"].dump();
}

}  // namespace
}  // namespace colocate
