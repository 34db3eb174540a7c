// The uncorrected error's growth with the range from the transmitter (range_error.hpp).
#include "calib/tracker/range_error.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace colocate::calib {
namespace {

TEST(RangeErrorModelTest, APowerLawIsRecoveredAndTheNoiseFloorIgnored) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> coordinate(-900.0, 900.0);
  std::vector<Eigen::Vector3d> at;
  std::vector<double> magnitude;
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector3d p(coordinate(rng), coordinate(rng), coordinate(rng));
    at.push_back(p);
    // 75 mm at 1 m growing as r^4, with a floor of 1 mm (noise) that the fit must leave out.
    magnitude.push_back(std::max(1.0, 75.0 * std::pow(p.norm() / 1000.0, 4.0)));
  }
  const RangeErrorModel model = FitRangeErrorModel(at, magnitude, 2.0);
  ASSERT_TRUE(model.Valid());
  EXPECT_NEAR(model.exponent, 4.0, 1e-6);
  EXPECT_NEAR(model.at_1m_mm, 75.0, 1e-4);
  EXPECT_NEAR(model.At(Eigen::Vector3d(0, 0, 2000)), 75.0 * 16.0, 1e-2);
}

TEST(RangeErrorModelTest, TooFewPointsOrOneRangeGiveNoModel) {
  std::vector<Eigen::Vector3d> at;
  std::vector<double> magnitude;
  for (int i = 0; i < 7; ++i) {
    at.emplace_back(500.0 + 50.0 * i, 0.0, 0.0);
    magnitude.push_back(10.0 + i);
  }
  EXPECT_FALSE(FitRangeErrorModel(at, magnitude, 1.0).Valid());
  // Many points, all at one range: the slope is undetermined.
  at.clear();
  magnitude.clear();
  for (int i = 0; i < 50; ++i) {
    const double angle = 0.1 * i;
    at.emplace_back(800.0 * std::cos(angle), 800.0 * std::sin(angle), 0.0);
    magnitude.push_back(20.0 + (i % 3));
  }
  EXPECT_FALSE(FitRangeErrorModel(at, magnitude, 1.0).Valid());
  EXPECT_EQ(RangeErrorModel().At(Eigen::Vector3d(0, 0, 1000)), 0.0);
}

}  // namespace
}  // namespace colocate::calib

namespace colocate::calib {
namespace {

// The demo's workbench: a metal bump near the samples dominates them and the fitted slope is
// below 1. A power law through such points would be extrapolated to head level wrongly (it
// predicted 6.9 mm there against about 2 mm real): no model.
TEST(RangeErrorModelTest, PointsThatDoNotGrowWithRangeGiveNoModel) {
  std::vector<Eigen::Vector3d> at;
  std::vector<double> magnitude;
  for (int i = 0; i < 40; ++i) {
    const double r = 300.0 + 15.0 * i;
    at.push_back(Eigen::Vector3d(0.0, 0.0, r));
    magnitude.push_back(3.0 * std::pow(r / 1000.0, 0.5));  // grows as r^0.5
  }
  EXPECT_FALSE(FitRangeErrorModel(at, magnitude, 0.1).Valid());
  for (int i = 0; i < 40; ++i) magnitude[i] = 3.0 * std::pow(at[i].z() / 1000.0, 1.5);
  EXPECT_NEAR(FitRangeErrorModel(at, magnitude, 0.1).exponent, 1.5, 1e-6);
}

}  // namespace
}  // namespace colocate::calib
