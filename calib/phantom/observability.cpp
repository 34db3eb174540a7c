#include "calib/phantom/observability.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "calib/solver/option_checks.hpp"

namespace colocate::calib {

std::string UnidentifiableCombination::ToString() const {
  std::string text;
  char buffer[64];
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::snprintf(buffer, sizeof buffer, "%s (%+.2f)", names[i].c_str(), components[i]);
    text += (i ? " " : "") + std::string(buffer);
  }
  std::snprintf(buffer, sizeof buffer, ", relative singular value %.1e", relative_singular_value);
  return text + buffer;
}

bool ObservabilityOptions::IsValid(std::string* error) const {
  namespace c = option_checks;
  return c::Within(unidentifiable_ratio, 1e-12, 1.0, "unidentifiable_ratio", error) &&
         c::Within(report_component, 0.0, 1.0, "report_component", error);
}

ObservabilityReport AnalyzeObservability(const Eigen::MatrixXd& jacobian,
                                         const std::vector<std::string>& column_names,
                                         const ObservabilityOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("AnalyzeObservability: " + why);
  const Eigen::Index n = jacobian.cols();
  if (static_cast<Eigen::Index>(column_names.size()) != n) {
    throw std::invalid_argument("AnalyzeObservability: " + std::to_string(column_names.size()) +
                                " names for " + std::to_string(n) + " columns");
  }
  if (jacobian.rows() < n) {
    throw std::invalid_argument("AnalyzeObservability: " + std::to_string(jacobian.rows()) +
                                " residuals cannot determine " + std::to_string(n) + " parameters");
  }
  ObservabilityReport report;
  report.column_names = column_names;
  Eigen::MatrixXd scaled = jacobian;
  const double largest_norm = n > 0 ? jacobian.colwise().norm().maxCoeff() : 0.0;
  for (Eigen::Index c = 0; c < n; ++c) {
    const double norm = scaled.col(c).norm();
    // A column that is zero up to rounding must stay zero: scaling its rounding noise to unit
    // length would hide an unidentifiable parameter behind a random direction.
    if (norm > 1e-12 * largest_norm) {
      scaled.col(c) /= norm;
    } else {
      scaled.col(c).setZero();
    }
  }
  // Singular values and right singular vectors from the eigen-decomposition of the scaled
  // normal matrix Js^T Js (n x n, unit diagonal): an order of magnitude cheaper than an SVD of
  // the tall Js, and it resolves singular values down to about 1e-8 of the largest, well below
  // the 1e-6 default at which a direction counts as unidentifiable.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(scaled.transpose() * scaled);
  Eigen::VectorXd sigma(n);
  Eigen::MatrixXd V(n, n);
  for (Eigen::Index k = 0; k < n; ++k) {  // eigenvalues ascend; singular values descend
    sigma(k) = std::sqrt(std::max(0.0, eigen.eigenvalues()(n - 1 - k)));
    V.col(k) = eigen.eigenvectors().col(n - 1 - k);
  }
  report.singular_values.assign(sigma.data(), sigma.data() + sigma.size());
  const double sigma_max = n > 0 ? sigma(0) : 0.0;
  const double sigma_min = n > 0 ? sigma(n - 1) : 0.0;
  report.condition_number =
      sigma_min > 0.0 ? sigma_max / sigma_min : std::numeric_limits<double>::infinity();

  auto direction = [&](Eigen::Index k) {
    const double ratio = sigma_max > 0.0 ? sigma(k) / sigma_max : 0.0;
    const Eigen::VectorXd v = V.col(k);
    std::vector<int> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&v](int a, int b) { return std::abs(v(a)) > std::abs(v(b)); });
    UnidentifiableCombination combination;
    combination.relative_singular_value = ratio;
    combination.dominant_column = order.front();
    for (const int c : order) {
      if (std::abs(v(c)) < options.report_component && !combination.names.empty()) break;
      combination.names.push_back(column_names[static_cast<std::size_t>(c)]);
      combination.components.push_back(v(c));
    }
    return combination;
  };
  for (Eigen::Index k = 0; k < n; ++k) {
    if (sigma_max <= 0.0 || sigma(k) / sigma_max < options.unidentifiable_ratio) {
      report.unidentifiable.push_back(direction(k));
    }
  }
  if (n > 0) report.weakest = direction(n - 1);
  return report;
}

}  // namespace colocate::calib
