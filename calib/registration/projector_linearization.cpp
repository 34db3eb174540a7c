#include "calib/registration/projector_linearization.hpp"
#include "calib/geometry/error_metrics.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "calib/solver/option_checks.hpp"

namespace colocate::calib {
namespace {

int TermCount(int degree) { return ProjectorTermCount(degree); }

Eigen::VectorXd Monomials(const Eigen::Vector2d& u, int degree) {
  return ProjectorMonomials(u, degree);
}

Eigen::Vector2d ApplyHomography(const Eigen::Matrix3d& H, const Eigen::Vector2d& p) {
  const Eigen::Vector3d q = H * p.homogeneous();
  return q.hnormalized();
}

// Similarity normalising points to centroid 0 and RMS distance sqrt(2) (Hartley).
Eigen::Matrix3d Normalisation(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  double sum_sq = 0.0;
  for (const auto& p : points) sum_sq += (p - mean).squaredNorm();
  const double rms = std::sqrt(sum_sq / static_cast<double>(points.size()));
  if (!(rms > 1e-9)) throw std::invalid_argument("projector linearisation: all points coincide");
  const double s = std::sqrt(2.0) / rms;
  Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
  T(0, 0) = s;
  T(1, 1) = s;
  T(0, 2) = -s * mean.x();
  T(1, 2) = -s * mean.y();
  return T;
}

void CheckGrid(const std::vector<GridCorrespondence>& grid, int needed) {
  if (static_cast<int>(grid.size()) < needed) {
    throw std::invalid_argument("projector linearisation: " + std::to_string(grid.size()) +
                                " grid points given, the model needs at least " +
                                std::to_string(needed));
  }
  for (std::size_t i = 0; i < grid.size(); ++i) {
    if (!grid[i].measured_mm.allFinite() || !grid[i].ideal_mm.allFinite()) {
      throw std::invalid_argument("projector linearisation: grid point " + std::to_string(i) +
                                  " is not finite");
    }
  }
}

ProjectorCorrection Fit(const std::vector<GridCorrespondence>& grid, int degree) {
  ProjectorCorrection correction;
  correction.homography = FitHomography(grid);
  correction.polynomial_degree = degree;
  const int terms = TermCount(degree);
  if (terms == 0) return correction;
  std::vector<Eigen::Vector2d> projected;
  for (const auto& g : grid)
    projected.push_back(ApplyHomography(correction.homography, g.measured_mm));
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : projected) mean += p;
  mean /= static_cast<double>(projected.size());
  double max_extent = 0.0;
  for (const auto& p : projected)
    max_extent = std::max(max_extent, (p - mean).cwiseAbs().maxCoeff());
  correction.centre_mm = mean;
  correction.scale_mm = max_extent > 0.0 ? max_extent : 1.0;
  const int n = static_cast<int>(grid.size());
  Eigen::MatrixXd A(n, terms);
  Eigen::MatrixXd b(n, 2);
  for (int i = 0; i < n; ++i) {
    A.row(i) = Monomials((projected[i] - mean) / correction.scale_mm, degree).transpose();
    b.row(i) = (grid[i].ideal_mm - projected[i]).transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd sigma = svd.singularValues();
  if (sigma(sigma.size() - 1) < 1e-9 * sigma(0)) {
    throw std::invalid_argument(
        "projector linearisation: the grid points do not determine a "
        "degree-" +
        std::to_string(degree) +
        " polynomial (too few distinct rows and columns); use a lower "
        "degree or a denser grid");
  }
  correction.coefficients = svd.solve(b).transpose();
  return correction;
}

ErrorMetrics CorrectionErrors(const std::vector<GridCorrespondence>& grid,
                              const ProjectorCorrection& c) {
  ErrorAccumulator errors;
  for (const auto& g : grid) errors.Add((c.Apply(g.measured_mm) - g.ideal_mm).norm());
  return errors.Metrics();
}

}  // namespace

Eigen::Matrix3d FitHomography(const std::vector<GridCorrespondence>& grid) {
  CheckGrid(grid, 4);
  std::vector<Eigen::Vector2d> from;
  std::vector<Eigen::Vector2d> to;
  for (const auto& g : grid) {
    from.push_back(g.measured_mm);
    to.push_back(g.ideal_mm);
  }
  const Eigen::Matrix3d T_from = Normalisation(from);
  const Eigen::Matrix3d T_to = Normalisation(to);
  const int n = static_cast<int>(grid.size());
  Eigen::MatrixXd A(2 * n, 9);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p = T_from * from[i].homogeneous();
    const Eigen::Vector3d q = T_to * to[i].homogeneous();
    A.row(2 * i) << 0, 0, 0, -q.z() * p.transpose(), q.y() * p.transpose();
    A.row(2 * i + 1) << q.z() * p.transpose(), 0, 0, 0, -q.x() * p.transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::VectorXd sigma = svd.singularValues();
  // A has rank 8 for a unique projective map; rank below 8 means collinear points.
  if (sigma(7) < 1e-8 * sigma(0)) {
    throw std::invalid_argument(
        "projector linearisation: the grid points are (nearly) collinear, "
        "a projective map is undetermined");
  }
  const Eigen::VectorXd h = svd.matrixV().col(8);
  Eigen::Matrix3d H_normalised;
  H_normalised << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  Eigen::Matrix3d H = T_to.inverse() * H_normalised * T_from;
  return H / H(2, 2);
}

bool ProjectorLinearizationOptions::IsValid(std::string* error) const {
  namespace c = option_checks;
  return (polynomial_degree >= 0 && polynomial_degree <= kMaxProjectorPolynomialDegree) ||
         c::Fail("polynomial_degree",
                 "expected 0.." + std::to_string(kMaxProjectorPolynomialDegree) + ", got " +
                     std::to_string(polynomial_degree),
                 error);
}

ProjectorLinearization FitProjectorCorrection(const std::vector<GridCorrespondence>& grid,
                                              const ProjectorLinearizationOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("projector linearisation: " + why);
  const int degree = options.polynomial_degree;
  CheckGrid(grid, std::max(4, TermCount(degree) + 3));
  ProjectorLinearization result;
  result.num_points = static_cast<int>(grid.size());
  result.correction = Fit(grid, degree);
  ProjectorCorrection identity;
  result.rms_uncorrected_mm = CorrectionErrors(grid, identity).rms_mm;
  result.rms_projective_mm = CorrectionErrors(grid, Fit(grid, 0)).rms_mm;
  const ErrorMetrics corrected = CorrectionErrors(grid, result.correction);
  result.rms_corrected_mm = corrected.rms_mm;
  result.max_corrected_mm = corrected.max_mm;
  if (options.cross_validate) {
    ErrorAccumulator held_out;
    for (std::size_t i = 0; i < grid.size(); ++i) {
      std::vector<GridCorrespondence> others = grid;
      others.erase(others.begin() + static_cast<long>(i));
      const ProjectorCorrection c = Fit(others, degree);
      held_out.Add((c.Apply(grid[i].measured_mm) - grid[i].ideal_mm).norm());
    }
    result.leave_one_out_rms_mm = held_out.Rms();
  }
  return result;
}

std::string ProjectorLinearization::Report() const {
  std::ostringstream out;
  out << "projector linearisation: " << num_points << " grid points, projective + degree "
      << correction.polynomial_degree << " polynomial\n"
      << "  |corrected - ideal| rms: uncorrected " << rms_uncorrected_mm << " mm, projective "
      << rms_projective_mm << " mm, full " << rms_corrected_mm << " mm (max " << max_corrected_mm
      << " mm), leave-one-out " << leave_one_out_rms_mm << " mm\n";
  return out.str();
}

}  // namespace colocate::calib
