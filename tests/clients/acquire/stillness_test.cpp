// Stillness is judged on the record stream: counts of records at the device's rate, no clock.
#include "clients/acquire/stillness.hpp"

#include <gtest/gtest.h>

#include <random>

namespace colocate::acquire {
namespace {

Eigen::Isometry3d At(double x_mm, double yaw_deg = 0) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x_mm, 200, 300);
  X.linear() = Eigen::AngleAxisd(yaw_deg * 3.14159265358979323846 / 180, Eigen::Vector3d::UnitZ())
                   .toRotationMatrix();
  return X;
}

// Feeds `count` records of f(k) and returns the indices at which samples were taken.
template <typename F>
std::vector<std::uint64_t> Feed(StillnessDetector& d, std::uint64_t from, std::uint64_t count,
                                F f) {
  std::vector<std::uint64_t> taken;
  for (std::uint64_t k = from; k < from + count; ++k) {
    if (auto s = d.Add(f(k), k, static_cast<std::int64_t>(k))) taken.push_back(s->last_index);
  }
  return taken;
}

TEST(Stillness, AHoldOfHalfASecondOfRecordsGivesOneSampleAndOnlyOne) {
  StillnessDetector d(StillnessOptions{});  // 1 mm, 0.5 deg, 0.5 s at 120 records/s: 60
  EXPECT_EQ(StillnessOptions{}.WindowRecords(), 60u);
  std::mt19937 rng(1);
  std::normal_distribution<double> jitter(0.0, 0.1);
  const auto still = [&](std::uint64_t) { return At(10 + jitter(rng), jitter(rng)); };
  EXPECT_EQ(Feed(d, 0, 59, still), std::vector<std::uint64_t>{});  // one record short
  EXPECT_EQ(Feed(d, 59, 1, still), std::vector<std::uint64_t>{59});
  EXPECT_TRUE(Feed(d, 60, 600, still).empty());  // still holding: no second sample
  EXPECT_TRUE(d.waiting_for_move());
  // Moved 20 mm and held again: the next sample, a window after arriving.
  const auto moved = [&](std::uint64_t) { return At(30 + jitter(rng)); };
  EXPECT_EQ(Feed(d, 660, 120, moved), std::vector<std::uint64_t>{719});
}

TEST(Stillness, SamplesTakenWhileMovingAreRefused) {
  StillnessDetector d(StillnessOptions{});
  // A slow drift of 3 mm per half second: never within 1 mm of the window's mean.
  EXPECT_TRUE(Feed(d, 0, 1000, [](std::uint64_t k) { return At(0.05 * k); }).empty());
  EXPECT_GT(d.window_position_deviation_mm(), 1.0);
  // Turning at 2 degrees per half second: refused by the 0.5 degree bound.
  StillnessDetector r(StillnessOptions{});
  EXPECT_TRUE(Feed(r, 0, 1000, [](std::uint64_t k) { return At(0, 2.0 * k / 60); }).empty());
}

TEST(Stillness, TheBoundsAndTheWindowAreOptions) {
  StillnessOptions loose;
  loose.position_mm = 5.0;
  loose.duration_s = 0.25;
  loose.records_per_second = 40;  // three stations: 120 / 3 records per second each
  EXPECT_EQ(loose.WindowRecords(), 10u);
  StillnessDetector d(loose);
  // The 3 mm drift per 60 records is 0.5 mm per 10 records: still within 5 mm.
  const auto taken = Feed(d, 0, 10, [](std::uint64_t k) { return At(0.05 * k); });
  EXPECT_EQ(taken, std::vector<std::uint64_t>{9});
  StillnessOptions bad;
  bad.duration_s = 0;
  EXPECT_THROW(bad.WindowRecords(), std::invalid_argument);
}

TEST(Stillness, PivotCoverageSeesTheSpreadAndTheCoplanarCase) {
  std::vector<Eigen::Isometry3d> one_axis, two_axes;
  for (int i = 0; i < 6; ++i) {
    one_axis.push_back(At(0, 8.0 * i));  // 0..40 degrees about z only
    Eigen::Isometry3d X = At(0);
    X.linear() = (Eigen::AngleAxisd(0.14 * i, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(i % 2 ? 0.3 : -0.3, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    two_axes.push_back(X);
  }
  const PivotCoverage a = PivotCoverageOf(one_axis);
  EXPECT_NEAR(a.max_angle_rad, 40.0 * 3.14159265358979323846 / 180, 1e-9);
  EXPECT_LT(a.rotation_spread_rad, 1e-9);
  EXPECT_GT(PivotCoverageOf(two_axes).rotation_spread_rad, 0.1);
}

}  // namespace
}  // namespace colocate::acquire
