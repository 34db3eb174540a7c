#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "calib/tracker/correction_eval.hpp"
#include "calib/tracker/correction_grid.hpp"

namespace colocate::calib {

// The correction stored at one grid node, in transmitter coordinates: the true receiver position
// is p_measured + dp_mm and the true orientation exp(rotation_vector_rad) * R_measured.
// support is the number of fitted samples in the cells sharing this node; supported says
// whether the fit trusts it (see TableFitOptions::min_node_support).
struct NodeCorrection {
  Eigen::Vector3d dp_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_vector_rad = Eigen::Vector3d::Zero();
  double support = 0.0;
  bool supported = false;
};

// A distortion correction table: a regular grid over the region boxes users occupy, with one
// correction per node. A cell is usable when it overlaps at least one region box and all eight
// of its nodes are supported; readings elsewhere pass through unchanged, flagged in_table =
// false (see CorrectionTableView::Correct).
// Invariants: nodes().size() == grid().NodeCount(); every value finite; spacing > 0; dims >= 2.
class CorrectionTable {
 public:
  // Throws std::invalid_argument naming the problem (bad spacing or dims, wrong node count,
  // non-finite correction, a region box with min > max, no region box).
  CorrectionTable(const GridGeometry& grid, std::vector<Box3> regions,
                  std::vector<NodeCorrection> nodes);

  const GridGeometry& grid() const { return grid_; }
  const std::vector<Box3>& regions() const { return regions_; }
  const std::vector<NodeCorrection>& nodes() const { return nodes_; }
  bool CellUsable(std::size_t cell) const { return cell_usable_.at(cell) != 0; }

  // The allocation-free evaluator. Valid while this table is alive (moves keep it valid).
  CorrectionTableView View() const {
    return CorrectionTableView(grid_, packed_.data(), cell_usable_.data());
  }

  std::size_t SupportedNodeCount() const;
  std::size_t UsableCellCount() const;
  // Bytes the evaluator touches (packed nodes and cell flags), and everything this object owns.
  std::size_t EvaluatorBytes() const;
  std::size_t TotalBytes() const;

 private:
  GridGeometry grid_;
  std::vector<Box3> regions_;
  std::vector<NodeCorrection> nodes_;
  std::vector<PackedNode> packed_;
  std::vector<std::uint8_t> cell_usable_;
};

// The grid with the given spacing whose origin is the minimum corner of the union of the boxes
// and which covers all of them. Throws std::invalid_argument for no boxes, spacing <= 0, an
// inverted box, or more than max_nodes nodes.
GridGeometry GridCovering(const std::vector<Box3>& regions, double spacing_mm,
                          std::size_t max_nodes = 20'000'000);

}  // namespace colocate::calib
