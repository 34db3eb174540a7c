#include "calib/geometry/rigid_fit.hpp"

#include <gtest/gtest.h>

#include <random>

namespace colocate::calib {
namespace {

TEST(RigidFitTest, RecoversAKnownTransformFromNoisyPoints) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::uniform_real_distribution<double> coord(-300.0, 300.0);
  Eigen::Isometry3d X_a_b = Eigen::Isometry3d::Identity();
  X_a_b.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  X_a_b.translation() = Eigen::Vector3d(120.0, -40.0, 900.0);
  std::vector<Eigen::Vector3d> a, b;
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d p_b(coord(rng), coord(rng), coord(rng));
    b.push_back(p_b);
    a.push_back(X_a_b * p_b + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  const RigidFit fit = FitRigid(a, b);
  EXPECT_LT((fit.X_a_b.translation() - X_a_b.translation()).norm(), 0.1);
  EXPECT_LT(Eigen::AngleAxisd(fit.X_a_b.linear().transpose() * X_a_b.linear()).angle(), 1e-3);
  EXPECT_NEAR(fit.rms_residual, 0.1 * std::sqrt(3.0), 0.05);
  EXPECT_NEAR(fit.X_a_b.linear().determinant(), 1.0, 1e-12);
}

TEST(RigidFitTest, PlanarPointsGiveAProperRotationNotAReflection) {
  std::vector<Eigen::Vector3d> b = {{0, 0, 0}, {100, 0, 0}, {0, 100, 0}, {100, 100, 0}};
  Eigen::Isometry3d X_a_b = Eigen::Isometry3d::Identity();
  X_a_b.linear() = Eigen::AngleAxisd(2.5, Eigen::Vector3d::UnitX()).matrix();
  std::vector<Eigen::Vector3d> a;
  for (const auto& p : b) a.push_back(X_a_b * p);
  const RigidFit fit = FitRigid(a, b);
  EXPECT_TRUE(fit.X_a_b.isApprox(X_a_b, 1e-9));
}

TEST(RigidFitTest, RefusesCollinearPointsAndMismatchedSizes) {
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  EXPECT_THROW(FitRigid(line, line), std::invalid_argument);
  const std::vector<Eigen::Vector3d> two = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_THROW(FitRigid(two, two), std::invalid_argument);
  EXPECT_THROW(FitRigid(line, two), std::invalid_argument);
  std::vector<Eigen::Vector3d> with_nan = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  with_nan[1].x() = std::nan("");
  EXPECT_THROW(FitRigid(with_nan, with_nan), std::invalid_argument);
}

}  // namespace
}  // namespace colocate::calib
