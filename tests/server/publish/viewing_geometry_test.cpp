// server/publish: a workbench's viewing geometry file (`colocate-server --viewing-geometry`),
// every key with its unit, and the refusals that name the key and the reason.
#include "server/publish/viewing_geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace colocate::server {
namespace {

std::string RefusalOf(const std::string& text) {
  try {
    ParseViewingGeometry(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(ViewingGeometry, EveryKeyIsReadInItsUnitAndTheRestKeepTheirDefaults) {
  const calib::ColocationGeometry g = ParseViewingGeometry(R"({
    "p_screen_head_mm": [10, -300, 1100], "head_half_extent_mm": [80, 70, 90],
    "head_tilt_deg": 20, "p_screen_tip_mm": [0, 20, 250], "tip_half_extent_mm": [300, 200, 80],
    "samples": 500})");
  EXPECT_EQ(g.p_screen_head_mm, Eigen::Vector3d(10, -300, 1100));
  EXPECT_EQ(g.head_half_extent_mm, Eigen::Vector3d(80, 70, 90));
  EXPECT_NEAR(g.head_tilt_rad, 20.0 * M_PI / 180.0, 1e-15);
  EXPECT_EQ(g.p_screen_tip_mm, Eigen::Vector3d(0, 20, 250));
  EXPECT_EQ(g.tip_half_extent_mm, Eigen::Vector3d(300, 200, 80));
  EXPECT_EQ(g.samples, 500);

  const calib::ColocationGeometry partial = ParseViewingGeometry(R"({"head_tilt_deg": 5})");
  const calib::ColocationGeometry defaults;
  EXPECT_EQ(partial.p_screen_head_mm, defaults.p_screen_head_mm);
  EXPECT_EQ(partial.samples, defaults.samples);
  EXPECT_EQ(ParseViewingGeometry("{}").p_screen_tip_mm, defaults.p_screen_tip_mm);
}

TEST(ViewingGeometry, AMalformedFileIsRefusedNamingTheKeyAndTheReason) {
  EXPECT_EQ(
      RefusalOf(R"({"viewing_distance_mm": 700})").rfind("viewing_distance_mm: unknown key", 0),
      0u);
  EXPECT_EQ(RefusalOf(R"({"p_screen_head_mm": [0, 620]})"),
            "p_screen_head_mm: expected [x, y, z] in mm");
  EXPECT_EQ(RefusalOf(R"({"p_screen_tip_mm": [0, "a", 180]})"),
            "p_screen_tip_mm[1]: expected a finite number");
  EXPECT_EQ(RefusalOf(R"({"head_tilt_deg": 95})").rfind("head_tilt_deg: must be in [0, 90)", 0),
            0u);
  EXPECT_EQ(RefusalOf(R"({"samples": 2.5})"), "samples: expected an integer");
  EXPECT_EQ(RefusalOf(R"({"samples": 5})"), "samples: must be in [10, 1000000], got 5");
  EXPECT_EQ(RefusalOf(R"({"tip_half_extent_mm": [10, -1, 10]})")
                .rfind("tip_half_extent_mm[1]: must be finite and >= 0", 0),
            0u);
  // Tips through the screen, heads among the tips: the geometry itself is refused.
  EXPECT_EQ(RefusalOf(R"({"p_screen_tip_mm": [0, 0, 30]})").rfind("p_screen_tip_mm: tips reach", 0),
            0u);
  EXPECT_EQ(RefusalOf(R"({"p_screen_head_mm": [0, 0, 300]})")
                .rfind("p_screen_head_mm: heads come within 150 mm of a tip", 0),
            0u);
  EXPECT_EQ(RefusalOf("[1, 2]").rfind("(file): expected a JSON object", 0), 0u);
  EXPECT_EQ(RefusalOf("{").rfind("(file): not JSON", 0), 0u);
  try {
    LoadViewingGeometry("/nonexistent/geometry.json");
    FAIL() << "a missing file was read";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/geometry.json: cannot be read");
  }
}

}  // namespace
}  // namespace colocate::server
