#pragma once

#include <string>

namespace ceres {
class Problem;
}

namespace colocate::calib {

// The longest any one Ceres solve of the project may run (s): a deadline, so that a solve
// never holds the server's solver thread for long. Ceres stops at it without converging.
inline constexpr double kSolveDeadlineSeconds = 30.0;

// Solves a small dense refinement problem quietly (dense QR, Levenberg-Marquardt, no logging,
// the deadline above) and returns the number of iterations. A solver that fails, or stops
// without converging (iteration limit or deadline), gives no result: throws
// std::invalid_argument "<what>: the solver stopped without converging after N iterations
// (<Ceres' message>)" or std::runtime_error "<what>: refinement failed: <message>".
int SolveSmallProblem(ceres::Problem& problem, int max_iterations, const std::string& what);

}  // namespace colocate::calib
