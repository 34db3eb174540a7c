// Issue 12: the declared noise model of a workbench. The server's `--noise-model` sets what its
// devices do, every solve's residual tests are against it and every result records it; a
// solve's `noise` option overrides it key by key. The tracker's registration is tested against
// it too: a receiver that slipped on the stylus keeps the result a candidate. Real SQLite files,
// simulated devices with known truth (fixed seeds).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "clients/sim/registration/pivot_simulator.hpp"
#include "clients/sim/tracker/tracker_sim.hpp"
#include "server/solve/noise_model_file.hpp"
#include "tests/server/solve/solve_test_support.hpp"

namespace colocate::server::testing {
namespace {

using storage::MeasurementKind;
using storage::ResultKind;
using storage::ResultStatus;

sim::TrackerSimOptions SmallLink() {
  sim::TrackerSimOptions options;
  options.seed = 2;
  options.near_samples = 300;
  options.interaction_samples = 1200;
  options.head_samples = 0;
  return options;
}

// A workbench whose tracker was measured as quieter than its data sheet (the simulator's 0.8 mm
// and 0.15 degree as 3D figures: 0.46 mm and 0.087 degree per axis) declares that.
calib::NoiseModel MeasuredTracker() {
  calib::NoiseModel noise;
  noise.tracker_position_mm = 0.8 / std::sqrt(3.0);
  noise.tracker_orientation_rad = calib::DegToRad(0.15 / std::sqrt(3.0));
  return noise;
}

// The receiver slips 2.5 mm on its mount for every other near-source sample: the held-out
// table figures stay within their limits, the registration's residuals do not.
TEST_F(SolveTest, ATrackerReceiverThatSlippedOnTheStylusStaysACandidate) {
  const sim::TrackerSimulation data = sim::SimulateTracker(SmallLink());
  std::vector<calib::LinkSample> samples = sim::ReportedSamples(data.samples);
  Record("link", MeasurementKind::kTrackerLink, kTracker, LinkMeasurements(samples));
  const calib::NoiseModel workbench = MeasuredTracker();
  const SolveOutcome good = Run(Job(ResultKind::kTracker, {"link"}), {}, workbench);
  ASSERT_EQ(good.status, SolveStatus::kOk) << good.message;
  EXPECT_LT(Metric(good, "registration_chi2_per_dof"), 1.1);
  EXPECT_GT(Metric(good, "registration_chi2_per_dof"), 0.5);
  EXPECT_EQ(good.results[0].metrics.at("registration_chi2_per_dof"),
            Metric(good, "registration_chi2_per_dof"));

  Eigen::Isometry3d slip = Eigen::Isometry3d::Identity();
  slip.translation() = Eigen::Vector3d(0.0, 2.5, 0.0);
  int slipped = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (data.samples[i].region != sim::TrackerRegion::kNearSource || i % 2 == 0) continue;
    samples[i].X_transmitter_receiver_measured = samples[i].X_transmitter_receiver_measured * slip;
    ++slipped;
  }
  ASSERT_GT(slipped, 100);
  Record("slipped", MeasurementKind::kTrackerLink, kTracker, LinkMeasurements(samples));
  const SolveOutcome outcome = Run(Job(ResultKind::kTracker, {"slipped"}), {}, workbench);
  ASSERT_EQ(outcome.status, SolveStatus::kValidationFailed) << outcome.message;
  const storage::ResultRecord& result = outcome.results.at(0);
  std::printf("slipped receiver: registration rms %.2f mm, chi2/dof %.2f; %s\n",
              Metric(outcome, "registration_position_rms_mm"),
              Metric(outcome, "registration_chi2_per_dof"), result.status_reason.c_str());
  EXPECT_EQ(result.status, ResultStatus::kCandidate);
  EXPECT_EQ(result.status_reason.rfind("registration_chi2_per_dof ", 0), 0u)
      << result.status_reason;
  EXPECT_NE(result.status_reason.find("larger than the noise model allows"), std::string::npos);
  EXPECT_LT(Metric(outcome, "registration_position_rms_mm"), 2.0);  // a fixed 2 mm gate passed it
  EXPECT_LT(Metric(outcome, "heldout_position_rms_mm"), 2.0);

  // Declared as noisy as that, the same data passes the residual test (and the record says so).
  SolveJob declared = Job(ResultKind::kTracker, {"slipped"});
  declared.options_json = R"({"noise": {"tracker_position_mm": 2.0}})";
  const SolveOutcome noisy = Run(declared, {}, workbench);
  ASSERT_FALSE(noisy.results.empty()) << noisy.message;
  EXPECT_EQ(noisy.results[0].status_reason.find("registration_chi2"), std::string::npos)
      << noisy.results[0].status_reason;
  EXPECT_EQ(noisy.results[0].solver_options.at("noise").at("tracker_position_mm"), 2.0);
  EXPECT_EQ(noisy.results[0].solver_options.at("position_sigma_mm"), 2.0);

  // The older name of the same figure must agree with it (a stored result records both).
  declared.options_json = R"({"noise": {"tracker_position_mm": 2.0}, "position_sigma_mm": 0.8})";
  EXPECT_EQ(Run(declared, {}, workbench).message,
            "options_json.position_sigma_mm: differs from noise.tracker_position_mm: they are one "
            "figure (give one of them)");
  declared.options_json = noisy.results[0].solver_options.dump();  // a re-solve as stored
  const SolveOutcome again = Run(declared, {}, workbench);
  ASSERT_FALSE(again.results.empty()) << again.message;
  EXPECT_EQ(again.results[0].solver_options, noisy.results[0].solver_options);
  declared.options_json = R"({"noise": {"tracker_position_mm": 0}})";
  const std::string refused = Run(declared, {}, workbench).message;
  EXPECT_EQ(refused.rfind("options_json.noise: tracker_position_mm and ", 0), 0u) << refused;
}

// The workbench's model is what a solve uses when it names none, key by key under the job's.
TEST_F(SolveTest, TheWorkbenchsNoiseModelIsUsedAndRecordedAndAJobOverridesItKeyByKey) {
  sim::PivotSimulationOptions options;
  options.seed = 4;
  options.position_noise_mm = 2.0;  // a tracker far from its transmitter, per axis
  const sim::PivotSimulation data = sim::SimulatePivoting(options);
  std::vector<storage::Measurement> poses;
  for (const auto& X : data.X_tracker_receiver)
    poses.push_back(storage::PivotPose{io::ToPoseRecord(X)});
  Record("pivot", MeasurementKind::kPivot, kTracker, poses);

  // With the data sheet's 0.76 mm the residuals are too large; this workbench declares 2.0.
  const SolveOutcome sheet = Run(Job(ResultKind::kPivot, {"pivot"}));
  ASSERT_FALSE(sheet.results.empty()) << sheet.message;
  EXPECT_NE(sheet.results[0].status_reason.find("chi2_per_dof "), std::string::npos)
      << sheet.results[0].status_reason;

  calib::NoiseModel workbench;
  workbench.tracker_position_mm = 2.0;
  workbench.tip_placement_mm = 0.3;
  const SolveOutcome declared = Run(Job(ResultKind::kPivot, {"pivot"}), {}, workbench);
  ASSERT_FALSE(declared.results.empty()) << declared.message;
  EXPECT_EQ(declared.results[0].status_reason.find("chi2_per_dof"), std::string::npos)
      << declared.results[0].status_reason;
  const storage::Json& recorded = declared.results[0].solver_options.at("noise");
  EXPECT_EQ(recorded.at("tracker_position_mm"), 2.0);
  EXPECT_EQ(recorded.at("tip_placement_mm"), 0.3);

  SolveJob job = Job(ResultKind::kPivot, {"pivot"});
  job.options_json = R"({"noise": {"tip_placement_mm": 0.25}})";
  const SolveOutcome overridden = Run(job, {}, workbench);
  ASSERT_FALSE(overridden.results.empty()) << overridden.message;
  EXPECT_EQ(overridden.results[0].solver_options.at("noise").at("tracker_position_mm"), 2.0);
  EXPECT_EQ(overridden.results[0].solver_options.at("noise").at("tip_placement_mm"), 0.25);

  // A workbench model the tracker cannot be weighed by is named as the workbench's.
  calib::NoiseModel silent = workbench;
  silent.tracker_position_mm = 0.0;
  Record("link", MeasurementKind::kTrackerLink, kTracker,
         LinkMeasurements(sim::ReportedSamples(sim::SimulateTracker(SmallLink()).samples)));
  EXPECT_EQ(Run(Job(ResultKind::kTracker, {"link"}), {}, silent)
                .message.rfind("the workbench's noise model (colocate-server --noise-model): "
                               "tracker_position_mm and tracker_orientation_deg must be > 0",
                               0),
            0u);
}

// A re-solve from a result's stored options declares what the first solve was given: the
// near-source distortion (when given, not measured from the table) and the deadline.
TEST_F(SolveTest, AGivenNearSourceDistortionAndTheDeadlineAreRecordedForAReSolve) {
  Record("link", MeasurementKind::kTrackerLink, kTracker,
         LinkMeasurements(sim::ReportedSamples(sim::SimulateTracker(SmallLink()).samples)));
  SolveJob job = Job(ResultKind::kTracker, {"link"});
  job.options_json = R"({"near_distortion_mm": 0.3, "near_distortion_deg": 0.02, )"
                     R"("near_distortion_length_mm": 120, "max_solve_seconds": 900})";
  const SolveOutcome given = Run(job);
  ASSERT_FALSE(given.results.empty()) << given.message;
  const storage::Json& stored = given.results[0].solver_options;
  EXPECT_EQ(stored.at("near_distortion_mm"), 0.3);
  EXPECT_EQ(stored.at("near_distortion_deg"), 0.02);
  EXPECT_EQ(stored.at("near_distortion_length_mm"), 120.0);
  EXPECT_EQ(stored.at("max_solve_seconds"), 900.0);
  job.options_json = stored.dump();
  const SolveOutcome again = Run(job);
  ASSERT_FALSE(again.results.empty()) << again.message;
  EXPECT_EQ(again.results[0].solver_options, stored);
  // The same estimate (less the table's build time, which is the machine's).
  auto estimate = [](const SolveOutcome& outcome) {
    storage::Json e = outcome.results[0].estimate;
    e.at("fit").erase("build_ms");
    return e;
  };
  EXPECT_EQ(estimate(again), estimate(given));

  // Measured from the table (the default), the figures are the table's: a re-solve measures
  // them again, so none is recorded as given.
  const SolveOutcome measured = Run(Job(ResultKind::kTracker, {"link"}));
  ASSERT_FALSE(measured.results.empty()) << measured.message;
  EXPECT_FALSE(measured.results[0].solver_options.contains("near_distortion_mm"));
  EXPECT_EQ(measured.results[0].solver_options.at("max_solve_seconds"), 600.0);
}

// A workbench's declared far field (its survey or data sheet) replaces the range model fitted
// to the link's samples, is stored in the table a head reading is predicted by, and is recorded
// for a re-solve; half of one is refused naming the missing key.
TEST_F(SolveTest, ADeclaredFarFieldIsUsedRecordedAndRefusedWhenHalfGiven) {
  Record("link", MeasurementKind::kTrackerLink, kTracker,
         LinkMeasurements(sim::ReportedSamples(sim::SimulateTracker(SmallLink()).samples)));
  SolveJob job = Job(ResultKind::kTracker, {"link"});
  job.options_json = R"({"far_field_at_1m_mm": 5, "far_field_exponent": 4})";
  const SolveOutcome declared = Run(job);
  ASSERT_FALSE(declared.results.empty()) << declared.message;
  const storage::Json& range = declared.results[0].estimate.at("table").at("range_error");
  EXPECT_EQ(range.at("at_1m_mm"), 5.0);
  EXPECT_EQ(range.at("exponent"), 4.0);
  EXPECT_EQ(declared.results[0].solver_options.at("far_field_at_1m_mm"), 5.0);
  EXPECT_EQ(declared.results[0].solver_options.at("far_field_exponent"), 4.0);

  job.options_json = R"({"far_field_at_1m_mm": 5})";
  const SolveOutcome half = Run(job);
  EXPECT_EQ(half.status, SolveStatus::kInvalidArgument) << half.message;
  EXPECT_NE(half.message.find("far_field_exponent"), std::string::npos) << half.message;
  job.options_json = R"({"far_field_at_1m_mm": 5, "far_field_exponent": 9})";
  const SolveOutcome steep = Run(job);
  EXPECT_EQ(steep.status, SolveStatus::kInvalidArgument) << steep.message;
  EXPECT_NE(steep.message.find("far_field_exponent"), std::string::npos) << steep.message;
}

class NoiseModelFileTest : public SolveTest {
 protected:
  std::string Write(const std::string& text) {
    const std::string path = dir_ + "/noise.json";
    std::ofstream(path) << text;
    return path;
  }
  std::string Refusal(const std::string& text) {
    const std::string path = Write(text);
    try {
      LoadNoiseModel(path);
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      return what.rfind(path, 0) == 0 ? "FILE" + what.substr(path.size()) : what;
    }
    return "accepted";
  }
};

TEST_F(NoiseModelFileTest, AFileSetsTheFiguresItGivesAndNamesWhatIsWrong) {
  const calib::NoiseModel loaded = LoadNoiseModel(
      Write(R"({"tracker_position_mm": 1.2, "tracker_orientation_deg": 0.3, "marker_mm": 0.5})"));
  EXPECT_EQ(loaded.tracker_position_mm, 1.2);
  EXPECT_NEAR(calib::RadToDeg(loaded.tracker_orientation_rad), 0.3, 1e-12);
  EXPECT_EQ(loaded.marker_mm, 0.5);
  EXPECT_EQ(loaded.phantom_tip_mm, calib::NoiseModel{}.phantom_tip_mm);  // not given: default
  EXPECT_EQ(NoiseModelToJson(loaded).at("tracker_orientation_deg").get<double>(), 0.3);

  EXPECT_EQ(Refusal(R"({"tracker_position_in": 0.03})")
                .rfind("FILE: tracker_position_in: unknown key (known: tracker_position_mm", 0),
            0u);
  EXPECT_EQ(Refusal(R"({"marker_mm": -1})"), "FILE: marker_mm: expected a finite number >= 0");
  EXPECT_EQ(Refusal(R"({"marker_mm": "0.3"})"), "FILE: marker_mm: expected a finite number >= 0");
  EXPECT_EQ(Refusal("[0.76]"), "FILE: expected an object of per-axis standard deviations");
  EXPECT_EQ(Refusal("{\"marker_mm\": ").rfind("FILE: not JSON: ", 0), 0u);
  EXPECT_EQ(Refusal(R"({"tracker_position_mm": 0, "tracker_orientation_deg": 0,
      "phantom_tip_mm": 0, "tip_placement_mm": 0, "grid_placement_mm": 0, "marker_mm": 0,
      "alignment_angle_deg": 0})"),
            "FILE: noise model: every figure is zero");
  EXPECT_EQ(Refusal(std::string(70 * 1024, ' ')), "FILE: larger than 64 KiB: not a noise model");
  try {
    LoadNoiseModel(dir_ + "/missing.json");
    FAIL() << "a missing file was read";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), dir_ + "/missing.json: cannot be read");
  }
}

}  // namespace
}  // namespace colocate::server::testing
