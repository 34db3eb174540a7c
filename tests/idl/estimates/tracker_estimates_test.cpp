// The tracker's stored form: what is written reads back, older versions still read, and a
// malformed or newer form is refused naming the key.
#include "idl/estimates/tracker_estimates.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include <string>

#include "clients/sim/tracker/tracker_sim.hpp"

namespace colocate::estimates {
namespace {

std::string ErrorOf(const Json& j) {
  try {
    TrackerCalibrationFromJson(j, "T.json");
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

// A tracker calibration of a small simulated data set (near-source and interaction samples).
calib::TrackerCalibration SmallCalibration(std::uint32_t seed,
                                           const calib::TrackerCalibrationOptions& options) {
  sim::TrackerSimOptions o;
  o.seed = seed;
  o.near_samples = 100;
  o.interaction_samples = 200;
  o.head_samples = 0;
  return calib::CalibrateTracker(sim::ReportedSamples(sim::SimulateTracker(o).samples), options);
}

TEST(TrackerEstimatesTest, TrackerJsonRoundTripsTheRegistrationAndTheTable) {
  sim::TrackerSimOptions o;
  o.seed = 4;
  o.near_samples = 150;
  o.interaction_samples = 600;
  o.head_samples = 0;
  const auto data = sim::SimulateTracker(o);
  const calib::TrackerCalibrationOptions options;
  const calib::TrackerCalibration cal =
      calib::CalibrateTracker(sim::ReportedSamples(data.samples), options);
  const Json json = Json::parse(TrackerCalibrationToJson(cal, options).dump());
  const LoadedTrackerCalibration loaded = TrackerCalibrationFromJson(json, "TRACKER.json");
  EXPECT_TRUE(loaded.X_phantom_transmitter.isApprox(cal.registration.X_phantom_transmitter, 1e-12));
  EXPECT_TRUE(loaded.X_stylus_receiver.isApprox(cal.registration.X_stylus_receiver, 1e-12));
  EXPECT_EQ(loaded.table.grid().dims, cal.table->grid().dims);
  EXPECT_EQ(loaded.table.UsableCellCount(), cal.table->UsableCellCount());
  // The file says what the brief asks for.
  EXPECT_EQ(json["registration"]["near_source"]["radius_mm"], 300.0);
  EXPECT_EQ(json["registration"]["near_source"]["sample_count"],
            cal.registration.near_indices.size());
  EXPECT_EQ(json["registration"]["X_phantom_transmitter"]["std_dev"]["translation_mm"].size(), 3u);
  EXPECT_TRUE(json["fit"].contains("corrected_error_in_table"));
  // Both tables correct every reading identically.
  const calib::CorrectionTableView a = cal.table->View(), b = loaded.table.View();
  for (const auto& s : data.samples) {
    const Eigen::Isometry3d& X = s.sample.X_transmitter_receiver_measured;
    const auto ca = a.Correct(X.translation(), Eigen::Quaterniond(X.linear()));
    const auto cb = b.Correct(X.translation(), Eigen::Quaterniond(X.linear()));
    ASSERT_EQ(ca.in_table, cb.in_table);
    EXPECT_EQ(ca.p_transmitter_receiver, cb.p_transmitter_receiver);
    EXPECT_EQ(ca.predicted_error_mm, cb.predicted_error_mm);
  }
  EXPECT_TRUE(loaded.table.trust().continuous);
  EXPECT_EQ(loaded.table.trust().margin_mm, cal.table->trust().margin_mm);
  EXPECT_EQ(loaded.table.trust().far_error_mm, cal.table->trust().far_error_mm);
  // The range model of the far error reads back, and so does the prediction beyond the grid,
  // which varies with the reading's position.
  ASSERT_TRUE(cal.table->trust().range_error.Valid());
  EXPECT_EQ(loaded.table.trust().range_error.at_1m_mm, cal.table->trust().range_error.at_1m_mm);
  EXPECT_EQ(loaded.table.trust().range_error.exponent, cal.table->trust().range_error.exponent);
  EXPECT_EQ(loaded.table.trust().range_floor_mm, cal.table->trust().range_floor_mm);
  const calib::Box3& box = cal.table->regions().front();
  const Eigen::Vector3d out = box.max_mm + 2.0 * (box.max_mm - box.min_mm);
  const auto ca = a.Correct(out, Eigen::Quaterniond::Identity());
  const auto cb = b.Correct(out, Eigen::Quaterniond::Identity());
  const auto cc = b.Correct(2.0 * out, Eigen::Quaterniond::Identity());
  ASSERT_FALSE(cb.in_table);
  EXPECT_EQ(ca.predicted_error_mm, cb.predicted_error_mm);
  EXPECT_GT(cc.predicted_error_mm, cb.predicted_error_mm);
}

// A result stored before the far error was modelled by range (no "range_error") still reads,
// and predicts its single far_error_mm for every reading outside the grid, as it did.
TEST(TrackerEstimatesTest, ATableWithoutTheRangeModelPredictsItsSingleFarErrorOutside) {
  const calib::TrackerCalibrationOptions options;
  Json j = TrackerCalibrationToJson(SmallCalibration(4, options), options);
  ASSERT_TRUE(j["table"].contains("range_error"));
  j["table"].erase("range_error");
  const LoadedTrackerCalibration old = TrackerCalibrationFromJson(j, "OLD.json");
  EXPECT_FALSE(old.table.trust().range_error.Valid());
  const calib::Box3& box = old.table.regions().front();
  const Eigen::Vector3d out = box.max_mm + 2.0 * (box.max_mm - box.min_mm);
  for (const Eigen::Vector3d& p : {out, Eigen::Vector3d(2.0 * out)}) {
    const auto c = old.table.View().Correct(p, Eigen::Quaterniond::Identity());
    EXPECT_FALSE(c.in_table);
    EXPECT_EQ(c.predicted_error_mm, j["table"]["far_error_mm"].get<double>());
  }
  // A malformed model is refused naming the key.
  Json bad = TrackerCalibrationToJson(SmallCalibration(4, options), options);
  bad["table"]["range_error"]["exponent"] = 12.0;
  EXPECT_NE(ErrorOf(bad).find("T.json.table.range_error.exponent"), std::string::npos)
      << ErrorOf(bad);
  bad = TrackerCalibrationToJson(SmallCalibration(4, options), options);
  bad["table"]["range_error"].erase("floor_mm");
  EXPECT_NE(ErrorOf(bad).find("T.json.table.range_error"), std::string::npos) << ErrorOf(bad);
}

// A table stored before the continuous form (no "continuous", no predicted errors) still reads,
// with its own policy: unsupported cells pass readings through, and no error is predicted.
TEST(TrackerEstimatesTest, ATableOfTheEarlierFormReadsWithItsPassThroughPolicy) {
  const calib::TrackerCalibrationOptions options;
  Json j = TrackerCalibrationToJson(SmallCalibration(4, options), options);
  for (const char* key : {"continuous", "margin_mm", "fade_mm", "far_error_mm"}) {
    j["table"].erase(key);
  }
  for (Json& node : j["table"]["nodes"]) node.erase("predicted_error_mm");
  const LoadedTrackerCalibration legacy = TrackerCalibrationFromJson(j, "OLD.json");
  EXPECT_FALSE(legacy.table.trust().continuous);
  EXPECT_LT(legacy.table.UsableCellCount(), legacy.table.grid().CellCount());
  const auto c =
      legacy.table.View().Correct(legacy.table.grid().origin_mm, Eigen::Quaterniond::Identity());
  EXPECT_FALSE(c.in_table);  // the grid's corner: no support there
  EXPECT_TRUE(std::isnan(c.predicted_error_mm));
}

TEST(TrackerEstimatesTest, MalformedTrackerJsonIsRefusedNamingTheKey) {
  const calib::TrackerCalibrationOptions options;
  const Json good = TrackerCalibrationToJson(SmallCalibration(4, options), options);
  const auto& error = ErrorOf;
  Json j = good;
  j["table"]["nodes"].erase(0);
  EXPECT_NE(error(j).find("T.json.table.nodes: expected an array of"), std::string::npos)
      << error(j);
  j = good;
  j["table"]["nodes"][3]["dp_mm"][1] = "x";
  EXPECT_NE(error(j).find("T.json.table.nodes[3].dp_mm[1]"), std::string::npos) << error(j);
  j = good;
  j["registration"]["X_stylus_receiver"]["quaternion_wxyz"] = {1.0, 0.2, 0.0, 0.0};
  EXPECT_NE(error(j).find("X_stylus_receiver.quaternion_wxyz: quaternion is not unit"),
            std::string::npos)
      << error(j);
  j = good;
  j["table"]["colour"] = "blue";
  EXPECT_NE(error(j).find("unknown key 'colour'"), std::string::npos) << error(j);
  j = good;
  j["table"]["spacing_mm"] = -5.0;
  EXPECT_NE(error(j).find("spacing_mm must be positive"), std::string::npos) << error(j);
}

TEST(TrackerEstimatesTest, VersionOneWithOrWithoutTheKeyReadsAndANewerVersionIsRefused) {
  const calib::TrackerCalibrationOptions options;
  const calib::TrackerCalibration cal = SmallCalibration(5, options);
  Json j = TrackerCalibrationToJson(cal, options);
  EXPECT_EQ(j.at("version"), kFormVersion);
  // Every build so far wrote "version": 1; a form without the key is read as version 1.
  j["version"] = 1;
  EXPECT_EQ(ErrorOf(j), "no error");
  j.erase("version");
  const LoadedTrackerCalibration loaded = TrackerCalibrationFromJson(j, "T.json");
  EXPECT_TRUE(loaded.X_phantom_transmitter.isApprox(cal.registration.X_phantom_transmitter, 1e-12));
  j["version"] = kFormVersion + 1;
  EXPECT_NE(ErrorOf(j).find("T.json.version: 2 is not a version this build reads (1..1)"),
            std::string::npos)
      << ErrorOf(j);
}

}  // namespace
}  // namespace colocate::estimates
