#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace colocate::calib {

// Points grouped into cubic cells, so that a sum over all pairs of n points weighted by a smooth
// kernel of their distance, sum_ij k(|p_i - p_j|) f_i^T f_j, can be taken over pairs of cells
// instead: sum_cd k(|c_c - c_d|) F_c^T F_d with F_c the sum of f_i over cell c and c_c its
// points' centroid. That is exact when every point is its own cell (n <= max_cells), and
// beyond, costs max_cells^2 kernel evaluations whatever n: each f_i still counts in full (no
// point is dropped, so terms that cancel between points still cancel), only the kernel is
// taken at the centroids. Being a kernel matrix on points, the sum stays positive
// semi-definite, as a covariance must. Invariant: cell_of has one entry per point, each below
// centroid_mm.size(); cell_mm 0 exactly when each point is its own cell.
struct PointCells {
  std::vector<std::size_t> cell_of;
  std::vector<Eigen::Vector3d> centroid_mm;
  double cell_mm = 0.0;  // the cells' edge; 0: one cell per point (exact)
  bool Exact() const { return cell_mm == 0.0; }
};

// The first edge, from a quarter of extent / cbrt(max_cells) (the extent: the points' bounding
// box's largest side) grown in 25% steps, whose occupied cells number at most max_cells; so
// between about half and all of max_cells are occupied. max_cells < 1 is taken as 1. Throws
// std::invalid_argument naming the first non-finite point, or one more than 1e12 mm from the
// origin along an axis. A kernel of length L is then taken at most cell_mm * sqrt(3) from where
// each point is, and the points of one cell add before the kernel (so their terms may cancel where
// the exact sum would not): with cell_mm above L the sum is an approximation whose direction is
// not known (callers report cell_mm; the measured agreement is in
// Registration::near_distortion_cell_mm).
PointCells GroupIntoCells(const std::vector<Eigen::Vector3d>& p_mm, std::size_t max_cells);

}  // namespace colocate::calib
