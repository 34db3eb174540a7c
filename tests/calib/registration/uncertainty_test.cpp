// Issue 12: reported standard deviations must match observed errors. Over 50 seeded simulations
// per stage, the mean normalised estimation error squared (NEES / dimension, using the reported
// covariance) must lie in [0.7, 1.4]. The simulations include what real data has beyond white
// tracker noise: the tip's wobble in the divot and the distortion left after correction.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "calib/registration/eye_calibration.hpp"
#include "calib/registration/pivot_calibration.hpp"
#include "calib/registration/screen_registration.hpp"
#include "calib/registration/touch_hotspot.hpp"
#include "calib/registration/world_frame.hpp"
#include "clients/sim/registration/pivot_simulator.hpp"
#include "clients/sim/registration/screen_simulator.hpp"
#include "clients/sim/registration/touch_simulator.hpp"
#include "clients/sim/registration/view_simulator.hpp"

namespace colocate::calib {
namespace {

constexpr int kRuns = 50;

double Nees(const Eigen::Vector3d& error, const Eigen::Matrix3d& covariance) {
  return error.dot(covariance.ldlt().solve(error)) / 3.0;
}

struct PivotCase {
  const char* name;
  double tip_placement_mm;
  double residual_distortion_mm;
};

class PivotUncertaintyTest : public ::testing::TestWithParam<PivotCase> {};

TEST_P(PivotUncertaintyTest, TheTipCovarianceMatchesTheObservedErrors) {
  const PivotCase c = GetParam();
  double sum = 0.0;
  for (int seed = 1; seed <= kRuns; ++seed) {
    sim::PivotSimulationOptions o;
    o.seed = static_cast<unsigned>(100 + seed);
    o.num_poses = 30;
    o.tip_placement_mm = c.tip_placement_mm;
    o.residual_distortion_mm = c.residual_distortion_mm;
    const sim::PivotSimulation data = sim::SimulatePivoting(o);
    // The distortion left after correction is declared: the covariance includes it.
    PivotCalibrationOptions options;
    options.model_error_mm = c.residual_distortion_mm;
    const PivotCalibration pivot = CalibratePivot(data.X_tracker_receiver, options);
    sum += Nees(pivot.p_receiver_tip - data.p_receiver_tip,
                pivot.covariance_mm2.topLeftCorner<3, 3>());
  }
  const double mean = sum / kRuns;
  std::printf("pivot, %s: mean NEES/3 over %d seeds %.2f\n", c.name, kRuns, mean);
  EXPECT_GE(mean, 0.7);
  EXPECT_LE(mean, 1.4);
}

INSTANTIATE_TEST_SUITE_P(RealDataEffects, PivotUncertaintyTest,
                         ::testing::Values(PivotCase{"white noise only", 0.0, 0.0},
                                           PivotCase{"with divot wobble 0.3 mm", 0.3, 0.0},
                                           PivotCase{"with wobble and 0.5 mm residual distortion",
                                                     0.3, 0.5}),
                         [](const auto& param_info) {
                           return std::string(param_info.index == 0   ? "WhiteNoise"
                                              : param_info.index == 1 ? "DivotWobble"
                                                                      : "ResidualDistortion");
                         });

// Undeclared, the distortion left after correction makes the white-noise covariance too small:
// the effect the model error term is there for.
TEST(PivotModelErrorTest, UndeclaredModelErrorMakesTheCovarianceTooSmall) {
  double sum = 0.0;
  for (int seed = 1; seed <= kRuns; ++seed) {
    sim::PivotSimulationOptions o;
    o.seed = static_cast<unsigned>(100 + seed);
    o.num_poses = 30;
    o.tip_placement_mm = 0.3;
    o.residual_distortion_mm = 0.5;
    const sim::PivotSimulation data = sim::SimulatePivoting(o);
    const PivotCalibration pivot = CalibratePivot(data.X_tracker_receiver);
    sum += Nees(pivot.p_receiver_tip - data.p_receiver_tip,
                pivot.covariance_mm2.topLeftCorner<3, 3>());
  }
  std::printf("pivot with undeclared residual distortion: mean NEES/3 %.2f\n", sum / kRuns);
  EXPECT_GT(sum / kRuns, 1.4);
}

// Touches of the glove's pinch spot: tracker noise, the user's placement of the spot on the
// target (0.5 mm per axis, the simulator's default) and, where declared, the distortion left after
// correction.
struct TouchCase {
  const char* name;
  int num_touches;
  double residual_distortion_mm;
  bool declared;
  double target_spread_mm;
};

double TouchNees(const TouchCase& c, int seed) {
  sim::TouchSimulationOptions o;
  o.seed = static_cast<unsigned>(300 + seed);
  o.num_touches = c.num_touches;
  o.residual_distortion_mm = c.residual_distortion_mm;
  o.target_spread_mm = c.target_spread_mm;
  const sim::TouchSimulation data = sim::SimulateTouches(o);
  TouchHotspotOptions options;
  if (c.declared) options.model_error_mm = c.residual_distortion_mm;
  const TouchHotspot touch = CalibrateHotspotByTouch(data.touches, options);
  return Nees(touch.p_receiver_hotspot - data.p_receiver_hotspot, touch.covariance_mm2);
}

class TouchUncertaintyTest : public ::testing::TestWithParam<TouchCase> {};

TEST_P(TouchUncertaintyTest, TheHotspotCovarianceMatchesTheObservedErrors) {
  const TouchCase c = GetParam();
  double sum = 0.0;
  for (int seed = 1; seed <= kRuns; ++seed) sum += TouchNees(c, seed);
  const double mean = sum / kRuns;
  std::printf("touch, %s: mean NEES/3 over %d seeds %.2f\n", c.name, kRuns, mean);
  EXPECT_GE(mean, 0.7);
  EXPECT_LE(mean, 1.4);
}

const char* const kTouchCaseNames[] = {"ThreeTouches",
                                       "FourTouches",
                                       "EightTouches",
                                       "EightWithDistortion",
                                       "EightCloseWithDistortion",
                                       "SixteenCloseWithDistortion"};

// Far apart (the simulator's 400 mm cube) the distortion left after correction differs from
// touch to touch and the residuals show it; in a 100 mm cube it is shared, and only the
// declared model error accounts for it.
INSTANTIATE_TEST_SUITE_P(
    RealDataEffects, TouchUncertaintyTest,
    ::testing::Values(
        TouchCase{"3 touches, noise and placement", 3, 0.0, false, 400.0},
        TouchCase{"4 touches, noise and placement", 4, 0.0, false, 400.0},
        TouchCase{"8 touches, noise and placement", 8, 0.0, false, 400.0},
        TouchCase{"8 touches, 0.5 mm residual distortion declared", 8, 0.5, true, 400.0},
        TouchCase{"8 touches in 100 mm, 0.5 mm residual distortion declared", 8, 0.5, true, 100.0},
        TouchCase{"16 touches in 100 mm, 0.5 mm residual distortion declared", 16, 0.5, true,
                  100.0}),
    [](const auto& param_info) { return std::string(kTouchCaseNames[param_info.index]); });

TEST(TouchModelErrorTest, UndeclaredModelErrorMakesTheCovarianceTooSmall) {
  const TouchCase c{"16 touches in 100 mm, 0.5 mm residual distortion undeclared", 16, 0.5, false,
                    100.0};
  double sum = 0.0;
  for (int seed = 1; seed <= kRuns; ++seed) sum += TouchNees(c, seed);
  std::printf("touch, %s: mean NEES/3 %.2f\n", c.name, sum / kRuns);
  EXPECT_GT(sum / kRuns, 1.4);
}

// The screen registration: the PHANToM's tip on the four corners (and on extra markers), with
// the simulator's touch error (0.5 mm per axis: tip and marker). The error is the reported
// perturbation (exp(dr) R, t + dt) of the estimate from the truth: NEES / 6.
class ScreenUncertaintyTest : public ::testing::TestWithParam<int> {};

TEST_P(ScreenUncertaintyTest, TheScreenPoseCovarianceMatchesTheObservedErrors) {
  const int extra_markers = GetParam();
  double sum = 0.0;
  for (int seed = 1; seed <= kRuns; ++seed) {
    sim::ScreenSimulationOptions o;
    o.seed = static_cast<unsigned>(400 + seed);
    o.extra_markers = extra_markers;
    const sim::ScreenSimulation data = sim::SimulateScreenTouches(o);
    const ScreenRegistration r = RegisterScreen(data.touches, o.width_mm, o.height_mm);
    const Eigen::AngleAxisd dr(r.X_screen_phantom.linear() *
                               data.X_screen_phantom.linear().transpose());
    Eigen::Matrix<double, 6, 1> error;
    error << dr.angle() * dr.axis(),
        r.X_screen_phantom.translation() - data.X_screen_phantom.translation();
    sum += error.dot(r.covariance.ldlt().solve(error)) / 6.0;
  }
  const double mean = sum / kRuns;
  std::printf("screen, %d touches: mean NEES/6 over %d seeds %.2f\n", 4 + extra_markers, kRuns,
              mean);
  EXPECT_GE(mean, 0.7);
  EXPECT_LE(mean, 1.4);
}

INSTANTIATE_TEST_SUITE_P(CornersAndMarkers, ScreenUncertaintyTest, ::testing::Values(0, 4, 12));

// A world frame's covariance (WorldFrameCovariance, from the declared touch noise: what its
// acceptance predicts the workspace error from) against the observed error of the frame, for
// one definition and for three repeated ones.
class WorldUncertaintyTest : public ::testing::TestWithParam<int> {};

TEST_P(WorldUncertaintyTest, TheWorldFrameCovarianceMatchesTheObservedErrors) {
  const int definitions = GetParam();
  double sum = 0.0;
  for (int seed = 1; seed <= kRuns; ++seed) {
    sim::WorldSimulationOptions o;
    o.seed = static_cast<unsigned>(600 + seed);
    o.definitions = definitions;
    const sim::WorldSimulation data = sim::SimulateWorldDefinitions(o);
    const CombinedWorldDefinition combined = CombineWorldDefinitions(data.definitions);
    const WorldFrame frame = ComputeWorldFrame(
        combined.definition.p_parent_origin, combined.definition.x_direction_parent,
        combined.definition.y_direction_parent, Handedness::kRight);
    const Eigen::Matrix<double, 6, 6> covariance = WorldFrameCovariance(
        data.definitions, /*axes_are_points=*/true, o.touch_noise_mm, Handedness::kRight);
    const Eigen::AngleAxisd dr(frame.X_parent_local.linear() *
                               data.X_screen_world.linear().transpose());
    Eigen::Matrix<double, 6, 1> error;
    error << dr.angle() * dr.axis(), frame.origin() - data.X_screen_world.translation();
    sum += error.dot(covariance.ldlt().solve(error)) / 6.0;
  }
  const double mean = sum / kRuns;
  std::printf("world, %d definition(s): mean NEES/6 over %d seeds %.2f\n", definitions, kRuns,
              mean);
  EXPECT_GE(mean, 0.7);
  EXPECT_LE(mean, 1.4);
}

INSTANTIATE_TEST_SUITE_P(OneAndRepeated, WorldUncertaintyTest, ::testing::Values(1, 3));

TEST(EyeUncertaintyTest, TheEyeCovarianceMatchesTheObservedErrors) {
  double sum = 0.0;
  for (int seed = 1; seed <= kRuns; ++seed) {
    sim::ViewSimulationOptions o;
    o.seed = static_cast<unsigned>(200 + seed);
    const sim::ViewSimulation data = sim::SimulateViewCalibration(o);
    const EyeCalibration eye = CalibrateEye(data.alignments);
    sum += Nees(eye.p_receiver_eye - data.p_receiver_eye, eye.covariance_mm2);
  }
  const double mean = sum / kRuns;
  std::printf("eye: mean NEES/3 over %d seeds %.2f\n", kRuns, mean);
  EXPECT_GE(mean, 0.7);
  EXPECT_LE(mean, 1.4);
}

// In a chain, the alignments' tips, head readings and frame come from upstream stages whose own
// errors every alignment shares (a PHANToM table's tip error, the corrected tracker's, the screen
// registration's) and the residuals cannot show. Declared (EyeCalibrationOptions::shared_*), they
// are propagated into the covariance; left out, the covariance is far too small.
double EyeWithSharedErrorsNees(int seed, bool declared) {
  sim::ViewSimulationOptions o;
  o.seed = static_cast<unsigned>(400 + seed);
  sim::ViewSimulation data = sim::SimulateViewCalibration(o);
  // The upstream errors of this workbench, one draw each (the chain's sizes: tip sigma 0.48 mm
  // and tracker held-out 1.0 mm as 3-D RMS, screen translation 0.15 mm per axis).
  constexpr double kTipMm = 0.28, kHeadMm = 0.58, kFrameMm = 0.15;
  std::mt19937 rng(static_cast<unsigned>(900 + seed));
  std::normal_distribution<double> normal(0.0, 1.0);
  auto draw = [&](double sigma) {
    return Eigen::Vector3d(sigma * normal(rng), sigma * normal(rng), sigma * normal(rng));
  };
  const Eigen::Vector3d tip = draw(kTipMm), head = draw(kHeadMm), frame = draw(kFrameMm);
  for (EyeAlignment& a : data.alignments) {
    a.p_world_tip += tip + frame;
    a.X_world_receiver.translation() += head + frame;
  }
  EyeCalibrationOptions options;
  if (declared) {
    options.shared_tip_mm = kTipMm;
    options.shared_head_mm = kHeadMm;
    options.shared_frame_mm = kFrameMm;
  }
  const EyeCalibration eye = CalibrateEye(data.alignments, options);
  if (declared) {
    EXPECT_GT(eye.shared_covariance_mm2.trace(), 0.0);
    EXPECT_LT((eye.covariance_mm2 - eye.shared_covariance_mm2).trace(), eye.covariance_mm2.trace());
  }
  return Nees(eye.p_receiver_eye - data.p_receiver_eye, eye.covariance_mm2);
}

TEST(EyeUncertaintyTest, SharedUpstreamErrorsDeclaredAreInTheCovariance) {
  double declared = 0.0, undeclared = 0.0;
  for (int seed = 1; seed <= kRuns; ++seed) {
    declared += EyeWithSharedErrorsNees(seed, true);
    undeclared += EyeWithSharedErrorsNees(seed, false);
  }
  std::printf("eye with shared upstream errors: mean NEES/3 %.2f declared, %.2f not declared\n",
              declared / kRuns, undeclared / kRuns);
  EXPECT_GE(declared / kRuns, 0.7);
  EXPECT_LE(declared / kRuns, 1.4);
  EXPECT_GT(undeclared / kRuns, 1.4);
}

}  // namespace
}  // namespace colocate::calib
