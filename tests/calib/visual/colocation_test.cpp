// The three-dimensional perceived point against the paper's two-dimensional equations and the
// closed forms of section 5, and the colocation error's summary.
#include "calib/visual/colocation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "calib/visual/visual_distortion.hpp"

namespace colocate::calib {
namespace {

Eigen::Vector3d InPlane(const Eigen::Vector2d& xz) { return {xz.x(), 0.0, xz.y()}; }

StereoEyes InPlane(const EyePair& eyes) { return {InPlane(eyes.left), InPlane(eyes.right)}; }

TEST(ColocationTest, CorrectEyesSeeThePointWhereItIsDrawn) {
  const StereoEyes eyes{{-32.0, -150.0, 620.0}, {32.0, -150.0, 625.0}};
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(120, -40, 180), Eigen::Vector3d(-200, 90, -60)}) {
    const PerceivedPoint3 seen = PerceivedPointOnScreen(eyes, eyes, p);
    EXPECT_LT((seen.p_screen - p).norm(), 1e-9) << p.transpose();
    EXPECT_LT(seen.ray_gap_mm, 1e-9);
  }
}

TEST(ColocationTest, InThePlaneItIsEquationsTwoToFive) {
  // The paper's parallel case (general A_z != D_z too), against its closed form (2)-(5).
  const EyePair actual = {{-31.0, 600.0}, {33.0, 640.0}};
  const EyePair modelled = {{-25.0, 590.0}, {41.0, 652.0}};
  for (const Eigen::Vector2d& E :
       {Eigen::Vector2d(0, 100), Eigen::Vector2d(150, 250), Eigen::Vector2d(-180, -90)}) {
    const Eigen::Vector2d F = PerceivedPoint(actual, modelled, E);
    const PerceivedPoint3 seen =
        PerceivedPointOnScreen(InPlane(actual), InPlane(modelled), InPlane(E));
    EXPECT_NEAR(seen.p_screen.x(), F.x(), 1e-9);
    EXPECT_NEAR(seen.p_screen.y(), 0.0, 1e-12);
    EXPECT_NEAR(seen.p_screen.z(), F.y(), 1e-9);
    EXPECT_LT(seen.ray_gap_mm, 1e-9);  // coplanar rays cross
  }
}

TEST(ColocationTest, AHeadPositionErrorDisplacesByEquationEight) {
  // (8): |F - E| = |E_z| / |A_z + eps_z| * |eps| for eyes at one height, in any direction of the
  // screen plane (the 3D case is the 2D one in the plane through the eyes and E when eps and the
  // eye axis are parallel to the screen).
  const double height = 600.0;
  const StereoEyes actual{{-32.0, 10.0, height}, {32.0, 10.0, height}};
  const Eigen::Vector3d eps(4.0, 0.0, 3.0);
  const StereoEyes modelled{actual.p_screen_left + eps, actual.p_screen_right + eps};
  const Eigen::Vector3d E(50.0, 10.0, 150.0);
  const double expected = std::abs(E.z()) / std::abs(height + eps.z()) * eps.norm();
  EXPECT_NEAR(ColocationError(actual, modelled, E, E), expected, 1e-9);
}

TEST(ColocationTest, DegenerateGeometryIsRefusedByName) {
  const StereoEyes eyes{{-32.0, 0.0, 600.0}, {32.0, 0.0, 600.0}};
  try {
    PerceivedPointOnScreen(eyes, eyes, Eigen::Vector3d(0.0, 0.0, 600.0));
    FAIL();
  } catch (const std::domain_error& e) {
    EXPECT_NE(std::string(e.what()).find("left modelled eye is level with the drawn point"),
              std::string::npos)
        << e.what();
  }
  const StereoEyes on_screen{{-32.0, 0.0, 0.0}, {32.0, 0.0, 600.0}};
  EXPECT_THROW(PerceivedPointOnScreen(on_screen, eyes, Eigen::Vector3d(0, 0, 100)),
               std::domain_error);
}

TEST(ColocationTest, TheSummaryHasRmsMedianAndMax) {
  const ColocationSummary s = SummarizeColocation({3.0, 1.0, 2.0, 4.0});
  EXPECT_EQ(s.metrics.count, 4);
  EXPECT_NEAR(s.metrics.rms_mm, std::sqrt(30.0 / 4.0), 1e-12);
  EXPECT_DOUBLE_EQ(s.median_mm, 2.5);
  EXPECT_DOUBLE_EQ(s.metrics.max_mm, 4.0);
  EXPECT_EQ(s.ToString(), "rms 2.74 mm, median 2.50 mm, max 4.00 mm (n = 4)");
  EXPECT_THROW(SummarizeColocation({}), std::invalid_argument);
  EXPECT_THROW(SummarizeColocation({1.0, std::nan("")}), std::invalid_argument);
}

}  // namespace
}  // namespace colocate::calib
