// `colocate phantom ...` run as a user runs it: a real process, real files.
#include <gtest/gtest.h>

#include "clients/io/csv_table.hpp"
#include "clients/io/json_file.hpp"
#include "tests/clients/cli/cli_test_fixture.hpp"

namespace colocate {
namespace {

using PhantomCliTest = testing::CliTest;

TEST_F(PhantomCliTest, SimulateCalibratePredictEndToEnd) {
  std::string out;
  ASSERT_EQ(Run("phantom simulate --seed 2 --out-model MODEL.json --out-samples SAMPLES.csv "
                "--truth TRUTH.json",
                &out),
            0)
      << out;
  ASSERT_EQ(Run("phantom calibrate --model MODEL.json --samples SAMPLES.csv --mode full "
                "--validate every-third --out RESULT.json",
                &out),
            0)
      << out;
  // The Figure 7 comparison: nominal, offsets and full side by side, and each sample's errors.
  EXPECT_NE(out.find("nominal   offsets      full"), std::string::npos) << out;
  EXPECT_NE(out.find("held-out samples  rms (mm)"), std::string::npos) << out;
  EXPECT_NE(out.find("held-out"), std::string::npos);

  const io::Json result = io::ReadJsonFile(Path("RESULT.json"));
  EXPECT_EQ(result["kind"], "phantom");
  EXPECT_EQ(result["mode"], "full");
  EXPECT_EQ(result["estimated"].size(), 27u);
  EXPECT_LT(result["validation"]["calibrated"]["rms_mm"].get<double>(), 1.2);
  EXPECT_GT(result["validation"]["nominal"]["rms_mm"].get<double>(), 10.0);
  EXPECT_EQ(result["model"]["links"].size(), 8u);
  EXPECT_EQ(result["std_dev"].size(), 8u);

  // Predictions of the calibrated table land on the grid points (to the noise level).
  ASSERT_EQ(Run("phantom predict --params RESULT.json --samples SAMPLES.csv --out PRED.csv", &out),
            0)
      << out;
  const io::CsvTable samples = io::CsvTable::ReadFile(Path("SAMPLES.csv"));
  auto rms_to_grid_points = [&](const std::string& name) {
    const io::CsvTable predictions = io::CsvTable::ReadFile(Path(name));
    EXPECT_EQ(predictions.header(), (std::vector<std::string>{"x_mm", "y_mm", "z_mm"}));
    EXPECT_EQ(predictions.row_count(), samples.row_count());
    double sum_sq = 0.0;
    for (std::size_t i = 0; i < samples.row_count(); ++i) {
      const double dx = predictions.Number(i, "x_mm") - samples.Number(i, "qx_mm");
      const double dy = predictions.Number(i, "y_mm") - samples.Number(i, "qy_mm");
      const double dz = predictions.Number(i, "z_mm") - samples.Number(i, "qz_mm");
      sum_sq += dx * dx + dy * dy + dz * dz;
    }
    return std::sqrt(sum_sq / static_cast<double>(samples.row_count()));
  };
  const double calibrated = rms_to_grid_points("PRED.csv");
  EXPECT_LT(calibrated, 1.2);
  // --json: the same predictions, each with its line and grid, on standard output.
  ASSERT_EQ(Run("phantom predict --params RESULT.json --samples SAMPLES.csv --out PRED2.csv --json",
                &out),
            0)
      << out;
  const io::Json predicted = io::Json::parse(out);
  ASSERT_EQ(predicted["predictions"].size(), samples.row_count());
  const io::CsvTable written = io::CsvTable::ReadFile(Path("PRED2.csv"));
  EXPECT_NEAR(predicted["predictions"][3]["tip_mm"][1].get<double>(), written.Number(3, "y_mm"),
              1e-6);
  EXPECT_EQ(predicted["predictions"][3]["line"], samples.LineNumber(3));

  // The true table (TRUTH.json reads as parameters too) is as far from the grid points as the
  // placement noise; the calibrated one is not much closer, so it did not fit the noise.
  ASSERT_EQ(Run("phantom predict --params TRUTH.json --samples SAMPLES.csv --out TRUE.csv", &out),
            0)
      << out;
  const double truth = rms_to_grid_points("TRUE.csv");
  EXPECT_GT(truth, 0.4);
  EXPECT_LT(truth, 1.2);
  EXPECT_GT(calibrated, 0.7 * truth);
}

TEST_F(PhantomCliTest, JsonSummaryForScripts) {
  std::string out;
  ASSERT_EQ(Run("phantom simulate --seed 1 --out-model M.json --out-samples S.csv", &out), 0);
  // Offsets alone miss held-out points by ~4.5 mm: written, but only as a candidate (exit 3).
  ASSERT_EQ(Run("phantom calibrate --model M.json --samples S.csv --mode offsets --json "
                "--validate kfold:4 --out R.json",
                &out),
            3)
      << out;
  const io::Json summary = io::Json::parse(out.substr(0, out.rfind('}') + 1));
  EXPECT_EQ(summary["mode"], "offsets");
  EXPECT_EQ(summary["lifecycle"], "candidate");
  EXPECT_EQ(io::ReadJsonFile(Path("R.json"))["lifecycle"], "candidate");
  EXPECT_NE(out.find("candidate: heldout_rms_mm "), std::string::npos) << out;
  EXPECT_EQ(summary["samples"], 57);
  EXPECT_GT(summary["comparison"]["nominal"]["fitted"]["rms_mm"].get<double>(),
            summary["comparison"]["offsets"]["fitted"]["rms_mm"].get<double>());
  EXPECT_GT(summary["comparison"]["offsets"]["held_out"]["rms_mm"].get<double>(),
            summary["comparison"]["full"]["held_out"]["rms_mm"].get<double>());
  EXPECT_EQ(io::ReadJsonFile(Path("R.json"))["validation"]["folds"].size(), 4u);
}

TEST_F(PhantomCliTest, AbsoluteThirdEncoderRoundTripsThroughTheModelFile) {
  std::string out;
  ASSERT_EQ(Run("phantom simulate --seed 4 --joint3 absolute --out-model M.json --out-samples "
                "S.csv",
                &out),
            0);
  EXPECT_EQ(io::ReadJsonFile(Path("M.json"))["joint3"], "absolute");
  ASSERT_EQ(Run("phantom calibrate --model M.json --samples S.csv --mode full --validate "
                "every-third --out R.json",
                &out),
            0)
      << out;
  const io::Json result = io::ReadJsonFile(Path("R.json"));
  EXPECT_LT(result["metrics"]["calibrated"]["rms_mm"].get<double>(), 1.0);
  EXPECT_EQ(result["lifecycle"], "active");
  EXPECT_TRUE(result["acceptance"]["accepted"].get<bool>()) << result["acceptance"].dump();
}

TEST_F(PhantomCliTest, BadSamplesAreRefusedNamingLineAndColumnAndWriteNothing) {
  std::string out;
  ASSERT_EQ(Run("phantom simulate --seed 1 --out-model M.json --out-samples S.csv", &out), 0);
  std::string samples = Read("S.csv");
  // Line 4 (the third data row): a NaN joint reading.
  std::size_t line_start = 0;
  for (int line = 1; line < 4; ++line) line_start = samples.find('\n', line_start) + 1;
  const std::size_t last_comma = samples.find_last_of(',', samples.find('\n', line_start));
  Write("NAN.csv",
        samples.substr(0, last_comma + 1) + "nan" + samples.substr(samples.find('\n', line_start)));
  EXPECT_EQ(
      Run("phantom calibrate --model M.json --samples NAN.csv --mode full --out R.json", &out), 1);
  EXPECT_NE(out.find("NAN.csv line 4, column 'psi6_rad'"), std::string::npos) << out;
  EXPECT_NE(out.find("not a finite number"), std::string::npos) << out;
  EXPECT_FALSE(Exists("R.json"));

  Write("SHORT.csv",
        "grid,qx_mm,qy_mm,qz_mm,psi1_rad,psi2_rad,psi3_rad,psi4_rad,psi5_rad,psi6_rad\n"
        "1,0,0,0,0.1,0.2,0.3,0.4,0.5\n");
  EXPECT_EQ(Run("phantom calibrate --model M.json --samples SHORT.csv --out R.json", &out), 1);
  EXPECT_NE(out.find("SHORT.csv line 2: 9 columns, the header has 10"), std::string::npos) << out;

  Write("MISSING.csv", "grid,qx_mm,qy_mm,psi1_rad\n1,0,0,0\n");
  EXPECT_EQ(Run("phantom calibrate --model M.json --samples MISSING.csv --out R.json", &out), 1);
  EXPECT_NE(out.find("missing column(s) 'qz_mm'"), std::string::npos) << out;
  EXPECT_FALSE(Exists("R.json"));
}

TEST_F(PhantomCliTest, ModelFileWithAnUnknownKeyIsRefused) {
  std::string out;
  ASSERT_EQ(Run("phantom simulate --seed 1 --out-model M.json --out-samples S.csv", &out), 0);
  io::Json model = io::ReadJsonFile(Path("M.json"));
  model["links"][3]["theta_deg"] = 0.0;
  Write("BAD.json", model.dump());
  EXPECT_EQ(Run("phantom calibrate --model BAD.json --samples S.csv --out R.json", &out), 1);
  EXPECT_NE(out.find("BAD.json.links[3]: unknown key 'theta_deg'"), std::string::npos) << out;

  model = io::ReadJsonFile(Path("M.json"));
  model["links"][7]["estimate"].push_back("psi");
  Write("BAD2.json", model.dump());
  EXPECT_EQ(Run("phantom calibrate --model BAD2.json --samples S.csv --out R.json", &out), 1);
  EXPECT_NE(out.find("unknown table entry 'psi'"), std::string::npos) << out;

  model = io::ReadJsonFile(Path("M.json"));
  model["links"].erase(model["links"].begin() + 5);
  Write("BAD3.json", model.dump());
  EXPECT_EQ(Run("phantom calibrate --model BAD3.json --samples S.csv --out R.json", &out), 1);
  EXPECT_NE(out.find("7 rows, expected eight"), std::string::npos) << out;
  EXPECT_FALSE(Exists("R.json"));
}

TEST_F(PhantomCliTest, UsageErrorsExitTwoWithHelp) {
  std::string out;
  EXPECT_EQ(Run("phantom calibrate --model M.json", &out), 2);
  EXPECT_NE(out.find("--out is required"), std::string::npos) << out;
  EXPECT_EQ(Run("phantom calibrate --modle M.json --out R.json", &out), 2);
  EXPECT_NE(out.find("unknown option --modle"), std::string::npos) << out;
  EXPECT_EQ(Run("phantom frobnicate", &out), 2);
  EXPECT_EQ(Run("phantom calibrate --help", &out), 0);
  EXPECT_NE(out.find("--validate every-third|kfold:K"), std::string::npos) << out;
  EXPECT_EQ(Run("phantom calibrate --model M.json --samples S.csv --mode fast --out R.json", &out),
            2);  // the option is checked before the (missing) files are read
  EXPECT_NE(out.find("--mode: unknown calibration mode 'fast'"), std::string::npos) << out;
  // A bad option value is a usage error like an unknown option, whatever the files hold.
  ASSERT_EQ(Run("phantom simulate --seed 1 --out-model UM.json --out-samples US.csv", &out), 0);
  for (const char* bad : {"--mode bogus", "--validate kfold:x", "--loss bogus"}) {
    EXPECT_EQ(
        Run(std::string("phantom calibrate --model UM.json --samples US.csv --out UR.json ") + bad,
            &out),
        2)
        << bad << "\n"
        << out;
    EXPECT_NE(out.find(std::string(bad).substr(0, std::string(bad).find(' ')) + ":"),
              std::string::npos)
        << out;
  }
  EXPECT_FALSE(Exists("UR.json"));
}

TEST_F(PhantomCliTest, RobustLossListsOutliersInTheResult) {
  std::string out;
  ASSERT_EQ(Run("phantom simulate --seed 3 --out-model M.json --out-samples S.csv", &out), 0);
  io::CsvTable table = io::CsvTable::ReadFile(Path("S.csv"));
  // Move sample 5's grid point by 30 mm: as if the probe sat in the neighbouring hole.
  std::string text = Read("S.csv");
  std::size_t line_start = 0;
  for (int line = 1; line < 7; ++line) line_start = text.find('\n', line_start) + 1;
  const std::size_t first_comma = text.find(',', line_start);
  const std::size_t second_comma = text.find(',', first_comma + 1);
  const double qx = table.Number(5, "qx_mm") + 30.0;
  text = text.substr(0, first_comma + 1) + std::to_string(qx) + text.substr(second_comma);
  Write("S2.csv", text);
  // Nothing held out: written, but only as a candidate (exit 3), with the reason; the slipped
  // sample is set aside by the loss and out of the residuals' test.
  ASSERT_EQ(
      Run("phantom calibrate --model M.json --samples S2.csv --loss huber:1.0 --out R.json", &out),
      3)
      << out;
  EXPECT_NE(out.find("candidate: not validated (validate none)"), std::string::npos) << out;
  const io::Json result = io::ReadJsonFile(Path("R.json"));
  EXPECT_EQ(result["lifecycle"], "candidate");
  EXPECT_EQ(result["acceptance"]["outliers"], 1);
  ASSERT_EQ(result["outliers"].size(), 1u) << result["outliers"].dump();
  EXPECT_EQ(result["outliers"][0], 5);
  EXPECT_EQ(result["options"]["loss"], "huber:1");
}

}  // namespace
}  // namespace colocate
