#include "calib/tracker/table_fit.hpp"

#include "calib/solver/option_checks.hpp"
#include "calib/tracker/range_error.hpp"
#include "calib/tracker/table_fill.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace colocate::calib {
namespace {

using Triplets = std::vector<Eigen::Triplet<double>>;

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

Box3 Grown(const Box3& box, double by_mm) {
  return {box.min_mm.array() - by_mm, box.max_mm.array() + by_mm};
}

double DistanceToRegions(const Eigen::Vector3d& p, const std::vector<Box3>& regions) {
  double best = std::numeric_limits<double>::infinity();
  for (const Box3& b : regions) {
    best = std::min(best, (b.min_mm - p).cwiseMax(p - b.max_mm).cwiseMax(0.0).norm());
  }
  return best;
}

// Chamfer distance (mm) from every node to the nearest seed node, over the 26-neighbourhood with
// Euclidean step lengths: within about 8% of the Euclidean distance. Infinity without seeds.
std::vector<double> DistanceFromSeeds(const GridGeometry& g, const std::vector<char>& seed) {
  std::vector<double> d(g.NodeCount(), std::numeric_limits<double>::infinity());
  for (std::size_t n = 0; n < d.size(); ++n) {
    if (seed[n]) d[n] = 0.0;
  }
  auto relax = [&](int i, int j, int k, int sign) {
    double& here = d[g.NodeIndex(i, j, k)];
    for (int dk = -1; dk <= 1; ++dk) {
      for (int dj = -1; dj <= 1; ++dj) {
        for (int di = -1; di <= 1; ++di) {
          // Only neighbours already visited in this pass's order (the lexicographic "before").
          const int order = dk != 0 ? dk : (dj != 0 ? dj : di);
          if (order != -sign) continue;
          const int a = i + di, b = j + dj, c = k + dk;
          if (a < 0 || b < 0 || c < 0 || a >= g.dims[0] || b >= g.dims[1] || c >= g.dims[2]) {
            continue;
          }
          const double step = g.spacing_mm * std::sqrt(double(di * di + dj * dj + dk * dk));
          here = std::min(here, d[g.NodeIndex(a, b, c)] + step);
        }
      }
    }
  };
  for (int k = 0; k < g.dims[2]; ++k) {
    for (int j = 0; j < g.dims[1]; ++j) {
      for (int i = 0; i < g.dims[0]; ++i) relax(i, j, k, +1);
    }
  }
  for (int k = g.dims[2] - 1; k >= 0; --k) {
    for (int j = g.dims[1] - 1; j >= 0; --j) {
      for (int i = g.dims[0] - 1; i >= 0; --i) relax(i, j, k, -1);
    }
  }
  return d;
}

// RMS over the supported nodes of |second difference of the position correction| / h^2 along
// each axis (1/mm): how fast the field bends where the data are.
double CurvaturePerMm(const GridGeometry& g, const Eigen::MatrixXd& values,
                      const UnknownIndex& unknown, const std::vector<char>& supported) {
  double sum = 0.0;
  std::size_t count = 0;
  const int step[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int k = 0; k < g.dims[2]; ++k) {
    for (int j = 0; j < g.dims[1]; ++j) {
      for (int i = 0; i < g.dims[0]; ++i) {
        if (!supported[g.NodeIndex(i, j, k)]) continue;
        const int at[3] = {i, j, k};
        for (int a = 0; a < 3; ++a) {
          if (at[a] < 1 || at[a] + 1 >= g.dims[a]) continue;
          const int u[3] = {unknown[g.NodeIndex(i - step[a][0], j - step[a][1], k - step[a][2])],
                            unknown[g.NodeIndex(i, j, k)],
                            unknown[g.NodeIndex(i + step[a][0], j + step[a][1], k + step[a][2])]};
          if (u[0] < 0 || u[1] < 0 || u[2] < 0) continue;
          const Eigen::Vector3d second =
              (values.row(u[0]) - 2.0 * values.row(u[1]) + values.row(u[2])).head<3>().transpose();
          sum += second.squaredNorm();
          ++count;
        }
      }
    }
  }
  return count == 0 ? 0.0 : std::sqrt(sum / count) / (g.spacing_mm * g.spacing_mm);
}

// The unknowns: nodes of fade weight above 0 with samples in a cell around them, numbered in
// grid order; -1 for the others.
UnknownIndex Supported(const std::vector<double>& support, const std::vector<double>& fade) {
  UnknownIndex unknown(support.size(), -1);
  int n = 0;
  for (std::size_t k = 0; k < support.size(); ++k) {
    if (support[k] > 0.0 && fade[k] > 0.0) unknown[k] = n++;
  }
  return unknown;
}

}  // namespace

bool TableFitOptions::IsValid(std::string* error) const {
  namespace c = option_checks;
  if (!c::Positive(spacing_mm, "spacing_mm", error) ||
      !c::NonNegative(margin_mm, "margin_mm", error) ||
      !c::Positive(fade_mm, "fade_mm (a zero fade is a jump)", error) ||
      !c::NonNegative(base_error_mm, "base_error_mm", error) ||
      !c::Positive(curvature_scale, "curvature_scale", error) ||
      !c::NonNegative(fill_growth_scale, "fill_growth_scale", error) ||
      !c::NonNegative(smoothing, "smoothing", error) ||
      !c::NonNegative(min_node_support, "min_node_support", error) ||
      !c::Positive(ridge, "ridge", error) ||
      !c::NonNegative(declared_range_error.at_1m_mm, "declared_range_error.at_1m_mm", error) ||
      !c::Within(declared_range_error.exponent, 0.0, 8.0, "declared_range_error.exponent", error) ||
      !c::AtLeast(static_cast<long>(std::min<std::size_t>(max_nodes, 1L << 40)), 8, "max_nodes",
                  error)) {
    return false;
  }
  for (std::size_t r = 0; r < regions.size(); ++r) {
    if (!regions[r].min_mm.allFinite() || !regions[r].max_mm.allFinite() ||
        (regions[r].min_mm.array() > regions[r].max_mm.array()).any()) {
      return c::Fail(
          "regions",
          "box " + std::to_string(r) + ": min_mm must be finite and <= max_mm on every axis",
          error);
    }
  }
  return true;
}

std::string TableFitSummary::ToString() const {
  std::ostringstream out;
  out << "correction table: " << node_count << " nodes (" << supported_node_count << " supported), "
      << usable_cell_count << " of " << cell_count << " cells usable; " << samples_in_grid << " of "
      << sample_count << " samples inside the grid; built in " << build_seconds * 1e3 << " ms\n"
      << "  " << trusted_node_count << " nodes within the margin; predicted error " << base_error_mm
      << " mm next to the data, " << far_error_mm << " mm far from it (curvature "
      << curvature_per_mm << " /mm; uncorrected ";
  if (range_error_at_1m_mm > 0.0) {
    out << range_error_at_1m_mm << " mm (r / 1 m)^" << range_error_exponent << ")";
  } else {
    out << "level not modelled by range)";
  }
  return out.str();
}

void RequireFiniteSamples(const std::vector<DistortionSample>& samples) {
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const DistortionSample& s = samples[i];
    if (!s.p_transmitter_measured.allFinite() || !s.dp_mm.allFinite() ||
        !s.rotation_vector_rad.allFinite()) {
      throw std::invalid_argument("distortion sample " + std::to_string(i) +
                                  " has a non-finite value");
    }
  }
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
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("table fit: " + why);
  RequireFiniteSamples(samples);
  if (samples.empty()) throw std::invalid_argument("table fit: no samples");
  const std::vector<Box3> regions =
      options.regions.empty() ? std::vector<Box3>{BoundingBox(samples)} : options.regions;
  // (The boxes were checked by options.IsValid; the samples' box is valid by construction.)
  std::vector<Box3> grown;
  for (const Box3& box : regions) grown.push_back(Grown(box, options.margin_mm + options.fade_mm));
  const GridGeometry grid = GridCovering(grown, options.spacing_mm, options.max_nodes);
  const GridLocator locator(grid);

  // The fade weight of every node: 1 within the margin, linear to 0 over fade_mm.
  std::vector<double> fade(grid.NodeCount(), 0.0);
  for (int k = 0; k < grid.dims[2]; ++k) {
    for (int j = 0; j < grid.dims[1]; ++j) {
      for (int i = 0; i < grid.dims[0]; ++i) {
        const double d = DistanceToRegions(grid.NodePosition(i, j, k), regions);
        fade[grid.NodeIndex(i, j, k)] =
            std::clamp(1.0 - (d - options.margin_mm) / options.fade_mm, 0.0, 1.0);
      }
    }
  }
  const std::size_t stride[3] = {1, static_cast<std::size_t>(grid.dims[0]),
                                 static_cast<std::size_t>(grid.dims[0]) * grid.dims[1]};

  // Pass 1: locate the samples and count, per node, the samples in the cells sharing it. A
  // sample whose tetrahedron reaches a node of fade weight 0 (the grid's outermost layer) is
  // left out.
  std::vector<TetraStencil> stencils(samples.size());
  std::vector<char> located(samples.size(), 0);
  std::vector<double> support(grid.NodeCount(), 0.0);
  std::size_t in_grid = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!locator.Locate(samples[i].p_transmitter_measured.data(), &stencils[i])) continue;
    bool fitted = true;
    for (int a = 0; a < 4; ++a) fitted = fitted && fade[stencils[i].node[a]] > 0.0;
    if (!fitted) continue;
    located[i] = 1;
    ++in_grid;
    for (int c = 0; c < 8; ++c) {
      support[stencils[i].node[0] + (c & 1) * stride[0] + ((c >> 1) & 1) * stride[1] +
              ((c >> 2) & 1) * stride[2]] += 1.0;
    }
  }
  if (in_grid == 0) throw std::invalid_argument("table fit: no sample lies inside the grid");
  // The unknowns of the least-squares fit: the nodes with samples around them. The others are
  // filled by FillFromFit; a joint solve over the whole grid would cost 100 times more.
  const UnknownIndex unknown = Supported(support, fade);
  const int n =
      static_cast<int>(std::count_if(unknown.begin(), unknown.end(), [](int u) { return u >= 0; }));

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

  const Eigen::MatrixXd field = FillFromFit(grid, values, unknown);
  std::vector<NodeCorrection> nodes(grid.NodeCount());
  std::vector<char> supported(grid.NodeCount(), 0);
  for (std::size_t k = 0; k < grid.NodeCount(); ++k) {
    NodeCorrection& node = nodes[k];
    node.support = support[k];
    node.supported = support[k] > 0.0 && support[k] >= options.min_node_support;
    supported[k] = node.supported ? 1 : 0;
    node.dp_mm = fade[k] * field.row(static_cast<Eigen::Index>(k)).head<3>().transpose();
    node.rotation_vector_rad =
        fade[k] * field.row(static_cast<Eigen::Index>(k)).tail<3>().transpose();
  }

  // The predicted error (see the header): base error next to the data, growing with the
  // distance from it, and the uncorrected level where the correction has faded out.
  double residual2 = 0.0, raw2 = 0.0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!located[i]) continue;
    const TetraStencil& st = stencils[i];
    Eigen::Vector3d fitted = Eigen::Vector3d::Zero();
    for (int a = 0; a < 4; ++a) fitted += st.weight[a] * nodes[st.node[a]].dp_mm;
    residual2 += (fitted - samples[i].dp_mm).squaredNorm();
    raw2 += samples[i].dp_mm.squaredNorm();
  }
  const double base_error =
      options.base_error_mm > 0.0 ? options.base_error_mm : std::sqrt(residual2 / in_grid);
  const double samples_raw = std::max(base_error, std::sqrt(raw2 / in_grid));
  // How the uncorrected error grows with the range from the transmitter, from the fitted field
  // at the supported nodes (see range_error.hpp); no model: the samples' RMS everywhere.
  auto node_position = [&grid](std::size_t k) {
    const std::size_t nx = static_cast<std::size_t>(grid.dims[0]);
    const std::size_t ny = static_cast<std::size_t>(grid.dims[1]);
    return grid.NodePosition(static_cast<int>(k % nx), static_cast<int>((k / nx) % ny),
                             static_cast<int>(k / (nx * ny)));
  };
  RangeErrorModel range;
  double range_ref2 = 0.0;  // mean of r^(2 (n - 2)) over the supported nodes (curvature's)
  if (options.grow_error_with_range) {
    std::vector<Eigen::Vector3d> at;
    std::vector<double> magnitude;
    for (std::size_t k = 0; k < grid.NodeCount(); ++k) {
      if (!supported[k] || unknown[k] < 0) continue;
      at.push_back(node_position(k));
      magnitude.push_back(field.row(static_cast<Eigen::Index>(k)).head<3>().norm());
    }
    range = options.declared_range_error.Valid()
                ? options.declared_range_error
                : FitRangeErrorModel(at, magnitude, 2.0 * base_error);
    for (const Eigen::Vector3d& p : at) {
      range_ref2 += std::pow(p.norm(), 2.0 * (range.exponent - 2.0)) / double(at.size());
    }
  }
  const double kappa = options.curvature_scale * CurvaturePerMm(grid, values, unknown, supported);
  const std::vector<double> distance = DistanceFromSeeds(grid, supported);
  // The uncorrected level at a node, and the curvature there: a field growing as r^n bends as
  // r^(n - 2), so the fitted (RMS) curvature is scaled by (r / r_ref)^(n - 2).
  auto raw_at = [&](const Eigen::Vector3d& p) { return std::max(samples_raw, range.At(p)); };
  auto kappa_at = [&](const Eigen::Vector3d& p) {
    if (!range.Valid() || range.exponent <= 2.0 || !(range_ref2 > 0.0)) return kappa;
    return kappa * std::pow(p.norm(), range.exponent - 2.0) / std::sqrt(range_ref2);
  };
  double edge_max = 0.0;  // the largest uncorrected level on the grid's edge
  for (std::size_t k = 0; k < grid.NodeCount(); ++k) {
    NodeCorrection& node = nodes[k];
    const Eigen::Vector3d p = node_position(k);
    const double raw = raw_at(p);
    if (fade[k] <= 0.0 || !std::isfinite(distance[k])) {
      // Faded out, or no node anchored by data at all: the uncorrected level.
      node.predicted_error_mm = raw;
      if (fade[k] <= 0.0) edge_max = std::max(edge_max, raw);
      continue;
    }
    const double d = distance[k];
    // A reading here is corrected by fade * field: its error is (1 - fade) of the distortion
    // plus fade times the error of the extrapolated field. That error is the curvature's over d
    // and, beyond the first extrapolated layer, where the fill holds the field nearly flat, the
    // growth of the distortion it misses (its range gradient n R / r) beyond that layer.
    const double gradient = range.exponent * range.At(p) / std::max(p.norm(), grid.spacing_mm);
    const double flat = range.Valid() && d > grid.spacing_mm
                            ? options.fill_growth_scale * gradient * (d - grid.spacing_mm)
                            : 0.0;
    const double extrapolation = fade[k] * std::hypot(0.5 * kappa_at(p) * d * d, flat);
    const double field_norm = node.dp_mm.norm() / fade[k];
    const double left_out = (1.0 - fade[k]) * std::max(field_norm, range.At(p));
    // At most the uncorrected level there: correcting is not predicted to be worse than not.
    node.predicted_error_mm = std::min(
        std::max(raw, field_norm),
        std::sqrt(base_error * base_error + extrapolation * extrapolation + left_out * left_out));
  }
  // Outside the grid a reading is predicted the uncorrected level at its own position
  // (TableTrust::FarErrorAt: the range model, never below the samples' level), continuous with
  // the edge nodes' raw_at. far_error_mm, the single figure of tables without a model (and of
  // readers of the earlier form), stays the largest level on the grid's edge.
  const double far_error = range.Valid() ? std::max(samples_raw, edge_max) : samples_raw;
  TableTrust trust;
  trust.continuous = true;
  trust.margin_mm = options.margin_mm;
  trust.far_error_mm = far_error;
  if (range.Valid()) {
    trust.range_error = range;
    trust.range_floor_mm = samples_raw;
  }
  CorrectionTable table(grid, regions, std::move(nodes), trust);
  if (summary != nullptr) {
    summary->trusted_node_count = static_cast<std::size_t>(
        std::count_if(fade.begin(), fade.end(), [](double f) { return f >= 1.0; }));
    summary->base_error_mm = base_error;
    summary->far_error_mm = far_error;
    summary->curvature_per_mm = kappa;
    summary->range_error_at_1m_mm = range.at_1m_mm;
    summary->range_error_exponent = range.exponent;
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
