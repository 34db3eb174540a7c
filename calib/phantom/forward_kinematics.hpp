#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>

#include "calib/phantom/dhh_table.hpp"

namespace colocate::calib {

// Joint readings psi_1..psi_6 in radians, psi_3 relative to link 2 (see Joint3Convention).
using JointAngles = std::array<double, kJointCount>;

// Jacobian of the probe tip position (mm) with respect to every table entry (mm or rad).
using TipJacobian = Eigen::Matrix<double, 3, kDhhParameterCount>;

// Probe tip p_grid1: the origin of frame 7 in the grid-1 frame P_-1.
Eigen::Vector3d TipPosition(const DhhParameters& table, const JointAngles& psi);

// Tip position and its analytic Jacobian d p_grid1 / d table (3 x 40), in one pass over the
// chain. Each column is the instantaneous motion of the tip for a unit change of that entry:
// an elementary rotation about axis u through point o moves the tip by u x (p - o), an
// elementary translation along u by u.
Eigen::Vector3d TipPositionAndJacobian(const DhhParameters& table, const JointAngles& psi,
                                       TipJacobian* jacobian);

// Pose of frame `frame` (0..7) in the grid-1 frame, X_grid1_frame.
Eigen::Isometry3d FramePose(const DhhParameters& table, const JointAngles& psi, int frame);

// Generic-scalar tip position for automatic differentiation (the benchmark's baseline and the
// test oracle). `table` points at kDhhParameterCount scalars.
template <typename T>
Eigen::Matrix<T, 3, 1> TipPositionT(const T* table, const JointAngles& psi) {
  using std::cos;
  using std::sin;
  Eigen::Matrix<T, 3, 3> R = Eigen::Matrix<T, 3, 3>::Identity();
  Eigen::Matrix<T, 3, 1> o = Eigen::Matrix<T, 3, 1>::Zero();
  for (int j = 0; j < kDhhRowCount; ++j) {
    const T* row = table + j * kDhhEntriesPerRow;
    const T theta = row[4] + T(j >= 1 && j <= kJointCount ? psi[j - 1] : 0.0);
    Eigen::Matrix<T, 3, 3> Rz, Rx, Ry;
    Rz << cos(theta), -sin(theta), T(0), sin(theta), cos(theta), T(0), T(0), T(0), T(1);
    Rx << T(1), T(0), T(0), T(0), cos(row[2]), -sin(row[2]), T(0), sin(row[2]), cos(row[2]);
    Ry << cos(row[3]), T(0), sin(row[3]), T(0), T(1), T(0), -sin(row[3]), T(0), cos(row[3]);
    const Eigen::Matrix<T, 3, 3> R1 = R * Rz;
    o += R1.col(2) * row[0] + R1.col(0) * row[1];
    R = R1 * Rx * Ry;
  }
  return o;
}

}  // namespace colocate::calib
