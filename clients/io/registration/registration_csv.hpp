#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "calib/registration/eye_calibration.hpp"
#include "calib/registration/projector_linearization.hpp"
#include "calib/registration/screen_registration.hpp"
#include "calib/registration/touch_hotspot.hpp"
#include "clients/io/csv_table.hpp"

// CSV measurement files of hotspot, view and screen calibration. Columns are found by header
// name; unknown columns are ignored. Every error names the file, the line and the column.
namespace colocate::io {

// How a rotation is written in a pose row: the matrix R00,R01,R02,R10,...,R22 (row-major) or
// the unit quaternion qw,qx,qy,qz (w first).
enum class RotationForm { kMatrix, kQuaternion };

// The rotation form a table uses. Throws std::runtime_error when it has both forms' columns,
// neither, or only some of the matrix or quaternion columns (the missing ones are listed).
RotationForm DetectRotationForm(const CsvTable& table);
// The pose in a row: rotation (either form, validated: unit quaternion, orthonormal matrix) and
// position px_mm,py_mm,pz_mm. Errors name the row's line.
Eigen::Isometry3d PoseAt(const CsvTable& table, std::size_t row, RotationForm form);
// A point from columns <prefix>x_mm, <prefix>y_mm, <prefix>z_mm.
Eigen::Vector3d PointAt(const CsvTable& table, std::size_t row, const std::string& prefix);

// POSES.csv: one receiver pose per row.
std::vector<Eigen::Isometry3d> ReadPoses(const CsvTable& table);
std::vector<Eigen::Isometry3d> ReadPosesFile(const std::string& path);
void WritePosesFile(const std::string& path, const std::vector<Eigen::Isometry3d>& poses,
                    RotationForm form = RotationForm::kQuaternion);

// ALIGN.csv: head receiver pose, marker mx_mm,my_mm,mz_mm, aligned tool tip qx_mm,qy_mm,qz_mm.
std::vector<calib::EyeAlignment> ReadAlignments(const CsvTable& table);
std::vector<calib::EyeAlignment> ReadAlignmentsFile(const std::string& path);
void WriteAlignmentsFile(const std::string& path,
                         const std::vector<calib::EyeAlignment>& alignments,
                         RotationForm form = RotationForm::kQuaternion);

// TOUCHES.csv: receiver pose and the precisely known touched point tx_mm,ty_mm,tz_mm.
std::vector<calib::HotspotTouch> ReadTouches(const CsvTable& table);
std::vector<calib::HotspotTouch> ReadTouchesFile(const std::string& path);
void WriteTouchesFile(const std::string& path, const std::vector<calib::HotspotTouch>& touches);

// CORNERS.csv: the touched point px_mm,py_mm,pz_mm (PHANToM base frame) and where it is on the
// screen: a `corner` column (lower_left, lower_right, upper_right, upper_left; positions from
// the width and height) and/or sx_mm,sy_mm (screen frame, used where `corner` is empty or absent).
std::vector<calib::ScreenTouch> ReadCorners(const CsvTable& table, double width_mm,
                                            double height_mm);
// Where row `row` of a CORNERS.csv is on the screen: its `corner` (from the width and height) or
// sx_mm,sy_mm.
Eigen::Vector2d ScreenPositionAt(const CsvTable& table, std::size_t row, double width_mm,
                                 double height_mm);
std::vector<calib::ScreenTouch> ReadCornersFile(const std::string& path, double width_mm,
                                                double height_mm);
void WriteCornersFile(const std::string& path, const std::vector<std::string>& labels,
                      const std::vector<calib::ScreenTouch>& touches);

// GRID.csv: measured mx_mm,my_mm and ideal ix_mm,iy_mm grid intersections (screen frame).
std::vector<calib::GridCorrespondence> ReadGrid(const CsvTable& table);
std::vector<calib::GridCorrespondence> ReadGridFile(const std::string& path);
void WriteGridFile(const std::string& path, const std::vector<calib::GridCorrespondence>& grid);

}  // namespace colocate::io
