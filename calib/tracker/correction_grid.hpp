#pragma once

// The regular grid of a distortion correction table and its point location by linear
// tetrahedral interpolation. Header-only and allocation-free: this is the code applications run
// at tracker rate for every receiver, and the fit uses the very same weights.

#include <Eigen/Core>
#include <array>
#include <cstddef>

namespace colocate::calib {

// An axis-aligned box in transmitter coordinates (mm). Invariant: min_mm <= max_mm per axis.
struct Box3 {
  Eigen::Vector3d min_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_mm = Eigen::Vector3d::Zero();
  bool Contains(const Eigen::Vector3d& p) const {
    return (p.array() >= min_mm.array()).all() && (p.array() <= max_mm.array()).all();
  }
};

// A regular grid of nodes in the transmitter frame. Node (i, j, k) sits at
// origin_mm + spacing_mm * (i, j, k); nodes are stored with i fastest, then j, then k.
// Cell (i, j, k) is the cube between nodes (i, j, k) and (i+1, j+1, k+1).
// Invariant: spacing_mm > 0 and every dims entry >= 2.
struct GridGeometry {
  Eigen::Vector3d origin_mm = Eigen::Vector3d::Zero();
  double spacing_mm = 1.0;
  std::array<int, 3> dims = {2, 2, 2};

  std::size_t NodeCount() const { return static_cast<std::size_t>(dims[0]) * dims[1] * dims[2]; }
  std::size_t CellCount() const {
    return static_cast<std::size_t>(dims[0] - 1) * (dims[1] - 1) * (dims[2] - 1);
  }
  std::size_t NodeIndex(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(dims[0]) * (j + static_cast<std::size_t>(dims[1]) * k);
  }
  std::size_t CellIndex(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(dims[0] - 1) * (j + static_cast<std::size_t>(dims[1] - 1) * k);
  }
  Eigen::Vector3d NodePosition(int i, int j, int k) const {
    return origin_mm + spacing_mm * Eigen::Vector3d(i, j, k);
  }
  // The far corner of the grid, origin_mm + spacing_mm * (dims - 1).
  Eigen::Vector3d MaxCorner() const { return NodePosition(dims[0] - 1, dims[1] - 1, dims[2] - 1); }
};

// The tetrahedron of the grid that holds a point: its cell, its four nodes and the barycentric
// weights of the point (non-negative, summing to 1).
struct TetraStencil {
  std::size_t cell = 0;
  std::array<std::size_t, 4> node = {0, 0, 0, 0};
  std::array<double, 4> weight = {1.0, 0.0, 0.0, 0.0};
};

// Precomputed constants for locating points in a grid quickly (no division, no allocation).
class GridLocator {
 public:
  GridLocator() { FillOffsets(); }
  explicit GridLocator(const GridGeometry& grid)
      : origin_{grid.origin_mm.x(), grid.origin_mm.y(), grid.origin_mm.z()},
        inv_spacing_(1.0 / grid.spacing_mm),
        upper_{grid.dims[0] - 1.0, grid.dims[1] - 1.0, grid.dims[2] - 1.0},
        last_cell_{grid.dims[0] - 2, grid.dims[1] - 2, grid.dims[2] - 2},
        node_stride_{1, static_cast<std::size_t>(grid.dims[0]),
                     static_cast<std::size_t>(grid.dims[0]) * grid.dims[1]},
        cell_stride_{1, static_cast<std::size_t>(grid.dims[0] - 1),
                     static_cast<std::size_t>(grid.dims[0] - 1) * (grid.dims[1] - 1)} {
    FillOffsets();
  }

  // Finds the tetrahedron holding p (transmitter coordinates, mm). Each cube is split into six
  // tetrahedra along its main diagonal (node 000 to node 111), the form of Kasson et al. used by
  // LittleCMS: the three fractional coordinates are sorted, f_a >= f_b >= f_c, and the point is
  // the barycentric combination of nodes 000, a, a+b and 111 with weights 1 - f_a, f_a - f_b,
  // f_b - f_c and f_c. Every cube uses the same diagonal direction, so neighbouring cubes share
  // their face triangulations and the interpolant is continuous everywhere in the grid.
  // Returns false (leaving *out untouched) when p is outside the grid or not finite.
  bool Locate(const double p[3], TetraStencil* out) const noexcept {
    double f[3];
    std::size_t base = 0;
    std::size_t cell = 0;
    for (int a = 0; a < 3; ++a) {
      const double u = (p[a] - origin_[a]) * inv_spacing_;
      if (!(u >= 0.0 && u <= upper_[a])) return false;  // also refuses NaN
      int c = static_cast<int>(u);
      c = c > last_cell_[a] ? last_cell_[a] : c;
      f[a] = u - c;
      base += static_cast<std::size_t>(c) * node_stride_[a];
      cell += static_cast<std::size_t>(c) * cell_stride_[a];
    }
    // Which of the six tetrahedra: a table lookup on the three comparisons instead of nested
    // branches, which random queries would mispredict. The two index combinations that no
    // ordering can produce map to the first entry.
    const unsigned key = static_cast<unsigned>(f[0] >= f[1]) |
                         static_cast<unsigned>(f[0] >= f[2]) << 1 |
                         static_cast<unsigned>(f[1] >= f[2]) << 2;
    const Order& o = kOrders[key];
    const int first = o.axis[0], second = o.axis[1], third = o.axis[2];
    out->cell = cell;
    out->node[0] = base;
    out->node[1] = base + node_offset_[key][0];
    out->node[2] = base + node_offset_[key][1];
    out->node[3] = base + node_stride_[0] + node_stride_[1] + node_stride_[2];
    out->weight[0] = 1.0 - f[first];
    out->weight[1] = f[first] - f[second];
    out->weight[2] = f[second] - f[third];
    out->weight[3] = f[third];
    return true;
  }

 private:
  // Axes in decreasing order of the fractional coordinate, indexed by the comparison key
  // (bit 0: f0 >= f1, bit 1: f0 >= f2, bit 2: f1 >= f2).
  struct Order {
    int axis[3];
  };
  static constexpr Order kOrders[8] = {
      {{2, 1, 0}},  // 000: f2 > f1 > f0
      {{2, 0, 1}},  // 001: f2 > f0 >= f1
      {{0, 1, 2}},  // 010: impossible
      {{0, 2, 1}},  // 011: f0 >= f2 > f1
      {{1, 2, 0}},  // 100: f1 >= f2 > f0
      {{0, 1, 2}},  // 101: impossible
      {{1, 0, 2}},  // 110: f1 > f0 >= f2
      {{0, 1, 2}},  // 111: f0 >= f1 >= f2
  };
  void FillOffsets() {
    for (unsigned key = 0; key < 8; ++key) {
      node_offset_[key][0] = node_stride_[kOrders[key].axis[0]];
      node_offset_[key][1] = node_offset_[key][0] + node_stride_[kOrders[key].axis[1]];
    }
  }

  double origin_[3] = {0, 0, 0};
  double inv_spacing_ = 1.0;
  double upper_[3] = {1, 1, 1};
  int last_cell_[3] = {0, 0, 0};
  std::size_t node_stride_[3] = {1, 2, 4};
  std::size_t cell_stride_[3] = {1, 1, 1};
  std::size_t node_offset_[8][2] = {};  // offsets of the tetrahedron's nodes 1 and 2 from base
};

}  // namespace colocate::calib
