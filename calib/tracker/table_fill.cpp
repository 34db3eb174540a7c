#include "calib/tracker/table_fill.hpp"

#include <algorithm>

namespace colocate::calib {

Eigen::MatrixXd FillFromFit(const GridGeometry& g, const Eigen::MatrixXd& values,
                            const UnknownIndex& unknown) {
  const std::size_t count = g.NodeCount();
  // Row-major, six values a node: the sweeps below touch a node's six values together.
  std::vector<double> f(count * 6, 0.0);
  std::vector<char> known(count, 0);
  std::vector<std::size_t> frontier;
  for (std::size_t k = 0; k < count; ++k) {
    if (unknown[k] < 0) continue;
    for (int c = 0; c < 6; ++c) f[k * 6 + c] = values(unknown[k], c);
    known[k] = 1;
    frontier.push_back(k);
  }
  const std::size_t nx = static_cast<std::size_t>(g.dims[0]);
  const std::size_t ny = static_cast<std::size_t>(g.dims[1]);
  const std::size_t nz = static_cast<std::size_t>(g.dims[2]);
  const std::size_t nxy = nx * ny;
  auto neighbours = [&](std::size_t k, std::size_t* out) {
    const std::size_t i = k % nx, j = (k / nx) % ny, l = k / nxy;
    int m = 0;
    if (i > 0) out[m++] = k - 1;
    if (i + 1 < nx) out[m++] = k + 1;
    if (j > 0) out[m++] = k - nx;
    if (j + 1 < ny) out[m++] = k + nx;
    if (l > 0) out[m++] = k - nxy;
    if (l + 1 < nz) out[m++] = k + nxy;
    return m;
  };
  // The extrapolated layer.
  const std::size_t stride[3] = {1, nx, nxy};
  const std::size_t dim[3] = {nx, ny, nz};
  std::vector<std::size_t> layer;
  for (std::size_t k = 0; k < count; ++k) {
    if (known[k]) continue;
    const std::size_t at[3] = {k % nx, (k / nx) % ny, k / nxy};
    double sum[6] = {0, 0, 0, 0, 0, 0};
    int axes = 0;
    for (int a = 0; a < 3; ++a) {
      for (const int dir : {-1, 1}) {
        // Nodes k + dir and k + 2 dir along axis a, both fitted.
        if (dir < 0 ? at[a] < 2 : at[a] + 2 >= dim[a]) continue;
        const std::size_t k1 = dir < 0 ? k - stride[a] : k + stride[a];
        const std::size_t k2 = dir < 0 ? k1 - stride[a] : k1 + stride[a];
        if (!known[k1] || !known[k2]) continue;
        for (int c = 0; c < 6; ++c) sum[c] += 2.0 * f[k1 * 6 + c] - f[k2 * 6 + c];
        ++axes;
      }
    }
    if (axes == 0) continue;
    for (int c = 0; c < 6; ++c) f[k * 6 + c] = sum[c] / axes;
    layer.push_back(k);
  }
  for (const std::size_t k : layer) {
    known[k] = 1;
    frontier.push_back(k);
  }
  std::vector<char> filled = known;
  std::size_t nb[6];
  for (std::size_t head = 0; head < frontier.size(); ++head) {
    const std::size_t k = frontier[head];
    const int m = neighbours(k, nb);
    for (int a = 0; a < m; ++a) {
      if (filled[nb[a]]) continue;
      filled[nb[a]] = 1;
      std::copy(&f[k * 6], &f[k * 6] + 6, &f[nb[a] * 6]);
      frontier.push_back(nb[a]);
    }
  }
  std::vector<std::size_t> free_nodes;
  for (std::size_t k = 0; k < count; ++k) {
    if (!known[k]) free_nodes.push_back(k);
  }
  constexpr int kSweeps = 30;
  for (int sweep = 0; sweep < kSweeps; ++sweep) {
    for (const std::size_t k : free_nodes) {
      const int m = neighbours(k, nb);
      double sum[6] = {0, 0, 0, 0, 0, 0};
      for (int a = 0; a < m; ++a) {
        const double* v = &f[nb[a] * 6];
        for (int c = 0; c < 6; ++c) sum[c] += v[c];
      }
      for (int c = 0; c < 6; ++c) f[k * 6 + c] = sum[c] / m;
    }
  }
  Eigen::MatrixXd field(static_cast<Eigen::Index>(count), 6);
  for (std::size_t k = 0; k < count; ++k) {
    for (int c = 0; c < 6; ++c) field(static_cast<Eigen::Index>(k), c) = f[k * 6 + c];
  }
  return field;
}

}  // namespace colocate::calib
