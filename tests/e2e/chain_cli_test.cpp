// The calibration chain as a workbench runs it, every step a separate `colocate` process against
// a real server: raw readings for every stage up to the eyes (PHANToM grids, screen markers as
// joint readings, the tracker link, eye alignments as raw head readings with joint readings),
// then `colocate apply` turns fresh raw readings into eye and probe-tip positions in the screen
// frame, checked against the simulated workbench's truth.
#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <random>

#include "calib/geometry/error_metrics.hpp"
#include "calib/visual/colocation.hpp"
#include "clients/io/csv_table.hpp"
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

std::vector<std::string> PoseHeader(const std::string& prefix) {
  std::vector<std::string> out;
  for (const char* s : {"x_mm", "y_mm", "z_mm", "qw", "qx", "qy", "qz"}) out.push_back(prefix + s);
  return out;
}

const std::vector<std::string> kJoints = {"psi1_rad", "psi2_rad", "psi3_rad",
                                          "psi4_rad", "psi5_rad", "psi6_rad"};

template <typename... Parts>
std::vector<std::string> Header(Parts... parts) {
  std::vector<std::string> out;
  for (const std::vector<std::string>& part : {parts...})
    out.insert(out.end(), part.begin(), part.end());
  return out;
}

class ChainCliTest : public ServiceCliTest {
 protected:
  void SetUp() override {
    ServiceCliTest::SetUp();
    phantom_options_.seed = 1;  // what `record --kind phantom-grid --simulate --seed 1` records
    phantom_ = std::make_unique<sim::PhantomSimulator>(phantom_options_);
    // A tracker whose far-field distortion is weak: the table covers only where the arm carries
    // the receiver, not head level (open on issue 11).
    link_options_.distortion.far_position_mm = 5.0;
    link_options_.distortion.far_orientation_rad = calib::DegToRad(0.5);
    link_options_.samples = 4000;  // enough for 75 mm cells around the stylus's divot
    link_ = sim::SimulateRawLink(*phantom_, phantom_options_, link_options_);
    truth_.X_phantom_transmitter = link_.truth.X_phantom_transmitter;
    truth_.X_phantom_screen = sim::BenchScreenPose(phantom_options_);
    truth_.distortion = link_options_.distortion;
  }

  sim::PhantomSimulatorOptions phantom_options_;
  std::unique_ptr<sim::PhantomSimulator> phantom_;
  sim::RawLinkSimOptions link_options_;
  sim::RawLinkSimulation link_;
  sim::RawWorkbenchTruth truth_;
};

TEST_F(ChainCliTest, EveryStageInRawFormThenApplyMeetsTheTruth) {
  std::string out;
  // Eyes before their upstream stages: refused naming the first stage to calibrate.
  sim::RawViewSimOptions view_options;
  for (const char* eye : {"left", "right"}) {
    view_options.seed = std::string(eye) == "left" ? 3 : 4;
    view_options.p_head_eye_mm = std::string(eye) == "left" ? Eigen::Vector3d(-31.6, -42.0, 24.0)
                                                            : Eigen::Vector3d(32.3, -41.2, 23.1);
    io::CsvWriter csv(Header(PoseHeader("head_"),
                             std::vector<std::string>{"marker_x_mm", "marker_y_mm"}, kJoints));
    for (const auto& a : sim::SimulateRawView(*phantom_, truth_, view_options)) {
      std::vector<double> row = PoseCells(a.X_transmitter_head_measured);
      row.push_back(a.p_screen_marker_mm.x());
      row.push_back(a.p_screen_marker_mm.y());
      row.insert(row.end(), a.psi_rad.begin(), a.psi_rad.end());
      csv.AddRow(row);
    }
    const std::string file = Path(std::string("ALIGN-") + eye + ".csv");
    csv.WriteFile(file);
    ASSERT_EQ(Client(std::string("record --kind eye-alignment --user alice --eye ") + eye +
                         " --samples " + file + " --session alice-" + eye,
                     &out),
              0)
        << out;
    EXPECT_NE(out.find("eye-alignment in raw form"), std::string::npos) << out;
  }
  const std::string solve_view =
      "solve --kind view --user alice --session alice-left --session alice-right";
  EXPECT_EQ(Client(solve_view, &out), 1) << out;
  EXPECT_NE(out.find("calibrate the PHANToM first"), std::string::npos) << out;

  Record("--kind phantom-grid --simulate --seed 1 --session grids --out-model " +
         Path("MODEL.json"));
  ASSERT_EQ(
      ClientJson("solve --kind phantom --session grids --mode full --model " + Path("MODEL.json"))
          .value("status", ""),
      "ok");

  io::CsvWriter screen(Header(std::vector<std::string>{"sx_mm", "sy_mm"}, kJoints));
  for (const auto& t : sim::SimulateRawScreen(*phantom_, truth_)) {
    std::vector<double> row = {t.p_screen_mm.x(), t.p_screen_mm.y()};
    row.insert(row.end(), t.psi_rad.begin(), t.psi_rad.end());
    screen.AddRow(row);
  }
  screen.WriteFile(Path("SCREEN.csv"));
  Record("--kind screen --samples " + Path("SCREEN.csv") + " --session screen");
  ASSERT_EQ(ClientJson("solve --kind screen --session screen").value("status", ""), "ok");

  io::CsvWriter link(Header(kJoints, PoseHeader("tracker_")));
  for (const auto& s : link_.samples) {
    std::vector<double> row(s.psi_rad.begin(), s.psi_rad.end());
    for (const double v : PoseCells(s.X_transmitter_receiver_measured)) row.push_back(v);
    link.AddRow(row);
  }
  link.WriteFile(Path("LINK.csv"));
  Record("--kind tracker-link --samples " + Path("LINK.csv") + " --session link");
  Write("TRACKER-OPTIONS.json", R"({"spacing_mm": 75})");
  ASSERT_EQ(
      ClientJson("solve --kind tracker --session link --options " + Path("TRACKER-OPTIONS.json"))
          .value("status", ""),
      "ok");

  // The stylus: pivoting in a divot under the metal object, read raw, corrected by the server.
  sim::RawPivotSimOptions pivot_options;
  pivot_options.p_phantom_pivot_mm =
      truth_.X_phantom_transmitter *
      (truth_.distortion.metal_center_mm - Eigen::Vector3d(0.0, 0.0, 215.0));
  const sim::RawPivotSimulation pivot = sim::SimulateRawPivot(truth_, pivot_options);
  io::CsvWriter pivot_csv(PoseHeader("tracker_"));
  for (const auto& X : pivot.X_transmitter_receiver_measured) pivot_csv.AddRow(PoseCells(X));
  pivot_csv.WriteFile(Path("PIVOT.csv"));
  Record("--kind pivot --samples " + Path("PIVOT.csv") + " --session stylus");
  ASSERT_EQ(ClientJson("solve --kind pivot --session stylus").value("status", ""), "ok");

  const json view = ClientJson(solve_view);
  ASSERT_EQ(view.value("status", ""), "ok") << view;

  // Fresh readings of the same workbench: a head pose and the probe tip somewhere in front of
  // the user, as an application would read them.
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  io::CsvWriter readings(Header(PoseHeader("head_"), kJoints, PoseHeader("tool_")));
  std::vector<Eigen::Vector3d> true_left, true_right, true_tip, true_tool_tip;
  const Eigen::Isometry3d X_transmitter_screen =
      truth_.X_phantom_transmitter.inverse() * truth_.X_phantom_screen;
  while (true_tip.size() < 20) {
    const Eigen::Vector3d p_screen_tip(150.0 * u(rng), 100.0 * u(rng), 120.0 + 80.0 * u(rng));
    const auto psi = phantom_->Reach(truth_.X_phantom_screen * p_screen_tip,
                                     truth_.X_phantom_screen.linear().col(2), rng);
    if (!psi) continue;
    const calib::JointAngles reported = phantom_->DeviceReadings(*psi);
    Eigen::Isometry3d X_screen_head = Eigen::Isometry3d::Identity();
    X_screen_head.linear() =
        Eigen::AngleAxisd(calib::DegToRad(8.0) * u(rng), Eigen::Vector3d::UnitY()).matrix();
    X_screen_head.translation() = Eigen::Vector3d(40.0 * u(rng), -150.0, 620.0);
    std::vector<double> row =
        PoseCells(sim::RawReading(truth_, X_transmitter_screen * X_screen_head, rng));
    row.insert(row.end(), reported.begin(), reported.end());
    // The stylus held in one of its pivoting poses (inside the corrected region).
    const Eigen::Isometry3d& X_transmitter_tool =
        pivot.X_transmitter_receiver_true[true_tip.size() %
                                          pivot.X_transmitter_receiver_true.size()];
    for (const double v : PoseCells(sim::RawReading(truth_, X_transmitter_tool, rng))) {
      row.push_back(v);
    }
    true_tool_tip.push_back(X_transmitter_screen.inverse() * X_transmitter_tool *
                            pivot_options.p_receiver_tip_mm);
    readings.AddRow(row);
    true_left.push_back(X_screen_head * Eigen::Vector3d(-31.6, -42.0, 24.0));
    true_right.push_back(X_screen_head * Eigen::Vector3d(32.3, -41.2, 23.1));
    true_tip.push_back(p_screen_tip);
  }
  // A row without readings: its cells stay empty.
  readings.AddTextRow(std::vector<std::string>(20, ""));
  readings.WriteFile(Path("READINGS.csv"));
  struct Applied {
    double eye_rms_mm = 0.0, tip_rms_mm = 0.0, tool_rms_mm = 0.0;
    calib::ColocationSummary colocation;
  };
  auto apply = [&](const std::string& name) {
    Applied result;
    std::string output;
    EXPECT_EQ(
        Client("apply --user alice --readings " + Path("READINGS.csv") + " --out " + Path(name),
               &output),
        0)
        << output;
    const io::CsvTable applied = io::CsvTable::ReadFile(Path(name));
    EXPECT_EQ(applied.row_count(), true_tip.size() + 1);
    for (const char* column :
         {"left_eye_x_mm", "right_eye_z_mm", "phantom_tip_y_mm", "tool_tip_x_mm", "head_in_table",
          "tool_in_table", "head_predicted_error_mm", "tool_predicted_error_mm"}) {
      EXPECT_TRUE(applied.HasColumn(column)) << column;
    }
    EXPECT_FALSE(applied.HasColumn("head_x_mm"));  // inputs are not echoed
    calib::ErrorAccumulator eye_errors, tip_errors, tool_errors;
    std::vector<double> colocation;
    auto point = [&](std::size_t r, const std::string& prefix) {
      return Eigen::Vector3d(applied.Number(r, prefix + "x_mm"), applied.Number(r, prefix + "y_mm"),
                             applied.Number(r, prefix + "z_mm"));
    };
    for (std::size_t r = 0; r < true_tip.size() && r < applied.row_count(); ++r) {
      const calib::StereoEyes modelled{point(r, "left_eye_"), point(r, "right_eye_")};
      eye_errors.Add((modelled.p_screen_left - true_left[r]).norm());
      eye_errors.Add((modelled.p_screen_right - true_right[r]).norm());
      const Eigen::Vector3d drawn = point(r, "phantom_tip_");
      tip_errors.Add((drawn - true_tip[r]).norm());
      colocation.push_back(
          calib::ColocationError({true_left[r], true_right[r]}, modelled, drawn, true_tip[r]));
      tool_errors.Add((point(r, "tool_tip_") - true_tool_tip[r]).norm());
      EXPECT_EQ(applied.Text(r, "tool_in_table"), "1");
      EXPECT_EQ(applied.Text(r, "head_in_table"), "0");  // head level: outside the table
      // The table's prediction: about its held-out error where the tool is, the uncorrected
      // level at head level beyond it.
      EXPECT_GT(applied.Number(r, "tool_predicted_error_mm"), 0.3);
      EXPECT_LT(applied.Number(r, "tool_predicted_error_mm"), 3.0);
      EXPECT_GT(applied.Number(r, "head_predicted_error_mm"),
                applied.Number(r, "tool_predicted_error_mm"));
    }
    const std::size_t last = true_tip.size();
    EXPECT_EQ(applied.Text(last, "left_eye_x_mm"), "");
    EXPECT_EQ(applied.Text(last, "phantom_tip_x_mm"), "");
    EXPECT_EQ(applied.Text(last, "tool_tip_x_mm"), "");
    EXPECT_EQ(applied.Text(last, "tool_in_table"), "");
    EXPECT_EQ(applied.Text(last, "tool_predicted_error_mm"), "");
    result.tool_rms_mm = tool_errors.Rms();
    result.eye_rms_mm = eye_errors.Rms();
    result.tip_rms_mm = tip_errors.Rms();
    result.colocation = calib::SummarizeColocation(colocation);
    std::cout << name << ": eyes " << eye_errors.Rms() << " mm RMS (max " << eye_errors.Max()
              << "), PHANToM tip " << tip_errors.Rms() << " mm RMS (max " << tip_errors.Max()
              << "), tool tip " << tool_errors.Rms() << " mm RMS, colocation error "
              << result.colocation.ToString() << "\n";
    return result;
  };
  const Applied first = apply("OUT.csv");
  // The calibrated PHANToM (~0.3 mm) through the screen registration (~0.6 mm); the eyes as
  // solved (~2.8 mm, head readings outside the table) plus the head reading's noise; the
  // perceived tip is displaced by less than the eyes are (equation 8: E_z / A_z < 1).
  EXPECT_LT(first.tip_rms_mm, 1.5);
  EXPECT_LT(first.eye_rms_mm, 5.0);
  EXPECT_LT(first.colocation.metrics.rms_mm, first.tip_rms_mm + first.eye_rms_mm);
  // The tracked stylus: its corrected reading (~1.7 mm RMS in the pivot region, noise 0.8 mm)
  // and its calibrated tip, through the screen registration.
  EXPECT_LT(first.tool_rms_mm, 3.0);

  // An application's world frame, touched with the probe (raw world points through colocate
  // record), and the same readings in that frame.
  const double angle = calib::DegToRad(30.0);
  const Eigen::Vector3d origin(100.0, -50.0, 0.0), x_axis(std::cos(angle), std::sin(angle), 0.0),
      y_axis(-std::sin(angle), std::cos(angle), 0.0);
  std::vector<std::string> world_header;
  for (const char* prefix : {"origin_", "x_", "y_"}) {
    for (const auto& j : kJoints) world_header.push_back(prefix + j);
  }
  io::CsvWriter world(world_header);
  std::vector<double> world_row;
  for (const Eigen::Vector3d& p : {origin, Eigen::Vector3d(origin + 150.0 * x_axis),
                                   Eigen::Vector3d(origin + 120.0 * y_axis)}) {
    const auto psi =
        phantom_->Reach(truth_.X_phantom_screen * p, truth_.X_phantom_screen.linear().col(2), rng);
    ASSERT_TRUE(psi.has_value()) << p.transpose();
    const calib::JointAngles reported = phantom_->DeviceReadings(*psi);
    world_row.insert(world_row.end(), reported.begin(), reported.end());
  }
  world.AddRow(world_row);
  world.WriteFile(Path("WORLD.csv"));
  Record("--kind world --app lab --samples " + Path("WORLD.csv") + " --session lab-world");
  ASSERT_EQ(ClientJson("solve --kind world --app lab --session lab-world").value("status", ""),
            "ok");
  ASSERT_EQ(Client("apply --user alice --app lab --frame world --readings " + Path("READINGS.csv") +
                       " --out " + Path("OUT-WORLD.csv"),
                   &out),
            0)
      << out;
  const io::CsvTable in_world = io::CsvTable::ReadFile(Path("OUT-WORLD.csv"));
  calib::ErrorAccumulator world_tip;
  Eigen::Matrix3d R_screen_world;
  R_screen_world << x_axis, y_axis, x_axis.cross(y_axis);
  for (std::size_t r = 0; r < true_tip.size(); ++r) {
    const Eigen::Vector3d p_world_true = R_screen_world.transpose() * (true_tip[r] - origin);
    world_tip.Add((Eigen::Vector3d(in_world.Number(r, "phantom_tip_x_mm"),
                                   in_world.Number(r, "phantom_tip_y_mm"),
                                   in_world.Number(r, "phantom_tip_z_mm")) -
                   p_world_true)
                      .norm());
  }
  std::cout << "apply --frame world: PHANToM tip " << world_tip.Rms() << " mm RMS in 'lab'\n";
  // The tip's own error (~0.3 mm) and the frame's, touched through the same chain (~0.5 mm).
  EXPECT_LT(world_tip.Rms(), 2.0);

  // A new PHANToM calibration: everything computed through the old one is stale, and rederive
  // makes it current again with the same accuracy.
  const json again =
      ClientJson("solve --kind phantom --session grids --mode full --model " + Path("MODEL.json"));
  ASSERT_EQ(again.value("status", ""), "ok") << again;
  auto states = [&] {
    std::map<std::string, std::string> state_of;
    const json chain_json = ClientJson("chain --user alice");
    for (const auto& stage : chain_json.at("stages")) {
      state_of[stage.at("stage").get<std::string>()] = stage.value("state", "");
    }
    return state_of;
  };
  const char* const downstream[] = {"screen",    "tracker",    "pivot",
                                    "view/left", "view/right", "view/head"};
  std::map<std::string, std::string> chain = states();
  EXPECT_EQ(chain["phantom"], "current");
  for (const char* stage : downstream) EXPECT_EQ(chain[stage], "stale") << stage;
  ASSERT_EQ(Client("rederive", &out), 0) << out;
  // One re-solve per stale solve: the view's three results came from one.
  EXPECT_EQ(out.find("view result 5"), std::string::npos) << out;
  chain = states();
  for (const char* stage : downstream) EXPECT_EQ(chain[stage], "current") << stage << ": " << out;
  const Applied rederived = apply("OUT-REDERIVED.csv");
  EXPECT_NEAR(rederived.tip_rms_mm, first.tip_rms_mm, 0.2);
  EXPECT_NEAR(rederived.eye_rms_mm, first.eye_rms_mm, 0.5);
  EXPECT_NEAR(rederived.tool_rms_mm, first.tool_rms_mm, 0.5);
}

}  // namespace
}  // namespace colocate
