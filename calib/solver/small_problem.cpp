#include "calib/solver/small_problem.hpp"

#include <ceres/ceres.h>

#include <stdexcept>

namespace colocate::calib {

int SolveSmallProblem(ceres::Problem& problem, int max_iterations, const std::string& what) {
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = max_iterations;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  if (!summary.IsSolutionUsable()) {
    throw std::runtime_error(what + ": refinement failed: " + summary.message);
  }
  return static_cast<int>(summary.iterations.size());
}

}  // namespace colocate::calib
