#pragma once

// Applying a distortion correction table to a tracker reading. Header-only and allocation-free:
// one call per receiver per tracker sample. The table itself (and how it is built) is in
// correction_table.hpp; this file only needs the packed arrays it exposes.

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>

#include "calib/tracker/correction_grid.hpp"

namespace colocate::calib {

// One node of the packed table, in single precision (the tracker's own noise is ~0.8 mm, so
// float's ~1e-5 mm resolution is ample) and padded to 32 bytes so that a node never straddles a
// cache line: the position correction (mm) and the orientation correction as a rotation vector
// (rad), both in transmitter coordinates.
struct alignas(32) PackedNode {
  float dp_mm[3];
  float rotation_vector_rad[3];
  float unused[2];
};

// A corrected receiver pose in the transmitter frame. in_table is false when the reading lies
// outside the table or in a cell without full support: then the pose is the reading unchanged
// (the documented pass-through policy).
struct CorrectedPose {
  Eigen::Vector3d p_transmitter_receiver;
  Eigen::Quaterniond q_transmitter_receiver;
  bool in_table;
};

// The unit quaternion of exp(rotation vector w). A short series for the small angles a
// correction table holds (|w| < 0.2 rad, error below 2e-9), the exact formula beyond.
inline Eigen::Quaterniond QuaternionFromRotationVector(double wx, double wy, double wz) noexcept {
  const double t2 = wx * wx + wy * wy + wz * wz;
  double c, s;  // cos(theta/2) and sin(theta/2)/theta
  if (t2 < 0.04) {
    c = 1.0 - t2 * (1.0 / 8.0) + t2 * t2 * (1.0 / 384.0);
    s = 0.5 - t2 * (1.0 / 48.0) + t2 * t2 * (1.0 / 3840.0);
  } else {
    const double t = std::sqrt(t2);
    c = std::cos(0.5 * t);
    s = std::sin(0.5 * t) / t;
  }
  return Eigen::Quaterniond(c, s * wx, s * wy, s * wz);
}

// A non-owning view of a correction table for evaluation. Cheap to copy; valid while the
// CorrectionTable it came from is alive and unchanged.
class CorrectionTableView {
 public:
  CorrectionTableView(const GridGeometry& grid, const PackedNode* nodes,
                      const std::uint8_t* cell_usable) noexcept
      : locator_(grid), nodes_(nodes), cell_usable_(cell_usable) {}

  // The interpolated correction at p_transmitter (mm): dp_mm and rotation_vector_rad. Returns
  // false (outputs untouched) outside the grid or in a cell that is not usable.
  bool Interpolate(const double p_transmitter[3], double dp_mm[3],
                   double rotation_vector_rad[3]) const noexcept {
    TetraStencil s;
    if (!locator_.Locate(p_transmitter, &s) || cell_usable_[s.cell] == 0) return false;
    const PackedNode& n0 = nodes_[s.node[0]];
    const PackedNode& n1 = nodes_[s.node[1]];
    const PackedNode& n2 = nodes_[s.node[2]];
    const PackedNode& n3 = nodes_[s.node[3]];
    for (int a = 0; a < 3; ++a) {
      dp_mm[a] = s.weight[0] * n0.dp_mm[a] + s.weight[1] * n1.dp_mm[a] + s.weight[2] * n2.dp_mm[a] +
                 s.weight[3] * n3.dp_mm[a];
      rotation_vector_rad[a] =
          s.weight[0] * n0.rotation_vector_rad[a] + s.weight[1] * n1.rotation_vector_rad[a] +
          s.weight[2] * n2.rotation_vector_rad[a] + s.weight[3] * n3.rotation_vector_rad[a];
    }
    return true;
  }

  // Corrects a reading: p = p_measured + dp, R = exp(w) * R_measured (the orientation
  // correction acts on the rotation group, left-multiplied in transmitter coordinates).
  CorrectedPose Correct(const Eigen::Vector3d& p_transmitter_measured,
                        const Eigen::Quaterniond& q_transmitter_measured) const noexcept {
    double dp[3], w[3];
    if (!Interpolate(p_transmitter_measured.data(), dp, w)) {
      return {p_transmitter_measured, q_transmitter_measured, false};
    }
    return {p_transmitter_measured + Eigen::Vector3d(dp[0], dp[1], dp[2]),
            QuaternionFromRotationVector(w[0], w[1], w[2]) * q_transmitter_measured, true};
  }

 private:
  GridLocator locator_;
  const PackedNode* nodes_;
  const std::uint8_t* cell_usable_;
};

}  // namespace colocate::calib
