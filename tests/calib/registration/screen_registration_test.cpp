#include "calib/registration/screen_registration.hpp"

#include <gtest/gtest.h>

#include "calib/geometry/rotation.hpp"
#include "calib/registration/projector_linearization.hpp"
#include "clients/sim/registration/screen_simulator.hpp"

namespace colocate::calib {
namespace {

TEST(ScreenRegistrationTest, RecoversThePhantomBaseFromTouchedCorners) {
  sim::ScreenSimulationOptions options;
  options.seed = 3;
  options.extra_markers = 4;
  const auto sim = sim::SimulateScreenTouches(options);
  const ScreenRegistration result = RegisterScreen(sim.touches, 1200.0, 900.0);
  EXPECT_LT((result.X_screen_phantom.translation() - sim.X_screen_phantom.translation()).norm(),
            1.5);
  EXPECT_LT(RotationAngleBetween(result.X_screen_phantom.linear(), sim.X_screen_phantom.linear()),
            DegToRad(0.15));
  EXPECT_LT(result.rms_residual_mm, 1.5);
  EXPECT_LT(result.rms_out_of_plane_mm, 1.0);
  EXPECT_EQ(result.num_touches, 8);
}

TEST(ScreenRegistrationTest, StandardDeviationsMatchTheActualErrors) {
  // Over many simulated registrations the normalised squared error e^T C^-1 e (rotation and
  // translation, 6 dof) averages 6 when the covariance is honest.
  double sum = 0.0;
  const int runs = 60;
  for (int seed = 1; seed <= runs; ++seed) {
    sim::ScreenSimulationOptions options;
    options.seed = static_cast<unsigned>(seed);
    options.extra_markers = 4;
    const auto sim = sim::SimulateScreenTouches(options);
    const ScreenRegistration r = RegisterScreen(sim.touches, 1200.0, 900.0);
    Eigen::Matrix<double, 6, 1> e;
    const Eigen::AngleAxisd dr(r.X_screen_phantom.linear() *
                               sim.X_screen_phantom.linear().transpose());
    e.head<3>() = dr.angle() * dr.axis();
    e.tail<3>() = r.X_screen_phantom.translation() - sim.X_screen_phantom.translation();
    ASSERT_GT(r.translation_stddev_mm.minCoeff(), 0.0);
    sum += e.dot(r.covariance.inverse() * e);
  }
  RecordProperty("mean_normalised_squared_error", std::to_string(sum / runs));
  EXPECT_GT(sum / runs, 6.0 / 2.0);
  EXPECT_LT(sum / runs, 6.0 * 2.0);
}

TEST(ScreenRegistrationTest, NoiselessCornersGiveTheTruthExactly) {
  sim::ScreenSimulationOptions options;
  options.touch_noise_mm = 0.0;
  const auto sim = sim::SimulateScreenTouches(options);
  const ScreenRegistration result = RegisterScreen(sim.touches, 1200.0, 900.0);
  EXPECT_TRUE(result.X_screen_phantom.isApprox(sim.X_screen_phantom, 1e-9));
  EXPECT_LT(result.rms_residual_mm, 1e-9);
}

TEST(ScreenRegistrationTest, RefusesAWrongScreenSizeCollinearTouchesAndNan) {
  const auto sim = sim::SimulateScreenTouches(sim::ScreenSimulationOptions{});
  try {
    // The touches are for a 1200 x 900 screen, but the width is given in error; the corner
    // positions are computed from the wrong width.
    std::vector<ScreenTouch> touches = sim.touches;
    for (auto& t : touches) t.p_screen_mm.x() *= 1300.0 / 1200.0;
    RegisterScreen(touches, 1300.0, 900.0);
    FAIL() << "a wrong width was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("check the width, height"), std::string::npos);
  }
  std::vector<ScreenTouch> collinear;
  for (int i = 0; i < 4; ++i) {
    ScreenTouch t;
    t.p_screen_mm = Eigen::Vector2d(100.0 * i, 0.0);
    t.p_phantom = Eigen::Vector3d(100.0 * i, 50.0, 20.0);
    collinear.push_back(t);
  }
  EXPECT_THROW(RegisterScreen(collinear, 1200.0, 900.0), std::invalid_argument);
  std::vector<ScreenTouch> with_nan = sim.touches;
  with_nan[1].p_phantom.y() = std::nan("");
  EXPECT_THROW(RegisterScreen(with_nan, 1200.0, 900.0), std::invalid_argument);
  EXPECT_THROW(RegisterScreen(sim.touches, -1.0, 900.0), std::invalid_argument);
  EXPECT_THROW(ParseScreenCorner("top"), std::invalid_argument);
  EXPECT_EQ(ParseScreenCorner("ur"), ScreenCorner::kUpperRight);
}

TEST(ProjectorLinearizationTest, CorrectsKeystoneAndPincushionAtOffGridPoints) {
  sim::ProjectorGridOptions options;
  options.seed = 8;
  const auto sim = sim::SimulateProjectorGrid(options);
  const ProjectorLinearization fit = FitProjectorCorrection(sim.grid);
  EXPECT_GT(fit.rms_uncorrected_mm, 5.0);
  EXPECT_LT(fit.rms_projective_mm, fit.rms_uncorrected_mm);
  EXPECT_LT(fit.rms_corrected_mm, 0.6);
  EXPECT_LT(fit.leave_one_out_rms_mm, 0.6);
  // Off the grid: a point meant for u appears at f(u); the correction brings it back to u.
  double worst = 0.0;
  for (double x = -550; x <= 550; x += 73) {
    for (double y = -400; y <= 400; y += 61) {
      const Eigen::Vector2d u(x, y);
      worst = std::max(worst, (fit.correction.Apply(sim.distortion.Apply(u)) - u).norm());
    }
  }
  EXPECT_LT(worst, 0.6);
  // The projective map alone cannot take out the pincushion.
  ProjectorLinearizationOptions projective;
  projective.polynomial_degree = 0;
  EXPECT_GT(FitProjectorCorrection(sim.grid, projective).rms_corrected_mm,
            2.0 * fit.rms_corrected_mm)
      << fit.Report();
}

TEST(ProjectorLinearizationTest, RefusesTooFewCollinearAndNanPoints) {
  const auto sim = sim::SimulateProjectorGrid(sim::ProjectorGridOptions{});
  std::vector<GridCorrespondence> few(sim.grid.begin(), sim.grid.begin() + 8);
  EXPECT_THROW(FitProjectorCorrection(few), std::invalid_argument);
  std::vector<GridCorrespondence> line;
  for (int i = 0; i < 20; ++i) line.push_back({{10.0 * i, 5.0 * i}, {10.0 * i, 5.0 * i}});
  EXPECT_THROW(FitProjectorCorrection(line), std::invalid_argument);
  auto with_nan = sim.grid;
  with_nan[7].measured_mm.x() = std::nan("");
  EXPECT_THROW(FitProjectorCorrection(with_nan), std::invalid_argument);
  ProjectorLinearizationOptions negative;
  negative.polynomial_degree = -1;
  EXPECT_THROW(FitProjectorCorrection(sim.grid, negative), std::invalid_argument);
}

}  // namespace
}  // namespace colocate::calib
