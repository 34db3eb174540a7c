#include "calib/tracker/table_fit.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace colocate::calib {
namespace {

using Triplets = std::vector<Eigen::Triplet<double>>;

// Maps grid node indices to unknowns; -1 for nodes without any sample nearby, which are left
// out of the solve (they can only belong to unusable cells).
using UnknownIndex = std::vector<int>;

// Adds weight * (sum_t coeff_t c_{node_t})^2 to the normal matrix, if every node is an unknown.
template <int N>
void AddStencil(const std::size_t (&node)[N], const double (&coeff)[N], double weight,
                const UnknownIndex& unknown, Triplets* triplets) {
  int u[N];
  for (int a = 0; a < N; ++a) {
    u[a] = unknown[node[a]];
    if (u[a] < 0) return;
  }
  for (int a = 0; a < N; ++a) {
    for (int b = 0; b < N; ++b) triplets->emplace_back(u[a], u[b], weight * coeff[a] * coeff[b]);
  }
}

void AddSmoothness(const GridGeometry& g, double weight, const UnknownIndex& unknown,
                   Triplets* triplets) {
  const std::array<int, 3>& d = g.dims;
  const int step[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int k = 0; k < d[2]; ++k) {
    for (int j = 0; j < d[1]; ++j) {
      for (int i = 0; i < d[0]; ++i) {
        const int at[3] = {i, j, k};
        for (int a = 0; a < 3; ++a) {
          // Pure second difference along axis a, centred on this node.
          if (at[a] >= 1 && at[a] + 1 < d[a]) {
            const std::size_t n[3] = {g.NodeIndex(i - step[a][0], j - step[a][1], k - step[a][2]),
                                      g.NodeIndex(i, j, k),
                                      g.NodeIndex(i + step[a][0], j + step[a][1], k + step[a][2])};
            AddStencil(n, {1.0, -2.0, 1.0}, weight, unknown, triplets);
          }
          // Mixed second difference on the face spanned by axes a and b = a + 1, counted twice
          // as in the thin-plate energy f_xx^2 + f_yy^2 + f_zz^2 + 2 (f_xy^2 + f_yz^2 + f_zx^2).
          const int b = (a + 1) % 3;
          if (at[a] + 1 < d[a] && at[b] + 1 < d[b]) {
            const int* sa = step[a];
            const int* sb = step[b];
            const std::size_t n[4] = {
                g.NodeIndex(i, j, k), g.NodeIndex(i + sa[0], j + sa[1], k + sa[2]),
                g.NodeIndex(i + sb[0], j + sb[1], k + sb[2]),
                g.NodeIndex(i + sa[0] + sb[0], j + sa[1] + sb[1], k + sa[2] + sb[2])};
            AddStencil(n, {1.0, -1.0, -1.0, 1.0}, 2.0 * weight, unknown, triplets);
          }
        }
      }
    }
  }
}

void ValidateOptions(const TableFitOptions& o) {
  if (!(o.smoothing >= 0.0) || !std::isfinite(o.smoothing)) {
    throw std::invalid_argument("table fit: smoothing must be finite and >= 0");
  }
  if (!(o.min_node_support >= 0.0) || !std::isfinite(o.min_node_support)) {
    throw std::invalid_argument("table fit: min_node_support must be finite and >= 0");
  }
  if (!(o.ridge > 0.0) || !std::isfinite(o.ridge)) {
    throw std::invalid_argument("table fit: ridge must be finite and > 0");
  }
}

}  // namespace

std::string TableFitSummary::ToString() const {
  std::ostringstream out;
  out << "correction table: " << node_count << " nodes (" << supported_node_count << " supported), "
      << usable_cell_count << " of " << cell_count << " cells usable; " << samples_in_grid << " of "
      << sample_count << " samples inside the grid; built in " << build_seconds * 1e3 << " ms";
  return out.str();
}

Box3 BoundingBox(const std::vector<DistortionSample>& samples) {
  if (samples.empty()) throw std::invalid_argument("bounding box of no samples");
  Box3 box{samples[0].p_transmitter_measured, samples[0].p_transmitter_measured};
  for (const auto& s : samples) {
    box.min_mm = box.min_mm.cwiseMin(s.p_transmitter_measured);
    box.max_mm = box.max_mm.cwiseMax(s.p_transmitter_measured);
  }
  return box;
}

CorrectionTable FitCorrectionTable(const std::vector<DistortionSample>& samples,
                                   const TableFitOptions& options, TableFitSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  ValidateOptions(options);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const DistortionSample& s = samples[i];
    if (!s.p_transmitter_measured.allFinite() || !s.dp_mm.allFinite() ||
        !s.rotation_vector_rad.allFinite()) {
      throw std::invalid_argument("distortion sample " + std::to_string(i) +
                                  " has a non-finite value");
    }
  }
  if (samples.empty()) throw std::invalid_argument("table fit: no samples");
  const std::vector<Box3> regions =
      options.regions.empty() ? std::vector<Box3>{BoundingBox(samples)} : options.regions;
  const GridGeometry grid = GridCovering(regions, options.spacing_mm, options.max_nodes);
  const GridLocator locator(grid);
  const std::size_t stride[3] = {1, static_cast<std::size_t>(grid.dims[0]),
                                 static_cast<std::size_t>(grid.dims[0]) * grid.dims[1]};

  // Pass 1: locate the samples and count, per node, the samples in the cells sharing it.
  std::vector<TetraStencil> stencils(samples.size());
  std::vector<char> located(samples.size(), 0);
  std::vector<double> support(grid.NodeCount(), 0.0);
  std::size_t in_grid = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!locator.Locate(samples[i].p_transmitter_measured.data(), &stencils[i])) continue;
    located[i] = 1;
    ++in_grid;
    for (int c = 0; c < 8; ++c) {
      support[stencils[i].node[0] + (c & 1) * stride[0] + ((c >> 1) & 1) * stride[1] +
              ((c >> 2) & 1) * stride[2]] += 1.0;
    }
  }
  if (in_grid == 0) throw std::invalid_argument("table fit: no sample lies inside the grid");
  UnknownIndex unknown(grid.NodeCount(), -1);
  int n = 0;
  for (std::size_t k = 0; k < grid.NodeCount(); ++k) {
    if (support[k] > 0.0) unknown[k] = n++;
  }

  // Pass 2: normal equations of data + smoothness + ridge over the unknowns.
  Triplets triplets;
  triplets.reserve(in_grid * 16 + static_cast<std::size_t>(n) * 43);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, 6);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!located[i]) continue;
    const TetraStencil& st = stencils[i];
    Eigen::Matrix<double, 1, 6> y;
    y << samples[i].dp_mm.transpose(), samples[i].rotation_vector_rad.transpose();
    for (int a = 0; a < 4; ++a) {
      const int ua = unknown[st.node[a]];
      rhs.row(ua) += st.weight[a] * y;
      for (int b = 0; b < 4; ++b) {
        triplets.emplace_back(ua, unknown[st.node[b]], st.weight[a] * st.weight[b]);
      }
    }
  }
  AddSmoothness(grid, options.smoothing, unknown, &triplets);
  for (int u = 0; u < n; ++u) triplets.emplace_back(u, u, options.ridge);

  Eigen::SparseMatrix<double> normal(n, n);
  normal.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(normal);
  if (solver.info() != Eigen::Success) {
    throw std::runtime_error("table fit: the normal equations could not be factorised");
  }
  const Eigen::MatrixXd values = solver.solve(rhs);
  if (solver.info() != Eigen::Success || !values.allFinite()) {
    throw std::runtime_error("table fit: the solve failed");
  }

  std::vector<NodeCorrection> nodes(grid.NodeCount());
  for (std::size_t k = 0; k < grid.NodeCount(); ++k) {
    NodeCorrection& node = nodes[k];
    node.support = support[k];
    if (unknown[k] < 0) continue;  // no sample nearby: zero correction, unsupported
    node.dp_mm = values.row(unknown[k]).head<3>().transpose();
    node.rotation_vector_rad = values.row(unknown[k]).tail<3>().transpose();
    node.supported = support[k] >= options.min_node_support;
  }
  CorrectionTable table(grid, regions, std::move(nodes));
  if (summary != nullptr) {
    summary->sample_count = samples.size();
    summary->samples_in_grid = in_grid;
    summary->node_count = grid.NodeCount();
    summary->supported_node_count = table.SupportedNodeCount();
    summary->usable_cell_count = table.UsableCellCount();
    summary->cell_count = grid.CellCount();
    summary->build_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return table;
}

}  // namespace colocate::calib
