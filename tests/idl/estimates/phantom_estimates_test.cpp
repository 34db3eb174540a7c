// The PHANToM's stored forms: MODEL.json as earlier builds wrote it (no "version") still reads,
// this build writes "version", and a newer version is refused.
#include "idl/estimates/phantom_estimates.hpp"

#include <gtest/gtest.h>

#include <string>

namespace colocate::estimates {
namespace {

// A MODEL.json as builds before the "version" key wrote it (eight rows, degrees at the edge).
const char* const kModelVersion1 = R"({
  "joint3": "relative",
  "links": [
    {"j": 0, "d_mm": 0, "a_mm": 0, "alpha_deg": 0, "beta_deg": 0, "gamma_deg": 0, "estimate": ["d"]},
    {"j": 1, "d_mm": 0, "a_mm": 0, "alpha_deg": -90, "beta_deg": 0, "gamma_deg": 0, "estimate": []},
    {"j": 2, "d_mm": 0, "a_mm": 457.2, "alpha_deg": 0, "beta_deg": 0, "gamma_deg": 0},
    {"j": 3, "d_mm": 457.2, "a_mm": 0, "alpha_deg": 90, "beta_deg": 0, "gamma_deg": 0},
    {"j": 4, "d_mm": 0, "a_mm": 0, "alpha_deg": -90, "beta_deg": 0, "gamma_deg": 0},
    {"j": 5, "d_mm": 0, "a_mm": 0, "alpha_deg": 90, "beta_deg": 0, "gamma_deg": 0},
    {"j": 6, "d_mm": 0, "a_mm": 0, "alpha_deg": 0, "beta_deg": 0, "gamma_deg": 0},
    {"j": 7, "d_mm": 50, "a_mm": 0, "alpha_deg": 0, "beta_deg": 0, "gamma_deg": 0}
  ]
})";

std::string ErrorOf(const Json& j) {
  try {
    ParsePhantomModel(j, "MODEL.json");
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

TEST(PhantomEstimatesTest, AVersionOneModelWithoutTheKeyStillReads) {
  const calib::PhantomModel model = ParsePhantomModel(Json::parse(kModelVersion1), "MODEL.json");
  EXPECT_EQ(model.joint3, calib::Joint3Convention::kRelative);
  EXPECT_DOUBLE_EQ(model.table[calib::DhhIndex(2, calib::DhhEntry::kA)], 457.2);
  EXPECT_DOUBLE_EQ(model.table[calib::DhhIndex(1, calib::DhhEntry::kAlpha)], -M_PI / 2);
  EXPECT_TRUE(model.full_estimate[calib::DhhIndex(0, calib::DhhEntry::kD)]);
}

TEST(PhantomEstimatesTest, WrittenModelsCarryTheVersionAndReadBack) {
  const calib::PhantomModel model = ParsePhantomModel(Json::parse(kModelVersion1), "MODEL.json");
  const Json written = PhantomModelToJson(model);
  EXPECT_EQ(written.at("version"), kFormVersion);
  const calib::PhantomModel again = ParsePhantomModel(written, "MODEL.json");
  EXPECT_EQ(again.table, model.table);
  EXPECT_EQ(again.full_estimate, model.full_estimate);
}

TEST(PhantomEstimatesTest, ANewerVersionIsRefusedNamingTheKey) {
  Json j = Json::parse(kModelVersion1);
  j["version"] = 2;
  EXPECT_EQ(ErrorOf(j), "MODEL.json.version: 2 is not a version this build reads (1..1)");
  // A result form (kind "phantom") is checked the same way, as is its model.
  Json result = {{"kind", "phantom"}, {"version", 2}, {"model", Json::parse(kModelVersion1)}};
  try {
    PhantomParametersFromJson(result, "RESULT.json");
    FAIL() << "version 2 was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("RESULT.json.version: 2"), std::string::npos) << e.what();
  }
  result.erase("version");
  EXPECT_EQ(PhantomParametersFromJson(result, "RESULT.json").grid_poses.size(), 1u);
}

// A row index or grid id that is no int (beyond its range, fractional, NaN-like huge) is refused
// naming the key, never cast: the sanitizer job's fuzzer found "j": 609388674827 undefined.
TEST(PhantomEstimatesTest, ARowIndexOrGridIdBeyondAnIntIsRefusedNamingTheKey) {
  Json j = Json::parse(kModelVersion1);
  for (const double bad : {609388674827.0, -1.0, 8.0, 2.5, 1e300}) {
    j["links"][0]["j"] = bad;
    EXPECT_EQ(ErrorOf(j), "MODEL.json.links[0].j: must be an integer 0..7") << bad;
  }
  Json result = {{"kind", "phantom"}, {"model", Json::parse(kModelVersion1)}};
  result["grids"] =
      Json::array({{{"grid", 1e12}, {"X_grid1_grid", PoseToJson(Eigen::Isometry3d::Identity())}}});
  try {
    PhantomParametersFromJson(result, "RESULT.json");
    FAIL() << "grid 1e12 was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("RESULT.json.grids.grid: must be an integer"),
              std::string::npos)
        << e.what();
  }
}

// A PHANToM result's stored uncertainty: the covariance of its estimated entries reads back as
// written; a result stored before it was (the bare std_dev rows) has none; a malformed one is
// refused naming the field.
std::string CovarianceErrorOf(const Json& uncertainty) {
  try {
    PhantomCovarianceFromUncertainty(uncertainty, "uncertainty");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(PhantomEstimatesTest, TheEntriesCovarianceReadsBackAndAMalformedOneIsRefusedByName) {
  calib::PhantomCalibrationSummary fit;
  fit.covariance_available = true;
  fit.covariance_indices = {0, 4, 9};
  fit.covariance = Eigen::Matrix3d::Identity();
  fit.covariance(0, 1) = fit.covariance(1, 0) = 0.5;
  const Json stored = PhantomUncertaintyToJson(Json::array(), fit);
  EXPECT_TRUE(stored.at("std_dev").is_array());
  const auto back = PhantomCovarianceFromUncertainty(stored, "uncertainty");
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->indices, fit.covariance_indices);
  EXPECT_TRUE(back->matrix.isApprox(fit.covariance));
  EXPECT_EQ(stored.at("covariance").at("entries").size(), 3u);

  EXPECT_FALSE(PhantomCovarianceFromUncertainty(Json::array(), "uncertainty").has_value());
  fit.covariance_available = false;
  EXPECT_FALSE(
      PhantomCovarianceFromUncertainty(PhantomUncertaintyToJson(Json::array(), fit), "uncertainty")
          .has_value());

  Json bad = stored;
  bad["covariance"]["indices"] = {0, 4, 4294967297LL};
  EXPECT_NE(CovarianceErrorOf(bad).find("uncertainty.covariance.indices: 4294967297 is not a "
                                        "table index"),
            std::string::npos)
      << CovarianceErrorOf(bad);
  bad = stored;
  bad["covariance"]["indices"] = {4, 0, 9};
  EXPECT_NE(CovarianceErrorOf(bad).find("ascending, none repeated"), std::string::npos);
  bad = stored;
  bad["covariance"]["indices"] = {0, 4};
  EXPECT_NE(CovarianceErrorOf(bad).find("matrix_mm_rad"), std::string::npos)
      << CovarianceErrorOf(bad);
  bad = stored;
  bad["covariance"]["matrix_mm_rad"][0][1] = 0.9;
  EXPECT_NE(CovarianceErrorOf(bad).find("matrix_mm_rad: not symmetric"), std::string::npos);
  bad = stored;
  bad["covariance"]["matrix_mm_rad"][0][1] = bad["covariance"]["matrix_mm_rad"][1][0] = 2.0;
  EXPECT_NE(CovarianceErrorOf(bad).find("matrix_mm_rad: not positive semi-definite"),
            std::string::npos)
      << CovarianceErrorOf(bad);
  bad = stored;
  bad["covariance"]["matrix_mm_rad"][2][2] = "NaN";
  EXPECT_NE(CovarianceErrorOf(bad).find("matrix_mm_rad"), std::string::npos);
  bad = stored;
  bad["covariance"] = "none";
  EXPECT_NE(CovarianceErrorOf(bad).find("uncertainty.covariance: expected an object"),
            std::string::npos)
      << CovarianceErrorOf(bad);
}

}  // namespace
}  // namespace colocate::estimates
