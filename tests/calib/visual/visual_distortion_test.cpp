#include "calib/visual/visual_distortion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "calib/geometry/rotation.hpp"

namespace colocate::calib {
namespace {

// Typical workbench numbers: eyes 600 mm from the screen, 64 mm apart.
const EyePair kEyes = ParallelEyes(10.0, 600.0, 64.0);

TEST(VisualDistortionTest, WithoutErrorThePerceivedPointIsTheDesiredPoint) {
  for (const Eigen::Vector2d& E : {Eigen::Vector2d(0, 0), Eigen::Vector2d(120, 250),
                                   Eigen::Vector2d(-200, -300), Eigen::Vector2d(37, 599)}) {
    const Eigen::Vector2d F = PerceivedPoint(kEyes, kEyes, E);
    EXPECT_LT((F - E).norm(), 1e-9 * (1.0 + E.norm())) << E.transpose();
  }
}

TEST(VisualDistortionTest, ScreenIntersectionMatchesEquationsFourAndFive) {
  // A point on the screen projects to itself; a point halfway to the eye projects to twice its
  // offset from the eye's foot.
  EXPECT_DOUBLE_EQ(ScreenIntersectionX({5, 600}, {80, 0}), 80.0);
  EXPECT_DOUBLE_EQ(ScreenIntersectionX({0, 600}, {50, 300}), 100.0);
  EXPECT_THROW(ScreenIntersectionX({0, 600}, {50, 600}), std::domain_error);
}

TEST(VisualDistortionTest, EquationEightAgreesWithTheExactModelToMachinePrecision) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> coordinate(-300.0, 300.0);
  std::uniform_real_distribution<double> error(-40.0, 40.0);
  int checked = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector2d E(coordinate(rng), coordinate(rng));
    const Eigen::Vector2d eps(error(rng), error(rng));
    const EyePair modelled = ModelledEyesForPositionError(kEyes, eps);
    const Eigen::Vector2d F = PerceivedPoint(kEyes, modelled, E);
    const double scale = 1.0 + E.norm() + F.norm();
    // The norm, equation (8), and the displacement vector behind it.
    EXPECT_NEAR((F - E).norm(), PositionError(E, kEyes.left.y(), eps), 1e-13 * scale);
    EXPECT_LT((F - E - PositionErrorDisplacement(E, kEyes.left.y(), eps)).norm(), 1e-13 * scale);
    ++checked;
  }
  EXPECT_EQ(checked, 2000);
}

TEST(VisualDistortionTest, BoundElevenHoldsUnderNineAndCorrectedTen) {
  const double lambda = 0.6, kappa = 0.9;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> x(-400.0, 400.0);
  std::uniform_real_distribution<double> z(-lambda * 600.0, lambda * 600.0);
  std::uniform_real_distribution<double> error(-60.0, 60.0);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector2d E(x(rng), z(rng));
    const Eigen::Vector2d eps(error(rng), error(rng));
    ASSERT_TRUE(PositionErrorBoundApplies(E, 600.0, eps, lambda, kappa));
    const double actual =
        (PerceivedPoint(kEyes, ModelledEyesForPositionError(kEyes, eps), E) - E).norm();
    EXPECT_LE(actual, PositionErrorBound(lambda, kappa, eps) + 1e-9);
    // Within the fusible range the distortion is no MORE than the head position error (the
    // paper's text says "no less", a slip: lambda / kappa = 2/3 < 1).
    EXPECT_LE(actual, eps.norm() + 1e-9);
  }
}

TEST(VisualDistortionTest, PrintedInequalityTenDoesNotGiveTheBound) {
  // (10) as printed, |A_z| - |eps_z| <= kappa |A_z|, holds for a tracker error of half the eye
  // height, yet (11) fails: the inequality must be >=.
  const double lambda = 0.6, kappa = 0.9;
  const Eigen::Vector2d E(0.0, lambda * 600.0);
  const Eigen::Vector2d eps(0.0, -300.0);
  ASSERT_LE(600.0 - std::abs(eps.y()), kappa * 600.0);  // the printed (10) holds
  EXPECT_FALSE(PositionErrorBoundApplies(E, 600.0, eps, lambda, kappa));
  EXPECT_GT(PositionError(E, 600.0, eps), PositionErrorBound(lambda, kappa, eps));
}

TEST(VisualDistortionTest, EquationSixteenIsTheFirstOrderTermInEpsilon) {
  // Halving eps must divide the remainder of the first-order model by ~4 (second order), and
  // (16) must match the z displacement to first order at every point.
  for (const Eigen::Vector2d& E :
       {Eigen::Vector2d(150, 200), Eigen::Vector2d(-120, -150), Eigen::Vector2d(300, 100),
        Eigen::Vector2d(10.0, 250.0), Eigen::Vector2d(-250, 300)}) {
    double previous_remainder = 0.0;
    for (int k = 0; k < 4; ++k) {
      const double eps = 4.0 / std::pow(2.0, k);
      const Eigen::Vector2d F =
          PerceivedPoint(kEyes, ModelledEyesForOrientationError(kEyes, eps), E);
      const Eigen::Vector2d first_order = OrientationErrorFirstOrder(kEyes, E, eps);
      const double remainder = (F - E - first_order).norm();
      EXPECT_NEAR(std::abs(first_order.y()), OrientationErrorApprox(kEyes, E, eps), 1e-12);
      if (k > 0 && previous_remainder > 1e-9) {
        EXPECT_NEAR(previous_remainder / remainder, 4.0, 0.5) << E.transpose() << " eps " << eps;
      }
      previous_remainder = remainder;
    }
  }
}

TEST(VisualDistortionTest, EquationSixteenApproximatesTheErrorLengthUpToTheNeglectedXTerm) {
  // |F - E| = (16) + O(eps^2) + at most the x term (E_z/A_z) (e/2) |1 - u^2| / (A_z - E_z) eps,
  // which is small when the eyes are far from the point compared to half their separation.
  const double eps = OrientationEpsilon(64.0, DegToRad(1.0));
  for (double x = -300; x <= 300; x += 50) {
    for (double z = -300; z <= 300; z += 50) {
      const Eigen::Vector2d E(x, z);
      const double exact =
          (PerceivedPoint(kEyes, ModelledEyesForOrientationError(kEyes, eps), E) - E).norm();
      const double x_term = std::abs(OrientationErrorFirstOrder(kEyes, E, eps).x());
      EXPECT_LE(std::abs(exact - OrientationErrorApprox(kEyes, E, eps)),
                x_term + 0.05 * eps * eps + 1e-12)
          << E.transpose();
    }
  }
}

TEST(VisualDistortionTest, RegionSeventeenIsTheDiamondAroundTheBisectorFoot) {
  const double mu = 1.0;
  const double mid_x = 10.0;
  EXPECT_TRUE(InOrientationErrorRegion(kEyes, {mid_x, 0.0}, mu));
  EXPECT_TRUE(InOrientationErrorRegion(kEyes, {mid_x, 500.0}, mu));        // on the bisector
  EXPECT_TRUE(InOrientationErrorRegion(kEyes, {mid_x + 500.0, 0.0}, mu));  // on the screen
  EXPECT_FALSE(InOrientationErrorRegion(kEyes, {mid_x + 200.0, 200.0}, mu));
  // Symmetric about the bisector (the corrected |I_x - E_x|).
  EXPECT_EQ(InOrientationErrorRegion(kEyes, {mid_x - 100.0, 150.0}, mu),
            InOrientationErrorRegion(kEyes, {mid_x + 100.0, 150.0}, mu));
  // Inside the region, (16) is bounded by mu |eps|.
  const double eps = 2.0;
  for (double x = -300; x <= 300; x += 25) {
    for (double z = -300; z <= 300; z += 25) {
      if (InOrientationErrorRegion(kEyes, {x, z}, mu)) {
        EXPECT_LE(OrientationErrorApprox(kEyes, {x, z}, eps), mu * eps + 1e-12);
      }
    }
  }
}

TEST(VisualDistortionTest, FigureFiveMapGrowsWithDistanceFromTheScreen) {
  DistortionGrid grid;
  const DistortionMap map = PositionErrorMap(grid, kEyes, {20.0, 10.0});
  ASSERT_EQ(map.desired.size(), 121u);
  ASSERT_EQ(map.perceived.size(), 121u);
  // Row 5 is z = 0 (the screen): no distortion there; rows further from it distort more.
  for (int c = 0; c < map.columns; ++c) {
    EXPECT_LT(map.error_mm[5 * map.columns + c], 1e-9);
    EXPECT_GT(map.error_mm[10 * map.columns + c], map.error_mm[8 * map.columns + c]);
  }
  for (std::size_t i = 0; i < map.desired.size(); ++i) {
    ASSERT_TRUE(map.valid[i]);
    EXPECT_NEAR(map.error_mm[i], PositionError(map.desired[i], 600.0, {20.0, 10.0}), 1e-9);
  }
}

TEST(VisualDistortionTest, FigureSixMapIsMildInsideTheDiamondAndWorseOutside) {
  DistortionGrid grid;
  grid.columns = 21;
  grid.rows = 21;
  const double angle = DegToRad(10.0);
  const DistortionMap map = OrientationErrorMap(grid, kEyes, angle);
  const double eps = OrientationEpsilon(64.0, angle);
  double worst_inside = 0.0, worst_outside = 0.0;
  for (std::size_t i = 0; i < map.desired.size(); ++i) {
    if (!map.valid[i]) continue;
    const bool inside = InOrientationErrorRegion(kEyes, map.desired[i], 1.0);
    (inside ? worst_inside : worst_outside) =
        std::max(inside ? worst_inside : worst_outside, map.error_mm[i]);
  }
  EXPECT_LT(worst_inside, 2.0 * eps);
  EXPECT_GT(worst_outside, 3.0 * worst_inside);
}

TEST(VisualDistortionTest, BadInputsAreRefused) {
  EXPECT_THROW(ComputeDistortionMap({0, 1, 0, 1, 0, 3}, kEyes, kEyes), std::invalid_argument);
  EXPECT_THROW(OrientationErrorApprox(ParallelEyes(0, 600, -64), {0, 0}, 1.0),
               std::invalid_argument);
  EXPECT_THROW(PositionErrorBound(0.6, 0.0, {1, 1}), std::invalid_argument);
  // Rays from the actual eyes through the images are parallel: perceived at infinity.
  const EyePair modelled = ModelledEyesForPositionError(kEyes, {0.0, -300.0});
  EXPECT_THROW(PerceivedPoint(kEyes, modelled, {0.0, 300.0}), std::domain_error);
}

}  // namespace
}  // namespace colocate::calib
