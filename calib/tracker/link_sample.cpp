#include "calib/tracker/link_sample.hpp"

#include <cmath>
#include <stdexcept>

namespace colocate::calib {
namespace {

void CheckPose(const Eigen::Isometry3d& X, std::size_t index, const char* field) {
  const Eigen::Matrix4d& m = X.matrix();
  if (!m.allFinite()) {
    throw std::invalid_argument("sample " + std::to_string(index) + ": " + field +
                                " has a non-finite entry");
  }
  const Eigen::Matrix3d R = X.linear();
  const double orthonormality =
      (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthonormality > 1e-6 || std::abs(R.determinant() - 1.0) > 1e-6) {
    throw std::invalid_argument("sample " + std::to_string(index) + ": " + field +
                                " rotation is not a proper rotation");
  }
}

}  // namespace

void ValidateLinkSamples(const std::vector<LinkSample>& samples) {
  for (std::size_t i = 0; i < samples.size(); ++i) {
    CheckPose(samples[i].X_phantom_stylus, i, "X_phantom_stylus");
    CheckPose(samples[i].X_transmitter_receiver_measured, i, "X_transmitter_receiver_measured");
  }
}

Eigen::Isometry3d MakePose(const Eigen::Vector3d& translation_mm, const Eigen::Quaterniond& q) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.normalized().toRotationMatrix();
  X.translation() = translation_mm;
  return X;
}

Eigen::Matrix3d ExpRotation(const Eigen::Vector3d& rotation_vector_rad) {
  const double angle = rotation_vector_rad.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, rotation_vector_rad / angle).toRotationMatrix();
}

Eigen::Vector3d LogRotation(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace colocate::calib
