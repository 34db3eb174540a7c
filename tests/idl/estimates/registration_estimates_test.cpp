// The hotspot, view, world, screen and projector forms: each is written with "version"; the
// forms the server reads back (eye offsets, the projector correction) read without it as
// version 1 and refuse a newer version.
#include "idl/estimates/registration_estimates.hpp"

#include <gtest/gtest.h>

#include <string>

namespace colocate::estimates {
namespace {

TEST(RegistrationEstimatesTest, EveryFormIsWrittenWithTheVersion) {
  calib::EyeCalibration eye;
  calib::HeadFrame head;
  calib::WorldFrame world;
  calib::ScreenRegistration screen;
  calib::ProjectorLinearization projector;
  const EyeOffsetFile left, right;
  for (const Json& form :
       {PivotCalibrationToJson(calib::PivotCalibration{}),
        TouchHotspotToJson(calib::TouchHotspot{}), EyeCalibrationToJson(eye, "left"),
        HeadFrameToJson(head, left, right), WorldFrameToJson(world, "screen"),
        ScreenRegistrationToJson(screen), ProjectorLinearizationToJson(projector)}) {
    EXPECT_EQ(form.at("version"), kFormVersion) << form.at("kind");
  }
}

TEST(RegistrationEstimatesTest, AnEyeOffsetWithoutAVersionReadsAsVersionOne) {
  // EYE.json as builds before the "version" key wrote it (the keys the reader uses).
  const Json old = Json::parse(R"({"kind": "view_eye", "eye": "left",
      "eye_offset_mm": [-32.5, -80.0, 40.0], "eye_offset_stddev_mm": [0.5, 0.6, 0.7]})");
  const EyeOffsetFile eye = EyeOffsetFromJson(old, "EYE.json");
  EXPECT_EQ(eye.eye, "left");
  EXPECT_EQ(eye.p_receiver_eye, Eigen::Vector3d(-32.5, -80.0, 40.0));
  EXPECT_DOUBLE_EQ(eye.covariance_mm2(2, 2), 0.49);
  Json newer = old;
  newer["version"] = 2;
  try {
    EyeOffsetFromJson(newer, "EYE.json");
    FAIL() << "version 2 was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("EYE.json.version: 2"), std::string::npos) << e.what();
  }
}

TEST(RegistrationEstimatesTest, AProjectorCorrectionWithoutAVersionReadsAsVersionOne) {
  calib::ProjectorLinearization fit;
  fit.correction.homography << 1.01, 0.0, 2.0, 0.0, 0.99, -1.0, 0.0, 0.0, 1.0;
  fit.correction.polynomial_degree = 1;
  fit.correction.centre_mm = Eigen::Vector2d(5.0, -5.0);
  fit.correction.scale_mm = 400.0;
  fit.correction.coefficients = Eigen::MatrixXd::Constant(2, 3, 0.25);
  Json old = ProjectorLinearizationToJson(fit);
  old.erase("version");
  const calib::ProjectorCorrection c = ProjectorCorrectionFromJson(old, "GRID.json");
  const Eigen::Vector2d p(120.0, -80.0);
  EXPECT_TRUE(c.Apply(p).isApprox(fit.correction.Apply(p), 1e-12));
  old["version"] = 2;
  EXPECT_THROW(ProjectorCorrectionFromJson(old, "GRID.json"), std::runtime_error);
}

// The screen's sensitivity to the PHANToM table it was chained through reads back as written,
// is absent for a screen stored without one, and a malformed one is refused naming the field.
TEST(RegistrationEstimatesTest, TheScreensTableSensitivityReadsBackAndAMalformedOneIsRefused) {
  ScreenTableSensitivity written;
  written.phantom_result_id = 12;
  written.indices = {0, 3, 26};
  written.matrix = Eigen::MatrixXd::Constant(6, 3, 0.25);
  written.matrix(5, 2) = -1.5;
  const Json uncertainty = {{"touched_points_sensitivity", ScreenTableSensitivityToJson(written)}};
  const std::optional<ScreenTableSensitivity> read =
      ScreenTableSensitivityFromUncertainty(Json::parse(uncertainty.dump()), "screen");
  ASSERT_TRUE(read.has_value());
  EXPECT_EQ(read->phantom_result_id, 12);
  EXPECT_EQ(read->indices, written.indices);
  EXPECT_TRUE(read->matrix == written.matrix);
  EXPECT_FALSE(ScreenTableSensitivityFromUncertainty(Json{{"covariance", 1}}, "screen"));

  auto error_of = [](const Json& bad) {
    try {
      ScreenTableSensitivityFromUncertainty(bad, "screen");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  Json bad = uncertainty;
  bad["touched_points_sensitivity"]["phantom_result_id"] = 0;
  EXPECT_NE(error_of(bad).find("screen.touched_points_sensitivity.phantom_result_id"),
            std::string::npos)
      << error_of(bad);
  bad = uncertainty;
  bad["touched_points_sensitivity"]["indices"] = Json::array({3, 0, 26});
  EXPECT_NE(error_of(bad).find("touched_points_sensitivity.indices: 0 is not a table index"),
            std::string::npos)
      << error_of(bad);
  bad = uncertainty;
  bad["touched_points_sensitivity"]["indices"] = Json::array({0, 3});
  EXPECT_NE(error_of(bad).find("touched_points_sensitivity.matrix[0]: expected 2 numbers"),
            std::string::npos)
      << error_of(bad);
  bad = uncertainty;
  bad["touched_points_sensitivity"]["matrix"][1][1] = "NaN";
  EXPECT_NE(error_of(bad).find("matrix[1][1]: expected a finite number"), std::string::npos)
      << error_of(bad);
  bad = uncertainty;
  bad["touched_points_sensitivity"]["scale"] = 2;
  EXPECT_NE(error_of(bad).find("unknown key 'scale'"), std::string::npos) << error_of(bad);
}

}  // namespace
}  // namespace colocate::estimates
