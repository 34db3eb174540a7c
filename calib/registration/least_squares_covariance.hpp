#pragma once

#include <Eigen/Core>
#include <vector>

namespace ceres {
class Problem;
}

namespace colocate::calib {

// Covariance of the parameters of a solved least-squares problem, from the Jacobian J at the
// solution (robust losses applied, as Ceres evaluates them):
//   cov = s^2 (J^T J)^-1,  s^2 = sum r^2 / (m - n)
// with m residuals and n parameters (the a-posteriori variance of unit weight). Rows and columns
// follow `parameter_blocks` in order. `effective_residuals` replaces m in the degrees of freedom
// when residual blocks carry redundant components (e.g. a 3-vector perpendicular to a line has
// only 2 independent components); -1 (default) uses m. Throws std::invalid_argument when
// m <= n or J^T J is singular (the parameters are not determined by the data).
Eigen::MatrixXd EstimateCovariance(ceres::Problem& problem,
                                   const std::vector<double*>& parameter_blocks,
                                   int effective_residuals = -1);

}  // namespace colocate::calib
