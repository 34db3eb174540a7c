#pragma once

#include <Eigen/Core>
#include <vector>

#include "calib/phantom/forward_kinematics.hpp"

namespace colocate::calib {

// One measurement of the PHANToM grid calibration: the probe tip held on a known grid point.
// Invariant (checked by the calibration): grid >= 1, every value finite.
struct GridSample {
  // Which grid the point belongs to; grid 1 defines the reference frame P_-1.
  int grid = 1;
  // The grid point in its own grid's frame, mm.
  Eigen::Vector3d p_grid = Eigen::Vector3d::Zero();
  // Joint angles psi_1..psi_6 in rad, with psi_3 relative to link 2 (already converted from an
  // absolute reading, see ToTableJointAngles).
  JointAngles psi_rad{};
};

}  // namespace colocate::calib
