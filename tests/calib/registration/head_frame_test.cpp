#include "calib/registration/head_frame.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace colocate::calib {
namespace {

const Eigen::Vector3d kLeft(-31.6, -42.0, 24.0);
const Eigen::Vector3d kRight(32.3, -41.2, 23.1);
const Eigen::Matrix3d kCov = Eigen::Matrix3d::Identity() * 0.25;

TEST(HeadFrameTest, OriginBetweenTheEyesAndEyesOnTheXAxis) {
  const HeadFrame head = ComputeHeadFrame(kLeft, kCov, kRight, kCov);
  EXPECT_NEAR(head.eye_separation_mm, (kRight - kLeft).norm(), 1e-12);
  EXPECT_LT((head.X_receiver_head.translation() - 0.5 * (kLeft + kRight)).norm(), 1e-12);
  const Eigen::Vector3d left_in_head = head.X_receiver_head.inverse() * kLeft;
  const Eigen::Vector3d right_in_head = head.X_receiver_head.inverse() * kRight;
  EXPECT_LT((left_in_head - Eigen::Vector3d(-head.eye_separation_mm / 2, 0, 0)).norm(), 1e-12);
  EXPECT_LT((right_in_head - Eigen::Vector3d(head.eye_separation_mm / 2, 0, 0)).norm(), 1e-12);
  EXPECT_NEAR(head.X_receiver_head.linear().determinant(), 1.0, 1e-12);
  // y follows the receiver's up axis as closely as it can.
  EXPECT_GT(head.X_receiver_head.linear().col(1).dot(Eigen::Vector3d::UnitY()), 0.99);
  // Independent offsets with 0.5 mm sd each: sd of the separation sqrt(0.25 + 0.25).
  EXPECT_NEAR(head.eye_separation_stddev_mm, std::sqrt(0.5), 1e-12);
  EXPECT_FALSE(head.pupillometer_mm.has_value());
}

TEST(HeadFrameTest, ComparesWithThePupillometer) {
  const double e = (kRight - kLeft).norm();
  const HeadFrame close = ComputeHeadFrame(kLeft, kCov, kRight, kCov, e - 1.0);
  EXPECT_TRUE(close.pupillometer_consistent);
  EXPECT_NEAR(close.pupillometer_difference_mm, 1.0, 1e-12);
  const HeadFrame far = ComputeHeadFrame(kLeft, kCov, kRight, kCov, e + 3.0);
  EXPECT_FALSE(far.pupillometer_consistent);
  EXPECT_NEAR(far.pupillometer_difference_mm, -3.0, 1e-12);
}

TEST(HeadFrameTest, RefusesSwappedEyesImplausibleSeparationsAndBadValues) {
  EXPECT_THROW(ComputeHeadFrame(kRight, kCov, kLeft, kCov), std::invalid_argument);
  EXPECT_THROW(ComputeHeadFrame(kLeft, kCov, kLeft + Eigen::Vector3d(5, 0, 0), kCov),
               std::invalid_argument);
  Eigen::Vector3d nan_eye = kRight;
  nan_eye.z() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ComputeHeadFrame(kLeft, kCov, nan_eye, kCov), std::invalid_argument);
  EXPECT_THROW(ComputeHeadFrame(kLeft, kCov, kRight, kCov, -64.0), std::invalid_argument);
  HeadFrameOptions options;
  options.up_head_receiver = Eigen::Vector3d::UnitX();  // along the eye axis
  EXPECT_THROW(ComputeHeadFrame(kLeft, kCov, kRight, kCov, std::nullopt, options),
               std::invalid_argument);
}

}  // namespace
}  // namespace colocate::calib
