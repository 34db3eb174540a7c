// The near-source distortion's sums over pairs of samples (the registration's covariance and
// the residual test's effective dof) are n^2: exact up to NearSourceDistortion::max_kernel_cells
// samples, taken over cells of samples beyond (point_cells.hpp), so that a link of hundreds of
// thousands of near-source samples does not take hours. The cells' answer is checked against the
// exact sum on one simulated link of 3,000 near-source samples.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "calib/tracker/acceptance.hpp"
#include "calib/tracker/point_cells.hpp"
#include "calib/tracker/registration.hpp"
#include "clients/sim/tracker/tracker_sim.hpp"

namespace colocate::calib {
namespace {

std::vector<Eigen::Vector3d> RandomPoints(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-300.0, 300.0);
  std::vector<Eigen::Vector3d> p(n);
  for (auto& q : p) q = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return p;
}

TEST(PointCellsTest, UpToTheLimitEachPointIsItsOwnCell) {
  const std::vector<Eigen::Vector3d> p = RandomPoints(500, 1);
  const PointCells cells = GroupIntoCells(p, 500);
  EXPECT_TRUE(cells.Exact());
  ASSERT_EQ(cells.centroid_mm.size(), 500u);
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(cells.cell_of[i], i);
    EXPECT_EQ(cells.centroid_mm[i], p[i]);
  }
  EXPECT_TRUE(GroupIntoCells({}, 100).centroid_mm.empty());
}

TEST(PointCellsTest, BeyondTheLimitAtMostThatManyCellsEachTheMeanOfItsPoints) {
  const std::vector<Eigen::Vector3d> p = RandomPoints(10'000, 2);
  const PointCells cells = GroupIntoCells(p, 1000);
  EXPECT_FALSE(cells.Exact());
  EXPECT_GT(cells.cell_mm, 0.0);
  ASSERT_LE(cells.centroid_mm.size(), 1000u);
  EXPECT_GT(cells.centroid_mm.size(), 500u) << "cells far coarser than the limit needs";
  ASSERT_EQ(cells.cell_of.size(), p.size());
  std::vector<Eigen::Vector3d> sum(cells.centroid_mm.size(), Eigen::Vector3d::Zero());
  std::vector<int> count(cells.centroid_mm.size(), 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_LT(cells.cell_of[i], cells.centroid_mm.size());
    // Within a cube of the cell's edge of its centroid.
    EXPECT_LE((p[i] - cells.centroid_mm[cells.cell_of[i]]).cwiseAbs().maxCoeff(), cells.cell_mm);
    sum[cells.cell_of[i]] += p[i];
    ++count[cells.cell_of[i]];
  }
  for (std::size_t c = 0; c < sum.size(); ++c) {
    ASSERT_GT(count[c], 0) << "cell " << c << " is empty";
    EXPECT_LT((sum[c] / count[c] - cells.centroid_mm[c]).norm(), 1e-9);
  }
}

TEST(PointCellsTest, ANonFinitePointAndTooSmallALimitAreRefused) {
  std::vector<Eigen::Vector3d> p = RandomPoints(200, 3);
  p[17].y() = std::nan("");
  try {
    GroupIntoCells(p, 100);
    ADD_FAILURE() << "a NaN point was grouped";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("point 17"), std::string::npos) << e.what();
  }
  // Finite points whose span (or sums) a double cannot hold, and one merely absurdly far.
  {
    std::vector<Eigen::Vector3d> wide = RandomPoints(200, 4);
    wide[3].x() = -1.5e308;
    wide[4].x() = 1.5e308;
    try {
      GroupIntoCells(wide, 100);
      ADD_FAILURE() << "points 3e308 apart were grouped";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("point 3 lies"), std::string::npos) << e.what();
    }
    wide = RandomPoints(200, 4);
    wide[5].z() = 1e13;
    try {
      GroupIntoCells(wide, 100);
      ADD_FAILURE() << "a point 1e13 mm away was grouped";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("point 5 lies"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("beyond 1e12 mm"), std::string::npos) << e.what();
    }
  }
  NearSourceDistortion distortion;
  distortion.max_kernel_cells = 99;
  std::string why;
  EXPECT_FALSE(distortion.IsValid(&why));
  EXPECT_NE(why.find("max_kernel_cells"), std::string::npos) << why;
}

// One link with many near-source samples; a field declared as the simulator's default.
struct LargeLink {
  std::vector<LinkSample> samples;
  Registration registration;
  RegistrationOptions options;
};

LargeLink SimulateLargeLink() {
  sim::TrackerSimOptions sim_options;
  sim_options.seed = 7;
  sim_options.near_samples = 3000;
  sim_options.interaction_samples = 0;
  sim_options.head_samples = 0;
  LargeLink link;
  link.samples = sim::ReportedSamples(sim::SimulateTracker(sim_options).samples);
  link.registration = RegisterTracker(link.samples, link.options);
  return link;
}

Registration Declared(const LargeLink& link, int max_kernel_cells) {
  NearSourceDistortion field;
  field.position_mm = 0.2;
  field.rotation_rad = 0.0004;
  field.max_kernel_cells = max_kernel_cells;
  Registration registration = link.registration;
  DeclareNearSourceDistortion(link.samples, link.options, field, "given", &registration);
  return registration;
}

TEST(PointCellsTest, TheCellsCovarianceAndDofAgreeWithTheExactOnes) {
  const LargeLink link = SimulateLargeLink();
  ASSERT_GT(link.registration.near_indices.size(), 2500u);
  const Registration exact = Declared(link, 100'000);
  const Registration estimated = Declared(link, 500);
  // The registration's standard deviations (what TRACKER.json stores) within 2%, and those of
  // the field's part alone, which the pairs decide, within 10% (500 cells, a quarter of the
  // default; measured 0.2-1% and 0.1-7%).
  const Eigen::VectorXd exact_sd = exact.covariance.diagonal().cwiseSqrt();
  const Eigen::VectorXd estimated_sd = estimated.covariance.diagonal().cwiseSqrt();
  const Eigen::VectorXd exact_field = exact.covariance_near_distortion.diagonal().cwiseSqrt();
  const Eigen::VectorXd estimated_field =
      estimated.covariance_near_distortion.diagonal().cwiseSqrt();
  for (int k = 0; k < 12; ++k) {
    EXPECT_NEAR(estimated_sd[k] / exact_sd[k], 1.0, 0.02)
        << "parameter " << k << ": " << estimated_sd[k] << " against " << exact_sd[k];
    EXPECT_NEAR(estimated_field[k] / exact_field[k], 1.0, 0.10)
        << "parameter " << k << ": " << estimated_field[k] << " against " << exact_field[k];
  }
  const ResidualTest exact_test = TestRegistrationResiduals(exact, NoiseModel{});
  const ResidualTest estimated_test = TestRegistrationResiduals(estimated, NoiseModel{});
  std::printf("%zu near-source samples: effective dof %d exact, %d from 500 cells\n",
              link.registration.near_indices.size(), exact_test.dof, estimated_test.dof);
  EXPECT_NEAR(static_cast<double>(estimated_test.dof) / exact_test.dof, 1.0, 0.05);  // 1.2%
  // The threshold the cells decide (through the dof), to within a tenth of its distance from 1.
  EXPECT_NEAR(estimated_test.critical_per_dof - 1.0, exact_test.critical_per_dof - 1.0,
              0.1 * (exact_test.critical_per_dof - 1.0));
  EXPECT_EQ(estimated_test.consistent, exact_test.consistent);
  // Exact sums say so; 500 cells narrower than the default 150 mm correlation length need no
  // note.
  EXPECT_EQ(exact.near_distortion_cell_mm, 0.0);
  EXPECT_GT(estimated.near_distortion_cell_mm, 0.0);
  EXPECT_LT(estimated.near_distortion_cell_mm, 150.0);
  EXPECT_EQ(estimated.ToString().find("approximate"), std::string::npos);
}

// A field correlated over a short length, summed over cells wider than it: the registration
// records the cells' edge and its report says the field's share is approximate.
TEST(PointCellsTest, CellsCoarseForTheCorrelationLengthAreReported) {
  const LargeLink link = SimulateLargeLink();
  NearSourceDistortion field;
  field.position_mm = 0.2;
  field.correlation_length_mm = 20.0;
  field.max_kernel_cells = 100;
  Registration registration = link.registration;
  DeclareNearSourceDistortion(link.samples, link.options, field, "given", &registration);
  EXPECT_GT(registration.near_distortion_cell_mm, 20.0);
  const std::string report = registration.ToString();
  EXPECT_NE(report.find("wider than its correlation length (20.000 mm)"), std::string::npos)
      << report;
  // Declared again exactly, the note goes.
  field.max_kernel_cells = 100'000;
  DeclareNearSourceDistortion(link.samples, link.options, field, "given", &registration);
  EXPECT_EQ(registration.near_distortion_cell_mm, 0.0);
  EXPECT_EQ(registration.ToString().find("approximate"), std::string::npos);
}

// The residual test refuses a registration whose recorded field is not a valid one (a
// max_kernel_cells the options would refuse), naming it, rather than summing with it.
TEST(PointCellsTest, TheResidualTestRefusesAnInvalidRecordedField) {
  const LargeLink link = SimulateLargeLink();
  Registration registration = link.registration;
  registration.near_distortion.max_kernel_cells = 0;
  try {
    TestRegistrationResiduals(registration, NoiseModel{});
    ADD_FAILURE() << "max_kernel_cells 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("near_distortion: max_kernel_cells"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace colocate::calib
