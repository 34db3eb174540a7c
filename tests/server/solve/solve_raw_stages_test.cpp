// The stages after the tracker in raw form through the server's solves: screen points as joint
// readings, pivot poses and eye alignments as the tracker reports them. Each is chained through
// the active upstream results (screen: PHANToM; pivot: tracker; eyes: PHANToM, screen and
// tracker), records them as its inputs, and is refused naming the stage that is missing.
//
// One simulated workbench (clients/sim/workbench) gives every stage's readings. Its tracker's
// far-field distortion is weak (5 mm at 1 m): the correction table only covers where the arm
// carries the receiver (the interaction region), so head readings pass through it uncorrected,
// and what this test checks is the chain, not head-level correction (open on issue 11).
#include <cmath>
#include <iostream>
#include <random>

#include "calib/registration/touch_hotspot.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "clients/sim/workbench/raw_stage_sim.hpp"
#include "idl/estimates/tracker_estimates.hpp"
#include "storage/names.hpp"
#include "tests/server/solve/chain_test_support.hpp"

namespace colocate::server::testing {
namespace {

using storage::MeasurementKind;
using storage::ResultKind;

class RawStagesTest : public ChainSolveTest {
 protected:
  void SetUp() override {
    link_options_.distortion.far_position_mm = 5.0;
    link_options_.distortion.far_orientation_rad = calib::DegToRad(0.5);
    link_options_.samples = kLinkSamples;
    ChainSolveTest::SetUp();
    truth_.X_phantom_transmitter = link_.truth.X_phantom_transmitter;
    truth_.X_phantom_screen = sim::BenchScreenPose(phantom_options_);
    truth_.distortion = link_options_.distortion;
    truth_.position_noise_mm = link_options_.position_noise_mm;
    truth_.orientation_noise_rad = link_options_.orientation_noise_rad;

    std::vector<storage::Measurement> screen;
    for (const auto& t : sim::SimulateRawScreen(*phantom_, truth_)) {
      storage::ScreenPoint m;
      m.index = static_cast<std::int64_t>(screen.size());
      m.p_screen_mm = {t.p_screen_mm.x(), t.p_screen_mm.y()};
      m.has_joints = true;
      m.psi_rad = t.psi_rad;
      screen.push_back(m);
    }
    Record("raw-screen", MeasurementKind::kScreen, kScreen, screen);
  }

  // Solves and stores a stage whose sessions are recorded; returns the first result's id.
  std::int64_t Calibrate(ResultKind kind, const std::vector<std::string>& sessions,
                         const std::string& options_json = "") {
    SolveJob job = Job(kind, sessions);
    job.options_json = options_json;
    const SolveOutcome outcome = Run(job);
    EXPECT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
    return StoreAll(outcome).at(0);
  }

  // X_screen_phantom's translation error of a screen result against the truth, mm.
  double ScreenTranslationError(const storage::ResultRecord& screen) const {
    return (Vector(screen.estimate.at("translation_mm")) -
            truth_.X_phantom_screen.inverse().translation())
        .norm();
  }

  // A left eye's alignments of the simulated view (seed 3) in raw form: the head reading as the
  // tracker reports it, the marker on the screen, the PHANToM's joint readings.
  std::vector<storage::Measurement> RawLeftEyeAlignments() const {
    sim::RawViewSimOptions view_options;
    view_options.seed = 3;
    std::vector<storage::Measurement> raw;
    for (const auto& a : sim::SimulateRawView(*phantom_, truth_, view_options)) {
      storage::EyeAlignment m;
      m.eye = storage::Eye::kLeft;
      m.raw = true;
      m.X_frame_head = io::ToPoseRecord(a.X_transmitter_head_measured);
      m.p_marker_mm = {a.p_screen_marker_mm.x(), a.p_screen_marker_mm.y(), 0.0};
      m.psi_rad = a.psi_rad;
      raw.push_back(m);
    }
    return raw;
  }

  // Enough link samples for the table's cells around the divot to be supported.
  static constexpr int kLinkSamples = 4000;
  static constexpr const char* kTrackerOptions = R"({"spacing_mm": 75})";
  sim::RawWorkbenchTruth truth_;
};

TEST_F(RawStagesTest, RawScreenPointsAreTheCalibratedProbeTip) {
  SolveOutcome outcome = Run(Job(ResultKind::kScreen, {"raw-screen"}));
  EXPECT_EQ(outcome.status, SolveStatus::kNotFound);
  EXPECT_NE(outcome.message.find("screen points are joint readings: calibrate the PHANToM first"),
            std::string::npos)
      << outcome.message;

  const std::int64_t phantom_id = CalibratePhantom();
  outcome = Run(Job(ResultKind::kScreen, {"raw-screen"}));
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  const storage::ResultRecord& screen = outcome.results.at(0);
  EXPECT_EQ(screen.inputs,
            (std::map<ResultKind, std::int64_t>{{ResultKind::kPhantom, phantom_id}}));
  const double calibrated_mm = ScreenTranslationError(screen);

  StorePhantomTable(phantom_->data().model);  // the uncalibrated table
  SolveJob nominal_job = Job(ResultKind::kScreen, {"raw-screen"});
  // Its touches disagree with the screen's distances by ~35 mm, which the registration refuses
  // by default; measured here all the same.
  nominal_job.options_json = R"({"max_discrepancy_mm": 1000})";
  const SolveOutcome nominal = Run(nominal_job);
  ASSERT_FALSE(nominal.results.empty()) << nominal.message;
  const double nominal_mm = ScreenTranslationError(nominal.results.at(0));
  std::cout << "raw screen registration: X_screen_phantom translation error " << calibrated_mm
            << " mm through the calibrated PHANToM, " << nominal_mm << " mm through the nominal\n";
  // The touches' noise (0.5 mm) and the calibrated PHANToM's residual (~0.3 mm) over 12 markers.
  const double sigma_mm = Vector(screen.uncertainty.at("translation_mm")).norm();
  EXPECT_LT(calibrated_mm, 4.0 * std::max(sigma_mm, 0.3)) << "reported sigma " << sigma_mm;
  EXPECT_GT(nominal_mm, 5.0 * calibrated_mm);
}

TEST_F(RawStagesTest, RawPivotReadingsAreCorrectedByTheActiveTrackerTable) {
  // The divot under the metal object, so that the receiver turns in the skirt of its distortion
  // (~80 mm below its centre, 5-7 mm of error), well inside the region the link samples cover
  // (their receivers reach 360 mm above the transmitter; the metal is at 330 mm).
  sim::RawPivotSimOptions pivot_options;
  pivot_options.p_phantom_pivot_mm =
      truth_.X_phantom_transmitter *
      (truth_.distortion.metal_center_mm - Eigen::Vector3d(0, 0, 215.0));
  const sim::RawPivotSimulation pivot = sim::SimulateRawPivot(truth_, pivot_options);
  std::vector<storage::Measurement> raw, as_given;
  for (const auto& X : pivot.X_transmitter_receiver_measured) {
    raw.push_back(storage::PivotPose{io::ToPoseRecord(X), true});
    as_given.push_back(storage::PivotPose{io::ToPoseRecord(X), false});
  }
  Record("raw-pivot", MeasurementKind::kPivot, kTracker, raw);
  Record("uncorrected-pivot", MeasurementKind::kPivot, kTracker, as_given);

  SolveOutcome outcome = Run(Job(ResultKind::kPivot, {"raw-pivot"}));
  EXPECT_EQ(outcome.status, SolveStatus::kNotFound);
  EXPECT_NE(outcome.message.find("pivot poses are raw tracker readings: calibrate the tracker "
                                 "first (colocate solve --kind tracker)"),
            std::string::npos)
      << outcome.message;
  outcome = Run(Job(ResultKind::kPivot, {"raw-pivot", "uncorrected-pivot"}));
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_NE(outcome.message.find("40 raw (tracker readings) and 40 pre-composed"),
            std::string::npos)
      << outcome.message;

  CalibratePhantom();
  const std::int64_t tracker_id = Calibrate(ResultKind::kTracker, {"raw-link"}, kTrackerOptions);
  const estimates::LoadedTrackerCalibration table = estimates::TrackerCalibrationFromJson(
      estimates::Json::parse(Result(tracker_id).estimate.dump()), "estimate");
  int in_table = 0;
  calib::ErrorAccumulator corrected_receiver, uncorrected_receiver;
  for (std::size_t i = 0; i < pivot.X_transmitter_receiver_measured.size(); ++i) {
    const calib::PhantomFramePose corrected = calib::CorrectToPhantomFrame(
        table.table.View(), table.X_phantom_transmitter, pivot.X_transmitter_receiver_measured[i]);
    in_table += corrected.in_table ? 1 : 0;
    const Eigen::Vector3d p_phantom_true =
        truth_.X_phantom_transmitter * pivot.X_transmitter_receiver_true[i].translation();
    corrected_receiver.Add((corrected.X_phantom_receiver.translation() - p_phantom_true).norm());
    uncorrected_receiver.Add(
        (table.X_phantom_transmitter * pivot.X_transmitter_receiver_measured[i].translation() -
         p_phantom_true)
            .norm());
  }
  std::cout << "raw pivot: " << in_table << " of 40 readings in the table; receivers "
            << corrected_receiver.Rms() << " mm RMS from the truth corrected, "
            << uncorrected_receiver.Rms() << " mm uncorrected\n";
  // The divot's readings are where the table corrects, and the correction is what the solve used.
  EXPECT_EQ(in_table, 40);
  EXPECT_LT(corrected_receiver.Rms(), uncorrected_receiver.Rms() / 2.0);
  outcome = Run(Job(ResultKind::kPivot, {"raw-pivot"}));
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  const storage::ResultRecord& result = outcome.results.at(0);
  EXPECT_EQ(result.inputs,
            (std::map<ResultKind, std::int64_t>{{ResultKind::kTracker, tracker_id}}));
  const double corrected_mm =
      (Vector(result.estimate.at("tip_offset_mm")) - pivot_options.p_receiver_tip_mm).norm();
  // Raw form: the pivot is in the PHANToM frame.
  const double pivot_mm =
      (Vector(result.estimate.at("pivot_mm")) - pivot_options.p_phantom_pivot_mm).norm();

  const SolveOutcome uncorrected = Run(Job(ResultKind::kPivot, {"uncorrected-pivot"}));
  ASSERT_FALSE(uncorrected.results.empty()) << uncorrected.message;
  EXPECT_TRUE(uncorrected.results.at(0).inputs.empty());
  const double uncorrected_mm = (Vector(uncorrected.results.at(0).estimate.at("tip_offset_mm")) -
                                 pivot_options.p_receiver_tip_mm)
                                    .norm();
  std::cout << "raw pivot: tip offset error " << corrected_mm << " mm corrected, " << uncorrected_mm
            << " mm uncorrected; pivot point error " << pivot_mm << " mm (PHANToM frame)\n";
  const Eigen::Vector3d sigma = Vector(result.estimate.at("tip_offset_stddev_mm"));
  EXPECT_LT(corrected_mm, 4.0 * sigma.norm() + 0.5) << "reported sigma " << sigma.transpose();
  EXPECT_LT(pivot_mm, 4.0 * Vector(result.estimate.at("pivot_stddev_mm")).norm() + 1.0);
  EXPECT_NE(result.estimate.at("frames").get<std::string>().find("pivot_mm in the PHANToM frame"),
            std::string::npos);

  // A new PHANToM table makes the tracker stale; a pivot through it would be stale when stored.
  StorePhantomTable(phantom_->data().model);
  const SolveOutcome through_stale = Run(Job(ResultKind::kPivot, {"raw-pivot"}));
  EXPECT_EQ(through_stale.status, SolveStatus::kInvalidArgument);
  EXPECT_NE(through_stale.message.find("is stale (computed with an upstream result that was "
                                       "replaced): colocate rederive --kind tracker first"),
            std::string::npos)
      << through_stale.message;
}

TEST_F(RawStagesTest, RawEyeAlignmentsComposeScreenTrackerAndPhantom) {
  const std::vector<storage::Measurement> raw = RawLeftEyeAlignments();
  Record("alice-left", MeasurementKind::kEyeAlignment, kScreen, raw, std::string("alice"));
  SolveJob job = Job(ResultKind::kView, {"alice-left"});
  job.user = "alice";

  SolveOutcome outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kNotFound);
  EXPECT_NE(outcome.message.find("eye alignments are raw readings: calibrate the PHANToM first"),
            std::string::npos)
      << outcome.message;
  const std::int64_t phantom_id = CalibratePhantom();
  outcome = Run(job);
  EXPECT_NE(outcome.message.find("calibrate the screen first"), std::string::npos)
      << outcome.message;
  const std::int64_t screen_id = Calibrate(ResultKind::kScreen, {"raw-screen"});
  outcome = Run(job);
  EXPECT_NE(outcome.message.find("calibrate the tracker first"), std::string::npos)
      << outcome.message;
  const std::int64_t tracker_id = Calibrate(ResultKind::kTracker, {"raw-link"});

  outcome = Run(job);
  ASSERT_FALSE(outcome.results.empty()) << outcome.message;
  const storage::ResultRecord& eye = outcome.results.at(0);
  EXPECT_EQ(eye.inputs, (std::map<ResultKind, std::int64_t>{{ResultKind::kPhantom, phantom_id},
                                                            {ResultKind::kScreen, screen_id},
                                                            {ResultKind::kTracker, tracker_id}}));
  const double error_mm =
      (Vector(eye.estimate.at("eye_offset_mm")) - sim::RawViewSimOptions{}.p_head_eye_mm).norm();
  const Eigen::Vector3d sigma = Vector(eye.estimate.at("eye_offset_stddev_mm"));
  std::cout << "raw eye alignment: eye offset error " << error_mm << " mm (reported sigma "
            << sigma.transpose() << " mm, status " << storage::ToString(eye.status) << ")\n";
  // Noise (alignment 0.5 mm, head 0.8 mm / 0.15 deg) as the solve reports it, plus the head-level
  // distortion the table does not cover (~2 mm) and the upstream stages' residuals (~1 mm).
  EXPECT_LT(error_mm, 4.0 * sigma.norm() + 3.0);

  // Re-calibrating the PHANToM makes the eye stale, with the screen and tracker it went through.
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  const std::int64_t eye_id = StoreAll(outcome).at(0);
  EXPECT_FALSE(Result(eye_id).stale);
  StorePhantomTable(phantom_->data().model);
  EXPECT_TRUE(Result(eye_id).stale);
  EXPECT_TRUE(Result(screen_id).stale);
  EXPECT_TRUE(Result(tracker_id).stale);
}

}  // namespace
}  // namespace colocate::server::testing

namespace colocate::server::testing {
namespace {

// Issue 12's z bias of the eyes: head readings (~800 mm from the transmitter) lie beyond the
// correction table, which the link's samples fit only where the arm carries the receiver, and pass
// uncorrected; the far field shifts them all alike (~1.7 mm along the screen normal at the demo's
// 5 mm at 1 m), and the eye by as much the other way. The held-out RMS of corrected readings in
// the table (~1 mm 3-D) understated that shared error; a reading outside the table carries the
// table's own prediction for it AT ITS POSITION into the eye's covariance (TableTrust::FarErrorAt:
// the stored range model where the table has one). On this workbench the metal bump dominates
// the link's samples (the fitted slope is below 1), so the table holds no range model and the
// prediction is the samples' level, as before the model (a power law clamped to n = 1 gave 6.9
// mm at head level and held every eye back).
TEST_F(RawStagesTest, HeadReadingsBeyondTheTableCarryTheirOwnPredictedErrorIntoTheEyeCovariance) {
  const std::vector<storage::Measurement> raw = RawLeftEyeAlignments();
  Record("head-level", MeasurementKind::kEyeAlignment, kScreen, raw, std::string("dave"));
  CalibratePhantom();
  Calibrate(ResultKind::kScreen, {"raw-screen"});
  const storage::ResultRecord tracker = Result(Calibrate(ResultKind::kTracker, {"raw-link"}));
  const double far_error_mm = tracker.estimate.at("table").at("far_error_mm").get<double>();
  const double heldout_mm = tracker.metrics.at("heldout_position_rms_mm").get<double>();
  ASSERT_GT(far_error_mm, heldout_mm);  // what the table claims beyond it, above its fit
  EXPECT_FALSE(tracker.estimate.at("table").contains("range_error"));

  // What the stored table predicts for each head reading, and the readings' real error.
  const estimates::LoadedTrackerCalibration table =
      estimates::TrackerCalibrationFromJson(tracker.estimate, "tracker estimate");
  sim::RawViewSimOptions view_options;
  view_options.seed = 3;  // RawLeftEyeAlignments'
  double predicted2 = 0.0, real2 = 0.0;
  int count = 0;
  for (const auto& a : sim::SimulateRawView(*phantom_, truth_, view_options)) {
    const calib::PhantomFramePose pose = calib::CorrectToPhantomFrame(
        table.table.View(), table.X_phantom_transmitter, a.X_transmitter_head_measured);
    ASSERT_FALSE(pose.in_table);
    const double e = std::max(heldout_mm, pose.predicted_error_mm);
    predicted2 += e * e;
    const Eigen::Vector3d p_true = (truth_.X_phantom_screen * a.X_screen_head_true).translation();
    real2 += (pose.X_phantom_receiver.translation() - p_true).squaredNorm();
    ++count;
  }
  ASSERT_EQ(count, static_cast<int>(raw.size()));
  const double predicted_mm = std::sqrt(predicted2 / count);
  const double real_mm = std::sqrt(real2 / count);
  std::cout << "head readings beyond the table: predicted " << predicted_mm << " mm RMS (the "
            << "table's single far error " << far_error_mm << " mm), real " << real_mm
            << " mm against the simulated truth\n";
  // Without a range model the prediction is the samples' level, somewhat optimistic at head
  // level (printed; the table cannot know a far field it has no samples of: issue 11).
  EXPECT_GT(predicted_mm, 0.4 * real_mm);

  SolveJob job = Job(ResultKind::kView, {"head-level"});
  job.user = "dave";
  const SolveOutcome outcome = Run(job);
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  const storage::ResultRecord& eye = outcome.results.at(0);
  EXPECT_EQ(eye.metrics.at("head_readings_outside_table").get<int>(), static_cast<int>(raw.size()));
  EXPECT_NEAR(eye.solver_options.at("shared_head_mm").get<double>(), predicted_mm / std::sqrt(3.0),
              1e-6);
  // The head's shared error moves the eye one for one (the receiver turns little between
  // alignments): its part of the covariance is about (predicted_mm / sqrt 3)^2 on each axis.
  const Eigen::Vector3d sigma = Vector(eye.estimate.at("eye_offset_stddev_mm"));
  EXPECT_GT(sigma.minCoeff(), 0.9 * predicted_mm / std::sqrt(3.0));
}

// Issue 12's "unchained eye alignments": the head as the tracker reports it, the marker in the
// screen frame and the tip in the PHANToM frame, given as if they were one frame. The eye comes
// out far beyond a head's reach of its receiver, and the result is kept as a candidate saying so.
TEST_F(RawStagesTest, UnchainedEyeAlignmentsAreKeptAsImplausibleCandidates) {
  sim::RawViewSimOptions view_options;
  view_options.seed = 3;
  std::vector<storage::Measurement> unchained;
  for (const auto& a : sim::SimulateRawView(*phantom_, truth_, view_options)) {
    storage::EyeAlignment m;
    m.eye = storage::Eye::kLeft;
    m.X_frame_head = io::ToPoseRecord(a.X_transmitter_head_measured);
    m.p_marker_mm = {a.p_screen_marker_mm.x(), a.p_screen_marker_mm.y(), 0.0};
    m.p_tip_mm = io::ToArray3(truth_.X_phantom_screen * a.p_screen_tip_true);
    unchained.push_back(m);
  }
  Record("unchained", MeasurementKind::kEyeAlignment, kScreen, unchained, std::string("carol"));
  SolveJob job = Job(ResultKind::kView, {"unchained"});
  job.user = "carol";
  const SolveOutcome outcome = Run(job);
  ASSERT_FALSE(outcome.results.empty()) << outcome.message;
  EXPECT_EQ(outcome.results.at(0).status, storage::ResultStatus::kCandidate);
  EXPECT_NE(outcome.results.at(0).status_reason.find("eye_offset_mm"), std::string::npos)
      << outcome.results.at(0).status_reason;
  std::cout << "unchained alignments: " << outcome.results.at(0).status_reason << "\n";
}

}  // namespace
}  // namespace colocate::server::testing

namespace colocate::server::testing {
namespace {

// A world frame from three points touched with the probe (its origin and a point on each axis),
// as joint readings through the PHANToM table and the screen registration.
TEST_F(RawStagesTest, RawWorldPointsAreTouchedThroughThePhantomAndTheScreen) {
  const double angle = calib::DegToRad(30.0);
  const Eigen::Vector3d origin(100.0, -50.0, 0.0);
  const Eigen::Vector3d x_axis(std::cos(angle), std::sin(angle), 0.0);
  const Eigen::Vector3d y_axis(-std::sin(angle), std::cos(angle), 0.0);
  std::mt19937 rng(5);
  auto touch = [&](const Eigen::Vector3d& p_screen) {
    const auto psi = phantom_->Reach(truth_.X_phantom_screen * p_screen,
                                     truth_.X_phantom_screen.linear().col(2), rng);
    EXPECT_TRUE(psi.has_value()) << p_screen.transpose();
    return phantom_->DeviceReadings(psi.value_or(calib::JointAngles{}));
  };
  storage::WorldPoints m;
  m.has_joints = true;
  m.axes_are_points = true;
  m.psi_origin_rad = touch(origin);
  m.psi_x_rad = touch(origin + 150.0 * x_axis);
  m.psi_y_rad = touch(origin + 120.0 * y_axis);
  Record("raw-world", MeasurementKind::kWorld, kScreen, {m}, std::nullopt, std::string("lab"));
  SolveJob job = Job(ResultKind::kWorld, {"raw-world"});
  job.application = "lab";

  SolveOutcome outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kNotFound);
  EXPECT_NE(outcome.message.find("world points are joint readings: calibrate the PHANToM first"),
            std::string::npos)
      << outcome.message;
  const std::int64_t phantom_id = CalibratePhantom();
  const std::int64_t screen_id = Calibrate(ResultKind::kScreen, {"raw-screen"});
  outcome = Run(job);
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  const storage::ResultRecord& world = outcome.results.at(0);
  EXPECT_EQ(world.inputs, (std::map<ResultKind, std::int64_t>{{ResultKind::kPhantom, phantom_id},
                                                              {ResultKind::kScreen, screen_id}}));
  const double origin_mm = (Vector(world.estimate.at("origin_mm")) - origin).norm();
  const double x_deg =
      calib::RadToDeg(std::acos(std::min(1.0, Vector(world.estimate.at("x_axis")).dot(x_axis))));
  std::cout << "raw world frame: origin " << origin_mm << " mm, x axis " << x_deg
            << " deg from the truth\n";
  // The screen registration (~0.6 mm) and the PHANToM (~0.3 mm) at each touched point.
  EXPECT_LT(origin_mm, 2.0);
  EXPECT_LT(x_deg, 1.0);

  // Every touched point shares the registration's error and the table's, through the screen's
  // stored sensitivity to this very PHANToM result: the frame is more uncertain than its
  // touches alone say.
  const storage::ResultRecord stored_screen = Result(screen_id);
  ASSERT_TRUE(stored_screen.uncertainty.contains("touched_points_sensitivity"));
  EXPECT_EQ(stored_screen.uncertainty.at("touched_points_sensitivity").at("phantom_result_id"),
            phantom_id);
  EXPECT_EQ(world.uncertainty.at("shared_error").at("screen_registration"), true);
  EXPECT_EQ(world.uncertainty.at("shared_error").at("phantom_table"), true);
  const double chained_mm = world.uncertainty.at("point_stddev_mm").get<double>();
  const double touches_mm = world.uncertainty.at("point_stddev_touches_mm").get<double>();
  std::cout << "raw world frame: workspace error " << chained_mm << " mm predicted, " << touches_mm
            << " mm from the touches alone\n";
  EXPECT_GT(chained_mm, 1.02 * touches_mm);
  EXPECT_EQ(world.uncertainty.at("shared_error").at("phantom_table_correlated"), true);

  // A screen stored without that sensitivity (before it was kept): the registration counts
  // whole and the world's tips their table error as independent of it, on the safe side; never
  // the touch noise alone.
  storage::ResultRecord older = stored_screen;
  older.id = 0;
  older.uncertainty.erase("touched_points_sensitivity");
  older.status = storage::ResultStatus::kActive;
  older.created_us = storage::NowMicroseconds();
  store_->StoreResult(older, "chain-test");
  const SolveOutcome unmatched = Run(job);
  ASSERT_EQ(unmatched.status, SolveStatus::kOk) << unmatched.message;
  const storage::ResultRecord& world_unmatched = unmatched.results.at(0);
  EXPECT_EQ(world_unmatched.uncertainty.at("shared_error").at("phantom_table"), true);
  EXPECT_EQ(world_unmatched.uncertainty.at("shared_error").at("phantom_table_correlated"), false);
  const double unmatched_mm = world_unmatched.uncertainty.at("point_stddev_mm").get<double>();
  std::cout << "raw world frame through a screen without its sensitivity: " << unmatched_mm
            << " mm predicted\n";
  EXPECT_GT(unmatched_mm, 1.02 * touches_mm);
}

}  // namespace
}  // namespace colocate::server::testing

namespace colocate::server::testing {
namespace {

// Touch: a tool's hotspot held on points the PHANToM's probe touched first (joint readings),
// the tool's receiver read raw. The server corrects the readings, computes the points with the
// calibrated PHANToM, and solves the hotspot in the PHANToM frame.
TEST_F(RawStagesTest, RawTouchesUseTheCorrectedReadingsAndTheCalibratedProbe) {
  const Eigen::Vector3d p_receiver_hotspot(12.0, -8.0, 95.0);
  // Points around the stylus's divot region (inside the table), on the bench.
  const Eigen::Vector3d centre = truth_.X_phantom_transmitter * (truth_.distortion.metal_center_mm -
                                                                 Eigen::Vector3d(0.0, 0.0, 215.0));
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<storage::Measurement> touches;
  std::vector<calib::HotspotTouch> uncorrected;  // the same readings, registered only (truth)
  while (touches.size() < 8) {
    const Eigen::Vector3d p_phantom = centre + Eigen::Vector3d(60.0 * u(rng), 60.0 * u(rng), 0.0);
    const auto psi = phantom_->Reach(p_phantom, Eigen::Vector3d::UnitZ(), rng);
    if (!psi) continue;
    Eigen::Isometry3d X_phantom_receiver = Eigen::Isometry3d::Identity();
    X_phantom_receiver.linear() =
        (Eigen::AngleAxisd(3.14159265358979323846 * u(rng), Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(calib::DegToRad(30.0) * u(rng), Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(3.14159265358979323846, Eigen::Vector3d::UnitX()))
            .matrix();
    X_phantom_receiver.translation() = p_phantom - X_phantom_receiver.linear() * p_receiver_hotspot;
    storage::TouchPoint m;
    m.raw = true;
    m.has_joints = true;
    m.psi_rad = phantom_->DeviceReadings(*psi);
    const Eigen::Isometry3d reading =
        sim::RawReading(truth_, truth_.X_phantom_transmitter.inverse() * X_phantom_receiver, rng);
    m.X_transmitter_receiver = io::ToPoseRecord(reading);
    touches.push_back(m);
    uncorrected.push_back({truth_.X_phantom_transmitter * reading, p_phantom});
  }
  Record("raw-touch", MeasurementKind::kTouch, kTracker, touches, std::string("ana"));
  SolveJob job = Job(ResultKind::kTouch, {"raw-touch"});
  job.user = "ana";
  SolveOutcome outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kNotFound);
  EXPECT_NE(outcome.message.find("calibrate the PHANToM first"), std::string::npos)
      << outcome.message;

  const std::int64_t phantom_id = CalibratePhantom();
  const std::int64_t tracker_id = Calibrate(ResultKind::kTracker, {"raw-link"}, kTrackerOptions);
  outcome = Run(job);
  ASSERT_FALSE(outcome.results.empty()) << outcome.message;
  const storage::ResultRecord& touch = outcome.results.at(0);
  EXPECT_EQ(touch.inputs, (std::map<ResultKind, std::int64_t>{{ResultKind::kPhantom, phantom_id},
                                                              {ResultKind::kTracker, tracker_id}}));
  const double error_mm =
      (Vector(touch.estimate.at("hotspot_offset_mm")) - p_receiver_hotspot).norm();
  const Eigen::Vector3d sigma = Vector(touch.estimate.at("hotspot_offset_stddev_mm"));
  std::cout << "raw touch: hotspot error " << error_mm << " mm (reported sigma "
            << sigma.transpose() << " mm)\n";
  // The corrected readings (~1.7 mm here), the probe (~0.3 mm), over 8 touches. (The reported
  // sigma leaves out the correction's own error, so it is smaller than the error: issue 12.)
  EXPECT_LT(error_mm, 4.0 * sigma.norm() + 1.0);
  // Without the correction, even with the true registration and the true points, the same
  // readings put the hotspot several millimetres off: the table is what makes it right.
  const double uncorrected_mm =
      (calib::CalibrateHotspotByTouch(uncorrected, {}).p_receiver_hotspot - p_receiver_hotspot)
          .norm();
  std::cout << "raw touch without the correction (true registration, true points): "
            << uncorrected_mm << " mm\n";
  EXPECT_LT(error_mm, uncorrected_mm / 2.0);
}

}  // namespace
}  // namespace colocate::server::testing
