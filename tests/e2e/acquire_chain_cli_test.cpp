// `colocate acquire` in the chain: raw pivot readings from the simulated Fastrak (its distortion
// field and noise, through the real serial path) corrected by the server with the tracker result
// of the same simulated workbench, calibrated upstream from raw files as a workbench does.
#include <Eigen/Geometry>
#include <set>
#include <sstream>

#include "clients/io/csv_table.hpp"
#include "clients/sim/fastrak/fastrak_sim.hpp"
#include "clients/sim/phantom/joint_stream_sim.hpp"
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

// The rigid link acquired from both devices at once: the simulated Fastrak (paced by its reader)
// and the simulated arm (following it frame by frame over loopback TCP) hold each of the raw link
// simulation's configurations for 40 frames and move for 12; `colocate acquire` pairs the arm's
// still readings with the receiver's still reading, records them and solves the tracker.
TEST_F(AcquireChainCliTest, TheTrackerLinkFromTheArmAndTheFastrakTogether) {
  sim::PhantomSimulatorOptions phantom_options;
  phantom_options.seed = 1;
  const sim::PhantomSimulator phantom(phantom_options);
  Record("--kind phantom-grid --simulate --seed 1 --session grids --out-model " +
         Path("MODEL.json"));
  ASSERT_EQ(
      ClientJson("solve --kind phantom --session grids --mode full --model " + Path("MODEL.json"))
          .value("status", ""),
      "ok");
  sim::RawLinkSimOptions link_options;
  link_options.distortion.far_position_mm = 5.0;
  link_options.distortion.far_orientation_rad = calib::DegToRad(0.5);
  link_options.samples = 300;
  const sim::RawLinkSimulation link = sim::SimulateRawLink(phantom, phantom_options, link_options);
  constexpr std::uint64_t kHold = 40, kMove = 12, kPeriod = kHold + kMove;
  std::vector<Eigen::Isometry3d> poses;
  for (const auto& s : link.samples) poses.push_back(s.X_transmitter_receiver_true);
  sim::SimulatedFastrakOptions fastrak_options;
  fastrak_options.distortion = link_options.distortion;
  // In step: the arm sends its sample k as the Fastrak sends frame k, and the Fastrak sends a
  // frame only once the reader has read the last.
  fastrak_options.paced_by_reader = true;
  std::unique_ptr<sim::DrivenArmStream> arm;
  fastrak_options.on_frame = [&arm](std::uint64_t k) { arm->Send(k); };
  // The arm: the same configuration held over the same frames, joints interpolated in between.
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
  arm_options.period_us = 8333;  // one sample per Fastrak frame at 120 Hz
  arm = std::make_unique<sim::DrivenArmStream>(trajectory, arm_options);
  sim::SimulatedFastrak fake(sim::HoldAndMove(poses, kHold, kMove), fastrak_options);
  Write("TRACKER-OPTIONS.json", R"({"spacing_mm": 150})");
  std::string out;
  const int code = Client(
      "acquire --kind tracker-link --session link --auto --json --still-s 0.2 "
      "--min-samples 300 --max-samples 300 --near-mm 400 --min-near 5 --solve-options " +
          Path("TRACKER-OPTIONS.json") + " --tracker fastrak:" + fake.device_path() +
          ",units=cm,format=ascii --phantom tcp:127.0.0.1:" + std::to_string(arm->port()),
      &out);
  const json solved = SolvedEvent(out);
  std::size_t refused = 0, mispaired = 0, last_missing = 0;
  std::set<std::array<double, 3>> visited;
  std::array<double, 3> lo{1e9, 1e9, 1e9}, hi{-1e9, -1e9, -1e9};
  {
    std::istringstream in(out);
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] != '{') continue;
      const json e = json::parse(line);
      if (e.value("event", "") == "refused") ++refused;
      if (e.value("event", "") != "sample") continue;
      // Guidance on coverage: the cells of the region sampled so far (the box the visited
      // 100 mm cells span) still without a sample, counted, and the nearest one named.
      const auto cell = e.at("cell_mm").get<std::array<double, 3>>();
      visited.insert(cell);
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], cell[a]);
        hi[a] = std::max(hi[a], cell[a]);
      }
      std::size_t box = 1;
      for (int a = 0; a < 3; ++a)
        box *= static_cast<std::size_t>(std::lround((hi[a] - lo[a]) / 100)) + 1;
      EXPECT_EQ(e.value("cells_missing", std::size_t{0}), box - visited.size()) << line;
      if (box > visited.size()) {
        const auto next = e.at("next_cell_mm").get<std::array<double, 3>>();
        EXPECT_EQ(visited.count(next), 0u) << "a visited cell named as missing: " << line;
        for (int a = 0; a < 3; ++a) {
          EXPECT_GE(next[a], lo[a]);
          EXPECT_LE(next[a], hi[a]);
        }
      } else {
        EXPECT_TRUE(e.at("next_cell_mm").is_null()) << line;
      }
      last_missing = e.value("cells_missing", std::size_t{0});
      // Every pair is the arm's and the receiver's reading of the same hold.
      const std::uint64_t hold = e.value("last_record", std::uint64_t{0}) / kPeriod;
      const auto& want = link.samples[hold % link.samples.size()].psi_rad;
      const auto got = e.at("psi_rad").get<std::array<double, 6>>();
      for (std::size_t j = 0; j < 6; ++j) {
        if (std::abs(got[j] - want[j]) > 1e-6) {
          if (mispaired++ < 3) {
            ADD_FAILURE() << "hold " << hold << " joint " << j << ": " << got[j] << " vs "
                          << want[j] << " " << line;
          }
          break;
        }
      }
    }
  }
  EXPECT_EQ(mispaired, 0u);
  std::printf(
      "tracker link: exit %d, %d samples, %zu holds refused, lifecycle %s; %zu cells of "
      "100 mm visited, %zu of their box without a sample\n",
      code, solved.value("samples", 0), refused, solved.value("lifecycle", "").c_str(),
      visited.size(), last_missing);
  EXPECT_GT(visited.size(), 1u);
  ASSERT_EQ(code, 0) << out;
  EXPECT_EQ(solved.value("samples", 0), 300);
  EXPECT_EQ(solved.value("lifecycle", ""), "active") << solved.dump();
  // The table fits the acquired pairs to the tracker's noise (0.8 mm static error per pose):
  // mispaired readings would leave hundreds of millimetres.
  const json result = ClientJson("result get " + std::to_string(solved.value("result_id", 0)));
  const json fit = result["estimate"]["fit"];
  EXPECT_EQ(fit.value("sample_count", 0), 300);
  const double rms = fit["corrected_error_in_table"].value("position_rms_mm", 1e9);
  std::printf("tracker link: corrected error in the table %.2f mm RMS\n", rms);
  EXPECT_LT(rms, 2.0);
}

// Without --auto: a sample only when the stylus button is pressed, and only while still. The arm
// presses its button at frame 30 of each hold (the tracker's 0.2 s window, 24 records, is still)
// and again at frame 45, while moving: each hold gives one sample and one refusal.
TEST_F(AcquireChainCliTest, TheStylusButtonTakesASampleWhenStillAndIsRefusedWhileMoving) {
  sim::PhantomSimulatorOptions phantom_options;
  const sim::PhantomSimulator phantom(phantom_options);
  sim::RawLinkSimOptions link_options;
  link_options.samples = 30;
  const sim::RawLinkSimulation link = sim::SimulateRawLink(phantom, phantom_options, link_options);
  constexpr std::uint64_t kHold = 40, kMove = 12, kPeriod = kHold + kMove;
  std::vector<Eigen::Isometry3d> poses;
  for (const auto& s : link.samples) poses.push_back(s.X_transmitter_receiver_true);
  sim::SimulatedFastrakOptions fastrak_options;
  fastrak_options.paced_by_reader = true;
  std::unique_ptr<sim::DrivenArmStream> arm;
  fastrak_options.on_frame = [&arm](std::uint64_t k) { arm->Send(k); };
  const auto trajectory = [&link](std::uint64_t k) {
    const std::uint64_t hold = k / kPeriod, in = k % kPeriod;
    sim::ArmSample a;
    a.psi_rad = link.samples[hold % link.samples.size()].psi_rad;
    if (in >= kHold) {
      const auto& next = link.samples[(hold + 1) % link.samples.size()].psi_rad;
      const double t = static_cast<double>(in - kHold + 1) / (kMove + 1);
      for (std::size_t j = 0; j < 6; ++j) a.psi_rad[j] += t * (next[j] - a.psi_rad[j]);
    }
    a.buttons = (in == 30 || in == 45) ? 1u : 0u;
    return a;
  };
  sim::ArmStreamOptions arm_options;
  arm_options.period_us = 8333;
  arm = std::make_unique<sim::DrivenArmStream>(trajectory, arm_options);
  sim::SimulatedFastrak fake(sim::HoldAndMove(poses, kHold, kMove), fastrak_options);
  std::string out;
  ASSERT_EQ(
      Client("acquire --kind tracker-link --session pressed --json --still-s 0.2 "
             "--min-samples 10 --max-samples 10 --min-near 0 --no-solve --tracker fastrak:" +
                 fake.device_path() + " --phantom tcp:127.0.0.1:" + std::to_string(arm->port()),
             &out),
      0)
      << out;
  std::vector<json> samples, refusals;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] != '{') continue;
    const json e = json::parse(line);
    if (e.value("event", "") == "sample") samples.push_back(e);
    if (e.value("event", "") == "refused") refusals.push_back(e);
  }
  ASSERT_EQ(samples.size(), 10u) << out;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const std::uint64_t last = samples[i].value("last_record", std::uint64_t{0});
    EXPECT_EQ(last / kPeriod, i) << "one sample per hold, taken on its press";
    EXPECT_NEAR(static_cast<double>(last % kPeriod), 30.0, 2.0) << "taken at the press";
  }
  ASSERT_GE(refusals.size(), 9u) << out;
  EXPECT_NE(refusals[0].value("reason", "").find("moving"), std::string::npos) << out;
}

TEST_F(AcquireChainCliTest, WithoutAutoAndNoWayToPressItSaysSo) {
  sim::SimulatedFastrak fake(sim::HoldAndMove({Eigen::Isometry3d::Identity()}, 100, 0));
  std::string out;
  EXPECT_EQ(Client("acquire --kind pivot --session nopress --pre-corrected --tracker fastrak:" +
                       fake.device_path(),
                   &out),
            1)
      << out;
  EXPECT_NE(out.find("standard input is closed"), std::string::npos) << out;
}

}  // namespace
}  // namespace colocate
