// The server's hotspot, world-frame and screen solves against simulated devices with known truth.
#include <gtest/gtest.h>

#include "calib/geometry/rotation.hpp"
#include "clients/sim/registration/pivot_simulator.hpp"
#include "clients/sim/registration/screen_simulator.hpp"
#include "clients/sim/registration/touch_simulator.hpp"
#include "tests/server/solve/solve_test_support.hpp"

namespace colocate::server::testing {
namespace {

using storage::MeasurementKind;
using storage::ResultKind;
using storage::ResultStatus;

std::vector<storage::Measurement> PivotMeasurements(const sim::PivotSimulation& simulation) {
  std::vector<storage::Measurement> out;
  for (const auto& X : simulation.X_tracker_receiver) {
    out.push_back(storage::PivotPose{io::ToPoseRecord(X)});
  }
  return out;
}

TEST_F(SolveTest, PivotFindsTheTipWithinAMillimetre) {
  sim::PivotSimulationOptions options;
  options.seed = 3;
  const sim::PivotSimulation simulation = sim::SimulatePivoting(options);
  Record("pivot", MeasurementKind::kPivot, kTracker, PivotMeasurements(simulation));
  const SolveOutcome outcome = Run(Job(ResultKind::kPivot, {"pivot"}));
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  const storage::ResultRecord& result = outcome.results.at(0);
  EXPECT_EQ(result.status, ResultStatus::kActive);
  EXPECT_EQ(result.slot.scope, storage::Scope::kDevice);
  EXPECT_EQ(result.slot.device, kTracker);
  const Eigen::Vector3d tip = Vector(result.estimate.at("tip_offset_mm"));
  std::cout << "pivot tip error " << (tip - simulation.p_receiver_tip).norm() << " mm\n";
  EXPECT_LT((tip - simulation.p_receiver_tip).norm(), 1.0);
  EXPECT_EQ(result.estimate.at("kind"), "hotspot_pivot");
  EXPECT_EQ(result.sample_count, options.num_poses);
  EXPECT_LT(Metric(outcome, "tip_stddev_mm"), 1.0);
}

TEST_F(SolveTest, PivotWithoutRotationOrWithOnePoseIsDegenerate) {
  sim::PivotSimulationOptions options;
  Record("one-axis", MeasurementKind::kPivot, kTracker,
         PivotMeasurements(sim::SimulateSingleAxisPivoting(options)));
  SolveOutcome outcome = Run(Job(ResultKind::kPivot, {"one-axis"}));
  EXPECT_EQ(outcome.status, SolveStatus::kDegenerateData);
  EXPECT_EQ(outcome.message.rfind("session 'one-axis': ", 0), 0u) << outcome.message;
  EXPECT_TRUE(outcome.results.empty());

  options.num_poses = 1;
  Record("one-pose", MeasurementKind::kPivot, kTracker,
         PivotMeasurements(sim::SimulatePivoting(options)));
  outcome = Run(Job(ResultKind::kPivot, {"one-pose"}));
  EXPECT_EQ(outcome.status, SolveStatus::kDegenerateData);
  EXPECT_EQ(outcome.message.rfind("session 'one-pose': ", 0), 0u) << outcome.message;
}

TEST_F(SolveTest, NoisyPivotStaysACandidateWithItsReason) {
  sim::PivotSimulationOptions options;
  options.seed = 5;
  options.position_noise_mm = 4.0;
  Record("noisy", MeasurementKind::kPivot, kTracker,
         PivotMeasurements(sim::SimulatePivoting(options)));
  const SolveOutcome outcome = Run(Job(ResultKind::kPivot, {"noisy"}));
  ASSERT_EQ(outcome.status, SolveStatus::kValidationFailed) << outcome.message;
  const storage::ResultRecord& result = outcome.results.at(0);
  EXPECT_EQ(result.status, ResultStatus::kCandidate);
  // Noise five times the declared tracker noise: the chi-square test names it.
  EXPECT_NE(result.status_reason.find("chi2_per_dof "), std::string::npos) << result.status_reason;
  EXPECT_NE(result.status_reason.find("larger than the noise model allows"), std::string::npos)
      << result.status_reason;
  // Declared as that noisy, the residuals are consistent, and the tip's uncertainty is what
  // keeps it a candidate.
  SolveJob declared = Job(ResultKind::kPivot, {"noisy"});
  declared.options_json = R"({"noise": {"tracker_position_mm": 4.0}})";
  const SolveOutcome honest = Run(declared);
  ASSERT_FALSE(honest.results.empty()) << honest.message;
  EXPECT_EQ(honest.results[0].status_reason.find("chi2_per_dof"), std::string::npos)
      << honest.results[0].status_reason;
  EXPECT_EQ(honest.results[0].status_reason.rfind("tip_stddev_mm ", 0), 0u)
      << honest.results[0].status_reason;
  EXPECT_EQ(honest.results[0].solver_options.at("noise").at("tracker_position_mm"), 4.0);
}

// Issue 12: a pivot whose residual RMS exceeds the old fixed 2 mm gate, from a tracker as noisy
// as declared (far from its transmitter), is activated; the same data in inches is not.
TEST_F(SolveTest, APivotIsAcceptedByItsNoiseModelAndInchesAreNamed) {
  sim::PivotSimulationOptions options;
  options.seed = 3;
  options.num_poses = 40;
  options.position_noise_mm = 1.4;
  const sim::PivotSimulation data = sim::SimulatePivoting(options);
  Record("far", MeasurementKind::kPivot, kTracker, PivotMeasurements(data));
  SolveJob job = Job(ResultKind::kPivot, {"far"});
  job.options_json = R"({"noise": {"tracker_position_mm": 1.4}})";
  const SolveOutcome outcome = Run(job);
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  EXPECT_GT(outcome.results[0].rms_mm, 2.0);
  EXPECT_EQ(outcome.results[0].status, ResultStatus::kActive);

  sim::PivotSimulation inches = data;
  for (auto& X : inches.X_tracker_receiver) X.translation() /= 25.4;
  Record("inches", MeasurementKind::kPivot, kTracker, PivotMeasurements(inches));
  SolveJob in_inches = Job(ResultKind::kPivot, {"inches"});
  in_inches.options_json = R"({"min_spread_deg": 0})";
  const SolveOutcome refused = Run(in_inches);
  ASSERT_FALSE(refused.results.empty()) << refused.message;
  EXPECT_EQ(refused.results[0].status, ResultStatus::kCandidate);
  EXPECT_NE(refused.results[0].status_reason.find("positions look like inches"), std::string::npos)
      << refused.results[0].status_reason;
  // Bad noise figures are refused naming the key.
  job.options_json = R"({"noise": {"tracker_position_mm": -1}})";
  EXPECT_EQ(Run(job).message,
            "options_json.noise.tracker_position_mm: expected a finite number >= 0");
  job.options_json = R"({"noise": {"tracker_position_inch": 1}})";
  EXPECT_EQ(Run(job).message.rfind("options_json.noise.tracker_position_inch: unknown key", 0), 0u)
      << Run(job).message;
}

TEST_F(SolveTest, PivotOptionsAreChecked) {
  Record("pivot", MeasurementKind::kPivot, kTracker, PivotMeasurements(sim::SimulatePivoting({})));
  SolveJob job = Job(ResultKind::kPivot, {"pivot"});
  job.options_json = R"({"loss": "huber:-1"})";
  SolveOutcome outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_EQ(outcome.message.rfind("options_json.loss: ", 0), 0u) << outcome.message;
  job.options_json.clear();
  job.mode = "offsets";
  EXPECT_EQ(Run(job).message, "mode: 'offsets' applies to PHANToM solves only");
  job.mode = "full";
  job.model_json = "{}";
  EXPECT_EQ(Run(job).message, "model_json: only PHANToM solves start from a model");
  job.model_json.clear();
  job.options_json = R"({"loss": "huber:1.5", "min_spread_deg": 5})";
  outcome = Run(job);
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  EXPECT_EQ(outcome.results[0].solver_options.at("loss"), "huber:1.5");
}

TEST_F(SolveTest, SolvesInsideTheCallersSnapshot) {
  Record("pivot", MeasurementKind::kPivot, kTracker, PivotMeasurements(sim::SimulatePivoting({})));
  reader_->BeginSnapshot();
  const SolveOutcome outcome = Run(Job(ResultKind::kPivot, {"pivot"}));
  reader_->EndSnapshot();
  EXPECT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  // And opens (and closes) its own otherwise: a second solve works on the same reader.
  EXPECT_EQ(Run(Job(ResultKind::kPivot, {"pivot"})).status, SolveStatus::kOk);
}

TEST_F(SolveTest, TooManySamplesAreRefusedBeforeLoading) {
  const auto poses = PivotMeasurements(sim::SimulatePivoting({}));
  std::vector<storage::Measurement> many;
  while (many.size() <= static_cast<std::size_t>(MaxSolveSamples(ResultKind::kPivot))) {
    many.insert(many.end(), poses.begin(), poses.end());
  }
  Record("flood", MeasurementKind::kPivot, kTracker, many);
  const SolveOutcome outcome = Run(Job(ResultKind::kPivot, {"flood"}));
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_EQ(outcome.message, "sessions: " + std::to_string(many.size()) +
                                 " samples, more than the 10000 a pivot solve takes");
}

TEST_F(SolveTest, DeviceDataServesANewUsersResult) {
  Record("pivot", MeasurementKind::kPivot, kTracker, PivotMeasurements(sim::SimulatePivoting({})));
  SolveJob job = Job(ResultKind::kPivot, {"pivot"});
  job.user = "zoe";
  const SolveOutcome outcome = Run(job);
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  EXPECT_EQ(outcome.results[0].slot.user, "zoe");
  StoreAll(outcome);
  storage::ProfileQuery query;
  query.user = "zoe";
  EXPECT_NE(reader_->ActiveProfile(query).Find(ResultKind::kPivot), nullptr);
}

TEST_F(SolveTest, TouchFindsTheHotspotForAUser) {
  sim::TouchSimulationOptions options;
  options.seed = 2;
  options.num_touches = 12;
  const sim::TouchSimulation simulation = sim::SimulateTouches(options);
  std::vector<storage::Measurement> measurements;
  for (const auto& t : simulation.touches) {
    measurements.push_back(storage::TouchPoint{io::ToPoseRecord(t.X_tracker_receiver),
                                               io::ToArray3(t.p_tracker_target)});
  }
  Record("pinch", MeasurementKind::kTouch, kTracker, measurements, std::string("alice"));
  SolveJob job = Job(ResultKind::kTouch, {"pinch"});
  job.user = "alice";
  const SolveOutcome outcome = Run(job);
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  const storage::ResultRecord& result = outcome.results.at(0);
  EXPECT_EQ(result.slot.scope, storage::Scope::kUser);
  const Eigen::Vector3d hotspot = Vector(result.estimate.at("hotspot_offset_mm"));
  std::cout << "touch hotspot error " << (hotspot - simulation.p_receiver_hotspot).norm()
            << " mm\n";
  EXPECT_LT((hotspot - simulation.p_receiver_hotspot).norm(), 1.0);

  Record("one-touch", MeasurementKind::kTouch, kTracker, {measurements[0]});
  const SolveOutcome one = Run(Job(ResultKind::kTouch, {"one-touch"}));
  EXPECT_EQ(one.status, SolveStatus::kDegenerateData) << one.message;
}

storage::WorldPoints WorldDefinition(const Eigen::Vector3d& origin, double angle_rad) {
  storage::WorldPoints m;
  m.p_origin_mm = io::ToArray3(origin);
  // Touched points on each axis, 100 mm out; y two degrees off the right angle.
  const Eigen::Vector3d x(std::cos(angle_rad), std::sin(angle_rad), 0.0);
  const double y_angle = angle_rad + calib::DegToRad(92.0);
  const Eigen::Vector3d y(std::cos(y_angle), std::sin(y_angle), 0.0);
  m.x_axis = io::ToArray3(origin + 100.0 * x);
  m.y_axis = io::ToArray3(origin + 100.0 * y);
  m.axes_are_points = true;
  return m;
}

TEST_F(SolveTest, WorldFramesBelongToTheirApplications) {
  const Eigen::Vector3d origin(200.0, 10.0, -5.0);
  const double angle = calib::DegToRad(30.0);
  Record("surgery-world", MeasurementKind::kWorld, kScreen, {WorldDefinition(origin, angle)},
         std::nullopt, std::string("surgery"));
  SolveJob job = Job(ResultKind::kWorld, {"surgery-world"});
  SolveOutcome outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_EQ(outcome.message, "application: world frames need an application");

  job.application = "surgery";
  outcome = Run(job);
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  const storage::ResultRecord& result = outcome.results.at(0);
  EXPECT_EQ(result.status, ResultStatus::kActive);
  EXPECT_EQ(result.slot.scope, storage::Scope::kApplication);
  EXPECT_EQ(result.slot.application, "surgery");
  EXPECT_LT((Vector(result.estimate.at("origin_mm")) - origin).norm(), 1e-9);
  const Eigen::Vector3d x_axis = Vector(result.estimate.at("x_axis"));
  EXPECT_LT((x_axis - Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.0)).norm(), 1e-9);
  EXPECT_LT((Vector(result.estimate.at("z_axis")) - Eigen::Vector3d::UnitZ()).norm(), 1e-9);
  EXPECT_NEAR(result.estimate.at("y_adjustment_deg").get<double>(), 2.0, 1e-9);
  EXPECT_EQ(result.estimate.at("parent"), "screen");

  // Repeated definitions are averaged; their spread decides activation.
  Record("lab-world", MeasurementKind::kWorld, kScreen,
         {WorldDefinition(Eigen::Vector3d(0, 0, 0), 0.0),
          WorldDefinition(Eigen::Vector3d(1.0, 0, 0), 0.0)},
         std::nullopt, std::string("lab"));
  job = Job(ResultKind::kWorld, {"lab-world"});
  job.application = "lab";
  outcome = Run(job);
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  EXPECT_LT(
      (Vector(outcome.results[0].estimate.at("origin_mm")) - Eigen::Vector3d(0.5, 0, 0)).norm(),
      1e-9);
  EXPECT_NEAR(Metric(outcome, "origin_rms_mm"), 0.5, 1e-9);

  Record("bad-world", MeasurementKind::kWorld, kScreen,
         {WorldDefinition(Eigen::Vector3d(0, 0, 0), 0.0)}, std::nullopt, std::string("bad"));
  storage::WorldPoints parallel = WorldDefinition(Eigen::Vector3d(0, 0, 0), 0.0);
  parallel.y_axis = {200.0, 3.0, 0.0};
  Record("parallel-world", MeasurementKind::kWorld, kScreen, {parallel}, std::nullopt,
         std::string("bad"));
  job = Job(ResultKind::kWorld, {"parallel-world"});
  job.application = "bad";
  outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kDegenerateData);
  EXPECT_EQ(outcome.message.rfind("session 'parallel-world': ", 0), 0u) << outcome.message;
}

TEST_F(SolveTest, ScreenRegistrationMatchesTheTruth) {
  sim::ScreenSimulationOptions options;
  options.seed = 4;
  options.extra_markers = 6;
  const sim::ScreenSimulation simulation = sim::SimulateScreenTouches(options);
  std::vector<storage::Measurement> measurements;
  for (std::size_t i = 0; i < simulation.touches.size(); ++i) {
    const auto& t = simulation.touches[i];
    measurements.push_back(storage::ScreenPoint{static_cast<std::int64_t>(i),
                                                io::ToArray3(t.p_phantom),
                                                {t.p_screen_mm.x(), t.p_screen_mm.y()}});
  }
  Record("screen", MeasurementKind::kScreen, kScreen, measurements);
  SolveJob job = Job(ResultKind::kScreen, {"screen"});
  const SolveOutcome outcome = Run(job);
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  const storage::ResultRecord& result = outcome.results.at(0);
  EXPECT_EQ(result.slot.device, kScreen);
  EXPECT_NEAR(result.estimate.at("width_mm").get<double>(), options.width_mm, 1e-9);
  EXPECT_NEAR(result.estimate.at("height_mm").get<double>(), options.height_mm, 1e-9);
  const Eigen::Vector3d t = Vector(result.estimate.at("translation_mm"));
  std::cout << "screen registration translation error "
            << (t - simulation.X_screen_phantom.translation()).norm() << " mm\n";
  EXPECT_LT((t - simulation.X_screen_phantom.translation()).norm(), 2.0);
  EXPECT_LT(Metric(outcome, "rms_residual_mm"), 2.0);

  job.user = "alice";
  EXPECT_EQ(Run(job).status, SolveStatus::kInvalidArgument);
  job.user.reset();
  job.options_json = R"({"width_mm": 0})";
  EXPECT_EQ(Run(job).message, "options_json.width_mm: expected a positive number, got 0");
}

// The size measured when recording (`colocate record --width-mm/--height-mm`) is the one the
// result publishes, not the touched markers' extent; samples recorded with two sizes are refused.
TEST_F(SolveTest, ScreenRegistrationPublishesTheSizeMeasuredAtRecording) {
  sim::ScreenSimulationOptions options;
  options.seed = 5;
  options.extra_markers = 6;
  const sim::ScreenSimulation simulation = sim::SimulateScreenTouches(options);
  std::vector<storage::Measurement> measurements;
  for (std::size_t i = 4; i < simulation.touches.size(); ++i) {  // markers only, no corners
    const auto& t = simulation.touches[i];
    storage::ScreenPoint m{static_cast<std::int64_t>(i),
                           io::ToArray3(t.p_phantom),
                           {t.p_screen_mm.x(), t.p_screen_mm.y()}};
    m.screen_size_mm = {options.width_mm, options.height_mm};
    measurements.push_back(m);
  }
  Record("markers", MeasurementKind::kScreen, kScreen, measurements);
  const SolveOutcome outcome = Run(Job(ResultKind::kScreen, {"markers"}));
  // Six markers inside the screen, its corners extrapolated from them: the corners' predicted
  // error keeps this one a candidate (issue 12's gate), its size is the recorded one all the same.
  ASSERT_EQ(outcome.status, SolveStatus::kValidationFailed) << outcome.message;
  EXPECT_EQ(outcome.results.at(0).status_reason.rfind("corner_stddev_mm ", 0), 0u)
      << outcome.results[0].status_reason;
  EXPECT_EQ(outcome.results[0].estimate.at("width_mm").get<double>(), options.width_mm);
  EXPECT_EQ(outcome.results[0].estimate.at("height_mm").get<double>(), options.height_mm);

  std::get<storage::ScreenPoint>(measurements.back()).screen_size_mm = {1000.0, 900.0};
  Record("mixed", MeasurementKind::kScreen, kScreen, measurements);
  const SolveOutcome mixed = Run(Job(ResultKind::kScreen, {"mixed"}));
  EXPECT_EQ(mixed.status, SolveStatus::kInvalidArgument);
  EXPECT_NE(mixed.message.find("session 'mixed' seq " + std::to_string(measurements.size() - 1) +
                               ": recorded with a 1000.0 x 900.0 mm screen"),
            std::string::npos)
      << mixed.message;
}

std::vector<storage::Measurement> ScreenMeasurements(const sim::ScreenSimulation& simulation) {
  std::vector<storage::Measurement> out;
  for (std::size_t i = 0; i < simulation.touches.size(); ++i) {
    const auto& t = simulation.touches[i];
    out.push_back(storage::ScreenPoint{static_cast<std::int64_t>(i),
                                       io::ToArray3(t.p_phantom),
                                       {t.p_screen_mm.x(), t.p_screen_mm.y()}});
  }
  return out;
}

// Issue 12: the screen is activated by statistics, as the hotspot and eye stages are. Touches
// three times noisier than the declared PHANToM tip and markers are a candidate naming the
// chi-square; declared that noisy (a workbench's own noise, stored with the result) the same
// touches pass the chi-square.
TEST_F(SolveTest, TheScreenIsActivatedByItsNoiseModel) {
  sim::ScreenSimulationOptions options;
  options.seed = 6;
  options.extra_markers = 4;
  options.touch_noise_mm = 3.0 * std::sqrt(0.6 * 0.6 + 0.3 * 0.3);
  Record("loud", MeasurementKind::kScreen, kScreen,
         ScreenMeasurements(sim::SimulateScreenTouches(options)));
  const SolveOutcome outcome = Run(Job(ResultKind::kScreen, {"loud"}));
  ASSERT_EQ(outcome.status, SolveStatus::kValidationFailed) << outcome.message;
  const storage::ResultRecord& result = outcome.results.at(0);
  EXPECT_EQ(result.status, ResultStatus::kCandidate);
  EXPECT_NE(result.status_reason.find("chi2_per_dof "), std::string::npos) << result.status_reason;
  EXPECT_NE(result.status_reason.find("larger than the noise model allows"), std::string::npos)
      << result.status_reason;
  EXPECT_GT(result.metrics.at("chi2_per_dof").get<double>(),
            result.metrics.at("chi2_critical_per_dof").get<double>());
  EXPECT_EQ(result.solver_options.at("noise").at("phantom_tip_mm"), 0.6);

  SolveJob declared = Job(ResultKind::kScreen, {"loud"});
  declared.options_json = R"({"noise": {"phantom_tip_mm": 1.8, "marker_mm": 0.9}})";
  const SolveOutcome honest = Run(declared);
  ASSERT_FALSE(honest.results.empty()) << honest.message;
  EXPECT_EQ(honest.results[0].status_reason.find("chi2_per_dof"), std::string::npos)
      << honest.results[0].status_reason;
  EXPECT_EQ(honest.results[0].solver_options.at("noise").at("phantom_tip_mm"), 1.8);
  EXPECT_GT(Metric(honest, "corner_stddev_mm"), 0.0);

  // With the declared noise, a right registration is active.
  options.touch_noise_mm = std::sqrt(0.6 * 0.6 + 0.3 * 0.3);
  Record("quiet", MeasurementKind::kScreen, kScreen,
         ScreenMeasurements(sim::SimulateScreenTouches(options)));
  const SolveOutcome quiet = Run(Job(ResultKind::kScreen, {"quiet"}));
  ASSERT_EQ(quiet.status, SolveStatus::kOk) << quiet.message;
  EXPECT_EQ(quiet.results.at(0).status, ResultStatus::kActive) << quiet.results[0].status_reason;

  SolveJob zero = Job(ResultKind::kScreen, {"quiet"});
  zero.options_json = R"({"noise": {"phantom_tip_mm": 0, "marker_mm": 0}})";
  EXPECT_EQ(Run(zero).message.rfind("options_json.noise: phantom_tip_mm or marker_mm", 0), 0u)
      << Run(zero).message;
}

// Repeated world definitions, one origin touched 5 mm off: a candidate naming the chi-square,
// with the frame's covariance and its workspace error stored.
TEST_F(SolveTest, RepeatedWorldOriginsAreTestedAgainstTheNoiseModel) {
  sim::WorldSimulationOptions options;
  options.seed = 2;
  options.definitions = 3;
  sim::WorldSimulation simulation = sim::SimulateWorldDefinitions(options);
  std::vector<storage::Measurement> right, off;
  for (std::size_t i = 0; i < simulation.definitions.size(); ++i) {
    const calib::WorldFrameDefinition& d = simulation.definitions[i];
    storage::WorldPoints m;
    m.p_origin_mm = io::ToArray3(d.p_parent_origin);
    m.x_axis = io::ToArray3(d.p_parent_origin + d.x_direction_parent);
    m.y_axis = io::ToArray3(d.p_parent_origin + d.y_direction_parent);
    m.axes_are_points = true;
    right.push_back(m);
    if (i == 1) m.p_origin_mm[0] += 5.0;
    off.push_back(m);
  }
  Record("right-world", MeasurementKind::kWorld, kScreen, right, std::nullopt, std::string("lab"));
  Record("off-world", MeasurementKind::kWorld, kScreen, off, std::nullopt, std::string("lab"));
  SolveJob job = Job(ResultKind::kWorld, {"right-world"});
  job.application = "lab";
  const SolveOutcome outcome = Run(job);
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  const storage::ResultRecord& result = outcome.results.at(0);
  EXPECT_EQ(result.status, ResultStatus::kActive) << result.status_reason;
  EXPECT_EQ(result.uncertainty.at("covariance_6x6").size(), 36u);
  EXPECT_LT(result.uncertainty.at("point_stddev_mm").get<double>(), 3.0);
  EXPECT_LT(result.metrics.at("chi2_per_dof").get<double>(),
            result.metrics.at("chi2_critical_per_dof").get<double>());

  job.sessions = {"off-world"};
  const SolveOutcome slipped = Run(job);
  ASSERT_EQ(slipped.status, SolveStatus::kValidationFailed) << slipped.message;
  EXPECT_NE(slipped.results.at(0).status_reason.find("chi2_per_dof "), std::string::npos)
      << slipped.results[0].status_reason;
}

}  // namespace
}  // namespace colocate::server::testing
