#pragma once

#include <Eigen/Geometry>
#include <string>

#include "calib/tracker/correction_table.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "idl/estimates/estimate_json.hpp"

// The tracker's stored form (TRACKER.json as a file; a tracker result's estimate in the store):
// the registration with standard deviations, the near-source choice, the correction table and
// the fit metrics. "format": "colocate-tracker-calibration", "version" (estimate_json.hpp).
namespace colocate::estimates {

// A box as {"min_mm": [..], "max_mm": [..]}.
Json BoxToJson(const calib::Box3& box);

Json TrackerCalibrationToJson(const calib::TrackerCalibration& calibration,
                              const calib::TrackerCalibrationOptions& options);
// What `tracker correct` and the published device state need from the form. Throws
// std::runtime_error naming the key for a malformed file (unknown key, wrong node count, non-finite
// value, ...). The offline file's "lifecycle" and "acceptance" are allowed and not read.
struct LoadedTrackerCalibration {
  Eigen::Isometry3d X_phantom_transmitter = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_stylus_receiver = Eigen::Isometry3d::Identity();
  calib::CorrectionTable table;
};
LoadedTrackerCalibration TrackerCalibrationFromJson(const Json& json, const std::string& where);
}  // namespace colocate::estimates
