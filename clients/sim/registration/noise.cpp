#include "clients/sim/registration/noise.hpp"

#include <cmath>

#include "calib/geometry/rotation.hpp"

namespace colocate::sim {

Eigen::Vector3d MeasurementNoise::Gaussian3(double sigma) {
  if (sigma <= 0.0) return Eigen::Vector3d::Zero();
  std::normal_distribution<double> normal(0.0, sigma);
  const double x = normal(rng_);
  const double y = normal(rng_);
  const double z = normal(rng_);
  return {x, y, z};
}

Eigen::Isometry3d MeasurementNoise::NoisyPose(const Eigen::Isometry3d& X, double sigma_mm,
                                              double sigma_rad) {
  Eigen::Isometry3d noisy = X;
  const Eigen::Vector3d omega = Gaussian3(sigma_rad);
  if (omega.norm() > 0.0) noisy.linear() = X.linear() * AxisAngle(omega, omega.norm());
  noisy.translation() += Gaussian3(sigma_mm);
  return noisy;
}

ResidualDistortionField::ResidualDistortionField(double amplitude_mm, MeasurementNoise& noise)
    : amplitude_mm_(amplitude_mm) {
  if (!(amplitude_mm > 0.0)) return;
  const double k = 2.0 * calib::kPi / 300.0;
  for (int w = 0; w < 9; ++w) {
    const Eigen::Vector3d direction = noise.Gaussian3(1.0).normalized();
    waves_.push_back({k * direction, noise.Uniform(-calib::kPi, calib::kPi)});
  }
}

Eigen::Vector3d ResidualDistortionField::operator()(const Eigen::Vector3d& p_tracker) const {
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (std::size_t w = 0; w < waves_.size(); ++w) {
    b[static_cast<int>(w / 3)] +=
        amplitude_mm_ / std::sqrt(1.5) * std::sin(waves_[w].k.dot(p_tracker) + waves_[w].phase);
  }
  return b;
}

Eigen::Matrix3d AxisAngle(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

Eigen::Matrix3d LookAt(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                       const Eigen::Vector3d& up) {
  const Eigen::Vector3d back = (from - to).normalized();
  const Eigen::Vector3d right = up.cross(back).normalized();
  Eigen::Matrix3d R;
  R.col(0) = right;
  R.col(1) = back.cross(right);
  R.col(2) = back;
  return R;
}

}  // namespace colocate::sim
