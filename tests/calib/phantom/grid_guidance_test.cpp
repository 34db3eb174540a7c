// Live observability guidance of the PHANToM grid calibration: the weakest direction named is
// the scaled Jacobian's smallest singular direction, the point proposed lowers the condition
// number (the most of the candidates), and the tip uncertainty predicted before a solve is the one
// the acceptance computes from the solved fit, on the simulated device with a fixed seed.
#include "calib/phantom/grid_guidance.hpp"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "calib/phantom/acceptance.hpp"
#include "calib/phantom/phantom_calibration.hpp"
#include "calib/phantom/validation.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"

namespace colocate::calib {
namespace {

struct Scene {
  sim::SimulatedPhantomData data;
  std::vector<GridSample> taken;      // table convention, grid 1
  std::vector<GridSample> untouched;  // the other grid-1 points, psi from ReachWithTable
  GridKinematics nominal;
};

// 14 grid-1 points of the seeded simulator taken (every third point), the other grid-1 points
// as candidates with joint angles from the nominal table, the probe held as in the first sample.
Scene MakeScene() {
  sim::PhantomSimulatorOptions options;
  options.seed = 7;
  options.second_grid = false;
  const sim::PhantomSimulator simulator(options);
  Scene scene;
  scene.data = simulator.data();
  const auto samples = scene.data.TableConventionSamples();
  scene.nominal.table = scene.data.model.table;
  scene.nominal.estimated = EstimatedMask(scene.data.model, CalibrationMode::kFull);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (i % 3 == 0) scene.taken.push_back(samples[i]);
  }
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (i % 3 == 0) continue;
    const auto psi = ReachWithTable(scene.nominal.table, samples[i].p_grid, scene.taken[0].psi_rad);
    if (!psi) continue;
    GridSample c = samples[i];
    c.psi_rad = *psi;
    scene.untouched.push_back(c);
  }
  return scene;
}

TEST(GridGuidanceTest, ReachWithTablePutsThePredictedTipOnThePointKeepingTheWrist) {
  const Scene scene = MakeScene();
  ASSERT_GE(scene.untouched.size(), 20u);
  for (const GridSample& c : scene.untouched) {
    EXPECT_LT((TipPosition(scene.nominal.table, c.psi_rad) - c.p_grid).norm(), 1e-5);
    for (int j = 3; j < 6; ++j) EXPECT_EQ(c.psi_rad[j], scene.taken[0].psi_rad[j]);
  }
}

TEST(GridGuidanceTest, TheWeakestDirectionIsTheSmallestSingularDirection) {
  const Scene scene = MakeScene();
  const GridPointRanking ranking = RankGridPoints(scene.nominal, scene.taken, {});
  // An independent SVD of the column-scaled Jacobian.
  std::vector<std::string> names;
  Eigen::MatrixXd J =
      AggregateJacobian(scene.nominal.table, scene.nominal.estimated, {}, scene.taken, &names);
  for (Eigen::Index c = 0; c < J.cols(); ++c) J.col(c).normalize();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinV);
  const Eigen::VectorXd s = svd.singularValues();
  const double condition = s(0) / s(s.size() - 1);
  EXPECT_NEAR(ranking.now.condition_number, condition, 1e-6 * condition);
  const Eigen::VectorXd v = svd.matrixV().col(s.size() - 1);
  Eigen::Index dominant = 0;
  v.cwiseAbs().maxCoeff(&dominant);
  ASSERT_FALSE(ranking.now.weakest.names.empty());
  EXPECT_EQ(ranking.now.weakest.names[0], names[static_cast<std::size_t>(dominant)]);
  std::printf("14 grid-1 samples: condition number %.0f, weakest direction %s\n", condition,
              ranking.now.weakest.ToString().c_str());
}

TEST(GridGuidanceTest, TheProposedPointLowersTheConditionNumberTheMost) {
  const Scene scene = MakeScene();
  const GridPointRanking ranking = RankGridPoints(scene.nominal, scene.taken, scene.untouched);
  ASSERT_GE(ranking.best, 0);
  ASSERT_EQ(ranking.condition_with.size(), scene.untouched.size());
  const double best = ranking.condition_with[static_cast<std::size_t>(ranking.best)];
  EXPECT_LT(best, ranking.now.condition_number);
  EXPECT_EQ(best, *std::min_element(ranking.condition_with.begin(), ranking.condition_with.end()));
  // Better than a point picked without the guidance (the median candidate).
  std::vector<double> sorted = ranking.condition_with;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  EXPECT_LT(best, median);
  // And really so: with the proposed point taken, the condition number is the one predicted.
  std::vector<GridSample> with = scene.taken;
  with.push_back(scene.untouched[static_cast<std::size_t>(ranking.best)]);
  EXPECT_NEAR(RankGridPoints(scene.nominal, with, {}).now.condition_number, best, 1e-9 * best);
  std::printf("condition number %.1f now, %.1f with the proposed point, %.1f with the median\n",
              ranking.now.condition_number, best, median);
}

TEST(GridGuidanceTest, AGridWithoutAPoseIsNotRanked) {
  const Scene scene = MakeScene();
  GridSample other = scene.untouched[0];
  other.grid = 2;
  const GridPointRanking ranking = RankGridPoints(scene.nominal, scene.taken, {other});
  EXPECT_TRUE(std::isinf(ranking.condition_with[0]));
  EXPECT_EQ(ranking.best, -1);
  std::vector<GridSample> bad = scene.taken;
  bad.push_back(other);
  EXPECT_THROW(RankGridPoints(scene.nominal, bad, {}), std::invalid_argument);
}

// The prediction a live acquisition stops on is the figure the activation gate computes: at the
// solved fit (both grids, every sample), with the fit's own a-posteriori noise as the placement
// noise, PredictTipUncertainty gives AcceptPhantomCalibration's tip_std_dev_mm and
// tip_std_dev_max_mm (which come from Ceres' covariance through TipCovariance). It grows as
// 1/sqrt(n) with the samples and is infinite when a direction is left free.
TEST(GridGuidanceTest, ThePredictedTipUncertaintyIsTheAcceptancesFromTheSolvedFit) {
  sim::PhantomSimulatorOptions options;
  options.seed = 3;
  const sim::PhantomSimulator simulator(options);
  const auto samples = simulator.data().TableConventionSamples();
  const PhantomModel& model = simulator.data().model;
  const ValidatedCalibration fit =
      CalibrateAndValidate(model, samples, {}, ValidationSchemeFromString("none"));
  ASSERT_TRUE(fit.fit.covariance_available);
  const PhantomAcceptance acceptance = AcceptPhantomCalibration(model, samples, fit);
  GridKinematics at_fit;
  at_fit.table = fit.fit.table;
  at_fit.estimated = fit.fit.estimated;
  at_fit.grid_poses = fit.fit.grid_poses;
  const PredictedTipUncertainty predicted =
      PredictTipUncertainty(at_fit, samples, fit.fit.residual_sigma_mm);
  std::printf("tip sigma: predicted %.4f mm (worst axis %.4f), acceptance %.4f (%.4f)\n",
              predicted.tip_std_dev_mm, predicted.worst_axis_mm, acceptance.tip_std_dev_mm,
              acceptance.tip_std_dev_max_mm);
  EXPECT_NEAR(predicted.tip_std_dev_mm, acceptance.tip_std_dev_mm,
              1e-3 * acceptance.tip_std_dev_mm);
  EXPECT_NEAR(predicted.worst_axis_mm, acceptance.tip_std_dev_max_mm,
              1e-3 * acceptance.tip_std_dev_max_mm);

  // The server's default validation (every third held out): the estimate is the fit to the
  // training samples and the acceptance averages over every sample's pose; predicted so with `at`.
  const ValidationScheme every_third = ValidationSchemeFromString(kDefaultPhantomValidation);
  const ValidatedCalibration held = CalibrateAndValidate(model, samples, {}, every_third);
  const PhantomAcceptance held_acceptance = AcceptPhantomCalibration(model, samples, held);
  std::vector<GridSample> training;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (IsEstimateTraining(every_third, static_cast<int>(i))) training.push_back(samples[i]);
  }
  EXPECT_EQ(training.size(), held.training.size());
  GridKinematics at_held{held.fit.table, held.fit.estimated, held.fit.grid_poses};
  EXPECT_NEAR(
      PredictTipUncertainty(at_held, training, held.fit.residual_sigma_mm, &samples).tip_std_dev_mm,
      held_acceptance.tip_std_dev_mm, 1e-3 * held_acceptance.tip_std_dev_mm);

  // Each sample twice: the same poses, half the variance.
  std::vector<GridSample> twice = samples;
  twice.insert(twice.end(), samples.begin(), samples.end());
  EXPECT_NEAR(PredictTipUncertainty(at_fit, twice, 0.41).tip_std_dev_mm,
              PredictTipUncertainty(at_fit, samples, 0.41).tip_std_dev_mm / std::sqrt(2.0), 1e-9);
  // Five grid-1 samples cannot determine the full table: nothing bounds the tip.
  const std::vector<GridSample> few(samples.begin(), samples.begin() + 5);
  EXPECT_TRUE(std::isinf(PredictTipUncertainty(at_fit, few, 0.41).tip_std_dev_mm));
  EXPECT_THROW(PredictTipUncertainty(at_fit, samples, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace colocate::calib
