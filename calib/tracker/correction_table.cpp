#include "calib/tracker/correction_table.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace colocate::calib {
namespace {

void ValidateGrid(const GridGeometry& grid) {
  if (!(grid.spacing_mm > 0.0) || !std::isfinite(grid.spacing_mm)) {
    throw std::invalid_argument("correction table: spacing_mm must be positive and finite, got " +
                                std::to_string(grid.spacing_mm));
  }
  if (!grid.origin_mm.allFinite()) {
    throw std::invalid_argument("correction table: origin_mm is not finite");
  }
  for (int a = 0; a < 3; ++a) {
    if (grid.dims[a] < 2) {
      throw std::invalid_argument("correction table: dims[" + std::to_string(a) +
                                  "] must be at least 2, got " + std::to_string(grid.dims[a]));
    }
  }
}

void ValidateBox(const Box3& box, std::size_t index) {
  if (!box.min_mm.allFinite() || !box.max_mm.allFinite() ||
      (box.min_mm.array() > box.max_mm.array()).any()) {
    throw std::invalid_argument("region box " + std::to_string(index) +
                                ": min_mm must be finite and <= max_mm on every axis");
  }
}

bool CellOverlapsBox(const GridGeometry& grid, int i, int j, int k, const Box3& box) {
  const Eigen::Vector3d lo = grid.NodePosition(i, j, k);
  const Eigen::Vector3d hi = grid.NodePosition(i + 1, j + 1, k + 1);
  return (lo.array() <= box.max_mm.array()).all() && (hi.array() >= box.min_mm.array()).all();
}

}  // namespace

CorrectionTable::CorrectionTable(const GridGeometry& grid, std::vector<Box3> regions,
                                 std::vector<NodeCorrection> nodes, const TableTrust& trust)
    : grid_(grid), regions_(std::move(regions)), nodes_(std::move(nodes)), trust_(trust) {
  ValidateGrid(grid_);
  if (!(trust_.margin_mm >= 0.0) || !std::isfinite(trust_.margin_mm)) {
    throw std::invalid_argument("correction table: margin_mm must be finite and >= 0, got " +
                                std::to_string(trust_.margin_mm));
  }
  if (!(trust_.far_error_mm >= 0.0) || !std::isfinite(trust_.far_error_mm)) {
    throw std::invalid_argument("correction table: far_error_mm must be finite and >= 0, got " +
                                std::to_string(trust_.far_error_mm));
  }
  const RangeErrorModel& range = trust_.range_error;
  if (!(range.at_1m_mm >= 0.0) || !std::isfinite(range.at_1m_mm)) {
    throw std::invalid_argument(
        "correction table: range_error_at_1m_mm must be finite and >= 0, got " +
        std::to_string(range.at_1m_mm));
  }
  if (!(range.exponent >= 0.0 && range.exponent <= 8.0)) {
    throw std::invalid_argument(
        "correction table: range_error_exponent must be within [0, 8], got " +
        std::to_string(range.exponent));
  }
  if (!(trust_.range_floor_mm >= 0.0) || !std::isfinite(trust_.range_floor_mm)) {
    throw std::invalid_argument(
        "correction table: range_error_floor_mm must be finite and >= 0, got " +
        std::to_string(trust_.range_floor_mm));
  }
  if (regions_.empty()) throw std::invalid_argument("correction table: no region box");
  for (std::size_t r = 0; r < regions_.size(); ++r) ValidateBox(regions_[r], r);
  if (nodes_.size() != grid_.NodeCount()) {
    throw std::invalid_argument("correction table: " + std::to_string(nodes_.size()) +
                                " nodes given, the grid has " + std::to_string(grid_.NodeCount()));
  }
  packed_.resize(nodes_.size());
  for (std::size_t n = 0; n < nodes_.size(); ++n) {
    const NodeCorrection& node = nodes_[n];
    if (!node.dp_mm.allFinite() || !node.rotation_vector_rad.allFinite() ||
        !std::isfinite(node.support)) {
      throw std::invalid_argument("correction table: node " + std::to_string(n) +
                                  " has a non-finite value");
    }
    if (!(node.predicted_error_mm >= 0.0) || !std::isfinite(node.predicted_error_mm)) {
      throw std::invalid_argument("correction table: node " + std::to_string(n) +
                                  " has a predicted_error_mm that is not finite and >= 0");
    }
    for (int a = 0; a < 3; ++a) {
      packed_[n].dp_mm[a] = static_cast<float>(node.dp_mm[a]);
      packed_[n].rotation_vector_rad[a] = static_cast<float>(node.rotation_vector_rad[a]);
    }
    packed_[n].predicted_error_mm = static_cast<float>(node.predicted_error_mm);
    packed_[n].unused = 0.0f;
  }
  if (trust_.continuous) {
    cell_usable_.assign(grid_.CellCount(), 1);
    return;
  }
  cell_usable_.assign(grid_.CellCount(), 0);
  for (int k = 0; k + 1 < grid_.dims[2]; ++k) {
    for (int j = 0; j + 1 < grid_.dims[1]; ++j) {
      for (int i = 0; i + 1 < grid_.dims[0]; ++i) {
        bool all_supported = true;
        for (int c = 0; c < 8 && all_supported; ++c) {
          all_supported =
              nodes_[grid_.NodeIndex(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1))]
                  .supported;
        }
        const bool in_region = std::any_of(regions_.begin(), regions_.end(), [&](const Box3& b) {
          return CellOverlapsBox(grid_, i, j, k, b);
        });
        cell_usable_[grid_.CellIndex(i, j, k)] = all_supported && in_region ? 1 : 0;
      }
    }
  }
}

std::size_t CorrectionTable::SupportedNodeCount() const {
  return static_cast<std::size_t>(std::count_if(
      nodes_.begin(), nodes_.end(), [](const NodeCorrection& n) { return n.supported; }));
}

std::size_t CorrectionTable::UsableCellCount() const {
  return static_cast<std::size_t>(std::count(cell_usable_.begin(), cell_usable_.end(), 1));
}

std::size_t CorrectionTable::EvaluatorBytes() const {
  return packed_.size() * sizeof(PackedNode) + cell_usable_.size() * sizeof(std::uint8_t);
}

std::size_t CorrectionTable::TotalBytes() const {
  return sizeof(*this) + EvaluatorBytes() + nodes_.capacity() * sizeof(NodeCorrection) +
         regions_.capacity() * sizeof(Box3);
}

GridGeometry GridCovering(const std::vector<Box3>& regions, double spacing_mm,
                          std::size_t max_nodes) {
  if (regions.empty()) throw std::invalid_argument("GridCovering: no region box");
  if (!(spacing_mm > 0.0) || !std::isfinite(spacing_mm)) {
    throw std::invalid_argument("spacing_mm must be positive and finite, got " +
                                std::to_string(spacing_mm));
  }
  Eigen::Vector3d lo = regions[0].min_mm, hi = regions[0].max_mm;
  for (std::size_t r = 0; r < regions.size(); ++r) {
    ValidateBox(regions[r], r);
    lo = lo.cwiseMin(regions[r].min_mm);
    hi = hi.cwiseMax(regions[r].max_mm);
  }
  GridGeometry grid;
  grid.origin_mm = lo;
  grid.spacing_mm = spacing_mm;
  double count = 1.0;
  double dims[3];
  for (int a = 0; a < 3; ++a) {
    dims[a] = std::max(2.0, std::ceil((hi[a] - lo[a]) / spacing_mm - 1e-9) + 1.0);
    count *= dims[a];
  }
  if (count > static_cast<double>(max_nodes)) {
    throw std::invalid_argument(
        "a grid of spacing " + std::to_string(spacing_mm) + " mm over the region boxes needs " +
        std::to_string(static_cast<long long>(count)) + " nodes (limit " +
        std::to_string(max_nodes) + "); choose a larger spacing or smaller regions");
  }
  for (int a = 0; a < 3; ++a) grid.dims[a] = static_cast<int>(dims[a]);
  return grid;
}

}  // namespace colocate::calib
