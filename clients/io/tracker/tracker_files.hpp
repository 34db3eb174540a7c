#pragma once

// File formats of the tracker calibration (see calib/tracker/README.md for the full layout):
//   LINK.csv       stylus_x_mm,stylus_y_mm,stylus_z_mm,stylus_qw,stylus_qx,stylus_qy,stylus_qz
//                  (X_phantom_stylus) and tracker_x_mm,...,tracker_qz (X_transmitter_receiver as
//                  reported); the simulator adds a text column `region` (clients/sim/tracker).
//   RAW.csv        the tracker_* columns.
//   CORRECTED.csv  x_mm,y_mm,z_mm,qw,qx,qy,qz,in_table,predicted_error_mm.
//   TRACKER.json   registration (with standard deviations), near-source choice, the correction
//                  table and fit metrics.
// Columns are found by header name, unknown columns are ignored, quaternions are w-first and must
// be unit (|norm - 1| <= 1e-3). Every error names the file, the line and the field.

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "calib/tracker/link_sample.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/io/json_file.hpp"
#include "idl/estimates/tracker_estimates.hpp"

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

// LINK.csv in raw form: psi1_rad..psi6_rad (the PHANToM's joint readings as the device reports
// them) with the tracker_* columns (the receiver as the tracker reports it, transmitter frame).
// The server computes X_phantom_stylus from the active PHANToM result. Throws naming file, line
// and field for a missing column, a non-finite reading or a non-unit quaternion.
struct RawLinkReading {
  std::array<double, 6> psi_rad{};
  Eigen::Isometry3d X_transmitter_receiver_measured = Eigen::Isometry3d::Identity();
};
// Whether all of <prefix>psi1_rad..<prefix>psi6_rad are present.
bool HasJointColumns(const CsvTable& table, const std::string& prefix = "");
// <prefix>psi1_rad..<prefix>psi6_rad of one row (finite, else an error naming the line and
// column).
std::array<double, 6> ReadJointColumns(const CsvTable& table, std::size_t row,
                                       const std::string& prefix = "");
// Whether all seven columns <prefix>x_mm..<prefix>qz are present.
bool HasPoseColumns(const CsvTable& table, const std::string& prefix);
// The names of those seven columns, and of <prefix>psi1_rad..<prefix>psi6_rad, in that order
// (for writers and for checking rows).
std::vector<std::string> PoseColumnNames(const std::string& prefix);
std::vector<std::string> JointColumnNames(const std::string& prefix = "");
std::vector<RawLinkReading> ReadRawLinkSamples(const CsvTable& table);

// RAW.csv: X_transmitter_receiver as reported, one per row.
std::vector<Eigen::Isometry3d> ReadTrackerPoses(const CsvTable& table);

// CORRECTED.csv (atomically).
struct CorrectedRow {
  Eigen::Isometry3d X;  // in the frame the command was asked for
  bool in_table;
  double predicted_error_mm;  // NaN: not predicted (written as an empty cell)
};
void WriteCorrectedPosesFile(const std::string& path, const std::vector<CorrectedRow>& rows);

// Poses in JSON: PoseToJson / PoseFromJson from clients/io/json_file.hpp.

// TRACKER.json (its form: idl/estimates/tracker_estimates.hpp). Errors name the file and key.
estimates::LoadedTrackerCalibration ReadTrackerCalibrationFile(const std::string& path);

}  // namespace colocate::io
