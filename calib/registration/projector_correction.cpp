#include "calib/registration/projector_correction.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace colocate::calib {

int ProjectorTermCount(int degree) { return degree <= 0 ? 0 : (degree + 1) * (degree + 2) / 2; }

Eigen::VectorXd ProjectorMonomials(const Eigen::Vector2d& u, int degree) {
  Eigen::VectorXd terms(ProjectorTermCount(degree));
  int k = 0;
  for (int total = 0; total <= degree; ++total) {
    for (int i = total; i >= 0; --i) terms(k++) = std::pow(u.x(), i) * std::pow(u.y(), total - i);
  }
  return terms;
}

Eigen::Vector2d ProjectorCorrection::Apply(const Eigen::Vector2d& measured_mm) const {
  const Eigen::Vector2d projected = (homography * measured_mm.homogeneous()).hnormalized();
  if (polynomial_degree <= 0 || coefficients.cols() == 0) return projected;
  return projected +
         coefficients * ProjectorMonomials((projected - centre_mm) / scale_mm, polynomial_degree);
}

}  // namespace colocate::calib
