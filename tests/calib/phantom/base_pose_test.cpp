#include "calib/phantom/base_pose.hpp"

#include <gtest/gtest.h>

#include "calib/geometry/rotation.hpp"
#include "calib/phantom/forward_kinematics.hpp"

namespace colocate::calib {
namespace {

TEST(BasePoseTest, DecompositionRecomposesTheBasePose) {
  Eigen::Isometry3d X_grid1_base = Eigen::Isometry3d::Identity();
  X_grid1_base.rotate(Eigen::AngleAxisd(0.9, Eigen::Vector3d(0.3, -1.0, 0.2).normalized()));
  X_grid1_base.translation() = Eigen::Vector3d(410.0, -220.0, 640.0);
  const BaseRowDecomposition base = DecomposeBasePose(X_grid1_base);
  EXPECT_EQ(base.row0.beta_rad, 0.0);
  Eigen::Isometry3d recomposed = BaseRowPose(base.row0);
  recomposed.rotate(Eigen::AngleAxisd(base.gamma_shift_rad, Eigen::Vector3d::UnitZ()));
  recomposed.translate(Eigen::Vector3d(0.0, 0.0, base.d_shift_mm));
  EXPECT_TRUE(recomposed.isApprox(X_grid1_base, 1e-12)) << recomposed.matrix() << "\nvs\n"
                                                        << X_grid1_base.matrix();
}

TEST(BasePoseTest, RowZeroPoseIsTheTableFrameZero) {
  const DhhRow row0{120.0, -35.0, DegToRad(40.0), 0.0, DegToRad(-75.0)};
  DhhParameters table{};
  SetRow(table, 0, row0);
  EXPECT_TRUE(BaseRowPose(row0).isApprox(FramePose(table, JointAngles{}, 0), 1e-12));
}

TEST(BasePoseTest, RefusesABaseAxisParallelToTheGridNormal) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(100.0, 0.0, 700.0);
  EXPECT_THROW(DecomposeBasePose(X), std::invalid_argument);
  X.linear() = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).matrix();  // antiparallel
  EXPECT_THROW(DecomposeBasePose(X), std::invalid_argument);
}

}  // namespace
}  // namespace colocate::calib
