#include "calib/registration/eye_calibration.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "clients/sim/registration/view_simulator.hpp"

namespace colocate::calib {
namespace {

using sim::SimulateViewCalibration;
using sim::ViewSimulationOptions;

std::string ErrorOf(const std::vector<EyeAlignment>& alignments,
                    const EyeCalibrationOptions& options = {}) {
  try {
    CalibrateEye(alignments, options);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

ViewSimulationOptions Noiseless() {
  ViewSimulationOptions options;
  options.head_position_noise_mm = 0.0;
  options.head_orientation_noise_rad = 0.0;
  options.tip_noise_mm = 0.0;
  return options;
}

TEST(EyeCalibrationTest, NoiselessAlignmentsGiveTheEyeExactly) {
  const auto sim = SimulateViewCalibration(Noiseless());
  const EyeCalibration eye = CalibrateEye(sim.alignments);
  EXPECT_LT((eye.p_receiver_eye - sim.p_receiver_eye).norm(), 1e-6);
  EXPECT_LT((eye.linear_p_receiver_eye - sim.p_receiver_eye).norm(), 1e-6);
  EXPECT_LT(eye.rms_eye_to_line_mm, 1e-6);
  EXPECT_GT(eye.condition_number, 1.0);
  EXPECT_EQ(eye.num_alignments, 12);
}

TEST(EyeCalibrationTest, NoisyDozenGivesAboutAMillimetreAndConsistentMetrics) {
  ViewSimulationOptions options;
  options.seed = 21;
  options.eye = sim::EyeSide::kRight;
  const auto sim = SimulateViewCalibration(options);
  const EyeCalibration eye = CalibrateEye(sim.alignments);
  EXPECT_LT((eye.p_receiver_eye - sim.p_receiver_eye).norm(), 2.0);
  // The reported RMS is exactly sqrt(mean of squared eye-to-line distances).
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < sim.alignments.size(); ++i) {
    const auto& a = sim.alignments[i];
    const Eigen::Vector3d d = (a.p_world_tip - a.p_world_marker).normalized();
    const Eigen::Vector3d v = a.X_world_receiver * eye.p_receiver_eye - a.p_world_marker;
    const double distance = (v - d * d.dot(v)).norm();
    EXPECT_NEAR(eye.eye_to_line_mm[i], distance, 1e-9);
    sum_sq += distance * distance;
  }
  EXPECT_NEAR(eye.rms_eye_to_line_mm, std::sqrt(sum_sq / 12.0), 1e-12);
  for (int k = 0; k < 3; ++k) EXPECT_GT(eye.eye_stddev_mm(k), 0.0);
}

TEST(EyeCalibrationTest, CoplanarButNonParallelLinesStillDetermineTheEye) {
  // All markers on one screen row and a head that only turns about its vertical: the lines lie
  // (nearly) in one plane through the eye; two crossing lines still fix a point in it.
  ViewSimulationOptions options = Noiseless();
  options.markers_y = 1;
  options.head_position_jitter_mm = 0.0;
  options.head_rotation_jitter_rad = 0.0;
  const auto sim = SimulateViewCalibration(options);
  const EyeCalibration eye = CalibrateEye(sim.alignments);
  EXPECT_LT((eye.p_receiver_eye - sim.p_receiver_eye).norm(), 1e-6);
}

TEST(EyeCalibrationTest, RefusesParallelLinesWithTheMinimumSpreadInTheMessage) {
  // One marker and a head that never turns: every line has the same direction.
  ViewSimulationOptions options = Noiseless();
  options.markers_x = 1;
  options.markers_y = 1;
  options.head_rotation_jitter_rad = 0.0;
  const auto sim = SimulateViewCalibration(options);
  const std::string error = ErrorOf(sim.alignments);
  EXPECT_NE(error.find("nearly parallel"), std::string::npos) << error;
  EXPECT_NE(error.find("minimum 5 deg"), std::string::npos) << error;
}

TEST(EyeCalibrationTest, RefusesNanNonRotationsTipsOnMarkersAndTooFewAlignments) {
  const auto alignments = SimulateViewCalibration(ViewSimulationOptions{}).alignments;
  auto with_nan = alignments;
  with_nan[4].p_world_tip.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(ErrorOf(with_nan).find("alignment 4 tool tip: not finite"), std::string::npos);
  auto skewed = alignments;
  skewed[2].X_world_receiver.linear() *= 1.05;
  EXPECT_NE(ErrorOf(skewed).find("alignment 2 head pose: matrix is not a rotation"),
            std::string::npos);
  auto on_marker = alignments;
  on_marker[1].p_world_tip = on_marker[1].p_world_marker;
  EXPECT_NE(ErrorOf(on_marker).find("alignment 1: tool tip is 0"), std::string::npos);
  const std::vector<EyeAlignment> two(alignments.begin(), alignments.begin() + 2);
  EXPECT_NE(ErrorOf(two).find("2 alignments given, at least 3"), std::string::npos);
}

TEST(EyeCalibrationTest, RefinementDoesNotLoseAccuracyOverManySeeds) {
  double linear_sum = 0.0;
  double refined_sum = 0.0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    ViewSimulationOptions options;
    options.seed = seed;
    const auto sim = SimulateViewCalibration(options);
    const EyeCalibration eye = CalibrateEye(sim.alignments);
    linear_sum += (eye.linear_p_receiver_eye - sim.p_receiver_eye).norm();
    refined_sum += (eye.p_receiver_eye - sim.p_receiver_eye).norm();
  }
  EXPECT_LE(refined_sum, 1.05 * linear_sum);
}

}  // namespace
}  // namespace colocate::calib
