// End-to-end tests of `colocate hotspot | view | world | screen`: the real binary, simulated
// measurement files with known truth, and the JSON results read back.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "clients/io/csv_table.hpp"
#include "clients/io/json_file.hpp"
#include "tests/clients/cli/cli_test_fixture.hpp"

namespace colocate {
namespace {

struct CommandRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

class RegistrationCliTest : public testing::CliTest {
 protected:
  CommandRun Colocate(const std::string& arguments) const {
    CommandRun run;
    run.exit_code = Run(arguments, &run.output);
    return run;
  }

  static Eigen::Vector3d Vec(const io::Json& j, const std::string& key) {
    return estimates::RequireVector3(j, key, key);
  }
};

// A usage error points to the help of what was run: the subcommand's where there is one.
TEST_F(RegistrationCliTest, UsageErrorsPointToTheSubcommandsHelp) {
  CommandRun run = Colocate("view eye --bogus");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("(run 'colocate view eye --help' for usage)"), std::string::npos)
      << run.output;
  run = Colocate("screen linearize --grid --out X.json");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("--grid needs a value, got the option --out"), std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("'colocate screen linearize --help'"), std::string::npos) << run.output;
  run = Colocate("tracker bogus");  // no such subcommand: the command's own help
  EXPECT_NE(run.output.find("(run 'colocate tracker --help' for usage)"), std::string::npos)
      << run.output;
  run = Colocate("record --bogus");
  EXPECT_NE(run.output.find("(run 'colocate record --help' for usage)"), std::string::npos)
      << run.output;
}

// "-" reads standard input (issue 15): the same result as from the file.
TEST_F(RegistrationCliTest, AnInputOfDashIsStandardInput) {
  ASSERT_EQ(Colocate("screen simulate --seed 2 --out CORNERS.csv --grid-out GRID.csv").exit_code,
            0);
  ASSERT_EQ(Colocate("screen linearize --grid GRID.csv --out FROM-FILE.json").exit_code, 0);
  const std::string command = "cd '" + Path(".") +
                              "' && '" COLOCATE_BINARY
                              "' screen linearize --grid - --out FROM-STDIN.json < GRID.csv";
  ASSERT_EQ(std::system(command.c_str()), 0);
  const io::Json from_file = io::ReadJsonFile(Path("FROM-FILE.json"));
  const io::Json from_stdin = io::ReadJsonFile(Path("FROM-STDIN.json"));
  EXPECT_EQ(from_stdin.at("homography"), from_file.at("homography"));
  EXPECT_EQ(from_stdin.at("grid_file"), "-");
  // One standard input serves one input: a second "-" is refused, not read as empty.
  ASSERT_EQ(
      Colocate("phantom simulate --seed 1 --out-model M.json --out-samples S.csv --truth T.json")
          .exit_code,
      0);
  const std::string twice = "cd '" + Path(".") +
                            "' && '" COLOCATE_BINARY
                            "' phantom calibrate --model - --samples - --out R.json < M.json "
                            "> TWICE.txt 2>&1";
  EXPECT_NE(std::system(twice.c_str()), 0);
  std::ifstream in(Path("TWICE.txt"));
  const std::string said((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(said.find("standard input (-) was already read"), std::string::npos) << said;
}

TEST_F(RegistrationCliTest, HotspotPivotEndToEnd) {
  ASSERT_EQ(Colocate("hotspot simulate --seed 4 --out POSES.csv --truth T.json").exit_code, 0);
  const CommandRun run = Colocate("hotspot pivot --poses POSES.csv --out HOTSPOT.json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("rms"), std::string::npos);
  const io::Json result = io::ReadJsonFile(Path("HOTSPOT.json"));
  const io::Json truth = io::ReadJsonFile(Path("T.json"));
  EXPECT_LT((Vec(result, "tip_offset_mm") - Vec(truth, "tip_offset_mm")).norm(), 1.0);
  EXPECT_LT((Vec(result, "pivot_mm") - Vec(truth, "pivot_mm")).norm(), 1.0);
  EXPECT_EQ(result.at("sample_count").get<int>(), 24);
  for (const char* key : {"tip_offset_stddev_mm", "pivot_stddev_mm"}) Vec(result, key);
  EXPECT_GT(result.at("rms_residual_mm").get<double>(),
            result.at("mean_residual_mm").get<double>());
  EXPECT_EQ(result.at("lifecycle"), "active");
  EXPECT_TRUE(result.at("acceptance").at("accepted").get<bool>());
}

// Issue 12: the Fastrak left in inches, its default. The fit finds a 25 times shorter tip and
// residuals far below the declared noise: written, but only as a candidate (exit 3), named so.
TEST_F(RegistrationCliTest, APivotInInchesIsWrittenOnlyAsACandidate) {
  ASSERT_EQ(Colocate("hotspot simulate --seed 4 --out POSES.csv").exit_code, 0);
  const io::CsvTable mm = io::CsvTable::ReadFile(Path("POSES.csv"));
  std::string inches = "qw,qx,qy,qz,px_mm,py_mm,pz_mm\n";
  for (std::size_t row = 0; row < mm.row_count(); ++row) {
    for (const char* column : {"qw", "qx", "qy", "qz"}) {
      inches += std::to_string(mm.Number(row, column)) + ",";
    }
    inches += std::to_string(mm.Number(row, "px_mm") / 25.4) + "," +
              std::to_string(mm.Number(row, "py_mm") / 25.4) + "," +
              std::to_string(mm.Number(row, "pz_mm") / 25.4) + "\n";
  }
  Write("INCHES.csv", inches);
  const CommandRun run = Colocate("hotspot pivot --poses INCHES.csv --out HOTSPOT.json");
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_NE(run.output.find("candidate: chi2_per_dof"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("positions look like inches"), std::string::npos) << run.output;
  EXPECT_EQ(io::ReadJsonFile(Path("HOTSPOT.json")).at("lifecycle"), "candidate");
}

TEST_F(RegistrationCliTest, HotspotPivotRobustLossReportsOutlierLines) {
  ASSERT_EQ(Colocate("hotspot simulate --seed 3 --count 30 --outlier-fraction 0.15 --form matrix "
                     "--out POSES.csv --truth T.json")
                .exit_code,
            0);
  const CommandRun run =
      Colocate("hotspot pivot --poses POSES.csv --loss huber:1.0 --out HOTSPOT.json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const io::Json result = io::ReadJsonFile(Path("HOTSPOT.json"));
  const io::Json truth = io::ReadJsonFile(Path("T.json"));
  ASSERT_FALSE(truth.at("outliers").empty());
  EXPECT_EQ(result.at("outliers"), truth.at("outliers"));
  // Data row i is file line i + 2 (the header is line 1).
  const int first = truth.at("outliers")[0].get<int>();
  EXPECT_EQ(result.at("outlier_lines")[0].get<int>(), first + 2);
  EXPECT_NE(run.output.find("POSES.csv line " + std::to_string(first + 2)), std::string::npos);
}

TEST_F(RegistrationCliTest, HotspotPivotRefusesBadFilesWithClearErrors) {
  Write("STATIC.csv",
        "qw,qx,qy,qz,px_mm,py_mm,pz_mm\n1,0,0,0,1,2,3\n1,0,0,0,1,2,3.5\n1,0,0,0,1.2,2,3\n"
        "1,0,0,0,1,2.1,3\n1,0,0,0,1,2,3.1\n");
  CommandRun run = Colocate("hotspot pivot --poses STATIC.csv --out H.json");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("do not span enough"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("minimum 10 deg"), std::string::npos) << run.output;
  Write("NAN.csv", "qw,qx,qy,qz,px_mm,py_mm,pz_mm\n1,0,0,0,1,NaN,3\n");
  run = Colocate("hotspot pivot --poses NAN.csv --out H.json");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("NAN.csv line 2, column 'py_mm'"), std::string::npos) << run.output;
  Write("SKEW.csv",
        "R00,R01,R02,R10,R11,R12,R20,R21,R22,px_mm,py_mm,pz_mm\n1,0,0,0,1,0,0,0,1.1,0,0,0\n");
  run = Colocate("hotspot pivot --poses SKEW.csv --out H.json");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("SKEW.csv line 2, columns R00..R22: matrix is not a rotation"),
            std::string::npos)
      << run.output;
  run = Colocate("hotspot pivot --poses SKEW.csv --loss tukey:2 --out H.json");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("--loss"), std::string::npos);
  EXPECT_FALSE(std::ifstream(Path("H.json")).good()) << "no result may be written on error";
}

TEST_F(RegistrationCliTest, HotspotTouchEndToEnd) {
  ASSERT_EQ(Colocate("hotspot simulate --kind touch --seed 2 --count 10 --out TOUCHES.csv "
                     "--truth T.json")
                .exit_code,
            0);
  const CommandRun run = Colocate("hotspot touch --touches TOUCHES.csv --out PINCH.json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const io::Json result = io::ReadJsonFile(Path("PINCH.json"));
  const io::Json truth = io::ReadJsonFile(Path("T.json"));
  EXPECT_LT((Vec(result, "hotspot_offset_mm") - Vec(truth, "hotspot_offset_mm")).norm(), 1.0);
  EXPECT_EQ(result.at("sample_count").get<int>(), 10);
}

// Touches read through a tracker whose correction left 1 mm of smooth distortion: the
// distortion shows in the residuals, so undeclared it is refused as a noise model set too
// low (a right result held back); declared (--residual-distortion-mm, as the server's noise
// option), the result is active and its standard deviations cover the error against the truth.
TEST_F(RegistrationCliTest, HotspotTouchWithDeclaredResidualDistortionIsActiveAndCoversTheTruth) {
  ASSERT_EQ(Colocate("hotspot simulate --kind touch --seed 1 --residual-distortion-mm 1.0 "
                     "--out TOUCHES.csv --truth T.json")
                .exit_code,
            0);
  CommandRun run = Colocate("hotspot touch --touches TOUCHES.csv --out UNDECLARED.json");
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_NE(run.output.find("chi2_per_dof"), std::string::npos) << run.output;

  run = Colocate("hotspot touch --touches TOUCHES.csv --residual-distortion-mm 1.0 --out H.json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const io::Json result = io::ReadJsonFile(Path("H.json"));
  const io::Json undeclared = io::ReadJsonFile(Path("UNDECLARED.json"));
  EXPECT_EQ(result.at("lifecycle"), "active");
  const Eigen::Vector3d error =
      Vec(result, "hotspot_offset_mm") - Vec(io::ReadJsonFile(Path("T.json")), "hotspot_offset_mm");
  const Eigen::Vector3d sd = Vec(result, "hotspot_offset_stddev_mm");
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_LT(std::abs(error[axis]), 3.0 * sd[axis]) << "axis " << axis;
    EXPECT_GT(sd[axis], Vec(undeclared, "hotspot_offset_stddev_mm")[axis])
        << "the declared distortion is not in the covariance";
  }
}

TEST_F(RegistrationCliTest, ViewEyeAndHeadEndToEnd) {
  ASSERT_EQ(Colocate("view simulate --seed 5 --eye left --out AL.csv --truth TL.json").exit_code,
            0);
  ASSERT_EQ(
      Colocate("view simulate --seed 6 --eye right --form matrix --out AR.csv --truth TR.json")
          .exit_code,
      0);
  CommandRun run = Colocate("view eye --alignments AL.csv --eye left --out EYE_L.json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  run = Colocate("view eye --alignments AR.csv --eye right --out EYE_R.json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const io::Json left = io::ReadJsonFile(Path("EYE_L.json"));
  const io::Json truth_left = io::ReadJsonFile(Path("TL.json"));
  EXPECT_LT((Vec(left, "eye_offset_mm") - Vec(truth_left, "eye_offset_mm")).norm(), 2.0);
  EXPECT_EQ(left.at("sample_count").get<int>(), 12);
  Vec(left, "eye_offset_stddev_mm");
  EXPECT_GT(left.at("condition_number").get<double>(), 1.0);

  const double truth_separation = truth_left.at("eye_separation_mm").get<double>();
  run = Colocate("view head --left EYE_L.json --right EYE_R.json --pupillometer-mm " +
                 io::FormatNumber(truth_separation) + " --out HEAD.json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const io::Json head = io::ReadJsonFile(Path("HEAD.json"));
  EXPECT_NEAR(head.at("eye_separation_mm").get<double>(), truth_separation, 1.5);
  EXPECT_TRUE(head.at("pupillometer_consistent").get<bool>());

  run = Colocate("view head --left EYE_L.json --right EYE_R.json --pupillometer-mm " +
                 io::FormatNumber(truth_separation + 6.0) + " --out HEAD2.json");
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_NE(run.output.find("warning"), std::string::npos) << run.output;
  EXPECT_FALSE(io::ReadJsonFile(Path("HEAD2.json")).at("pupillometer_consistent").get<bool>());

  run = Colocate("view head --left EYE_R.json --right EYE_L.json --out HEAD3.json");
  EXPECT_EQ(run.exit_code, 2) << run.output;
}

// Issue 12: `view eye` decides as the server's view solve does: alignments far noisier than the
// declared model (here declared a hundredth of what the simulated devices do) are written, but
// only as a candidate (exit 3), the reason on stderr.
TEST_F(RegistrationCliTest, AnEyeWhoseResidualsTheNoiseModelCannotExplainIsACandidate) {
  ASSERT_EQ(Colocate("view simulate --seed 5 --eye left --out AL.csv --truth TL.json").exit_code,
            0);
  const CommandRun run = Colocate(
      "view eye --alignments AL.csv --eye left --out EYE.json --tracker-position-mm 0.01 "
      "--tracker-orientation-deg 0.001 --phantom-tip-mm 0.01 --marker-mm 0.01 "
      "--alignment-angle-deg 0.0001");
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_NE(run.output.find("candidate: chi2_per_dof "), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("larger than the noise model allows"), std::string::npos) << run.output;
  const io::Json eye = io::ReadJsonFile(Path("EYE.json"));
  EXPECT_EQ(eye.at("lifecycle"), "candidate");
  // With the defaults, the same alignments are active (exit 0).
  EXPECT_EQ(Colocate("view eye --alignments AL.csv --eye left --out EYE2.json").exit_code, 0);
  EXPECT_EQ(io::ReadJsonFile(Path("EYE2.json")).at("lifecycle"), "active");
}

TEST_F(RegistrationCliTest, ViewEyeRefusesParallelLines) {
  // The same marker and tip every time, the head only shifted: all lines parallel.
  std::string text = "qw,qx,qy,qz,px_mm,py_mm,pz_mm,mx_mm,my_mm,mz_mm,qx_mm,qy_mm,qz_mm\n";
  for (int i = 0; i < 6; ++i) {
    text +=
        "1,0,0,0," + std::to_string(10 * i) + ",0,600,0,0,0," + std::to_string(5 * i) + ",0,300\n";
  }
  Write("ALIGN.csv", text);
  const CommandRun run = Colocate("view eye --alignments ALIGN.csv --out EYE.json");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("nearly parallel"), std::string::npos) << run.output;
}

TEST_F(RegistrationCliTest, WorldFrameAndItsRefusals) {
  CommandRun run = Colocate(
      "world frame --origin 10,20,30 --x-axis 1,0,0 --y-axis 0.1,1,0 --left-handed --out W.json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const io::Json world = io::ReadJsonFile(Path("W.json"));
  EXPECT_EQ(world.at("handedness").get<std::string>(), "left");
  EXPECT_LT((Vec(world, "z_axis") - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
  EXPECT_LT((Vec(world, "y_axis") - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);
  EXPECT_EQ(world.at("lifecycle"), "active");  // one definition is taken as given
  EXPECT_EQ(world.at("sample_count"), 1);
  run = Colocate("world frame --origin 0,0,0 --x-axis 1,0,0 --y-axis 1,0.01,0 --out W2.json");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("nearly parallel"), std::string::npos) << run.output;
  run = Colocate("world frame --origin 0,0 --x-axis 1,0,0 --y-axis 0,1,0 --out W3.json");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("--origin"), std::string::npos) << run.output;
}

// Issue 12: repeated definitions of one frame are combined as the server combines repeated
// samples, and origins that disagree keep it a candidate: written, exit 3, the reason on stderr.
TEST_F(RegistrationCliTest, RepeatedWorldDefinitionsMustAgree) {
  CommandRun run = Colocate(
      "world frame --origin 9,20,30 --x-axis 1,0,0 --y-axis 0,1,0 --origin 11,20,30 --x-axis "
      "1,0.02,0 --y-axis 0,1,0.02 --out W.json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("2 definitions, origins 1.00 mm RMS from their mean"),
            std::string::npos)
      << run.output;
  const io::Json world = io::ReadJsonFile(Path("W.json"));
  EXPECT_LT((Vec(world, "origin_mm") - Eigen::Vector3d(10, 20, 30)).norm(), 1e-12);
  EXPECT_EQ(world.at("sample_count"), 2);
  EXPECT_DOUBLE_EQ(world.at("origin_rms_mm").get<double>(), 1.0);
  EXPECT_EQ(world.at("lifecycle"), "active");

  run = Colocate(
      "world frame --origin 5,20,30 --x-axis 1,0,0 --y-axis 0,1,0 --origin 15,20,30 --x-axis "
      "1,0,0 --y-axis 0,1,0 --out FAR.json");
  EXPECT_EQ(run.exit_code, 3) << run.output;
  // Origins 10 mm apart against the declared touch noise (0.67 mm per axis): a chi-square.
  EXPECT_NE(run.output.find("candidate: chi2_per_dof "), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("residuals larger than the noise model allows"), std::string::npos)
      << run.output;
  const io::Json far = io::ReadJsonFile(Path("FAR.json"));
  EXPECT_EQ(far.at("lifecycle"), "candidate");
  EXPECT_FALSE(far.at("acceptance").at("accepted").get<bool>());
  // The declared noise is the user's to set: a tip of 5 mm explains the spread, and then the
  // workspace's predicted error is what a 5 mm tip gives, unless its limit is loosened too.
  run = Colocate(
      "world frame --origin 5,20,30 --x-axis 1,0,0 --y-axis 0,1,0 --origin 15,20,30 --x-axis "
      "1,0,0 --y-axis 0,1,0 --phantom-tip-mm 5 --out LOOSE.json");
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_NE(run.output.find("candidate: point_stddev_mm 6.13 > 3.00"), std::string::npos)
      << run.output;
  run = Colocate(
      "world frame --origin 5,20,30 --x-axis 1,0,0 --y-axis 0,1,0 --origin 15,20,30 --x-axis "
      "1,0,0 --y-axis 0,1,0 --phantom-tip-mm 5 --max-point-stddev-mm 8 --out LOOSE.json");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  // Touched axis points 20 mm from the origin fix the axes too poorly for the workspace; a y
  // point 20 degrees off perpendicular is not on the axis meant.
  run = Colocate(
      "world frame --origin 0,0,0 --x-axis 20,0,0 --y-axis 0,20,0 --axis-points --out "
      "SHORT.json");
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_NE(run.output.find("candidate: point_stddev_mm "), std::string::npos) << run.output;
  run = Colocate(
      "world frame --origin 0,0,0 --x-axis 150,0,0 --y-axis -51.303,140.954,0 --axis-points --out "
      "SKEW.json");
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_NE(run.output.find("y_adjustment_deg 20."), std::string::npos) << run.output;

  run = Colocate(
      "world frame --origin 0,0,0 --x-axis 1,0,0 --y-axis 0,1,0 --origin 1,0,0 --out W2.json");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("the same number of times (2, 1, 1)"), std::string::npos) << run.output;
  EXPECT_FALSE(Exists("W2.json"));
}

// --json prints the very result --out wrote, for scripts, instead of the human report.
TEST_F(RegistrationCliTest, JsonPrintsTheResultItWrote) {
  ASSERT_EQ(Colocate("hotspot simulate --seed 4 --out POSES.csv").exit_code, 0);
  ASSERT_EQ(
      Colocate("hotspot simulate --kind touch --seed 2 --count 10 --out TOUCHES.csv").exit_code, 0);
  ASSERT_EQ(Colocate("view simulate --seed 5 --eye left --out AL.csv").exit_code, 0);
  ASSERT_EQ(Colocate("view simulate --seed 6 --eye right --out AR.csv").exit_code, 0);
  ASSERT_EQ(Colocate("screen simulate --seed 2 --markers 3 --out CORNERS.csv --grid-out GRID.csv")
                .exit_code,
            0);
  const std::vector<std::pair<std::string, std::string>> commands = {
      {"hotspot pivot --poses POSES.csv", "P.json"},
      {"hotspot touch --touches TOUCHES.csv", "T.json"},
      {"view eye --alignments AL.csv --eye left", "EYE_L.json"},
      {"view eye --alignments AR.csv --eye right", "EYE_R.json"},
      {"view head --left EYE_L.json --right EYE_R.json", "HEAD.json"},
      {"world frame --origin 10,20,30 --x-axis 1,0,0 --y-axis 0,1,0", "W.json"},
      {"screen register --corners CORNERS.csv --width-mm 1200 --height-mm 900", "S.json"},
      {"screen linearize --grid GRID.csv", "LIN.json"},
  };
  for (const auto& [command, out] : commands) {
    const CommandRun run = Colocate(command + " --out " + out + " --json");
    ASSERT_EQ(run.exit_code, 0) << command << "\n" << run.output;
    io::Json printed;
    try {
      printed = io::Json::parse(run.output);
    } catch (const std::exception& e) {
      FAIL() << command << ": stdout is not JSON alone: " << e.what() << "\n" << run.output;
    }
    EXPECT_EQ(printed, io::ReadJsonFile(Path(out))) << command;
  }
  EXPECT_EQ(Colocate("hotspot pivot --poses POSES.csv --out P.json --json yes").exit_code, 2);
}

TEST_F(RegistrationCliTest, ScreenRegisterAndLinearizeEndToEnd) {
  ASSERT_EQ(Colocate("screen simulate --seed 2 --markers 3 --out CORNERS.csv --grid-out GRID.csv "
                     "--truth T.json")
                .exit_code,
            0);
  CommandRun run = Colocate(
      "screen register --corners CORNERS.csv --width-mm 1200 --height-mm 900 --out SCREEN.json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const io::Json screen = io::ReadJsonFile(Path("SCREEN.json"));
  const io::Json truth = io::ReadJsonFile(Path("T.json"));
  Eigen::Vector3d t_truth, t_fit;
  for (int i = 0; i < 3; ++i) {
    t_truth(i) = truth.at("X_screen_phantom")[i][3].get<double>();
    t_fit(i) = screen.at("X_screen_phantom")[i][3].get<double>();
  }
  EXPECT_LT((t_truth - t_fit).norm(), 1.5);
  EXPECT_EQ(screen.at("sample_count").get<int>(), 7);
  EXPECT_EQ(screen.at("lifecycle"), "active");
  EXPECT_EQ(screen.at("acceptance").at("checks")[0].at("name"), "corner_stddev_mm");
  EXPECT_GT(screen.at("acceptance").at("dof").get<int>(), 0);  // the chi-square's
  run = Colocate(
      "screen register --corners CORNERS.csv --width-mm 1000 --height-mm 900 --out BAD.json");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("check the width, height"), std::string::npos) << run.output;

  run = Colocate("screen linearize --grid GRID.csv --out LIN.json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const io::Json lin = io::ReadJsonFile(Path("LIN.json"));
  EXPECT_LT(lin.at("rms_corrected_mm").get<double>(), 0.6);
  EXPECT_GT(lin.at("rms_uncorrected_mm").get<double>(), 5.0);
  EXPECT_EQ(lin.at("lifecycle"), "active");
  EXPECT_GT(lin.at("acceptance").at("dof").get<int>(), 0);
}

// Issue 12: a registration or linearisation the acceptance keeps back is written as a candidate,
// exit 3, with the reason on stderr, as the server would keep it.
TEST_F(RegistrationCliTest, ScreenResultsKeptBackAreWrittenAsCandidates) {
  ASSERT_EQ(Colocate("screen simulate --seed 2 --markers 3 --out CORNERS.csv --grid-out GRID.csv")
                .exit_code,
            0);
  // Touches with 0.5 mm noise per axis are consistent with the declared 0.67 mm ...
  CommandRun run = Colocate(
      "screen register --corners CORNERS.csv --width-mm 1200 --height-mm 900 --out OK.json");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(io::ReadJsonFile(Path("OK.json")).at("lifecycle"), "active");
  // ... not with a PHANToM and markers declared ten times better.
  run = Colocate(
      "screen register --corners CORNERS.csv --width-mm 1200 --height-mm 900 --phantom-tip-mm "
      "0.06 --marker-mm 0.03 --out SCREEN.json");
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_NE(run.output.find("candidate: chi2_per_dof "), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("residuals larger than the noise model allows"), std::string::npos)
      << run.output;
  EXPECT_EQ(io::ReadJsonFile(Path("SCREEN.json")).at("lifecycle"), "candidate");
  // The corners' predicted error against a limit set tighter than four touches reach.
  run = Colocate(
      "screen register --corners CORNERS.csv --width-mm 1200 --height-mm 900 "
      "--max-corner-stddev-mm 0.1 --out TIGHT.json");
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_NE(run.output.find("candidate: corner_stddev_mm "), std::string::npos) << run.output;

  // The projective map alone leaves the raster's bend: residuals the reading noise cannot
  // explain.
  run = Colocate("screen linearize --grid GRID.csv --degree 0 --out KEYSTONE.json");
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_NE(run.output.find("candidate: chi2_per_dof "), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("residuals larger than the noise model allows"), std::string::npos)
      << run.output;
  const io::Json keystone = io::ReadJsonFile(Path("KEYSTONE.json"));
  EXPECT_EQ(keystone.at("lifecycle"), "candidate");
  EXPECT_GT(keystone.at("acceptance").at("chi2_per_dof").get<double>(),
            keystone.at("acceptance").at("chi2_critical_per_dof").get<double>());
  // The reading error declared far too high: residuals far below it.
  run = Colocate("screen linearize --grid GRID.csv --marker-mm 20 --out HIGH.json");
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_NE(run.output.find("far below 1"), std::string::npos) << run.output;
  EXPECT_EQ(io::ReadJsonFile(Path("HIGH.json")).at("lifecycle"), "candidate");

  EXPECT_EQ(Colocate("screen linearize --grid GRID.csv --marker-mm 0 --out X.json").exit_code, 2);
  EXPECT_EQ(Colocate("screen register --corners CORNERS.csv --width-mm 1200 --height-mm 900 "
                     "--max-corner-stddev-mm -1 --out X.json")
                .exit_code,
            2);
  EXPECT_FALSE(Exists("X.json"));
}

TEST_F(RegistrationCliTest, DistortionMapsAsData) {
  CommandRun run = Colocate(
      "view distortion-map --kind orientation --angle-deg 10 --columns 5 --rows 4 "
      "--out MAP.csv");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const io::CsvTable map = io::CsvTable::ReadFile(Path("MAP.csv"));
  EXPECT_EQ(map.row_count(), 20u);
  map.RequireColumns({"ex_mm", "ez_mm", "fx_mm", "fz_mm", "error_mm", "approx_error_mm"});
  run = Colocate("view distortion-map --kind position --eps-mm 20,10 --out MAP5.csv");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const io::CsvTable map5 = io::CsvTable::ReadFile(Path("MAP5.csv"));
  for (std::size_t r = 0; r < map5.row_count(); ++r) {
    EXPECT_NEAR(map5.Number(r, "error_mm"), map5.Number(r, "approx_error_mm"), 1e-9);
  }
}

TEST_F(RegistrationCliTest, HelpAndUsageErrors) {
  for (const char* command :
       {"hotspot pivot", "hotspot touch", "hotspot simulate", "view eye", "view head",
        "view simulate", "world frame", "screen register", "screen linearize", "screen simulate"}) {
    const CommandRun run = Colocate(std::string(command) + " --help");
    EXPECT_EQ(run.exit_code, 0) << command;
    EXPECT_NE(run.output.find("usage: colocate"), std::string::npos) << command;
  }
  EXPECT_EQ(Colocate("hotspot pivot --poses P.csv --bogus 1 --out H.json").exit_code, 2);
  EXPECT_EQ(Colocate("hotspot spin").exit_code, 2);
  EXPECT_EQ(Colocate("view eye --out EYE.json").exit_code, 2);
  const CommandRun missing = Colocate("hotspot pivot --poses NOPE.csv --out H.json");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("NOPE.csv"), std::string::npos);
}

}  // namespace
}  // namespace colocate
