#include "clients/io/tracker/tracker_files.hpp"

#include <cmath>

#include <stdexcept>

#include "calib/geometry/rotation.hpp"

namespace colocate::io {
namespace {

const char* const kAxes[3] = {"x", "y", "z"};
const char* const kPsiColumns[6] = {"psi1_rad", "psi2_rad", "psi3_rad",
                                    "psi4_rad", "psi5_rad", "psi6_rad"};

}  // namespace

Eigen::Isometry3d ReadPoseColumns(const CsvTable& table, std::size_t row,
                                  const std::string& prefix) {
  Eigen::Vector3d p;
  for (int a = 0; a < 3; ++a) p[a] = table.Number(row, prefix + kAxes[a] + "_mm");
  const Eigen::Quaterniond q =
      calib::QuaternionFromWxyz(table.Number(row, prefix + "qw"), table.Number(row, prefix + "qx"),
                                table.Number(row, prefix + "qy"), table.Number(row, prefix + "qz"),
                                table.Where(row) + ", columns " + prefix + "qw.." + prefix + "qz");
  return calib::MakePose(p, q);
}

std::vector<calib::LinkSample> ReadLinkSamples(const CsvTable& table) {
  table.RequireColumns({"stylus_x_mm", "stylus_y_mm", "stylus_z_mm", "stylus_qw", "stylus_qx",
                        "stylus_qy", "stylus_qz", "tracker_x_mm", "tracker_y_mm", "tracker_z_mm",
                        "tracker_qw", "tracker_qx", "tracker_qy", "tracker_qz"});
  if (table.row_count() == 0) throw std::runtime_error(table.source() + ": no samples");
  std::vector<calib::LinkSample> samples(table.row_count());
  for (std::size_t r = 0; r < table.row_count(); ++r) {
    samples[r].X_phantom_stylus = ReadPoseColumns(table, r, "stylus_");
    samples[r].X_transmitter_receiver_measured = ReadPoseColumns(table, r, "tracker_");
  }
  return samples;
}

std::vector<calib::LinkSample> ReadLinkSamplesFile(const std::string& path) {
  return ReadLinkSamples(CsvTable::ReadFile(path));
}

bool HasJointColumns(const CsvTable& table, const std::string& prefix) {
  for (const char* c : kPsiColumns) {
    if (!table.HasColumn(prefix + c)) return false;
  }
  return true;
}

std::array<double, 6> ReadJointColumns(const CsvTable& table, std::size_t row,
                                       const std::string& prefix) {
  std::array<double, 6> psi_rad{};
  for (std::size_t j = 0; j < 6; ++j) psi_rad[j] = table.Number(row, prefix + kPsiColumns[j]);
  return psi_rad;
}

std::vector<std::string> PoseColumnNames(const std::string& prefix) {
  std::vector<std::string> names;
  for (const char* suffix : {"x_mm", "y_mm", "z_mm", "qw", "qx", "qy", "qz"}) {
    names.push_back(prefix + suffix);
  }
  return names;
}

std::vector<std::string> JointColumnNames(const std::string& prefix) {
  std::vector<std::string> names;
  for (const char* c : kPsiColumns) names.push_back(prefix + c);
  return names;
}

bool HasPoseColumns(const CsvTable& table, const std::string& prefix) {
  for (const std::string& name : PoseColumnNames(prefix)) {
    if (!table.HasColumn(name)) return false;
  }
  return true;
}

std::vector<RawLinkReading> ReadRawLinkSamples(const CsvTable& table) {
  table.RequireColumns({"psi1_rad", "psi2_rad", "psi3_rad", "psi4_rad", "psi5_rad", "psi6_rad",
                        "tracker_x_mm", "tracker_y_mm", "tracker_z_mm", "tracker_qw", "tracker_qx",
                        "tracker_qy", "tracker_qz"});
  if (table.row_count() == 0) throw std::runtime_error(table.source() + ": no samples");
  std::vector<RawLinkReading> out(table.row_count());
  for (std::size_t r = 0; r < table.row_count(); ++r) {
    out[r].psi_rad = ReadJointColumns(table, r);
    out[r].X_transmitter_receiver_measured = ReadPoseColumns(table, r, "tracker_");
  }
  return out;
}

std::vector<Eigen::Isometry3d> ReadTrackerPoses(const CsvTable& table) {
  table.RequireColumns({"tracker_x_mm", "tracker_y_mm", "tracker_z_mm", "tracker_qw", "tracker_qx",
                        "tracker_qy", "tracker_qz"});
  std::vector<Eigen::Isometry3d> poses;
  poses.reserve(table.row_count());
  for (std::size_t r = 0; r < table.row_count(); ++r) {
    poses.push_back(ReadPoseColumns(table, r, "tracker_"));
  }
  return poses;
}

void WriteCorrectedPosesFile(const std::string& path, const std::vector<CorrectedRow>& rows) {
  CsvWriter writer(
      {"x_mm", "y_mm", "z_mm", "qw", "qx", "qy", "qz", "in_table", "predicted_error_mm"});
  for (const CorrectedRow& row : rows) {
    const Eigen::Quaterniond q(row.X.linear());
    const Eigen::Vector3d& p = row.X.translation();
    std::vector<std::string> cells;
    for (const double v : {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z()}) {
      cells.push_back(FormatNumber(v));
    }
    cells.push_back(row.in_table ? "1" : "0");
    // Empty when the table predicts no error (a table of the earlier form).
    cells.push_back(std::isfinite(row.predicted_error_mm) ? FormatNumber(row.predicted_error_mm)
                                                          : std::string());
    writer.AddTextRow(cells);
  }
  writer.WriteFile(path);
}

estimates::LoadedTrackerCalibration ReadTrackerCalibrationFile(const std::string& path) {
  return estimates::TrackerCalibrationFromJson(ReadJsonFile(path), path);
}

}  // namespace colocate::io
