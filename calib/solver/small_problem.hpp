#pragma once

#include <string>

namespace ceres {
class Problem;
}

namespace colocate::calib {

// Solves a small dense refinement problem quietly (dense QR, Levenberg-Marquardt, no logging)
// and returns the number of iterations. Throws std::runtime_error "<what>: refinement failed:
// <Ceres' message>" when the solution is not usable.
int SolveSmallProblem(ceres::Problem& problem, int max_iterations, const std::string& what);

}  // namespace colocate::calib
