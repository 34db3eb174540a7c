#include "calib/geometry/rotation.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace colocate::calib {

Eigen::Quaterniond QuaternionFromWxyz(double w, double x, double y, double z,
                                      const std::string& what, const RotationTolerance& tolerance) {
  if (!std::isfinite(w) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
    throw std::invalid_argument(what + ": quaternion has a non-finite component");
  }
  Eigen::Quaterniond q(w, x, y, z);
  const double norm = q.norm();
  if (std::abs(norm - 1.0) > tolerance.quaternion_norm) {
    throw std::invalid_argument(what + ": quaternion is not unit (norm " + std::to_string(norm) +
                                ", tolerance " + std::to_string(tolerance.quaternion_norm) + ")");
  }
  q.coeffs() /= norm;
  return q;
}

Eigen::Matrix3d ValidatedRotation(const Eigen::Matrix3d& R, const std::string& what,
                                  const RotationTolerance& tolerance) {
  if (!R.allFinite()) throw std::invalid_argument(what + ": rotation has a non-finite entry");
  const double orthonormality_error =
      (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double det = R.determinant();
  if (orthonormality_error > tolerance.matrix_orthonormality ||
      std::abs(det - 1.0) > tolerance.matrix_orthonormality) {
    throw std::invalid_argument(what + ": matrix is not a rotation (max |R^T R - I| " +
                                std::to_string(orthonormality_error) + ", det " +
                                std::to_string(det) + ")");
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

double RotationAngleBetween(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b) {
  return Eigen::AngleAxisd(R_a.transpose() * R_b).angle();
}

}  // namespace colocate::calib
