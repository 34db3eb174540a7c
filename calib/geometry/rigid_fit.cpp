#include "calib/geometry/rigid_fit.hpp"
#include "calib/geometry/error_metrics.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>
#include <string>

namespace colocate::calib {

bool RigidFitOptions::IsValid(std::string* error) const {
  std::string why;
  if (min_points < 3) {
    why = "min_points: expected at least 3, got " + std::to_string(min_points);
  } else if (!(min_conditioning >= 0.0 && min_conditioning <= 1.0)) {
    why = "min_conditioning: expected a number in [0, 1], got " + std::to_string(min_conditioning);
  }
  if (why.empty()) return true;
  if (error != nullptr) *error = why;
  return false;
}

RigidFit FitRigid(const std::vector<Eigen::Vector3d>& points_a,
                  const std::vector<Eigen::Vector3d>& points_b, const RigidFitOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("FitRigid: " + why);
  if (points_a.size() != points_b.size()) {
    throw std::invalid_argument("FitRigid: point sets differ in size (" +
                                std::to_string(points_a.size()) + " vs " +
                                std::to_string(points_b.size()) + ")");
  }
  const int n = static_cast<int>(points_a.size());
  if (n < options.min_points) {
    throw std::invalid_argument("FitRigid: " + std::to_string(n) + " point pairs given, at least " +
                                std::to_string(options.min_points) + " needed");
  }
  Eigen::Vector3d mean_a = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_b = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    if (!points_a[i].allFinite() || !points_b[i].allFinite()) {
      throw std::invalid_argument("FitRigid: point pair " + std::to_string(i) +
                                  " has a non-finite coordinate");
    }
    mean_a += points_a[i];
    mean_b += points_b[i];
  }
  mean_a /= n;
  mean_b /= n;

  Eigen::Matrix3d cross = Eigen::Matrix3d::Zero();  // sum (a - mean_a)(b - mean_b)^T
  for (int i = 0; i < n; ++i) {
    cross += (points_a[i] - mean_a) * (points_b[i] - mean_b).transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cross, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d sigma = svd.singularValues();
  RigidFit fit;
  fit.conditioning = sigma(0) > 0.0 ? sigma(1) / sigma(0) : 0.0;
  if (fit.conditioning < options.min_conditioning) {
    throw std::invalid_argument(
        "FitRigid: the points are (nearly) collinear, the rotation about their line is "
        "undetermined (singular value ratio " +
        std::to_string(fit.conditioning) + ")");
  }
  // Umeyama: R = U diag(1, 1, sign) V^T, with sign correcting a reflection.
  Eigen::Matrix3d correction = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) correction(2, 2) = -1.0;
  const Eigen::Matrix3d R_a_b = svd.matrixU() * correction * svd.matrixV().transpose();
  fit.X_a_b.linear() = R_a_b;
  fit.X_a_b.translation() = mean_a - R_a_b * mean_b;

  ErrorAccumulator residuals;
  for (int i = 0; i < n; ++i) residuals.Add((fit.X_a_b * points_b[i] - points_a[i]).norm());
  fit.rms_residual = residuals.Rms();
  return fit;
}

}  // namespace colocate::calib
