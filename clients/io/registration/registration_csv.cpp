#include "clients/io/registration/registration_csv.hpp"

#include <stdexcept>

#include "calib/geometry/rotation.hpp"

namespace colocate::io {
namespace {

const char* const kMatrixColumns[9] = {"R00", "R01", "R02", "R10", "R11",
                                       "R12", "R20", "R21", "R22"};
const char* const kQuaternionColumns[4] = {"qw", "qx", "qy", "qz"};

std::string MissingOf(const CsvTable& table, const char* const* names, int count) {
  std::string missing;
  for (int i = 0; i < count; ++i) {
    if (!table.HasColumn(names[i]))
      missing += (missing.empty() ? "" : ", ") + std::string(names[i]);
  }
  return missing;
}

std::vector<std::string> PoseHeader(RotationForm form) {
  std::vector<std::string> header;
  if (form == RotationForm::kMatrix) {
    for (const char* c : kMatrixColumns) header.emplace_back(c);
  } else {
    for (const char* c : kQuaternionColumns) header.emplace_back(c);
  }
  for (const char* c : {"px_mm", "py_mm", "pz_mm"}) header.emplace_back(c);
  return header;
}

std::vector<double> PoseCells(const Eigen::Isometry3d& X, RotationForm form) {
  std::vector<double> cells;
  if (form == RotationForm::kMatrix) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) cells.push_back(X.linear()(r, c));
    }
  } else {
    Eigen::Quaterniond q(X.linear());
    if (q.w() < 0.0) q.coeffs() = -q.coeffs();
    cells.insert(cells.end(), {q.w(), q.x(), q.y(), q.z()});
  }
  const Eigen::Vector3d p = X.translation();
  cells.insert(cells.end(), {p.x(), p.y(), p.z()});
  return cells;
}

void Append(std::vector<double>& cells, const Eigen::Vector3d& v) {
  cells.insert(cells.end(), {v.x(), v.y(), v.z()});
}

}  // namespace

RotationForm DetectRotationForm(const CsvTable& table) {
  const std::string missing_matrix = MissingOf(table, kMatrixColumns, 9);
  const std::string missing_quaternion = MissingOf(table, kQuaternionColumns, 4);
  bool any_matrix = false;
  for (const char* c : kMatrixColumns) any_matrix = any_matrix || table.HasColumn(c);
  const bool all_matrix = missing_matrix.empty();
  const bool all_quaternion = missing_quaternion.empty();
  if (all_matrix && all_quaternion) {
    throw std::runtime_error(table.source() +
                             ": has both rotation forms (R00..R22 and qw,qx,qy,qz); give one");
  }
  if (all_matrix) return RotationForm::kMatrix;
  if (all_quaternion) return RotationForm::kQuaternion;
  if (any_matrix) {
    throw std::runtime_error(table.source() + ": incomplete rotation matrix, missing column(s) " +
                             missing_matrix);
  }
  throw std::runtime_error(table.source() +
                           ": no rotation: expected columns R00,R01,R02,R10,R11,R12,R20,R21,R22 "
                           "or qw,qx,qy,qz (missing " +
                           missing_quaternion + ")");
}

Eigen::Isometry3d PoseAt(const CsvTable& table, std::size_t row, RotationForm form) {
  const std::string where = table.Where(row);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  try {
    if (form == RotationForm::kMatrix) {
      Eigen::Matrix3d R;
      for (int k = 0; k < 9; ++k) R(k / 3, k % 3) = table.Number(row, kMatrixColumns[k]);
      X.linear() = calib::ValidatedRotation(R, where + ", columns R00..R22");
    } else {
      X.linear() = calib::QuaternionFromWxyz(table.Number(row, "qw"), table.Number(row, "qx"),
                                             table.Number(row, "qy"), table.Number(row, "qz"),
                                             where + ", columns qw,qx,qy,qz")
                       .toRotationMatrix();
    }
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  X.translation() = PointAt(table, row, "p");
  return X;
}

Eigen::Vector3d PointAt(const CsvTable& table, std::size_t row, const std::string& prefix) {
  return {table.Number(row, prefix + "x_mm"), table.Number(row, prefix + "y_mm"),
          table.Number(row, prefix + "z_mm")};
}

std::vector<Eigen::Isometry3d> ReadPoses(const CsvTable& table) {
  const RotationForm form = DetectRotationForm(table);
  table.RequireColumns({"px_mm", "py_mm", "pz_mm"});
  std::vector<Eigen::Isometry3d> poses;
  for (std::size_t row = 0; row < table.row_count(); ++row)
    poses.push_back(PoseAt(table, row, form));
  return poses;
}

std::vector<Eigen::Isometry3d> ReadPosesFile(const std::string& path) {
  return ReadPoses(CsvTable::ReadFile(path));
}

void WritePosesFile(const std::string& path, const std::vector<Eigen::Isometry3d>& poses,
                    RotationForm form) {
  CsvWriter writer(PoseHeader(form));
  for (const auto& X : poses) writer.AddRow(PoseCells(X, form));
  writer.WriteFile(path);
}

std::vector<calib::EyeAlignment> ReadAlignments(const CsvTable& table) {
  const RotationForm form = DetectRotationForm(table);
  table.RequireColumns(
      {"px_mm", "py_mm", "pz_mm", "mx_mm", "my_mm", "mz_mm", "qx_mm", "qy_mm", "qz_mm"});
  std::vector<calib::EyeAlignment> alignments;
  for (std::size_t row = 0; row < table.row_count(); ++row) {
    calib::EyeAlignment a;
    a.X_world_receiver = PoseAt(table, row, form);
    a.p_world_marker = PointAt(table, row, "m");
    a.p_world_tip = PointAt(table, row, "q");
    alignments.push_back(a);
  }
  return alignments;
}

std::vector<calib::EyeAlignment> ReadAlignmentsFile(const std::string& path) {
  return ReadAlignments(CsvTable::ReadFile(path));
}

void WriteAlignmentsFile(const std::string& path,
                         const std::vector<calib::EyeAlignment>& alignments, RotationForm form) {
  std::vector<std::string> header = PoseHeader(form);
  for (const char* c : {"mx_mm", "my_mm", "mz_mm", "qx_mm", "qy_mm", "qz_mm"})
    header.emplace_back(c);
  CsvWriter writer(header);
  for (const auto& a : alignments) {
    std::vector<double> cells = PoseCells(a.X_world_receiver, form);
    Append(cells, a.p_world_marker);
    Append(cells, a.p_world_tip);
    writer.AddRow(cells);
  }
  writer.WriteFile(path);
}

std::vector<calib::HotspotTouch> ReadTouches(const CsvTable& table) {
  const RotationForm form = DetectRotationForm(table);
  table.RequireColumns({"px_mm", "py_mm", "pz_mm", "tx_mm", "ty_mm", "tz_mm"});
  std::vector<calib::HotspotTouch> touches;
  for (std::size_t row = 0; row < table.row_count(); ++row) {
    calib::HotspotTouch t;
    t.X_tracker_receiver = PoseAt(table, row, form);
    t.p_tracker_target = PointAt(table, row, "t");
    touches.push_back(t);
  }
  return touches;
}

std::vector<calib::HotspotTouch> ReadTouchesFile(const std::string& path) {
  return ReadTouches(CsvTable::ReadFile(path));
}

void WriteTouchesFile(const std::string& path, const std::vector<calib::HotspotTouch>& touches) {
  std::vector<std::string> header = PoseHeader(RotationForm::kQuaternion);
  for (const char* c : {"tx_mm", "ty_mm", "tz_mm"}) header.emplace_back(c);
  CsvWriter writer(header);
  for (const auto& t : touches) {
    std::vector<double> cells = PoseCells(t.X_tracker_receiver, RotationForm::kQuaternion);
    Append(cells, t.p_tracker_target);
    writer.AddRow(cells);
  }
  writer.WriteFile(path);
}

Eigen::Vector2d ScreenPositionAt(const CsvTable& table, std::size_t row, double width_mm,
                                 double height_mm) {
  const bool has_corner = table.HasColumn("corner");
  const bool has_screen = table.HasColumn("sx_mm") && table.HasColumn("sy_mm");
  if (!has_corner && !has_screen) {
    throw std::runtime_error(table.source() +
                             ": needs a 'corner' column or 'sx_mm' and 'sy_mm' columns to say "
                             "where each touched point is on the screen");
  }
  const std::string corner = has_corner ? table.Text(row, "corner") : std::string();
  if (!corner.empty()) {
    try {
      return calib::ScreenCornerPosition(calib::ParseScreenCorner(corner), width_mm, height_mm);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(table.Where(row) + ", column 'corner': " + e.what());
    }
  }
  if (has_screen) return Eigen::Vector2d(table.Number(row, "sx_mm"), table.Number(row, "sy_mm"));
  throw std::runtime_error(table.Where(row) +
                           ", column 'corner': empty, and there are no sx_mm,sy_mm columns");
}

std::vector<calib::ScreenTouch> ReadCorners(const CsvTable& table, double width_mm,
                                            double height_mm) {
  table.RequireColumns({"px_mm", "py_mm", "pz_mm"});
  std::vector<calib::ScreenTouch> touches;
  for (std::size_t row = 0; row < table.row_count(); ++row) {
    calib::ScreenTouch t;
    t.p_phantom = PointAt(table, row, "p");
    t.p_screen_mm = ScreenPositionAt(table, row, width_mm, height_mm);
    touches.push_back(t);
  }
  return touches;
}

std::vector<calib::ScreenTouch> ReadCornersFile(const std::string& path, double width_mm,
                                                double height_mm) {
  return ReadCorners(CsvTable::ReadFile(path), width_mm, height_mm);
}

void WriteCornersFile(const std::string& path, const std::vector<std::string>& labels,
                      const std::vector<calib::ScreenTouch>& touches) {
  if (labels.size() != touches.size()) {
    throw std::invalid_argument("WriteCornersFile: labels and touches differ in number");
  }
  CsvWriter writer({"corner", "sx_mm", "sy_mm", "px_mm", "py_mm", "pz_mm"});
  for (std::size_t i = 0; i < touches.size(); ++i) {
    const bool is_corner = labels[i].find('_') != std::string::npos;
    const auto& t = touches[i];
    writer.AddTextRow({is_corner ? labels[i] : "", FormatNumber(t.p_screen_mm.x()),
                       FormatNumber(t.p_screen_mm.y()), FormatNumber(t.p_phantom.x()),
                       FormatNumber(t.p_phantom.y()), FormatNumber(t.p_phantom.z())});
  }
  writer.WriteFile(path);
}

std::vector<calib::GridCorrespondence> ReadGrid(const CsvTable& table) {
  table.RequireColumns({"mx_mm", "my_mm", "ix_mm", "iy_mm"});
  std::vector<calib::GridCorrespondence> grid;
  for (std::size_t row = 0; row < table.row_count(); ++row) {
    calib::GridCorrespondence g;
    g.measured_mm = Eigen::Vector2d(table.Number(row, "mx_mm"), table.Number(row, "my_mm"));
    g.ideal_mm = Eigen::Vector2d(table.Number(row, "ix_mm"), table.Number(row, "iy_mm"));
    grid.push_back(g);
  }
  return grid;
}

std::vector<calib::GridCorrespondence> ReadGridFile(const std::string& path) {
  return ReadGrid(CsvTable::ReadFile(path));
}

void WriteGridFile(const std::string& path, const std::vector<calib::GridCorrespondence>& grid) {
  CsvWriter writer({"mx_mm", "my_mm", "ix_mm", "iy_mm"});
  for (const auto& g : grid) {
    writer.AddRow({g.measured_mm.x(), g.measured_mm.y(), g.ideal_mm.x(), g.ideal_mm.y()});
  }
  writer.WriteFile(path);
}

}  // namespace colocate::io
