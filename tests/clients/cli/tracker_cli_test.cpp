// `colocate tracker ...` run as a user runs it: a real process, real files.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "clients/io/csv_table.hpp"
#include "clients/io/json_file.hpp"
#include "tests/clients/cli/cli_test_fixture.hpp"

namespace {

using TrackerCliTest = colocate::testing::CliTest;

TEST_F(TrackerCliTest, SimulateCalibrateCorrectEndToEnd) {
  std::string out;
  ASSERT_EQ(Run("tracker simulate --seed 3 --out-samples LINK.csv --truth TRUTH.json", &out), 0)
      << out;
  ASSERT_EQ(Run("tracker simulate --seed 3 --sample-seed 77 --near-count 0 --head-count 400 "
                "--interaction-count 400 --out-samples HELD.csv",
                &out),
            0)
      << out;
  ASSERT_EQ(Run("tracker calibrate --samples LINK.csv --near-mm 280 --out TRACKER.json", &out), 0)
      << out;
  EXPECT_NE(out.find("near-source samples (within 280.000 mm"), std::string::npos) << out;
  const colocate::io::Json cal = colocate::io::ReadJsonFile(Path("TRACKER.json"));
  EXPECT_EQ(cal["registration"]["near_source"]["radius_mm"], 280.0);
  // Accepted as the server would: the held-out figure, within its 2 mm (issue 12).
  EXPECT_EQ(cal["lifecycle"], "active");
  EXPECT_TRUE(cal["acceptance"]["accepted"].get<bool>());
  EXPECT_EQ(cal["acceptance"]["checks"][0]["name"], "heldout_position_rms_mm");
  EXPECT_LE(cal["acceptance"]["checks"][0]["value"].get<double>(), 2.0);
  const colocate::io::Json truth = colocate::io::ReadJsonFile(Path("TRUTH.json"));
  double d2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double d =
        cal["registration"]["X_phantom_transmitter"]["translation_mm"][a].get<double>() -
        truth["X_phantom_transmitter"]["translation_mm"][a].get<double>();
    d2 += d * d;
  }
  EXPECT_LT(std::sqrt(d2), 0.5);  // registration within half a millimetre of the truth
  // Issue 12: the registration's covariance includes the distortion left near the source,
  // by default the table's correction there, stored with its source; given, as given.
  const auto& near = cal["registration"]["near_distortion"];
  EXPECT_GT(near["position_mm"].get<double>(), 0.0);
  EXPECT_EQ(near["source"].get<std::string>().rfind("table: ", 0), 0u) << near.dump();
  ASSERT_EQ(Run("tracker calibrate --samples LINK.csv --near-mm 280 --near-distortion-mm 0.4 "
                "--out GIVEN.json",
                &out),
            0)
      << out;
  const colocate::io::Json given = colocate::io::ReadJsonFile(Path("GIVEN.json"));
  EXPECT_EQ(given["registration"]["near_distortion"]["position_mm"], 0.4);
  EXPECT_EQ(given["registration"]["near_distortion"]["source"], "given");
  EXPECT_EQ(
      Run("tracker calibrate --samples LINK.csv --near-distortion-length-mm 0 --out X.json", &out),
      2)
      << out;
  EXPECT_NE(out.find("--near-distortion-length-mm must be a positive number of mm"),
            std::string::npos)
      << out;
  // A declared far field is the table's range model for readings beyond it; half of one is a
  // usage error.
  ASSERT_EQ(Run("tracker calibrate --samples LINK.csv --near-mm 280 --far-field-at-1m-mm 5 "
                "--far-field-exponent 4 --out FAR.json",
                &out),
            0)
      << out;
  const colocate::io::Json far = colocate::io::ReadJsonFile(Path("FAR.json"));
  EXPECT_EQ(far["table"]["range_error"]["at_1m_mm"], 5.0) << far["table"].dump().substr(0, 300);
  EXPECT_EQ(far["table"]["range_error"]["exponent"], 4.0);
  EXPECT_EQ(Run("tracker calibrate --samples LINK.csv --far-field-exponent 4 --out X.json", &out),
            2)
      << out;
  EXPECT_NE(out.find("--far-field-at-1m-mm and --far-field-exponent go together"),
            std::string::npos)
      << out;

  // HELD.csv carries stylus columns too; correct uses only tracker_* and ignores the rest.
  ASSERT_EQ(Run("tracker correct --calibration TRACKER.json --poses HELD.csv --frame phantom "
                "--out CORRECTED.csv",
                &out),
            0)
      << out;
  const auto corrected = colocate::io::CsvTable::ReadFile(Path("CORRECTED.csv"));
  const auto held = colocate::io::CsvTable::ReadFile(Path("HELD.csv"));
  ASSERT_EQ(corrected.row_count(), 800u);
  corrected.RequireColumns({"x_mm", "y_mm", "z_mm", "qw", "qx", "qy", "qz", "in_table"});
  // In the PHANToM frame, corrected poses sit on the stylus-implied receiver position: compare
  // against the link with the truth's X_stylus_receiver (stylus error 0.3 mm, noise 0.8 mm).
  const auto& t = truth["X_stylus_receiver"]["translation_mm"];
  const Eigen::Vector3d t_sr(t[0].get<double>(), t[1].get<double>(), t[2].get<double>());
  double sum_sq = 0.0;
  std::size_t in_table = 0;
  for (std::size_t r = 0; r < corrected.row_count(); ++r) {
    if (corrected.Number(r, "in_table") != 1.0) continue;
    ++in_table;
    const Eigen::Quaterniond q_ps(held.Number(r, "stylus_qw"), held.Number(r, "stylus_qx"),
                                  held.Number(r, "stylus_qy"), held.Number(r, "stylus_qz"));
    const Eigen::Vector3d p_ps(held.Number(r, "stylus_x_mm"), held.Number(r, "stylus_y_mm"),
                               held.Number(r, "stylus_z_mm"));
    const Eigen::Vector3d expected = p_ps + q_ps.normalized() * t_sr;
    const Eigen::Vector3d got(corrected.Number(r, "x_mm"), corrected.Number(r, "y_mm"),
                              corrected.Number(r, "z_mm"));
    sum_sq += (got - expected).squaredNorm();
  }
  EXPECT_GT(in_table, 720u);
  EXPECT_LT(std::sqrt(sum_sq / in_table), 1.5);

  // --json: the same correction summarised for scripts.
  ASSERT_EQ(Run("tracker correct --calibration TRACKER.json --poses HELD.csv --frame phantom "
                "--out CORRECTED2.csv --json",
                &out),
            0)
      << out;
  const colocate::io::Json summary = colocate::io::Json::parse(out);
  EXPECT_EQ(summary["poses"], 800);
  EXPECT_EQ(summary["in_table"], in_table);
  EXPECT_EQ(summary["beyond_table"], 800 - in_table);
  EXPECT_EQ(summary["frame"], "phantom");
  EXPECT_GT(summary["max_predicted_error_mm"].get<double>(), 0.0);
  EXPECT_EQ(Read("CORRECTED2.csv"), Read("CORRECTED.csv"));
}

// Issue 12: a table the acceptance keeps back is still written, marked a candidate, and the exit
// code (3) and stderr say why; the file still serves `tracker correct`.
TEST_F(TrackerCliTest, ATableKeptBackIsWrittenAsACandidateAndExits3) {
  std::string out;
  ASSERT_EQ(Run("tracker simulate --seed 4 --near-count 150 --interaction-count 900 "
                "--head-count 0 --out-samples LINK.csv",
                &out),
            0)
      << out;
  // The limit a user asks for is tighter than what the tracker's noise allows held out.
  EXPECT_EQ(
      Run("tracker calibrate --samples LINK.csv --max-position-rms-mm 0.05 --out T.json", &out), 3)
      << out;
  EXPECT_NE(out.find("candidate: heldout_position_rms_mm "), std::string::npos) << out;
  EXPECT_NE(out.find(" > 0.05"), std::string::npos) << out;
  ASSERT_TRUE(Exists("T.json"));
  const colocate::io::Json candidate = colocate::io::ReadJsonFile(Path("T.json"));
  EXPECT_EQ(candidate["lifecycle"], "candidate");
  EXPECT_FALSE(candidate["acceptance"]["accepted"].get<bool>());
  EXPECT_EQ(candidate["acceptance"]["checks"][0]["limit"], 0.05);
  Write("RAW.csv",
        "tracker_x_mm,tracker_y_mm,tracker_z_mm,tracker_qw,tracker_qx,tracker_qy,tracker_qz\n"
        "0,300,300,1,0,0,0\n");
  EXPECT_EQ(Run("tracker correct --calibration T.json --poses RAW.csv --out C.csv", &out), 0)
      << out;

  // Without a held-out check nothing says how the table does between its samples: written as
  // a candidate (exit 3), the in-sample figure in the reason; --json too.
  ASSERT_EQ(
      Run("tracker calibrate --samples LINK.csv --holdout-every 0 --out T0.json --json", &out), 3)
      << out;
  // The summary on stdout, the reason ("candidate: ...") on stderr after it.
  const std::size_t begin = out.find('{'), end = out.rfind("\n}");
  ASSERT_NE(end, std::string::npos) << out;
  const colocate::io::Json summary = colocate::io::Json::parse(out.substr(begin, end + 2 - begin));
  EXPECT_NE(out.find("candidate: heldout_position_rms_mm: no held-out check"), std::string::npos)
      << out;
  EXPECT_EQ(summary["lifecycle"], "candidate");
  EXPECT_EQ(summary["acceptance"]["checks"][0]["name"], "heldout_position_rms_mm");
  EXPECT_EQ(colocate::io::ReadJsonFile(Path("T0.json"))["lifecycle"], "candidate");

  // Limits out of range are usage errors, nothing written.
  EXPECT_EQ(Run("tracker calibrate --samples LINK.csv --holdout-every 1 --out T1.json", &out), 2);
  EXPECT_NE(out.find("--holdout-every"), std::string::npos) << out;
  EXPECT_EQ(Run("tracker calibrate --samples LINK.csv --max-position-rms-mm 0 --out T1.json", &out),
            2);
  EXPECT_NE(out.find("--max-position-rms-mm"), std::string::npos) << out;
  EXPECT_FALSE(Exists("T1.json"));
}

// Issue 12: the registration's residuals are tested against the declared tracker noise, which
// the command takes as the server's noise model names it; a noise declared far below what the
// tracker does keeps the calibration a candidate, named; zero is a usage error.
TEST_F(TrackerCliTest, TheRegistrationIsTestedAgainstTheDeclaredTrackerNoise) {
  std::string out;
  ASSERT_EQ(Run("tracker simulate --seed 4 --near-count 150 --interaction-count 900 "
                "--head-count 0 --out-samples LINK.csv",
                &out),
            0)
      << out;
  ASSERT_EQ(Run("tracker calibrate --samples LINK.csv --out T.json", &out), 0) << out;
  const colocate::io::Json active = colocate::io::ReadJsonFile(Path("T.json"));
  bool tested = false;
  for (const auto& check : active["acceptance"]["checks"]) {
    if (check["name"] == "registration_chi2_per_dof") tested = check["passed"].get<bool>();
  }
  EXPECT_TRUE(tested) << active["acceptance"].dump();
  EXPECT_EQ(Run("tracker calibrate --samples LINK.csv --tracker-position-mm 0.1 "
                "--tracker-orientation-deg 0.02 --out T2.json",
                &out),
            3)
      << out;
  EXPECT_NE(out.find("registration_chi2_per_dof "), std::string::npos) << out;
  EXPECT_NE(out.find("larger than the noise model allows"), std::string::npos) << out;
  EXPECT_EQ(colocate::io::ReadJsonFile(Path("T2.json"))["lifecycle"], "candidate");
  EXPECT_EQ(Run("tracker calibrate --samples LINK.csv --tracker-position-mm 0 --out T3.json", &out),
            2)
      << out;
  EXPECT_NE(out.find("--tracker-position-mm and --tracker-orientation-deg must be > 0"),
            std::string::npos)
      << out;
}

TEST_F(TrackerCliTest, BadInputIsRefusedAndNothingIsWritten) {
  std::string out;
  ASSERT_EQ(Run("tracker simulate --seed 2 --near-count 60 --interaction-count 100 --head-count 0 "
                "--out-samples LINK.csv",
                &out),
            0);
  // Too few near-source samples.
  EXPECT_EQ(Run("tracker calibrate --samples LINK.csv --near-mm 120 --out T1.json", &out), 1);
  EXPECT_NE(out.find("too few near-source samples"), std::string::npos) << out;
  EXPECT_FALSE(Exists("T1.json"));

  const std::string header =
      "stylus_x_mm,stylus_y_mm,stylus_z_mm,stylus_qw,stylus_qx,stylus_qy,stylus_qz,tracker_x_mm,"
      "tracker_y_mm,tracker_z_mm,tracker_qw,tracker_qx,tracker_qy,tracker_qz\n";
  // Degenerate link motion: every orientation the same.
  std::ostringstream same;
  same << header;
  for (int i = 0; i < 40; ++i) {
    same << 100 + i * 3 << "," << -200 + (i % 7) * 11 << "," << -300 + (i % 5) * 9 << ",1,0,0,0,"
         << 10 + i * 3 << "," << 100 + (i % 7) * 11 << "," << 50 + (i % 5) * 9 << ",1,0,0,0\n";
  }
  Write("SAME.csv", same.str());
  EXPECT_EQ(Run("tracker calibrate --samples SAME.csv --out T2.json", &out), 1);
  EXPECT_NE(out.find("degenerate link motion"), std::string::npos) << out;
  EXPECT_FALSE(Exists("T2.json"));

  // NaN and a non-unit quaternion, named by line and column.
  Write("NAN.csv", header + "1,2,3,1,0,0,0,4,5,6,1,0,0,0\n1,2,nan,1,0,0,0,4,5,6,1,0,0,0\n");
  EXPECT_EQ(Run("tracker calibrate --samples NAN.csv --out T3.json", &out), 1);
  EXPECT_NE(out.find("NAN.csv line 3, column 'stylus_z_mm'"), std::string::npos) << out;
  EXPECT_FALSE(Exists("T3.json"));
  Write("QUAT.csv", header + "1,2,3,1,0,0,0,4,5,6,1,0,0.5,0\n");
  EXPECT_EQ(Run("tracker calibrate --samples QUAT.csv --out T4.json", &out), 1);
  EXPECT_NE(out.find("QUAT.csv line 2, columns tracker_qw..tracker_qz: quaternion is not unit"),
            std::string::npos)
      << out;
  EXPECT_FALSE(Exists("T4.json"));

  // Usage errors: exit code 2.
  EXPECT_EQ(Run("tracker calibrate --samples LINK.csv --out T5.json --region 1,2,3", &out), 2);
  EXPECT_NE(out.find("--region"), std::string::npos) << out;
  EXPECT_EQ(
      Run("tracker correct --calibration X.json --poses LINK.csv --frame screen --out C.csv", &out),
      2);
  EXPECT_NE(out.find("--frame"), std::string::npos) << out;
  EXPECT_EQ(Run("tracker frobnicate", &out), 2);
  EXPECT_FALSE(Exists("T5.json"));
  EXPECT_FALSE(Exists("C.csv"));
}

TEST_F(TrackerCliTest, RegionBoxesBoundTheTrustedTableAndReadingsFarAwayPassThrough) {
  std::string out;
  ASSERT_EQ(Run("tracker simulate --seed 5 --out-samples LINK.csv", &out), 0) << out;
  // Two boxes after one --region (the form): the interaction box and a head-level box.
  ASSERT_EQ(Run("tracker calibrate --samples LINK.csv --region -300,100,150,300,500,450 "
                "-250,-150,650,250,250,900 --out TRACKER.json",
                &out),
            0)
      << out;
  const colocate::io::Json cal = colocate::io::ReadJsonFile(Path("TRACKER.json"));
  ASSERT_EQ(cal["table"]["regions"].size(), 2u);
  EXPECT_EQ(cal["table"]["regions"][1]["min_mm"][2], 650.0);
  // The repeated form gives the same table.
  ASSERT_EQ(Run("tracker calibrate --samples LINK.csv --region -300,100,150,300,500,450 "
                "--region -250,-150,650,250,250,900 --out TRACKER2.json",
                &out),
            0)
      << out;
  EXPECT_EQ(colocate::io::ReadJsonFile(Path("TRACKER2.json"))["table"], cal["table"]);
  // A reading between the boxes (z = 550: 100 mm from both, beyond the 50 mm margin, inside
  // the 100 mm fade), one inside the interaction box, and one far above every box.
  Write("RAW.csv",
        "tracker_x_mm,tracker_y_mm,tracker_z_mm,tracker_qw,tracker_qx,tracker_qy,tracker_qz\n"
        "0,300,550,1,0,0,0\n0,300,300,1,0,0,0\n0,300,2000,1,0,0,0\n");
  ASSERT_EQ(Run("tracker correct --calibration TRACKER.json --poses RAW.csv --out C.csv", &out), 0)
      << out;
  const auto c = colocate::io::CsvTable::ReadFile(Path("C.csv"));
  ASSERT_EQ(c.row_count(), 3u);
  c.RequireColumns({"in_table", "predicted_error_mm"});
  EXPECT_EQ(c.Number(0, "in_table"), 0.0);
  EXPECT_NE(c.Number(0, "z_mm"), 550.0);  // corrected, fading: no jump at the margin
  EXPECT_EQ(c.Number(1, "in_table"), 1.0);
  EXPECT_NE(c.Number(1, "z_mm"), 300.0);  // corrected
  // The prediction knows where the data are: between the boxes it is worse than inside one.
  EXPECT_GT(c.Number(0, "predicted_error_mm"), c.Number(1, "predicted_error_mm"));
  EXPECT_GT(c.Number(1, "predicted_error_mm"), 0.0);
  EXPECT_EQ(c.Number(2, "in_table"), 0.0);
  EXPECT_EQ(c.Number(2, "z_mm"), 2000.0);  // outside the grid: passed through unchanged
  EXPECT_EQ(c.Number(2, "qw"), 1.0);
  EXPECT_GE(c.Number(2, "predicted_error_mm"), c.Number(0, "predicted_error_mm"));
  // A stray argument is an error, not silently ignored.
  EXPECT_EQ(Run("tracker calibrate --samples LINK.csv --out T.json extra", &out), 2);
  EXPECT_NE(out.find("unexpected argument 'extra'"), std::string::npos) << out;
}

TEST_F(TrackerCliTest, HelpNamesTheInterfaceForms) {
  std::string out;
  ASSERT_EQ(Run("tracker calibrate --help", &out), 0);
  EXPECT_NE(out.find("colocate tracker calibrate --samples LINK.csv [--near-mm R] [--spacing-mm S] "
                     "[--region xmin,ymin,zmin,xmax,ymax,zmax ...] --out TRACKER.json"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("--max-position-rms-mm MM"), std::string::npos) << out;
  EXPECT_NE(out.find("Exit 0 active, 3 written as a candidate"), std::string::npos) << out;
  ASSERT_EQ(Run("tracker correct --help", &out), 0);
  EXPECT_NE(out.find("[--frame transmitter|phantom] --out CORRECTED.csv"), std::string::npos)
      << out;
  ASSERT_EQ(Run("tracker simulate --help", &out), 0);
  EXPECT_NE(out.find("--seed N --out-samples LINK.csv [--truth TRUTH.json]"), std::string::npos);
}

}  // namespace
