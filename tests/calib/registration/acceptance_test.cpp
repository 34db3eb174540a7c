// The frames' acceptance (issue 12), shared by the server and the offline commands: a screen
// registration's and a world frame's touches against the declared touch noise, their predicted
// errors where the user works and their plausibility, and a projector linearisation's residuals
// against the reading noise, with the reasons the server stores. Seeded simulations with known
// truth: right results active in 19 of 20 seeds, wrong ones candidates naming the reason.
#include "calib/registration/acceptance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "calib/geometry/rotation.hpp"
#include "calib/registration/residual_tests.hpp"
#include "clients/sim/registration/screen_simulator.hpp"

namespace colocate::calib {
namespace {

// The touch noise the default model declares, per axis: the calibrated PHANToM tip and the
// corner's or marker's position (TouchedScreenPointVariance).
double DeclaredTouchMm() { return std::sqrt(TouchedScreenPointVariance(NoiseModel{})); }

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Corners and four markers touched with the noise as declared: active in at least 19 of 20
// seeds; the gate's checks are the chi-square, the corners' predicted error and plausibility.
TEST(ScreenAcceptanceTest, ARightRegistrationWithTheDeclaredNoiseIsActive) {
  int active = 0;
  double corner_sum = 0.0, chi2_sum = 0.0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    sim::ScreenSimulationOptions o;
    o.seed = seed;
    o.extra_markers = 4;
    o.touch_noise_mm = DeclaredTouchMm();
    const sim::ScreenSimulation data = sim::SimulateScreenTouches(o);
    const ScreenRegistration r = RegisterScreen(data.touches, o.width_mm, o.height_mm);
    const AcceptanceVerdict verdict = AcceptScreenRegistration(r, NoiseModel{});
    corner_sum += MaxScreenCornerStddevMm(r);
    chi2_sum += verdict.residual_test.chi2_per_dof;
    if (verdict.accepted())
      ++active;
    else
      std::printf("seed %u: %s\n", seed, verdict.Reasons().c_str());
    if (seed == 1) {
      std::vector<std::string> names;
      for (const auto& check : verdict.checks) names.push_back(check.name);
      EXPECT_EQ(names, (std::vector<std::string>{"corner_stddev_mm", "screen_width_mm",
                                                 "screen_height_mm", "phantom_distance_mm",
                                                 "chi2_per_dof", "chi2_per_dof_min"}));
      EXPECT_EQ(verdict.residual_test.dof, 3 * 8 - 6);
    }
  }
  std::printf(
      "screen, noise as declared: active in %d of 20 seeds (mean chi2/dof %.2f, mean corner "
      "stddev %.2f mm)\n",
      active, chi2_sum / 20.0, corner_sum / 20.0);
  EXPECT_GE(active, 19);
}

// One touch 5 mm off its marker (within the 10 mm discrepancy refusal), or the touches three
// times noisier than declared: a candidate naming the chi-square, in at least 19 of 20 seeds.
TEST(ScreenAcceptanceTest, AMarkerTouchedOffOrNoisierThanDeclaredIsACandidate) {
  int off_candidates = 0, noisy_candidates = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    sim::ScreenSimulationOptions o;
    o.seed = seed;
    o.extra_markers = 4;
    o.touch_noise_mm = DeclaredTouchMm();
    sim::ScreenSimulation off = sim::SimulateScreenTouches(o);
    // 5 mm along the screen's x axis, as seen in the PHANToM frame.
    off.touches[5].p_phantom += 5.0 * off.X_screen_phantom.linear().transpose().col(0);
    const AcceptanceVerdict slipped = AcceptScreenRegistration(
        RegisterScreen(off.touches, o.width_mm, o.height_mm), NoiseModel{});
    if (!slipped.accepted() && Contains(slipped.Reasons(), "chi2_per_dof") &&
        Contains(slipped.Reasons(), "larger than the noise model allows")) {
      ++off_candidates;
    }
    o.touch_noise_mm = 3.0 * DeclaredTouchMm();
    const sim::ScreenSimulation loud = sim::SimulateScreenTouches(o);
    const AcceptanceVerdict noisy = AcceptScreenRegistration(
        RegisterScreen(loud.touches, o.width_mm, o.height_mm), NoiseModel{});
    if (!noisy.accepted() && Contains(noisy.Reasons(), "chi2_per_dof")) ++noisy_candidates;
    if (seed == 1) std::printf("5 mm off: %s\n", slipped.Reasons().c_str());
  }
  std::printf("screen: a marker 5 mm off a candidate in %d of 20, noise 3x in %d of 20\n",
              off_candidates, noisy_candidates);
  EXPECT_GE(off_candidates, 19);
  EXPECT_GE(noisy_candidates, 19);
}

// The corners' predicted error: three touches close together fix the rotation poorly, and the
// corners of a large screen are far from them. Plausibility: a screen the size of a phone.
TEST(ScreenAcceptanceTest, ThePredictedErrorAtTheCornersAndTheSizeAreGates) {
  sim::ScreenSimulationOptions o;
  o.seed = 2;
  o.touch_noise_mm = DeclaredTouchMm();
  const sim::ScreenSimulation data = sim::SimulateScreenTouches(o);
  const Eigen::Isometry3d X_phantom_screen = data.X_screen_phantom.inverse();
  std::vector<ScreenTouch> close;
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, DeclaredTouchMm());
  for (const auto& [x, y] : {std::pair{-40.0, -30.0}, {40.0, -30.0}, {0.0, 30.0}, {5.0, 0.0}}) {
    ScreenTouch t;
    t.p_screen_mm = Eigen::Vector2d(x, y);
    t.p_phantom =
        X_phantom_screen * Eigen::Vector3d(x, y, 0.0) + Eigen::Vector3d(n(rng), n(rng), n(rng));
    close.push_back(t);
  }
  const ScreenRegistration r = RegisterScreen(close, o.width_mm, o.height_mm);
  const AcceptanceVerdict verdict = AcceptScreenRegistration(r, NoiseModel{});
  EXPECT_FALSE(verdict.accepted());
  EXPECT_TRUE(Contains(verdict.Reasons(), "corner_stddev_mm")) << verdict.Reasons();
  EXPECT_GT(MaxScreenCornerStddevMm(r), PredictedScreenPointStddevMm(r, Eigen::Vector3d::Zero()));

  sim::ScreenSimulationOptions tiny = o;
  tiny.width_mm = 80.0;
  tiny.height_mm = 60.0;
  const sim::ScreenSimulation phone = sim::SimulateScreenTouches(tiny);
  const AcceptanceVerdict small = AcceptScreenRegistration(
      RegisterScreen(phone.touches, tiny.width_mm, tiny.height_mm), NoiseModel{});
  EXPECT_TRUE(Contains(small.Reasons(), "screen_width_mm 80.00 < 100.0: not the size of a display"))
      << small.Reasons();
  EXPECT_TRUE(Contains(small.Reasons(), "screen_height_mm 60.00 < 100.0")) << small.Reasons();
}

TEST(ProjectorAcceptanceTest, TheDeclaredReadingNoisePassesAnUnmodelledBendDoesNot) {
  sim::ProjectorGridOptions o;
  o.seed = 4;
  const sim::ProjectorGridSimulation data = sim::SimulateProjectorGrid(o);
  const ProjectorLinearization cubic = FitProjectorCorrection(data.grid);
  const AcceptanceVerdict verdict =
      AcceptProjectorLinearization(data.grid, cubic, o.reading_noise_mm);
  EXPECT_TRUE(verdict.accepted()) << verdict.Reasons();
  EXPECT_GT(verdict.residual_test.dof, 0);
  ASSERT_EQ(verdict.checks.size(), 2u);
  EXPECT_EQ(verdict.checks[0].name, "chi2_per_dof");
  EXPECT_EQ(verdict.checks[1].name, "chi2_per_dof_min");

  // The projective map alone leaves the raster's bend.
  ProjectorLinearizationOptions projective;
  projective.polynomial_degree = 0;
  const AcceptanceVerdict bend = AcceptProjectorLinearization(
      data.grid, FitProjectorCorrection(data.grid, projective), o.reading_noise_mm);
  EXPECT_FALSE(bend.accepted());
  EXPECT_NE(bend.Reasons().find("residuals larger than the noise model allows"), std::string::npos)
      << bend.Reasons();
  // A reading noise declared far too high: residuals far below it, not a pass either, and no
  // word of inches (the grid is not a tracker's).
  const AcceptanceVerdict high = AcceptProjectorLinearization(data.grid, cubic, 30.0);
  EXPECT_FALSE(high.accepted());
  EXPECT_NE(high.Reasons().find("far below 1"), std::string::npos) << high.Reasons();
  EXPECT_EQ(high.Reasons().find("inches"), std::string::npos) << high.Reasons();

  // Four points fix the projective map exactly: nothing to test, refused.
  std::vector<GridCorrespondence> corners;
  for (const auto& [x, y] :
       {std::pair{-600.0, -450.0}, {600.0, -450.0}, {600.0, 450.0}, {-600.0, 450.0}}) {
    GridCorrespondence g;
    g.ideal_mm = Eigen::Vector2d(x, y);
    g.measured_mm = 1.02 * g.ideal_mm + Eigen::Vector2d(3.0, -2.0);
    corners.push_back(g);
  }
  projective.cross_validate = false;  // leaving one of four out leaves too few to fit
  const ProjectorLinearization exact = FitProjectorCorrection(corners, projective);
  EXPECT_THROW(AcceptProjectorLinearization(corners, exact, o.reading_noise_mm),
               std::invalid_argument);
  EXPECT_THROW(AcceptProjectorLinearization(data.grid, cubic, 0.0), std::invalid_argument);
}

AcceptanceVerdict AcceptSimulatedWorld(const sim::WorldSimulation& data,
                                       const NoiseModel& noise = {}) {
  const CombinedWorldDefinition combined = CombineWorldDefinitions(data.definitions);
  const WorldFrame frame =
      ComputeWorldFrame(combined.definition.p_parent_origin, combined.definition.x_direction_parent,
                        combined.definition.y_direction_parent, Handedness::kRight);
  const Eigen::Matrix<double, 6, 6> covariance =
      WorldFrameCovariance(data.definitions, /*axes_are_points=*/true,
                           std::sqrt(TouchedScreenPointVariance(noise)), Handedness::kRight);
  return AcceptWorldFrame(combined, frame, covariance, noise);
}

// One definition, and three, touched with the declared noise: active in at least 19 of 20
// seeds. One definition has nothing to test its residuals with: no chi-square check.
TEST(WorldAcceptanceTest, ARightFrameWithTheDeclaredNoiseIsActive) {
  for (const int definitions : {1, 3}) {
    int active = 0;
    for (unsigned seed = 1; seed <= 20; ++seed) {
      sim::WorldSimulationOptions o;
      o.seed = seed;
      o.definitions = definitions;
      const AcceptanceVerdict verdict = AcceptSimulatedWorld(sim::SimulateWorldDefinitions(o));
      if (verdict.accepted())
        ++active;
      else
        std::printf("seed %u: %s\n", seed, verdict.Reasons().c_str());
      if (seed == 1) {
        std::vector<std::string> names;
        for (const auto& check : verdict.checks) names.push_back(check.name);
        std::vector<std::string> expected = {"point_stddev_mm", "y_adjustment_deg",
                                             "origin_offset_mm"};
        if (definitions > 1) {
          expected.push_back("chi2_per_dof");
          expected.push_back("chi2_per_dof_min");
          EXPECT_EQ(verdict.residual_test.dof, 3 * (definitions - 1));
        }
        EXPECT_EQ(names, expected);
      }
    }
    std::printf("world, %d definition(s), noise as declared: active in %d of 20 seeds\n",
                definitions, active);
    EXPECT_GE(active, 19);
  }
}

// Three definitions, one origin touched 5 mm off; five with touches three times noisier than
// declared: a candidate naming the chi-square in at least 19 of 20 seeds.
TEST(WorldAcceptanceTest, AnOriginTouchedOffOrNoisierThanDeclaredIsACandidate) {
  int off_candidates = 0, noisy_candidates = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    sim::WorldSimulationOptions o;
    o.seed = seed;
    o.definitions = 3;
    sim::WorldSimulation off = sim::SimulateWorldDefinitions(o);
    off.definitions[1].p_parent_origin += Eigen::Vector3d(5.0, 0.0, 0.0);
    off.definitions[1].x_direction_parent -= Eigen::Vector3d(5.0, 0.0, 0.0);  // points stay
    off.definitions[1].y_direction_parent -= Eigen::Vector3d(5.0, 0.0, 0.0);
    const AcceptanceVerdict slipped = AcceptSimulatedWorld(off);
    if (!slipped.accepted() && Contains(slipped.Reasons(), "chi2_per_dof") &&
        Contains(slipped.Reasons(), "larger than the noise model allows")) {
      ++off_candidates;
    }
    if (seed == 1) std::printf("origin 5 mm off: %s\n", slipped.Reasons().c_str());
    o.definitions = 5;
    o.touch_noise_mm *= 3.0;
    const AcceptanceVerdict noisy = AcceptSimulatedWorld(sim::SimulateWorldDefinitions(o));
    if (!noisy.accepted() && Contains(noisy.Reasons(), "chi2_per_dof")) ++noisy_candidates;
  }
  std::printf("world: an origin 5 mm off a candidate in %d of 20, noise 3x in %d of 20\n",
              off_candidates, noisy_candidates);
  EXPECT_GE(off_candidates, 19);
  EXPECT_GE(noisy_candidates, 19);
}

// The workspace's predicted error: axis points 20 mm from the origin fix the axes poorly.
// Plausibility: y touched 20 degrees off perpendicular; an origin metres away.
TEST(WorldAcceptanceTest, TheWorkspaceErrorAndPlausibilityAreGates) {
  sim::WorldSimulationOptions o;
  o.seed = 3;
  o.axis_length_mm = 20.0;
  const AcceptanceVerdict short_axes = AcceptSimulatedWorld(sim::SimulateWorldDefinitions(o));
  EXPECT_TRUE(Contains(short_axes.Reasons(), "point_stddev_mm")) << short_axes.Reasons();

  o.axis_length_mm = 150.0;
  o.axis_angle_rad = DegToRad(110.0);
  const AcceptanceVerdict skew = AcceptSimulatedWorld(sim::SimulateWorldDefinitions(o));
  EXPECT_TRUE(Contains(skew.Reasons(), "y_adjustment_deg 20.")) << skew.Reasons();
  EXPECT_TRUE(Contains(skew.Reasons(), "not on a line perpendicular to x")) << skew.Reasons();

  o.axis_angle_rad = DegToRad(90.0);
  o.p_screen_origin = Eigen::Vector3d(3000.0, 0.0, 0.0);
  const AcceptanceVerdict far = AcceptSimulatedWorld(sim::SimulateWorldDefinitions(o));
  EXPECT_TRUE(Contains(far.Reasons(), "origin_offset_mm")) << far.Reasons();
}

TEST(WorldAcceptanceTest, RepeatedDefinitionsAreCombined) {
  const CombinedWorldDefinition one =
      CombineWorldDefinitions({{{10, 20, 30}, {2, 0, 0}, {0, 5, 0}}});
  EXPECT_EQ(one.count, 1);
  EXPECT_EQ(one.origin_rms_mm, 0.0);

  // Two touches 2 mm apart: the mean origin, the sum of the unit directions, 1 mm RMS.
  const CombinedWorldDefinition two = CombineWorldDefinitions(
      {{{-1, 0, 0}, {10, 0, 0}, {0, 1, 0}}, {{1, 0, 0}, {1, 0, 0}, {0, 3, 0}}});
  EXPECT_EQ(two.count, 2);
  EXPECT_LT((two.definition.p_parent_origin - Eigen::Vector3d::Zero()).norm(), 1e-12);
  EXPECT_LT((two.definition.x_direction_parent - Eigen::Vector3d(2, 0, 0)).norm(), 1e-12);
  EXPECT_LT((two.definition.y_direction_parent - Eigen::Vector3d(0, 2, 0)).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(two.origin_rms_mm, 1.0);
  // chi2 = n rms^2 / sigma^2 on 3 (n - 1) dof.
  const ResidualTest test = TestWorldResiduals(two, NoiseModel{});
  EXPECT_EQ(test.dof, 3);
  EXPECT_NEAR(test.chi2, 2.0 / TouchedScreenPointVariance(NoiseModel{}), 1e-12);
  EXPECT_THROW(TestWorldResiduals(one, NoiseModel{}), std::invalid_argument);

  EXPECT_THROW(CombineWorldDefinitions({}), std::invalid_argument);
  try {
    CombineWorldDefinitions({{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 0, 0}, {0, 0, 0}, {0, 1, 0}}});
    FAIL() << "a zero-length axis was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "world frame definition 1: x axis: zero length");
  }
}

}  // namespace
}  // namespace colocate::calib
