// The frames' acceptance (issue 12), shared by the server and the offline commands: a screen
// registration's residual, a projector linearisation's residuals against the reading noise and
// the agreement of a world frame's repeated definitions, with the reasons the server stores.
#include "calib/registration/acceptance.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <utility>
#include <vector>

#include "clients/sim/registration/screen_simulator.hpp"

namespace colocate::calib {
namespace {

TEST(ScreenAcceptanceTest, TheResidualRmsAgainstItsLimit) {
  sim::ScreenSimulationOptions o;
  o.seed = 3;
  o.extra_markers = 3;
  const sim::ScreenSimulation data = sim::SimulateScreenTouches(o);
  const ScreenRegistration good = RegisterScreen(data.touches, o.width_mm, o.height_mm);
  const AcceptanceVerdict verdict = AcceptScreenRegistration(good);
  EXPECT_TRUE(verdict.accepted()) << verdict.Reasons();
  ASSERT_EQ(verdict.checks.size(), 1u);
  EXPECT_EQ(verdict.checks[0].name, "rms_residual_mm");
  EXPECT_EQ(verdict.checks[0].value, good.rms_residual_mm);
  EXPECT_EQ(verdict.checks[0].limit, 2.0);

  ScreenRegistration slipped = good;
  slipped.rms_residual_mm = 2.53;
  EXPECT_EQ(AcceptScreenRegistration(slipped).Reasons(), "rms_residual_mm 2.53 > 2.00");
  RegistrationAcceptanceLimits tight;
  tight.max_screen_rms_mm = good.rms_residual_mm / 2.0;
  EXPECT_FALSE(AcceptScreenRegistration(good, tight).accepted());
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

TEST(WorldAcceptanceTest, RepeatedDefinitionsAreCombinedAndTheirOriginsMustAgree) {
  const CombinedWorldDefinition one =
      CombineWorldDefinitions({{{10, 20, 30}, {2, 0, 0}, {0, 5, 0}}});
  EXPECT_EQ(one.count, 1);
  EXPECT_EQ(one.origin_rms_mm, 0.0);
  EXPECT_TRUE(AcceptWorldFrame(one).accepted());  // a single definition is taken as given

  // Two touches 2 mm apart: the mean origin, the sum of the unit directions, 1 mm RMS.
  const CombinedWorldDefinition two = CombineWorldDefinitions(
      {{{-1, 0, 0}, {10, 0, 0}, {0, 1, 0}}, {{1, 0, 0}, {1, 0, 0}, {0, 3, 0}}});
  EXPECT_EQ(two.count, 2);
  EXPECT_LT((two.definition.p_parent_origin - Eigen::Vector3d::Zero()).norm(), 1e-12);
  EXPECT_LT((two.definition.x_direction_parent - Eigen::Vector3d(2, 0, 0)).norm(), 1e-12);
  EXPECT_LT((two.definition.y_direction_parent - Eigen::Vector3d(0, 2, 0)).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(two.origin_rms_mm, 1.0);
  const AcceptanceVerdict agree = AcceptWorldFrame(two);
  EXPECT_TRUE(agree.accepted());
  ASSERT_EQ(agree.checks.size(), 1u);
  EXPECT_EQ(agree.checks[0].name, "origin_rms_mm");

  const CombinedWorldDefinition apart = CombineWorldDefinitions(
      {{{-3, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{3, 0, 0}, {1, 0, 0}, {0, 1, 0}}});
  EXPECT_EQ(AcceptWorldFrame(apart).Reasons(), "origin_rms_mm 3.00 > 2.00");
  RegistrationAcceptanceLimits loose;
  loose.max_world_origin_rms_mm = 5.0;
  EXPECT_TRUE(AcceptWorldFrame(apart, loose).accepted());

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
