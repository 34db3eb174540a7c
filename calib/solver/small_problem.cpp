#include "calib/solver/small_problem.hpp"

#include <ceres/ceres.h>

#include <stdexcept>

namespace colocate::calib {

int SolveSmallProblem(ceres::Problem& problem, int max_iterations, const std::string& what) {
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = max_iterations;
  solver_options.logging_type = ceres::SILENT;
  solver_options.max_solver_time_in_seconds = kSolveDeadlineSeconds;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  if (!summary.IsSolutionUsable()) {
    throw std::runtime_error(what + ": refinement failed: " + summary.message);
  }
  if (summary.termination_type != ceres::CONVERGENCE) {
    throw std::invalid_argument(what + ": the solver stopped without converging after " +
                                std::to_string(summary.iterations.size() - 1) + " iterations (" +
                                summary.message + ")");
  }
  return static_cast<int>(summary.iterations.size());
}

}  // namespace colocate::calib
