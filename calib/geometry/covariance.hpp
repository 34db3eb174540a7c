#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

// The one covariance path of the small least-squares problems (pivot, screen registration, eye
// offsets): the information matrix J^T J (weighted where a robust loss applies) is built by the
// stage, this turns it into the covariance of the parameters.
namespace colocate::calib {

// The a-posteriori variance of unit weight s^2 = sum_sq / (residuals - parameters). Throws
// std::invalid_argument naming `what` when residuals <= parameters (no degrees of freedom).
double VarianceOfUnitWeight(double sum_sq, int residuals, int parameters, const std::string& what);

// cov = variance * information^-1. Throws std::invalid_argument naming `what` when the
// information matrix is not symmetric positive definite to 1e-12 of its norm (the data do not
// determine the parameters).
Eigen::MatrixXd CovarianceFromInformation(const Eigen::MatrixXd& information, double variance,
                                          const std::string& what);

// Checks what carries an upstream model's parameter covariance into a stage (the chained
// stages' Declare*Uncertainty): `parameter_covariance` finite and K x K, one Jacobian (Rows x K,
// finite) per one of the `expected` `items`. Throws std::invalid_argument starting with `what`
// and naming the offending field otherwise.
template <int Rows>
void CheckCarriedCovariance(
    const Eigen::MatrixXd& parameter_covariance,
    const std::vector<Eigen::Matrix<double, Rows, Eigen::Dynamic>>& jacobians, std::size_t expected,
    const std::string& items, const std::string& what) {
  const Eigen::Index K = parameter_covariance.rows();
  if (parameter_covariance.cols() != K || !parameter_covariance.allFinite()) {
    throw std::invalid_argument(what +
                                ": parameter_covariance must be a finite square matrix, is " +
                                std::to_string(parameter_covariance.rows()) + " x " +
                                std::to_string(parameter_covariance.cols()));
  }
  if (jacobians.size() != expected) {
    throw std::invalid_argument(what + ": " + std::to_string(jacobians.size()) +
                                " jacobians for the " + std::to_string(expected) + " " + items);
  }
  for (std::size_t i = 0; i < jacobians.size(); ++i) {
    if (jacobians[i].cols() != K || !jacobians[i].allFinite()) {
      throw std::invalid_argument(what + ": jacobians[" + std::to_string(i) + "] must be finite, " +
                                  std::to_string(Rows) + " x " + std::to_string(K) + ", is " +
                                  std::to_string(Rows) + " x " +
                                  std::to_string(jacobians[i].cols()));
    }
  }
}

}  // namespace colocate::calib
