#include "calib/registration/pivot_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "clients/sim/registration/pivot_simulator.hpp"

namespace colocate::calib {
namespace {

using sim::PivotSimulationOptions;
using sim::SimulatePivoting;

std::string ErrorOf(const std::vector<Eigen::Isometry3d>& poses,
                    const PivotCalibrationOptions& options = {}) {
  try {
    CalibratePivot(poses, options);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(PivotCalibrationTest, NoiselessPosesGiveTheTruthExactly) {
  PivotSimulationOptions options;
  options.position_noise_mm = 0.0;
  options.orientation_noise_rad = 0.0;
  const auto sim = SimulatePivoting(options);
  const PivotCalibration result = CalibratePivot(sim.X_tracker_receiver);
  EXPECT_LT((result.p_receiver_tip - sim.p_receiver_tip).norm(), 1e-9);
  EXPECT_LT((result.p_tracker_pivot - sim.p_tracker_pivot).norm(), 1e-9);
  EXPECT_LT(result.rms_residual_mm, 1e-9);
  EXPECT_TRUE(result.outliers.empty());
}

TEST(PivotCalibrationTest, NoisyPosesGiveASubMillimetreTipAndHonestStatistics) {
  PivotSimulationOptions options;
  options.seed = 11;
  options.num_poses = 24;
  const auto sim = SimulatePivoting(options);
  const PivotCalibration result = CalibratePivot(sim.X_tracker_receiver);
  EXPECT_LT((result.p_receiver_tip - sim.p_receiver_tip).norm(), 1.0);
  EXPECT_LT((result.p_tracker_pivot - sim.p_tracker_pivot).norm(), 1.0);
  // Squares: the refinement must land on the linear least-squares solution.
  EXPECT_LT((result.p_receiver_tip - result.linear_p_receiver_tip).norm(), 1e-6);
  // The residual per axis is ~0.8 mm position noise plus 0.15 deg over a 150 mm lever.
  const double per_axis = std::sqrt(0.8 * 0.8 + std::pow(DegToRad(0.15) * 151.5, 2) * 2.0 / 3.0);
  const double expected_rms = per_axis * std::sqrt(3.0 * (24.0 * 3 - 6) / (24.0 * 3));
  EXPECT_NEAR(result.rms_residual_mm, expected_rms, 0.35 * expected_rms);
  // RMS and mean of the distances differ, and RMS >= mean always.
  EXPECT_GE(result.rms_residual_mm, result.mean_residual_mm);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(result.tip_stddev_mm(k), 0.01);
    EXPECT_LT(result.tip_stddev_mm(k), 1.0);
  }
  // The definition of the reported metric, recomputed.
  double sum_sq = 0.0;
  for (const auto& X : sim.X_tracker_receiver) {
    sum_sq += (X.linear() * result.p_receiver_tip + X.translation() - result.p_tracker_pivot)
                  .squaredNorm();
  }
  EXPECT_NEAR(result.rms_residual_mm, std::sqrt(sum_sq / 24.0), 1e-12);
}

TEST(PivotCalibrationTest, RobustLossRejectsSlippedPosesAndReportsThem) {
  PivotCalibrationOptions robust_options;
  robust_options.loss = ParseRobustLoss("huber:1.0");
  double plain_error_sum = 0.0;
  double robust_error_sum = 0.0;
  constexpr int kSeeds = 10;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    PivotSimulationOptions options;
    options.seed = seed;
    options.num_poses = 40;
    options.outlier_fraction = 0.15;
    options.outlier_magnitude_mm = 25.0;
    const auto sim = SimulatePivoting(options);
    const PivotCalibration plain = CalibratePivot(sim.X_tracker_receiver);
    const PivotCalibration robust = CalibratePivot(sim.X_tracker_receiver, robust_options);
    const double robust_error = (robust.p_receiver_tip - sim.p_receiver_tip).norm();
    plain_error_sum += (plain.p_receiver_tip - sim.p_receiver_tip).norm();
    robust_error_sum += robust_error;
    EXPECT_LT(robust_error, 1.0) << "seed " << seed;
    EXPECT_EQ(robust.outliers, sim.outliers) << "seed " << seed;
    EXPECT_EQ(robust.loss, robust_options.loss.ToString());
    EXPECT_LT(robust.inlier_rms_residual_mm, robust.rms_residual_mm);
  }
  EXPECT_LT(robust_error_sum, 0.5 * plain_error_sum);
}

TEST(PivotCalibrationTest, RefusesStaticPosesWithTheMinimumSpreadInTheMessage) {
  PivotSimulationOptions options;
  options.max_tilt_rad = 0.0;
  options.max_spin_rad = 0.0;
  options.orientation_noise_rad = 0.0;
  const auto sim = SimulatePivoting(options);
  const std::string error = ErrorOf(sim.X_tracker_receiver);
  EXPECT_NE(error.find("do not span enough"), std::string::npos) << error;
  EXPECT_NE(error.find("minimum 10 deg"), std::string::npos) << error;
}

TEST(PivotCalibrationTest, RefusesRotationsAboutASingleAxis) {
  // The tip traces a circle in one plane: the offset along the axis is undetermined.
  const auto sim = sim::SimulateSingleAxisPivoting(PivotSimulationOptions{});
  EXPECT_NE(ErrorOf(sim.X_tracker_receiver).find("do not span enough"), std::string::npos);
}

TEST(PivotCalibrationTest, SmallTiltsAreRefusedAndTheThresholdIsAnOption) {
  PivotSimulationOptions options;
  options.max_tilt_rad = DegToRad(8.0);
  options.max_spin_rad = DegToRad(8.0);
  const auto sim = SimulatePivoting(options);
  EXPECT_NE(ErrorOf(sim.X_tracker_receiver).find("do not span enough"), std::string::npos);
  PivotCalibrationOptions lenient;
  lenient.min_angular_spread_rad = DegToRad(1.0);
  EXPECT_EQ(ErrorOf(sim.X_tracker_receiver, lenient), "");
}

TEST(PivotCalibrationTest, RefusesNanNonRotationsAndTooFewPoses) {
  auto poses = SimulatePivoting(PivotSimulationOptions{}).X_tracker_receiver;
  auto with_nan = poses;
  with_nan[3].translation().y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(ErrorOf(with_nan).find("pose 3: position has a non-finite"), std::string::npos);
  auto skewed = poses;
  skewed[5].linear()(0, 1) += 0.1;
  EXPECT_NE(ErrorOf(skewed).find("pose 5: matrix is not a rotation"), std::string::npos);
  auto scaled = poses;
  scaled[2].linear() *= 1.01;
  EXPECT_NE(ErrorOf(scaled).find("pose 2"), std::string::npos);
  poses.resize(3);
  EXPECT_NE(ErrorOf(poses).find("3 poses given, at least 4"), std::string::npos);
}

TEST(PivotCalibrationTest, ParseRobustLossNamesBadInput) {
  EXPECT_EQ(ParseRobustLoss("huber:1.5").kind, RobustLoss::Kind::kHuber);
  EXPECT_DOUBLE_EQ(ParseRobustLoss("cauchy:2").scale_mm, 2.0);
  EXPECT_FALSE(ParseRobustLoss("none").robust());
  EXPECT_THROW(ParseRobustLoss("tukey:1"), std::invalid_argument);
  EXPECT_THROW(ParseRobustLoss("huber"), std::invalid_argument);
  EXPECT_THROW(ParseRobustLoss("huber:-1"), std::invalid_argument);
  EXPECT_THROW(ParseRobustLoss("huber:nan"), std::invalid_argument);
  EXPECT_THROW(ParseRobustLoss("huber:1mm"), std::invalid_argument);
}

}  // namespace
}  // namespace colocate::calib
