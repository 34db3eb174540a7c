#pragma once

// The uncertainty tests' figure for a pose: the perturbation from an estimate to the truth in the
// project's convention, X = (exp(dr) R, t + dt) (rotation about the parent frame's axes, absolute
// translation), and its normalised estimation error squared against a reported covariance.
#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "calib/geometry/rotation.hpp"

namespace colocate::calib::testing {

// (dr, dt) with truth = (exp(dr) R, t + dt) for the estimate (R, t).
inline Eigen::Matrix<double, 6, 1> Perturbation(const Eigen::Isometry3d& estimate,
                                                const Eigen::Isometry3d& truth) {
  Eigen::Matrix<double, 6, 1> e;
  e << LogRotation(truth.linear() * estimate.linear().transpose()),
      truth.translation() - estimate.translation();
  return e;
}

// e^T C^-1 e / 6: 1 on average for a covariance that matches the errors.
inline double NeesPerDof(const Eigen::Matrix<double, 6, 1>& e,
                         const Eigen::Matrix<double, 6, 6>& covariance) {
  return e.dot(covariance.ldlt().solve(e)) / 6.0;
}

}  // namespace colocate::calib::testing
