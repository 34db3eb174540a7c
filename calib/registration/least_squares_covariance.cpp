#include "calib/registration/least_squares_covariance.hpp"

#include <ceres/crs_matrix.h>
#include <ceres/problem.h>

#include <Eigen/Cholesky>
#include <stdexcept>
#include <string>

namespace colocate::calib {

Eigen::MatrixXd EstimateCovariance(ceres::Problem& problem,
                                   const std::vector<double*>& parameter_blocks,
                                   int effective_residuals) {
  ceres::Problem::EvaluateOptions options;
  options.parameter_blocks = parameter_blocks;
  double cost = 0.0;
  std::vector<double> residuals;
  ceres::CRSMatrix crs;
  if (!problem.Evaluate(options, &cost, &residuals, nullptr, &crs)) {
    throw std::invalid_argument("EstimateCovariance: the problem could not be evaluated");
  }
  const int m = effective_residuals > 0 ? effective_residuals : crs.num_rows;
  const int n = crs.num_cols;
  if (m <= n) {
    throw std::invalid_argument("EstimateCovariance: " + std::to_string(m) + " residuals for " +
                                std::to_string(n) +
                                " parameters leave no degrees of freedom for a variance estimate");
  }
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, n);
  for (int row = 0; row < crs.num_rows; ++row) {
    for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k) J(row, crs.cols[k]) = crs.values[k];
  }
  const Eigen::MatrixXd JtJ = J.transpose() * J;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(JtJ);
  if (ldlt.info() != Eigen::Success || ldlt.vectorD().minCoeff() <= 1e-12 * JtJ.norm()) {
    throw std::invalid_argument(
        "EstimateCovariance: J^T J is singular, the parameters are not determined by the data");
  }
  const double variance = 2.0 * cost / static_cast<double>(m - n);
  return variance * ldlt.solve(Eigen::MatrixXd::Identity(n, n));
}

}  // namespace colocate::calib
