#include "calib/tracker/point_cells.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

namespace colocate::calib {
namespace {

using CellKey = std::tuple<long long, long long, long long>;

constexpr double kMaxCoordinateMm = 1e12;

// Cells of edge cell_mm from origin_mm: the number of occupied ones, and (when fill) the
// grouping.
std::size_t Occupied(const std::vector<Eigen::Vector3d>& p_mm, const Eigen::Vector3d& origin_mm,
                     double cell_mm, PointCells* fill) {
  std::map<CellKey, std::size_t> cells;
  for (std::size_t i = 0; i < p_mm.size(); ++i) {
    const Eigen::Vector3d q = (p_mm[i] - origin_mm) / cell_mm;
    const CellKey key{static_cast<long long>(std::floor(q.x())),
                      static_cast<long long>(std::floor(q.y())),
                      static_cast<long long>(std::floor(q.z()))};
    const auto [at, added] = cells.emplace(key, cells.size());
    if (fill != nullptr) {
      if (added) fill->centroid_mm.push_back(Eigen::Vector3d::Zero());
      fill->cell_of[i] = at->second;
    }
  }
  return cells.size();
}

}  // namespace

PointCells GroupIntoCells(const std::vector<Eigen::Vector3d>& p_mm, std::size_t max_cells) {
  if (max_cells < 1) max_cells = 1;
  PointCells out;
  out.cell_of.resize(p_mm.size());
  for (std::size_t i = 0; i < p_mm.size(); ++i) {
    if (!p_mm[i].allFinite()) {
      throw std::invalid_argument("GroupIntoCells: point " + std::to_string(i) + " is not finite");
    }
    // Far beyond any workspace, and what keeps the extent, the cells' edge and the centroids'
    // sums finite.
    if (p_mm[i].cwiseAbs().maxCoeff() > kMaxCoordinateMm) {
      throw std::invalid_argument("GroupIntoCells: point " + std::to_string(i) + " lies " +
                                  std::to_string(p_mm[i].cwiseAbs().maxCoeff()) +
                                  " mm along an axis from the origin, beyond 1e12 mm");
    }
    out.cell_of[i] = i;
  }
  if (p_mm.size() <= max_cells) {
    out.centroid_mm = p_mm;
    return out;
  }
  Eigen::Vector3d lo = p_mm.front(), hi = p_mm.front();
  for (const auto& p : p_mm) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = std::max((hi - lo).maxCoeff(), 1e-9);
  // A quarter of the edge that would divide the extent's cube into max_cells: the points seldom
  // fill their bounding cube (the near-source samples lie in a shell). Each point's cell index
  // is then at most 4 cbrt(max_cells) along each axis, well inside a long long.
  double cell_mm = 0.25 * extent / std::cbrt(static_cast<double>(max_cells));
  for (;;) {
    PointCells trial = out;
    if (Occupied(p_mm, lo, cell_mm, &trial) <= max_cells) {
      out = std::move(trial);
      break;
    }
    cell_mm *= 1.25;
  }
  out.cell_mm = cell_mm;
  std::vector<double> count(out.centroid_mm.size(), 0.0);
  for (std::size_t i = 0; i < p_mm.size(); ++i) {
    out.centroid_mm[out.cell_of[i]] += p_mm[i];
    count[out.cell_of[i]] += 1.0;
  }
  for (std::size_t c = 0; c < count.size(); ++c) out.centroid_mm[c] /= count[c];
  return out;
}

}  // namespace colocate::calib
