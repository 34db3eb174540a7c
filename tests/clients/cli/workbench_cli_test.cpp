// `colocate workbench simulate` and `evaluate` as a user runs them: the files of every stage in
// raw form with the truth, and the colocation error of an applied file against that truth.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <nlohmann/json.hpp>

#include "clients/io/csv_table.hpp"
#include "tests/clients/cli/cli_test_fixture.hpp"

namespace colocate {
namespace {

class WorkbenchCliTest : public testing::CliTest {};

TEST_F(WorkbenchCliTest, SimulateWritesEveryStageInRawFormWithTheTruth) {
  std::string out;
  ASSERT_EQ(Run("workbench simulate --seed 3 --out wb --readings 40", &out), 0) << out;
  const nlohmann::json truth = nlohmann::json::parse(Read("wb/TRUTH.json"));
  EXPECT_EQ(truth.at("version"), 1);
  EXPECT_EQ(truth.at("seed"), 3);
  EXPECT_EQ(truth.at("users").size(), 2u);
  const std::vector<std::pair<std::string, std::vector<std::string>>> files = {
      {"SCREEN.csv", {"sx_mm", "sy_mm", "psi1_rad", "psi6_rad"}},
      {"LINK.csv", {"psi1_rad", "tracker_x_mm", "tracker_qz"}},
      {"PIVOT.csv", {"tracker_x_mm", "tracker_qw"}},
      {"ALIGN-alice-left.csv", {"head_x_mm", "head_qz", "marker_x_mm", "marker_y_mm", "psi3_rad"}},
      {"ALIGN-bob-right.csv", {"head_x_mm", "psi1_rad"}},
      {"READINGS-bob.csv", {"head_x_mm", "psi6_rad"}},
      {"READINGS-bob-TRUTH.csv", {"left_eye_x_mm", "right_eye_z_mm", "tip_y_mm"}},
      {"GRIDS.csv", {"grid", "psi1_rad"}}};
  for (const auto& [file, columns] : files) {
    const io::CsvTable table = io::CsvTable::ReadFile(Path("wb/" + file));
    EXPECT_GT(table.row_count(), 0u) << file;
    for (const auto& c : columns) EXPECT_TRUE(table.HasColumn(c)) << file << " " << c;
  }
  EXPECT_EQ(io::CsvTable::ReadFile(Path("wb/READINGS-alice.csv")).row_count(), 40u);
  // VIEWING.json (for colocate-server --viewing-geometry) describes where the held-out frames
  // are: every true tip inside its tips' box, the true eyes' midpoints about its head centre
  // (within the box, widened by the 10 degree tilt over the eyes' ~50 mm from the receiver).
  const nlohmann::json viewing = nlohmann::json::parse(Read("wb/VIEWING.json"));
  auto vector = [&](const char* key) {
    const auto& a = viewing.at(key);
    return Eigen::Vector3d(a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>());
  };
  const Eigen::Vector3d tip_centre = vector("p_screen_tip_mm");
  const Eigen::Vector3d tip_half = vector("tip_half_extent_mm");
  const Eigen::Vector3d head_centre = vector("p_screen_head_mm");
  const Eigen::Vector3d head_half = vector("head_half_extent_mm");
  EXPECT_EQ(viewing.at("head_tilt_deg"), 10.0);
  for (const char* user : {"alice", "bob"}) {
    const io::CsvTable t =
        io::CsvTable::ReadFile(Path(std::string("wb/READINGS-") + user + "-TRUTH.csv"));
    Eigen::Vector3d mean_eyes = Eigen::Vector3d::Zero();
    for (std::size_t r = 0; r < t.row_count(); ++r) {
      auto at = [&](const std::string& prefix) {
        return Eigen::Vector3d(t.Number(r, prefix + "x_mm"), t.Number(r, prefix + "y_mm"),
                               t.Number(r, prefix + "z_mm"));
      };
      const Eigen::Vector3d tip = at("tip_");
      EXPECT_TRUE(((tip - tip_centre).cwiseAbs() - tip_half).maxCoeff() <= 1e-9)
          << user << " row " << r << ": tip " << tip.transpose();
      const Eigen::Vector3d eyes = 0.5 * (at("left_eye_") + at("right_eye_"));
      EXPECT_TRUE(((eyes - head_centre).cwiseAbs() - head_half).maxCoeff() <= 15.0)
          << user << " row " << r << ": eyes " << eyes.transpose();
      mean_eyes += eyes / static_cast<double>(t.row_count());
    }
    EXPECT_LT((mean_eyes - head_centre).norm(), 30.0) << user << ": " << mean_eyes.transpose();
  }
  // Deterministic: the same seed writes the same files.
  ASSERT_EQ(Run("workbench simulate --seed 3 --out wb2 --readings 40", &out), 0) << out;
  EXPECT_EQ(Read("wb/LINK.csv"), Read("wb2/LINK.csv"));
  EXPECT_EQ(Read("wb/TRUTH.json"), Read("wb2/TRUTH.json"));
}

// An applied file whose eyes are the true ones shifted by `shift` and whose tips are true.
std::string Applied(const io::CsvTable& truth, const Eigen::Vector3d& shift) {
  io::CsvWriter writer({"left_eye_x_mm", "left_eye_y_mm", "left_eye_z_mm", "right_eye_x_mm",
                        "right_eye_y_mm", "right_eye_z_mm", "phantom_tip_x_mm", "phantom_tip_y_mm",
                        "phantom_tip_z_mm"});
  for (std::size_t r = 0; r < truth.row_count(); ++r) {
    std::vector<double> row;
    for (const char* eye : {"left_eye_", "right_eye_"}) {
      for (int a = 0; a < 3; ++a) {
        row.push_back(truth.Number(r, std::string(eye) + "xyz"[a] + "_mm") + shift[a]);
      }
    }
    for (const char* a : {"tip_x_mm", "tip_y_mm", "tip_z_mm"}) row.push_back(truth.Number(r, a));
    writer.AddRow(row);
  }
  return writer.ToString();
}

TEST_F(WorkbenchCliTest, EvaluateIsZeroForTheTruthAndGrowsWithAnEyeError) {
  std::string out;
  ASSERT_EQ(Run("workbench simulate --seed 1 --out wb --readings 30", &out), 0) << out;
  const io::CsvTable truth = io::CsvTable::ReadFile(Path("wb/READINGS-alice-TRUTH.csv"));
  Write("exact.csv", Applied(truth, Eigen::Vector3d::Zero()));
  const std::string evaluate = "workbench evaluate --truth " + Path("wb/READINGS-alice-TRUTH.csv");
  ASSERT_EQ(Run(evaluate + " --applied " + Path("exact.csv") + " --json", &out), 0) << out;
  nlohmann::json figures = nlohmann::json::parse(out);
  EXPECT_LT(figures.at("colocation_rms_mm").get<double>(), 1e-6);
  EXPECT_EQ(figures.at("count"), 30);

  // Both modelled eyes 5 mm to the right: the perceived tip moves by E_z / A_z * 5 mm
  // (equation 8), less than the eye error for tips in front of the screen.
  Write("shifted.csv", Applied(truth, Eigen::Vector3d(5.0, 0.0, 0.0)));
  ASSERT_EQ(Run(evaluate + " --applied " + Path("shifted.csv") + " --json", &out), 0) << out;
  figures = nlohmann::json::parse(out);
  EXPECT_NEAR(figures.at("eye_rms_mm").get<double>(), 5.0, 1e-6);
  EXPECT_GT(figures.at("colocation_rms_mm").get<double>(), 0.2);
  EXPECT_LT(figures.at("colocation_max_mm").get<double>(), 5.0);

  Write("short.csv", "left_eye_x_mm\n1\n");
  EXPECT_EQ(Run(evaluate + " --applied " + Path("short.csv"), &out), 1);
  EXPECT_NE(out.find("1 rows, but"), std::string::npos) << out;
}

}  // namespace
}  // namespace colocate
