// Issue 12, the chain: the screen's markers are touched with the calibrated PHANToM, and every
// touched tip shares the table's error. Over 50 seeded workbenches (clients/sim/workbench's arm
// and screen: each its own true arm, grids and touches; the PHANToM calibrated from its grids, full
// mode, as the server does), X_screen_phantom must be as uncertain as its covariance says: mean
// NEES / 6 (e^T C^-1 e / 6, e the perturbation (exp(dr) R, t + dt) from the estimate to the truth)
// in [0.7, 1.4] with the touched points' declared uncertainty (DeclareTouchedPointUncertainty, the
// table's covariance carried by StylusPoseJacobian, as server/solve/solve_frames.cpp composes
// it), and the predicted error at the screen's corner (where the rotation shows most) matching
// the observed one. The truth is the simulator's own.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <vector>

#include "calib/geometry/rotation.hpp"
#include "calib/phantom/phantom_calibration.hpp"
#include "calib/phantom/phantom_model.hpp"
#include "calib/registration/screen_registration.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"
#include "clients/sim/workbench/raw_stage_sim.hpp"
#include "tests/calib/pose_nees.hpp"
#include "tests/calib/registration/chained_bench.hpp"

namespace colocate::calib {
namespace {

constexpr int kRuns = 50;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using testing::NeesPerDof;
using testing::Perturbation;

struct Figures {
  double declared = 0.0, undeclared = 0.0;                                        // mean NEES / 6
  double corner_mm = 0.0, corner_predicted_mm = 0.0, corner_undeclared_mm = 0.0;  // RMS
};

Figures Measure() {
  Figures f;
  double corner_sq = 0, predicted_sq = 0, undeclared_sq = 0;
  for (int seed = 1; seed <= kRuns; ++seed) {
    const testing::ChainedBench bench = testing::MakeChainedBench(seed);
    if (!bench.table) continue;
    const sim::RawWorkbenchTruth& truth = bench.truth;
    const testing::BenchTouches bench_touches = testing::TouchesOf(bench);
    const std::vector<ScreenTouch>& touches = bench_touches.touches;
    const std::vector<JointAngles>& touched = bench_touches.psi;
    const double x_max = bench_touches.x_max, y_max = bench_touches.y_max;
    ScreenRegistration reg = RegisterScreen(touches, 2.0 * x_max, 2.0 * y_max);
    const Eigen::Isometry3d X_screen_phantom_true = truth.X_phantom_screen.inverse();
    const Vector6 e = Perturbation(reg.X_screen_phantom, X_screen_phantom_true);
    const Eigen::Vector3d corner(x_max, y_max, 0.0);
    f.undeclared += NeesPerDof(e, reg.covariance) / kRuns;
    undeclared_sq += std::pow(PredictedScreenPointStddevMm(reg, corner), 2) / kRuns;
    DeclareTouchedPointUncertainty(touches, testing::TipUncertainty(*bench.table, touched), &reg);
    f.declared += NeesPerDof(e, reg.covariance) / kRuns;
    predicted_sq += std::pow(PredictedScreenPointStddevMm(reg, corner), 2) / kRuns;
    const Eigen::Vector3d p_phantom = X_screen_phantom_true.inverse() * corner;
    corner_sq += (reg.X_screen_phantom * p_phantom - corner).squaredNorm() / kRuns;
  }
  f.corner_mm = std::sqrt(corner_sq);
  f.corner_predicted_mm = std::sqrt(predicted_sq);
  f.corner_undeclared_mm = std::sqrt(undeclared_sq);
  std::printf(
      "chained screen registration, %d seeds: mean NEES/6 %.2f with the touched points' "
      "uncertainty declared, %.2f without; corner error rms %.2f mm, predicted %.2f mm (%.2f mm "
      "without)\n",
      kRuns, f.declared, f.undeclared, f.corner_mm, f.corner_predicted_mm, f.corner_undeclared_mm);
  return f;
}

TEST(ChainedScreenUncertaintyTest, TheCalibratedTablesErrorIsInTheScreenRegistrationsCovariance) {
  const Figures f = Measure();
  EXPECT_GE(f.declared, 0.7);
  EXPECT_LE(f.declared, 1.4);
  EXPECT_LT(f.declared, f.undeclared);
  // The corner's predicted error within a third of the observed (50 seeds: RMS to ~10%).
  EXPECT_GT(f.corner_predicted_mm, 0.75 * f.corner_mm);
  EXPECT_LT(f.corner_predicted_mm, 1.33 * f.corner_mm);
}

TEST(ChainedScreenUncertaintyTest, MismatchedSizesAreRefusedNamingTheField) {
  std::vector<ScreenTouch> touches = {{{-100, -100}, {0, 0, 0}},
                                      {{100, -100}, {200, 0, 0}},
                                      {{100, 100}, {200, 200, 0}},
                                      {{-100, 100}, {0, 200, 0}}};
  ScreenRegistration reg = RegisterScreen(touches, 300, 300);
  const Eigen::Matrix<double, 6, 6> before = reg.covariance;
  TouchedPointUncertainty points;
  points.parameter_covariance = Eigen::MatrixXd::Identity(2, 2);
  try {
    DeclareTouchedPointUncertainty(touches, points, &reg);
    FAIL() << "no jacobians accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0 jacobians for the 4 touches"), std::string::npos)
        << e.what();
  }
  points.jacobians.assign(4, Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, 3));
  try {
    DeclareTouchedPointUncertainty(touches, points, &reg);
    FAIL() << "3 x 3 jacobians accepted for 2 parameters";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("jacobians[0] must be finite, 3 x 2, is 3 x 3"),
              std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(reg.covariance == before);
}

}  // namespace
}  // namespace colocate::calib
