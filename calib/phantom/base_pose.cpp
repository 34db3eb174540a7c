#include "calib/phantom/base_pose.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace colocate::calib {

Eigen::Isometry3d BaseRowPose(const DhhRow& row0) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.rotate(Eigen::AngleAxisd(row0.gamma_rad, Eigen::Vector3d::UnitZ()));
  X.translate(Eigen::Vector3d(0.0, 0.0, row0.d_mm));
  X.translate(Eigen::Vector3d(row0.a_mm, 0.0, 0.0));
  X.rotate(Eigen::AngleAxisd(row0.alpha_rad, Eigen::Vector3d::UnitX()));
  X.rotate(Eigen::AngleAxisd(row0.beta_rad, Eigen::Vector3d::UnitY()));
  return X;
}

BaseRowDecomposition DecomposeBasePose(const Eigen::Isometry3d& X_grid1_base, double min_tilt_rad) {
  const Eigen::Vector3d z_grid = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d z_base = X_grid1_base.linear().col(2);
  const Eigen::Vector3d o_base = X_grid1_base.translation();
  const Eigen::Vector3d normal = z_grid.cross(z_base);  // common normal direction = x of row 0
  const double tilt = std::atan2(normal.norm(), z_grid.dot(z_base));
  if (tilt < min_tilt_rad || tilt > M_PI - min_tilt_rad) {
    throw std::invalid_argument(
        "base z axis is " + std::to_string(tilt * 180.0 / M_PI) +
        " deg from the grid normal: joint axis 1 (anti)parallel to the grid normal makes d0/d1 "
        "and gamma0/gamma1 indistinguishable in the table's row 0");
  }
  const Eigen::Vector3d x = normal.normalized();
  BaseRowDecomposition out;
  out.row0.gamma_rad = std::atan2(x.y(), x.x());
  out.row0.alpha_rad = tilt;  // rotation from z_grid to z_base about x
  // Closest points of the grid z axis {s z_grid} and joint axis 1 {o_base + t z_base}: the foot on
  // the grid axis is at height d0, and the one on joint axis 1 is the origin of frame 0.
  // Solve s z_grid + a0 x = o_base + t z_base; x is orthogonal to both axes.
  out.row0.a_mm = x.dot(o_base);
  const Eigen::Vector3d rest = o_base - out.row0.a_mm * x;  // = s z_grid - t z_base
  const double c = z_grid.dot(z_base);
  const double s_grid = z_grid.dot(rest), s_base = z_base.dot(rest);
  // rest = s z - t zb  =>  [1 -c; c -1] [s; t] = [s_grid; s_base]
  const double det = -1.0 + c * c;
  const double s = (-s_grid + c * s_base) / det;
  const double t = (s_base - c * s_grid) / det;
  out.row0.d_mm = s;
  out.row0.beta_rad = 0.0;
  // Frame 0 origin is o_base + t z_base; the base origin lies -t further along z_base.
  out.d_shift_mm = -t;
  const Eigen::Isometry3d X_row0 = BaseRowPose(out.row0);
  const Eigen::Vector3d x_base_in_row0 = X_row0.linear().transpose() * X_grid1_base.linear().col(0);
  out.gamma_shift_rad = std::atan2(x_base_in_row0.y(), x_base_in_row0.x());
  return out;
}

}  // namespace colocate::calib
