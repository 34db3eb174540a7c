#pragma once

#include <Eigen/Geometry>

#include "calib/phantom/dhh_table.hpp"

namespace colocate::calib {

// The PHANToM base as the table sees it: row 0 (with beta0 = 0) places the line of joint axis 1
// in the grid-1 frame; the rotation about that axis and the position along it are carried by
// row 1's gamma1 and d1. So a 6-dof pose X_grid1_base splits into row 0 plus two shifts:
//   X_grid1_base = T_0(d0, a0, alpha0, gamma0) * Rot_z(gamma_shift) * Trans_z(d_shift).
struct BaseRowDecomposition {
  DhhRow row0;
  double gamma_shift_rad = 0.0;  // to add to gamma1
  double d_shift_mm = 0.0;       // to add to d1
};

// Splits X_grid1_base as above. Throws std::invalid_argument when the base z axis is within
// `min_tilt_rad` of the grid's z axis (parallel or antiparallel): then d0 and d1 (and gamma0 and
// gamma1) describe the same motion and row 0 is not a valid chart. Default 1 deg.
BaseRowDecomposition DecomposeBasePose(const Eigen::Isometry3d& X_grid1_base,
                                       double min_tilt_rad = 0.0174533);

// The pose of frame 0 in the grid-1 frame given by row 0 alone.
Eigen::Isometry3d BaseRowPose(const DhhRow& row0);

}  // namespace colocate::calib
