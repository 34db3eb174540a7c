// `colocate acquire` in the chain: raw pivot readings from the simulated Fastrak (its distortion
// field and noise, through the real serial path) corrected by the server with the tracker result
// of the same simulated workbench, calibrated upstream from raw files as a workbench does.
#include <Eigen/Geometry>
#include <sstream>

#include "clients/io/csv_table.hpp"
#include "clients/sim/fastrak/fastrak_sim.hpp"
#include "clients/sim/tracker/raw_link_sim.hpp"
#include "clients/sim/workbench/raw_stage_sim.hpp"
#include "tests/e2e/service_cli_fixture.hpp"

namespace colocate {
namespace {

using nlohmann::json;

std::vector<double> PoseCells(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  return {
      X.translation().x(), X.translation().y(), X.translation().z(), q.w(), q.x(), q.y(), q.z()};
}

json SolvedEvent(const std::string& out) {
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] == '{') {
      const json e = json::parse(line);
      if (e.value("event", "") == "solved") return e;
    }
  }
  return json();
}

class AcquireChainCliTest : public ServiceCliTest {};

TEST_F(AcquireChainCliTest, RawPivotReadingsAreCorrectedWithTheActiveTrackerResult) {
  // Upstream, as tests/e2e/chain_cli_test.cpp: the PHANToM from its grids, then the tracker from
  // the rigid link (a weak far field: the table covers where the arm carries the receiver).
  sim::PhantomSimulatorOptions phantom_options;
  phantom_options.seed = 1;
  const sim::PhantomSimulator phantom(phantom_options);
  sim::RawLinkSimOptions link_options;
  link_options.distortion.far_position_mm = 5.0;
  link_options.distortion.far_orientation_rad = calib::DegToRad(0.5);
  link_options.samples = 4000;
  const sim::RawLinkSimulation link = sim::SimulateRawLink(phantom, phantom_options, link_options);
  Record("--kind phantom-grid --simulate --seed 1 --session grids --out-model " +
         Path("MODEL.json"));
  ASSERT_EQ(
      ClientJson("solve --kind phantom --session grids --mode full --model " + Path("MODEL.json"))
          .value("status", ""),
      "ok");
  std::vector<std::string> header = {"psi1_rad", "psi2_rad", "psi3_rad",
                                     "psi4_rad", "psi5_rad", "psi6_rad"};
  for (const char* s : {"x_mm", "y_mm", "z_mm", "qw", "qx", "qy", "qz"}) {
    header.push_back(std::string("tracker_") + s);
  }
  io::CsvWriter csv(header);
  for (const auto& s : link.samples) {
    std::vector<double> row(s.psi_rad.begin(), s.psi_rad.end());
    for (const double v : PoseCells(s.X_transmitter_receiver_measured)) row.push_back(v);
    csv.AddRow(row);
  }
  csv.WriteFile(Path("LINK.csv"));
  Record("--kind tracker-link --samples " + Path("LINK.csv") + " --session link");
  Write("TRACKER-OPTIONS.json", R"({"spacing_mm": 75})");
  ASSERT_EQ(
      ClientJson("solve --kind tracker --session link --options " + Path("TRACKER-OPTIONS.json"))
          .value("status", ""),
      "ok");

  // The stylus pivoting in a divot under the metal object, held at each of the simulator's
  // pivot poses in turn; the simulated Fastrak distorts them with the same field.
  sim::RawWorkbenchTruth truth;
  truth.X_phantom_transmitter = link.truth.X_phantom_transmitter;
  truth.X_phantom_screen = sim::BenchScreenPose(phantom_options);
  truth.distortion = link_options.distortion;
  sim::RawPivotSimOptions pivot_options;
  pivot_options.p_phantom_pivot_mm =
      truth.X_phantom_transmitter *
      (truth.distortion.metal_center_mm - Eigen::Vector3d(0.0, 0.0, 215.0));
  const sim::RawPivotSimulation pivot = sim::SimulateRawPivot(truth, pivot_options);
  sim::SimulatedFastrakOptions fastrak_options;
  fastrak_options.distortion = link_options.distortion;
  sim::SimulatedFastrak fake(sim::HoldAndMove(pivot.X_transmitter_receiver_true, 100, 40),
                             fastrak_options);
  std::string out;
  ASSERT_EQ(Client("acquire --kind pivot --session stylus --auto --json --min-samples 16 "
                   "--tracker fastrak:" +
                       fake.device_path() + ",units=in,format=ascii",
                   &out),
            0)
      << out;
  const json solved = SolvedEvent(out);
  EXPECT_EQ(solved.value("lifecycle", ""), "active") << out;
  const json result = ClientJson("result get " + std::to_string(solved.value("result_id", 0)));
  const json& tip = result["estimate"]["tip_offset_mm"];
  ASSERT_TRUE(tip.is_array()) << result.dump(2);
  const double error =
      (Eigen::Vector3d(tip[0], tip[1], tip[2]) - pivot_options.p_receiver_tip_mm).norm();
  std::printf("raw pivot through the chain: tip %.2f mm from the truth (%d samples)\n", error,
              solved.value("samples", 0));
  EXPECT_LT(error, 3.0) << tip.dump();
}

}  // namespace
}  // namespace colocate
