#pragma once

// Applying a distortion correction table to a tracker reading. Header-only and allocation-free:
// one call per receiver per tracker sample. The table itself (and how it is built) is in
// correction_table.hpp; this file only needs the packed arrays it exposes.

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <limits>

#include "calib/tracker/correction_grid.hpp"
#include "calib/tracker/range_error.hpp"

namespace colocate::calib {

// One node of the packed table, in single precision (the tracker's own noise is ~0.8 mm, so
// float's ~1e-5 mm resolution is ample) and padded to 32 bytes so that a node never straddles a
// cache line: the position correction (mm) and the orientation correction as a rotation vector
// (rad), both in transmitter coordinates, and the predicted position error of a reading
// corrected at that node (mm).
struct alignas(32) PackedNode {
  float dp_mm[3];
  float rotation_vector_rad[3];
  float predicted_error_mm;
  float unused;
};

// A corrected receiver pose in the transmitter frame.
// - in_table: the reading lies inside the sampled regions or within the table's margin of them
//   (continuous tables), or in a usable cell (legacy tables).
// - predicted_error_mm: the predicted position error (RMS, mm) of the corrected reading,
//   interpolated like the correction; outside the grid TableTrust::FarErrorAt the reading (the
//   uncorrected error level there); NaN for legacy tables, which do not predict it.
// Outside the grid (and, for legacy tables, outside usable cells) the pose is the reading
// unchanged.
struct CorrectedPose {
  Eigen::Vector3d p_transmitter_receiver;
  Eigen::Quaterniond q_transmitter_receiver;
  bool in_table;
  double predicted_error_mm;
};

// How a table is evaluated away from its samples (see CorrectionTable).
struct TableTrust {
  // true (every table FitCorrectionTable makes): the correction is interpolated everywhere in
  // the grid (it fades to zero at the grid's edge, so it is continuous everywhere) and in_table
  // means "within margin_mm of a region box". false: a table of the earlier form, whose cells
  // are usable only when all eight nodes are supported; elsewhere readings pass through.
  bool continuous = true;
  // How far beyond the region boxes readings count as in_table (mm, >= 0).
  double margin_mm = 0.0;
  // The predicted error of a reading outside the grid (mm, >= 0) when the table holds no range
  // model: the uncorrected error level (FitCorrectionTable: the largest on the grid's edge).
  // A single figure for every reading beyond the table; kept for tables stored before the range
  // model was (and as a summary figure).
  double far_error_mm = 0.0;
  // How the uncorrected error grows with the range from the transmitter (range_error.hpp), and
  // the level it never falls below (the samples' RMS correction, mm, >= 0). When
  // range_error.Valid() a reading outside the grid is predicted max(range_floor_mm, R(r)) at its
  // own position: continuous with the grid's edge nodes, which predict the same level there.
  // Invalid (at_1m_mm 0, a table stored without it): far_error_mm everywhere outside, as before.
  RangeErrorModel range_error;
  double range_floor_mm = 0.0;

  // The predicted error (mm) of an uncorrected reading at p_transmitter outside the grid.
  double FarErrorAt(const Eigen::Vector3d& p_transmitter) const noexcept {
    if (!range_error.Valid()) return far_error_mm;
    const double r = range_error.At(p_transmitter);
    return r > range_floor_mm ? r : range_floor_mm;
  }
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
                      const std::uint8_t* cell_usable, const Box3* regions,
                      std::size_t region_count, const TableTrust& trust) noexcept
      : locator_(grid),
        nodes_(nodes),
        cell_usable_(cell_usable),
        regions_(regions),
        region_count_(region_count),
        trust_(trust) {}

  // The interpolated correction at p_transmitter (mm): dp_mm and rotation_vector_rad, and (when
  // predicted_error_mm is not null) the predicted error. Returns false (outputs untouched)
  // outside the grid or, for legacy tables, in a cell that is not usable.
  bool Interpolate(const double p_transmitter[3], double dp_mm[3], double rotation_vector_rad[3],
                   double* predicted_error_mm = nullptr) const noexcept {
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
    if (predicted_error_mm != nullptr) {
      *predicted_error_mm =
          s.weight[0] * n0.predicted_error_mm + s.weight[1] * n1.predicted_error_mm +
          s.weight[2] * n2.predicted_error_mm + s.weight[3] * n3.predicted_error_mm;
    }
    return true;
  }

  // Whether p_transmitter lies within the margin of a region box (continuous tables only).
  bool NearRegion(const Eigen::Vector3d& p_transmitter) const noexcept {
    const double margin2 = trust_.margin_mm * trust_.margin_mm;
    for (std::size_t r = 0; r < region_count_; ++r) {
      const Eigen::Vector3d outside = (regions_[r].min_mm - p_transmitter)
                                          .cwiseMax(p_transmitter - regions_[r].max_mm)
                                          .cwiseMax(0.0);
      if (outside.squaredNorm() <= margin2) return true;
    }
    return false;
  }

  // Corrects a reading: p = p_measured + dp, R = exp(w) * R_measured (the orientation
  // correction acts on the rotation group, left-multiplied in transmitter coordinates).
  CorrectedPose Correct(const Eigen::Vector3d& p_transmitter_measured,
                        const Eigen::Quaterniond& q_transmitter_measured) const noexcept {
    constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
    double dp[3], w[3], error = kUnknown;
    if (!Interpolate(p_transmitter_measured.data(), dp, w, &error)) {
      return {p_transmitter_measured, q_transmitter_measured, false,
              trust_.continuous ? trust_.FarErrorAt(p_transmitter_measured) : kUnknown};
    }
    const bool in_table = !trust_.continuous || NearRegion(p_transmitter_measured);
    return {p_transmitter_measured + Eigen::Vector3d(dp[0], dp[1], dp[2]),
            QuaternionFromRotationVector(w[0], w[1], w[2]) * q_transmitter_measured, in_table,
            trust_.continuous ? error : kUnknown};
  }

  const TableTrust& trust() const noexcept { return trust_; }

 private:
  GridLocator locator_;
  const PackedNode* nodes_;
  const std::uint8_t* cell_usable_;
  const Box3* regions_;
  std::size_t region_count_;
  TableTrust trust_;
};

}  // namespace colocate::calib
