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
// whether data anchor it (support >= TableFitOptions::min_node_support). predicted_error_mm is
// the predicted position error (RMS, mm) of a reading corrected at this node.
struct NodeCorrection {
  Eigen::Vector3d dp_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_vector_rad = Eigen::Vector3d::Zero();
  double support = 0.0;
  bool supported = false;
  double predicted_error_mm = 0.0;
};

// A distortion correction table: a regular grid around the region boxes users occupy, with one
// correction per node, evaluated by CorrectionTableView::Correct.
// - Continuous tables (trust.continuous, every table FitCorrectionTable makes): every reading
//   inside the grid is corrected by interpolation; the node values fade to zero towards the
//   grid's edge, so the correction is continuous everywhere, also into the pass-through outside
//   the grid. in_table means "within trust.margin_mm of a region box".
// - Legacy tables (the earlier stored form): a cell is usable when it overlaps a region box and
//   all eight of its nodes are supported; readings elsewhere pass through unchanged, flagged
//   in_table = false.
// Invariants: nodes().size() == grid().NodeCount(); every value finite; spacing > 0; dims >= 2;
// margin_mm, far_error_mm and every predicted_error_mm finite and >= 0.
class CorrectionTable {
 public:
  // Throws std::invalid_argument naming the problem (bad spacing or dims, wrong node count,
  // non-finite correction, a region box with min > max, no region box, a negative or
  // non-finite margin or error).
  CorrectionTable(const GridGeometry& grid, std::vector<Box3> regions,
                  std::vector<NodeCorrection> nodes, const TableTrust& trust);

  const GridGeometry& grid() const { return grid_; }
  const std::vector<Box3>& regions() const { return regions_; }
  const std::vector<NodeCorrection>& nodes() const { return nodes_; }
  bool CellUsable(std::size_t cell) const { return cell_usable_.at(cell) != 0; }

  // The allocation-free evaluator. Valid while this table is alive (moves keep it valid).
  CorrectionTableView View() const {
    return CorrectionTableView(grid_, packed_.data(), cell_usable_.data(), regions_.data(),
                               regions_.size(), trust_);
  }
  const TableTrust& trust() const { return trust_; }

  std::size_t SupportedNodeCount() const;
  // Cells the evaluator corrects in: all of them for a continuous table.
  std::size_t UsableCellCount() const;
  // Bytes the evaluator touches (packed nodes and cell flags), and everything this object owns.
  std::size_t EvaluatorBytes() const;
  std::size_t TotalBytes() const;

 private:
  GridGeometry grid_;
  std::vector<Box3> regions_;
  std::vector<NodeCorrection> nodes_;
  TableTrust trust_;
  std::vector<PackedNode> packed_;
  std::vector<std::uint8_t> cell_usable_;
};

// The grid with the given spacing whose origin is the minimum corner of the union of the boxes
// and which covers all of them. Throws std::invalid_argument for no boxes, spacing <= 0, an
// inverted box, or more than max_nodes nodes.
GridGeometry GridCovering(const std::vector<Box3>& regions, double spacing_mm,
                          std::size_t max_nodes = 20'000'000);

}  // namespace colocate::calib
