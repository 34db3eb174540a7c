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

// Sines and cosines of a table's angles: they do not change from sample to sample, so a fit
// computes them once per evaluation point (see TableTrigCache) instead of once per sample.
struct TableTrig {
  std::array<double, kDhhRowCount> cos_gamma, sin_gamma, cos_alpha, sin_alpha, cos_beta, sin_beta;
};
TableTrig ComputeTableTrig(const DhhParameters& table);

// Sines and cosines of one sample's joint readings psi_1..psi_6 (constant during a fit).
struct JointTrig {
  std::array<double, kJointCount> cos, sin;
};
JointTrig ComputeJointTrig(const JointAngles& psi);

// TipPositionAndJacobian with the trigonometry precomputed: the row angle gamma_j + psi_j is
// formed by the angle-addition formulas. `trig` must be ComputeTableTrig(table).
Eigen::Vector3d TipPositionAndJacobian(const DhhParameters& table, const TableTrig& trig,
                                       const JointTrig& joints, TipJacobian* jacobian);

// Pose of frame `frame` (0..7) in the grid-1 frame, X_grid1_frame.
Eigen::Isometry3d FramePose(const DhhParameters& table, const JointAngles& psi, int frame);

// One row's rotation applied in place: R <- R * Rot_z(theta), etc. Written on columns, which
// is several times cheaper than general 3x3 products (this is the calibration's inner loop).
template <typename T>
void RotateAboutZ(Eigen::Matrix<T, 3, 3>& R, const T& c, const T& s) {
  const Eigen::Matrix<T, 3, 1> x = R.col(0);
  R.col(0) = c * x + s * R.col(1);
  R.col(1) = c * R.col(1) - s * x;
}
template <typename T>
void RotateAboutX(Eigen::Matrix<T, 3, 3>& R, const T& c, const T& s) {
  const Eigen::Matrix<T, 3, 1> y = R.col(1);
  R.col(1) = c * y + s * R.col(2);
  R.col(2) = c * R.col(2) - s * y;
}
template <typename T>
void RotateAboutY(Eigen::Matrix<T, 3, 3>& R, const T& c, const T& s) {
  const Eigen::Matrix<T, 3, 1> x = R.col(0);
  R.col(0) = c * x - s * R.col(2);
  R.col(2) = s * x + c * R.col(2);
}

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
    RotateAboutZ(R, cos(theta), sin(theta));
    o += R.col(2) * row[0] + R.col(0) * row[1];
    RotateAboutX(R, cos(row[2]), sin(row[2]));
    RotateAboutY(R, cos(row[3]), sin(row[3]));
  }
  return o;
}

}  // namespace colocate::calib
