// LINK.csv / RAW.csv / TRACKER.json: reading what we write, and clear errors for bad files.
#include "clients/io/tracker/tracker_files.hpp"

#include <gtest/gtest.h>

#include <string>

namespace colocate::io {
namespace {

const char* const kHeader =
    "region,stylus_x_mm,stylus_y_mm,stylus_z_mm,stylus_qw,stylus_qx,stylus_qy,stylus_qz,"
    "tracker_qw,tracker_qx,tracker_qy,tracker_qz,tracker_x_mm,tracker_y_mm,tracker_z_mm\n";

std::string ErrorOf(const std::string& text) {
  try {
    ReadLinkSamples(CsvTable::Parse(text, "LINK.csv"));
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

TEST(TrackerFilesTest, LinkSamplesAreFoundByColumnNameInAnyOrder) {
  const std::string text =
      std::string(kHeader) +
      "near,1,2,3,1,0,0,0,0.7071067811865476,0.7071067811865476,0,0,10,20,30\n";
  const auto samples = ReadLinkSamples(CsvTable::Parse(text, "LINK.csv"));
  ASSERT_EQ(samples.size(), 1u);
  EXPECT_EQ(samples[0].X_phantom_stylus.translation(), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(samples[0].X_transmitter_receiver_measured.translation(), Eigen::Vector3d(10, 20, 30));
  const Eigen::Matrix3d Rx90 =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_TRUE(samples[0].X_transmitter_receiver_measured.linear().isApprox(Rx90, 1e-12));
}

TEST(TrackerFilesTest, BadLinkFilesAreRefusedNamingLineAndField) {
  const std::string good = "near,1,2,3,1,0,0,0,1,0,0,0,10,20,30\n";
  // NaN in a position.
  std::string m = ErrorOf(std::string(kHeader) + good + "near,1,nan,3,1,0,0,0,1,0,0,0,10,20,30\n");
  EXPECT_NE(m.find("LINK.csv line 3, column 'stylus_y_mm'"), std::string::npos) << m;
  // A non-unit quaternion.
  m = ErrorOf(std::string(kHeader) + good + good + "near,1,2,3,1,0,0,0,0.9,0.1,0,0,10,20,30\n");
  EXPECT_NE(m.find("LINK.csv line 4, columns tracker_qw..tracker_qz"), std::string::npos) << m;
  EXPECT_NE(m.find("not unit"), std::string::npos) << m;
  // A missing column.
  m = ErrorOf("stylus_x_mm,stylus_y_mm\n1,2\n");
  EXPECT_NE(m.find("missing column(s)"), std::string::npos) << m;
  EXPECT_NE(m.find("'tracker_qz'"), std::string::npos) << m;
  // Wrong cell count, and an empty file.
  m = ErrorOf(std::string(kHeader) + "near,1,2,3\n");
  EXPECT_NE(m.find("line 2"), std::string::npos) << m;
  m = ErrorOf(kHeader);
  EXPECT_NE(m.find("no samples"), std::string::npos) << m;
}

TEST(TrackerFilesTest, TrackerJsonRoundTripsTheRegistrationAndTheTable) {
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
  }
}

TEST(TrackerFilesTest, MalformedTrackerJsonIsRefusedNamingTheKey) {
  sim::TrackerSimOptions o;
  o.seed = 4;
  o.near_samples = 100;
  o.interaction_samples = 200;
  o.head_samples = 0;
  const calib::TrackerCalibrationOptions options;
  const Json good = TrackerCalibrationToJson(
      calib::CalibrateTracker(sim::ReportedSamples(sim::SimulateTracker(o).samples), options),
      options);
  auto error = [](const Json& j) {
    try {
      TrackerCalibrationFromJson(j, "T.json");
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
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

}  // namespace
}  // namespace colocate::io
