#pragma once

// File formats of the tracker calibration (see calib/tracker/README.md for the full layout):
//   LINK.csv       stylus_x_mm,stylus_y_mm,stylus_z_mm,stylus_qw,stylus_qx,stylus_qy,stylus_qz
//                  (X_phantom_stylus) and tracker_x_mm,...,tracker_qz (X_transmitter_receiver as
//                  reported); an optional text column `region` is written by the simulator.
//   RAW.csv        the tracker_* columns.
//   CORRECTED.csv  x_mm,y_mm,z_mm,qw,qx,qy,qz,in_table.
//   TRACKER.json   registration (with standard deviations), near-source choice, the correction
//                  table and fit metrics.
//   TRUTH.json     the simulator's truth.
// Columns are found by header name, unknown columns are ignored, quaternions are w-first and must
// be unit (|norm - 1| <= 1e-3). Every error names the file, the line and the field.

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "calib/tracker/correction_table.hpp"
#include "calib/tracker/link_sample.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/io/json_file.hpp"
#include "clients/sim/tracker/tracker_sim.hpp"

namespace colocate::io {

// Reads the pose stored in columns <prefix>x_mm, <prefix>y_mm, <prefix>z_mm, <prefix>qw, ...,
// <prefix>qz of one row. Throws std::runtime_error / std::invalid_argument naming the line and
// the column(s).
Eigen::Isometry3d ReadPoseColumns(const CsvTable& table, std::size_t row,
                                  const std::string& prefix);

// LINK.csv. Throws naming file, line and field for a missing column, NaN, a non-unit quaternion,
// or an empty file.
std::vector<calib::LinkSample> ReadLinkSamples(const CsvTable& table);
std::vector<calib::LinkSample> ReadLinkSamplesFile(const std::string& path);
// Writes LINK.csv (atomically), with the simulator's `region` column.
void WriteLinkSamplesFile(const std::string& path,
                          const std::vector<sim::SimulatedLinkSample>& samples);

// RAW.csv: X_transmitter_receiver as reported, one per row.
std::vector<Eigen::Isometry3d> ReadTrackerPoses(const CsvTable& table);

// CORRECTED.csv (atomically).
struct CorrectedRow {
  Eigen::Isometry3d X;  // in the frame the command was asked for
  bool in_table;
};
void WriteCorrectedPosesFile(const std::string& path, const std::vector<CorrectedRow>& rows);

// Poses in JSON: PoseToJson / PoseFromJson from clients/io/json_file.hpp.

// TRACKER.json.
Json TrackerCalibrationToJson(const calib::TrackerCalibration& calibration,
                              const calib::TrackerCalibrationOptions& options);
// What `tracker correct` needs from TRACKER.json. Throws std::runtime_error naming the key for a
// malformed file (unknown key, wrong node count, non-finite value, ...).
struct LoadedTrackerCalibration {
  Eigen::Isometry3d X_phantom_transmitter = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_stylus_receiver = Eigen::Isometry3d::Identity();
  calib::CorrectionTable table;
};
LoadedTrackerCalibration TrackerCalibrationFromJson(const Json& json, const std::string& where);
LoadedTrackerCalibration ReadTrackerCalibrationFile(const std::string& path);

// TRUTH.json of the simulator.
Json TrackerTruthToJson(const sim::TrackerSimTruth& truth, const sim::TrackerSimOptions& options);

}  // namespace colocate::io
