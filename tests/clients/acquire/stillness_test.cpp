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

TEST(Stillness, ASampleAskedForIsRefusedWhileMovingAndTakenWhenStill) {
  StillnessOptions on_request;
  on_request.automatic = false;  // the stylus button or Enter asks
  StillnessDetector d(on_request);
  std::string why;
  d.Add(At(0), 0, 0);
  EXPECT_FALSE(d.TakeNow(&why));
  EXPECT_NE(why.find("not enough records yet: 1 of 60"), std::string::npos) << why;
  // Drifting 3 mm per window: asked for, refused as moving.
  EXPECT_TRUE(Feed(d, 1, 100, [](std::uint64_t k) { return At(0.05 * k); }).empty());
  EXPECT_FALSE(d.TakeNow(&why));
  EXPECT_NE(why.find("moving"), std::string::npos) << why;
  // Held still at 20 mm: nothing by itself; asked for, taken; asked again, already sampled.
  EXPECT_TRUE(Feed(d, 101, 100, [](std::uint64_t) { return At(20); }).empty());
  const std::optional<StillSample> s = d.TakeNow(&why);
  ASSERT_TRUE(s) << why;
  EXPECT_NEAR(s->X_mean.translation().x(), 20.0, 1e-9);
  EXPECT_EQ(s->last_index, 200u);
  EXPECT_FALSE(d.TakeNow(&why));
  EXPECT_NE(why.find("already sampled"), std::string::npos) << why;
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

TEST(Stillness, AnArmIsStillWhenItsJointsStayPutForTheWindowOfItsOwnStream) {
  JointWindow arm(0.002, 0.5);
  std::array<double, 6> psi{0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  // A 1 kHz stream: 0.5 s is 500 samples, as 0.5 s of a 120 Hz tracker is 60 records.
  for (int k = 0; k < 499; ++k) arm.Add(1000 * k, psi);
  EXPECT_FALSE(arm.StillMean());
  arm.Add(499000, psi);
  ASSERT_TRUE(arm.StillMean());
  EXPECT_NEAR((*arm.StillMean())[2], 0.3, 1e-12);
  // A joint turned by 0.005 rad: moving, until 500 samples of the new reading.
  psi[1] += 0.005;
  for (int k = 500; k < 999; ++k) arm.Add(1000 * k, psi);
  EXPECT_FALSE(arm.StillMean());  // one old reading is still inside the window
  EXPECT_NEAR(arm.deviation_rad(), 0.005 * 499.0 / 500.0, 1e-12);
  arm.Add(999000, psi);
  ASSERT_TRUE(arm.StillMean());
  EXPECT_NEAR((*arm.StillMean())[1], 0.205, 1e-12);
  // A stream whose period does not divide the window (120 Hz: 8333 us, 0.2 s): 24 samples.
  JointWindow fast(0.002, 0.2);
  for (int k = 0; k < 23; ++k) fast.Add(8333 * k, psi);
  EXPECT_FALSE(fast.StillMean());
  fast.Add(8333 * 23, psi);
  EXPECT_TRUE(fast.StillMean());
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
