#include "calib/registration/world_frame.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace colocate::calib {
namespace {

TEST(WorldFrameTest, GramSchmidtKeepsXAndMakesYPerpendicular) {
  const Eigen::Vector3d origin(10, 20, 30);
  const WorldFrame frame = ComputeWorldFrame(origin, {2, 0, 0}, {1, 1, 0}, Handedness::kRight);
  EXPECT_LT((frame.axis(0) - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_LT((frame.axis(1) - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  EXPECT_LT((frame.axis(2) - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  EXPECT_NEAR(frame.y_adjustment_rad, DegToRad(45.0), 1e-12);
  EXPECT_LT((frame.X_parent_local * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(11, 20, 30)).norm(),
            1e-12);
}

TEST(WorldFrameTest, HandednessFlipsZ) {
  const WorldFrame right = ComputeWorldFrame({0, 0, 0}, {0, 1, 0}, {0, 0, 1}, Handedness::kRight);
  const WorldFrame left = ComputeWorldFrame({0, 0, 0}, {0, 1, 0}, {0, 0, 1}, Handedness::kLeft);
  EXPECT_LT((right.axis(2) - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_LT((left.axis(2) + Eigen::Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_NEAR(right.X_parent_local.linear().determinant(), 1.0, 1e-12);
  EXPECT_NEAR(left.X_parent_local.linear().determinant(), -1.0, 1e-12);
  const Eigen::Matrix3d R = left.X_parent_local.linear();
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST(WorldFrameTest, RefusesNearlyParallelZeroAndNanAxes) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  try {
    ComputeWorldFrame({0, 0, 0}, {1, 0, 0}, {1, 0.1, 0}, Handedness::kRight);
    FAIL() << "nearly parallel axes accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("nearly parallel"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ComputeWorldFrame({0, 0, 0}, {1, 0, 0}, {-1, 0.05, 0}, Handedness::kRight),
               std::invalid_argument);
  EXPECT_THROW(ComputeWorldFrame({0, 0, 0}, {0, 0, 0}, {0, 1, 0}, Handedness::kRight),
               std::invalid_argument);
  EXPECT_THROW(ComputeWorldFrame({nan, 0, 0}, {1, 0, 0}, {0, 1, 0}, Handedness::kRight),
               std::invalid_argument);
  // 15 degrees apart passes the default 10 degree limit.
  EXPECT_NO_THROW(ComputeWorldFrame({0, 0, 0}, {1, 0, 0}, {1, std::tan(DegToRad(15.0)), 0},
                                    Handedness::kRight));
}

}  // namespace
}  // namespace colocate::calib
