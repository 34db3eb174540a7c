// Issue 12: every Options struct of a solve validates itself (Ceres' IsValid(std::string*)):
// its defaults are valid, and a value out of range is refused naming the field, both by
// IsValid and by the solve that takes it (before any work).
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "calib/geometry/rigid_fit.hpp"
#include "calib/phantom/acceptance.hpp"
#include "calib/phantom/observability.hpp"
#include "calib/phantom/phantom_calibration.hpp"
#include "calib/phantom/validation.hpp"
#include "calib/registration/acceptance.hpp"
#include "calib/registration/eye_calibration.hpp"
#include "calib/registration/head_frame.hpp"
#include "calib/registration/pivot_calibration.hpp"
#include "calib/registration/projector_linearization.hpp"
#include "calib/registration/screen_registration.hpp"
#include "calib/registration/touch_hotspot.hpp"
#include "calib/registration/world_frame.hpp"
#include "calib/solver/noise_model.hpp"
#include "calib/solver/solve_deadline.hpp"
#include "calib/tracker/acceptance.hpp"
#include "calib/tracker/hand_eye.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"
#include "clients/sim/tracker/tracker_sim.hpp"

namespace colocate::calib {
namespace {

template <typename Options>
std::string WhyInvalid(const Options& options) {
  std::string why;
  return options.IsValid(&why) ? std::string("valid") : why;
}

TEST(OptionsValidationTest, DefaultsAreValid) {
  const TableFitOptions table;
  EXPECT_EQ(WhyInvalid(table), "valid");
  EXPECT_EQ(WhyInvalid(RegistrationOptions{}), "valid");
  const TrackerCalibrationOptions tracker;
  EXPECT_EQ(WhyInvalid(tracker), "valid");
  EXPECT_EQ(WhyInvalid(PivotCalibrationOptions{}), "valid");
  EXPECT_EQ(WhyInvalid(TouchHotspotOptions{}), "valid");
  EXPECT_EQ(WhyInvalid(EyeCalibrationOptions{}), "valid");
  EXPECT_EQ(WhyInvalid(PhantomCalibrationOptions{}), "valid");
  EXPECT_EQ(WhyInvalid(NoiseModel{}), "valid");
  EXPECT_EQ(WhyInvalid(ScreenRegistrationOptions{}), "valid");
  EXPECT_EQ(WhyInvalid(HeadFrameOptions{}), "valid");
  EXPECT_EQ(WhyInvalid(ProjectorLinearizationOptions{}), "valid");
  EXPECT_EQ(WhyInvalid(WorldFrameOptions{}), "valid");
  EXPECT_EQ(WhyInvalid(HandEyeOptions{}), "valid");
  EXPECT_EQ(WhyInvalid(RigidFitOptions{}), "valid");
  EXPECT_EQ(WhyInvalid(ObservabilityOptions{}), "valid");
  EXPECT_EQ(WhyInvalid(ResidualTestOptions{}), "valid");
  EXPECT_EQ(WhyInvalid(RegistrationAcceptanceLimits{}), "valid");
  EXPECT_EQ(WhyInvalid(TrackerAcceptanceLimits{}), "valid");
}

// The geometry stages' and the acceptance limits' options: each bad field is named.
TEST(OptionsValidationTest, TheGeometryStagesAndLimitsNameABadField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ScreenRegistrationOptions screen;
  screen.min_touches = 2;
  EXPECT_EQ(WhyInvalid(screen), "min_touches: expected at least 3, got 2");
  screen = {};
  screen.max_distance_discrepancy_mm = nan;
  EXPECT_EQ(WhyInvalid(screen).rfind("max_distance_discrepancy_mm: ", 0), 0u);

  HeadFrameOptions head;
  head.up_head_receiver = Eigen::Vector3d::Zero();
  EXPECT_EQ(WhyInvalid(head), "up_head_receiver: expected a finite, non-zero direction");
  head = {};
  head.right_head_receiver.x() = nan;
  EXPECT_EQ(WhyInvalid(head).rfind("right_head_receiver: ", 0), 0u);
  head = {};
  head.max_eye_separation_mm = 30.0;  // below the minimum's 40
  EXPECT_EQ(WhyInvalid(head),
            "max_eye_separation_mm: expected a finite number >= min_eye_separation_mm "
            "(40.000000), got 30.000000");
  head = {};
  head.min_up_to_eye_axis_angle_rad = 0.0;
  EXPECT_EQ(WhyInvalid(head).rfind("min_up_to_eye_axis_angle_rad: ", 0), 0u);
  head = {};
  head.pupillometer_tolerance_mm = -1.0;
  EXPECT_EQ(WhyInvalid(head).rfind("pupillometer_tolerance_mm: ", 0), 0u);

  ProjectorLinearizationOptions projector;
  projector.polynomial_degree = -1;
  EXPECT_EQ(WhyInvalid(projector), "polynomial_degree: expected 0..10, got -1");
  projector.polynomial_degree = kMaxProjectorPolynomialDegree + 1;
  EXPECT_EQ(WhyInvalid(projector), "polynomial_degree: expected 0..10, got 11");

  WorldFrameOptions world;
  world.min_axis_angle_rad = DegToRad(95.0);
  EXPECT_EQ(WhyInvalid(world).rfind("min_axis_angle_rad: ", 0), 0u);

  HandEyeOptions link;
  link.max_pairs = 1;
  EXPECT_EQ(WhyInvalid(link), "max_pairs: expected at least 2, got 1");
  RegistrationOptions registration;
  registration.closed_form.min_rotation_spread_rad = -0.1;
  EXPECT_EQ(WhyInvalid(registration).rfind("closed_form: min_rotation_spread_rad: ", 0), 0u)
      << WhyInvalid(registration);

  RigidFitOptions rigid;
  rigid.min_points = 2;
  EXPECT_EQ(WhyInvalid(rigid), "min_points: expected at least 3, got 2");
  rigid = {};
  rigid.min_conditioning = nan;
  EXPECT_EQ(WhyInvalid(rigid).rfind("min_conditioning: ", 0), 0u);

  ObservabilityOptions observability;
  observability.report_component = 1.5;
  EXPECT_EQ(WhyInvalid(observability).rfind("report_component: ", 0), 0u);

  ResidualTestOptions residuals;
  residuals.significance = 0.0;
  EXPECT_EQ(WhyInvalid(residuals).rfind("significance: ", 0), 0u);
  residuals = {};
  residuals.far_below_ratio = nan;
  EXPECT_EQ(WhyInvalid(residuals).rfind("far_below_ratio: ", 0), 0u);
  PhantomAcceptanceOptions acceptance;
  acceptance.residual_test.far_below_ratio = 2.0;
  EXPECT_EQ(WhyInvalid(acceptance).rfind("residual_test: far_below_ratio: ", 0), 0u);

  RegistrationAcceptanceLimits limits;
  limits.max_eye_offset_mm = 0.0;
  EXPECT_EQ(WhyInvalid(limits).rfind("max_eye_offset_mm: expected a finite number > 0", 0), 0u);
  limits = {};
  limits.min_screen_size_mm = 4000.0;  // above the maximum's 3000
  EXPECT_EQ(WhyInvalid(limits).rfind("max_screen_size_mm: ", 0), 0u) << WhyInvalid(limits);
  TrackerAcceptanceLimits tracker;
  tracker.max_orientation_rms_rad = nan;
  EXPECT_EQ(WhyInvalid(tracker).rfind("max_orientation_rms_rad: ", 0), 0u);
}

TEST(OptionsValidationTest, ABadFieldIsNamed) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  TableFitOptions spacing;
  spacing.spacing_mm = 0.0;
  EXPECT_EQ(WhyInvalid(spacing).rfind("spacing_mm: expected a finite number > 0", 0), 0u);
  TableFitOptions smoothing;
  smoothing.smoothing = nan;
  EXPECT_EQ(WhyInvalid(smoothing).rfind("smoothing: ", 0), 0u);
  TableFitOptions nodes;
  nodes.max_nodes = 0;
  EXPECT_EQ(WhyInvalid(nodes).rfind("max_nodes: expected at least 8", 0), 0u);

  TrackerCalibrationOptions far;
  far.registration.near_radius_mm = -1.0;
  EXPECT_EQ(WhyInvalid(far).rfind("registration: near_radius_mm: ", 0), 0u);
  TrackerCalibrationOptions jump;
  jump.table.fade_mm = 0.0;
  EXPECT_EQ(WhyInvalid(jump).rfind("table: fade_mm (a zero fade is a jump): ", 0), 0u);
  TrackerCalibrationOptions holdout;
  holdout.holdout_every = 1;
  EXPECT_EQ(WhyInvalid(holdout).rfind("holdout_every: expected 0", 0), 0u);
  TrackerCalibrationOptions blocks;
  blocks.extrapolation_block_mm = -1.0;
  EXPECT_EQ(WhyInvalid(blocks).rfind("extrapolation_block_mm: ", 0), 0u);
  TableFitOptions scale;
  scale.curvature_scale = 0.0;
  EXPECT_EQ(WhyInvalid(scale).rfind("curvature_scale: ", 0), 0u);
  TrackerCalibrationOptions candidates;
  candidates.smoothing_candidates = {0.1, -1.0};
  EXPECT_EQ(WhyInvalid(candidates).rfind("smoothing_candidates: ", 0), 0u);

  PivotCalibrationOptions pivot;
  pivot.loss = ParseRobustLoss("huber:1");
  pivot.loss.scale_mm = 0.0;
  EXPECT_EQ(WhyInvalid(pivot).rfind("loss.scale_mm: ", 0), 0u);
  pivot = {};
  pivot.max_iterations = 0;
  EXPECT_EQ(WhyInvalid(pivot).rfind("max_iterations: expected at least 1", 0), 0u);
  pivot = {};
  pivot.model_error_length_mm = 0.0;
  EXPECT_EQ(WhyInvalid(pivot).rfind("model_error_length_mm: ", 0), 0u);

  TouchHotspotOptions touch;
  touch.model_error_mm = -0.1;
  EXPECT_EQ(WhyInvalid(touch).rfind("model_error_mm: ", 0), 0u);
  touch = {};
  touch.model_error_length_mm = 0.0;
  EXPECT_EQ(WhyInvalid(touch).rfind("model_error_length_mm: ", 0), 0u);

  EyeCalibrationOptions eye;
  eye.min_alignments = 1;
  EXPECT_EQ(WhyInvalid(eye).rfind("min_alignments: expected at least 2", 0), 0u);

  PhantomCalibrationOptions phantom;
  phantom.condition_warning = -5.0;
  EXPECT_EQ(WhyInvalid(phantom).rfind("condition_warning: ", 0), 0u);
  phantom = {};
  phantom.observability.unidentifiable_ratio = 2.0;
  EXPECT_EQ(WhyInvalid(phantom).rfind("observability: unidentifiable_ratio: ", 0), 0u);
}

TEST(OptionsValidationTest, SolvesRefuseInvalidOptionsBeforeAnyWork) {
  PivotCalibrationOptions pivot;
  pivot.max_iterations = 0;
  try {
    CalibratePivot({}, pivot);  // no poses either: the options are checked first
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "pivot calibration: max_iterations: expected at least 1, got 0");
  }
  TrackerCalibrationOptions tracker;
  tracker.table.spacing_mm = -50.0;
  try {
    CalibrateTracker({}, tracker);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("table: spacing_mm: ", 0), 0u) << e.what();
  }
  EyeCalibrationOptions eye;
  eye.max_iterations = -3;
  EXPECT_THROW(CalibrateEye({}, eye), std::invalid_argument);
}

// Each geometry stage checks its options before its inputs: the message names the option even
// when the inputs are empty or would be refused too.
TEST(OptionsValidationTest, TheGeometryStagesRefuseInvalidOptionsFirst) {
  const auto message = [](const auto& run) {
    try {
      run();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  ScreenRegistrationOptions screen;
  screen.min_touches = 0;
  EXPECT_EQ(message([&] { RegisterScreen({}, -1.0, -1.0, screen); }),
            "screen registration: min_touches: expected at least 3, got 0");
  HeadFrameOptions head;
  head.up_head_receiver = Eigen::Vector3d::Zero();
  const Eigen::Matrix3d none = Eigen::Matrix3d::Zero();
  EXPECT_EQ(message([&] {
              ComputeHeadFrame(Eigen::Vector3d::Zero(), none, Eigen::Vector3d::Zero(), none,
                               std::nullopt, head);
            }),
            "head frame: up_head_receiver: expected a finite, non-zero direction");
  ProjectorLinearizationOptions projector;
  projector.polynomial_degree = 11;
  EXPECT_EQ(message([&] { FitProjectorCorrection({}, projector); }),
            "projector linearisation: polynomial_degree: expected 0..10, got 11");
  WorldFrameOptions world;
  world.min_axis_angle_rad = -1.0;
  EXPECT_EQ(message([&] {
              ComputeWorldFrame(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                Eigen::Vector3d::Zero(), Handedness::kRight, world);
            }).rfind("world frame: min_axis_angle_rad: ", 0),
            0u);
  HandEyeOptions link;
  link.max_pairs = 0;
  EXPECT_EQ(message([&] { SolveLinkClosedForm({}, link); }),
            "hand-eye: max_pairs: expected at least 2, got 0");
  RigidFitOptions rigid;
  rigid.min_points = 1;
  EXPECT_EQ(message([&] { FitRigid({}, {Eigen::Vector3d::Zero()}, rigid); }),
            "FitRigid: min_points: expected at least 3, got 1");
  ObservabilityOptions observability;
  observability.unidentifiable_ratio = 0.0;
  EXPECT_EQ(message([&] {
              AnalyzeObservability(Eigen::MatrixXd(0, 1), {}, observability);
            }).rfind("AnalyzeObservability: unidentifiable_ratio: ", 0),
            0u);
  ResidualTestOptions residuals;
  residuals.significance = 0.9;
  EXPECT_EQ(
      message([&] { TestResiduals(1.0, 3, residuals); }).rfind("residual test: significance: ", 0),
      0u);
  RegistrationAcceptanceLimits limits;
  limits.max_tip_offset_mm = -400.0;
  EXPECT_EQ(message([&] {
              AcceptPivot(PivotCalibration{}, false, NoiseModel{}, limits);
            }).rfind("acceptance limits: max_tip_offset_mm: ", 0),
            0u);
  TrackerAcceptanceLimits tracker;
  tracker.max_position_rms_mm = 0.0;
  EXPECT_EQ(message([&] {
              AcceptTrackerCalibration(TrackerCalibration{}, 3, NoiseModel{}, tracker);
            }).rfind("tracker acceptance: max_position_rms_mm: ", 0),
            0u);
}

// A whole solve's budget (issue 12): the multi-fit stages check it between their fits and stop
// with an error naming where they were (a budget of a nanosecond has passed by the first check,
// whatever the machine's speed).
TEST(OptionsValidationTest, AWholeSolvePastItsDeadlineStopsNamingWhereItWas) {
  EXPECT_THROW(SolveDeadline{0.0}, std::invalid_argument);
  EXPECT_THROW(SolveDeadline{std::numeric_limits<double>::quiet_NaN()}, std::invalid_argument);
  EXPECT_FALSE(SolveDeadline().Expired());
  EXPECT_FALSE(SolveDeadline(3600.0).Expired());

  TrackerCalibrationOptions tracker;
  tracker.max_solve_seconds = 0.0;
  EXPECT_EQ(WhyInvalid(tracker).rfind("max_solve_seconds: ", 0), 0u);
  tracker.max_solve_seconds = 1e-9;
  sim::TrackerSimOptions link;
  link.near_samples = 100;
  link.interaction_samples = 300;
  link.head_samples = 0;
  try {
    CalibrateTracker(sim::ReportedSamples(sim::SimulateTracker(link).samples), tracker);
    FAIL() << "no deadline";
  } catch (const SolveDeadlineExceeded& e) {
    EXPECT_EQ(std::string(e.what()).rfind("the solve's deadline of 1e-09 s passed after the "
                                          "registration (",
                                          0),
              0u)
        << e.what();
  }

  PhantomCalibrationOptions phantom;
  phantom.max_solve_seconds = -1.0;
  EXPECT_EQ(WhyInvalid(phantom).rfind("max_solve_seconds: ", 0), 0u);
  phantom.max_solve_seconds = 1e-9;
  const sim::PhantomSimulator arm{sim::PhantomSimulatorOptions{}};
  try {
    CalibrateAndValidate(arm.data().model, arm.data().samples, phantom,
                         ValidationSchemeFromString("kfold:4"));
    FAIL() << "no deadline";
  } catch (const SolveDeadlineExceeded& e) {
    EXPECT_NE(std::string(e.what()).find("passed after fold 1 of 4"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace colocate::calib
