#pragma once

#include <Eigen/Geometry>
#include <random>
#include <vector>

namespace colocate::sim {

// Seeded Gaussian noise for simulated measurements. One instance per simulation run, so a seed
// fixes every draw. The standard deviations are per axis.
class MeasurementNoise {
 public:
  explicit MeasurementNoise(unsigned seed) : rng_(seed) {}

  std::mt19937& rng() { return rng_; }
  double Uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  // A vector with independent N(0, sigma^2) components.
  Eigen::Vector3d Gaussian3(double sigma);
  // A pose measured with position noise sigma_mm and a rotation error whose rotation vector has
  // N(0, sigma_rad^2) components, applied in the body frame: R_measured = R Exp(omega).
  Eigen::Isometry3d NoisyPose(const Eigen::Isometry3d& X, double sigma_mm, double sigma_rad);

 private:
  std::mt19937 rng_;
};

// The tracker distortion left after correction, as a smooth field over receiver positions: per
// axis a sum of three plane waves of 300 mm wavelength, random direction and phase, so the field
// has `amplitude_mm` RMS per axis. Draws its waves from `noise` only when amplitude_mm > 0, so
// simulations without it keep their draws.
class ResidualDistortionField {
 public:
  ResidualDistortionField(double amplitude_mm, MeasurementNoise& noise);
  bool empty() const { return waves_.empty(); }
  Eigen::Vector3d operator()(const Eigen::Vector3d& p_tracker) const;

 private:
  struct Wave {
    Eigen::Vector3d k;
    double phase;
  };
  double amplitude_mm_ = 0.0;
  std::vector<Wave> waves_;
};

// A rotation of `angle` about `axis` (normalised here).
Eigen::Matrix3d AxisAngle(const Eigen::Vector3d& axis, double angle);

// The rotation whose -z axis looks from `from` toward `to`, with y as close as possible to `up`
// (OpenGL camera convention: x right, y up, looking along -z).
Eigen::Matrix3d LookAt(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                       const Eigen::Vector3d& up);

}  // namespace colocate::sim
