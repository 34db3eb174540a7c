#include "clients/sim/registration/pivot_simulator.hpp"

#include <cmath>
#include <stdexcept>

#include "clients/sim/registration/noise.hpp"

namespace colocate::sim {
namespace {

PivotSimulation Measure(const PivotSimulationOptions& options,
                        const std::vector<Eigen::Matrix3d>& rotations, MeasurementNoise& noise) {
  PivotSimulation sim;
  sim.p_receiver_tip = options.p_receiver_tip;
  sim.p_tracker_pivot = options.p_tracker_pivot;
  // The residual distortion field (drawn only when asked for, so other simulations keep their
  // draws).
  const ResidualDistortionField distortion(options.residual_distortion_mm, noise);
  for (std::size_t i = 0; i < rotations.size(); ++i) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = rotations[i];
    Eigen::Vector3d p_pivot = options.p_tracker_pivot;
    if (options.tip_placement_mm > 0.0) p_pivot += noise.Gaussian3(options.tip_placement_mm);
    X.translation() = p_pivot - rotations[i] * options.p_receiver_tip;
    Eigen::Isometry3d measured =
        noise.NoisyPose(X, options.position_noise_mm, options.orientation_noise_rad);
    if (!distortion.empty()) measured.translation() += distortion(X.translation());
    if (noise.Uniform(0.0, 1.0) < options.outlier_fraction) {
      const Eigen::Vector3d direction = noise.Gaussian3(1.0).normalized();
      measured.translation() += options.outlier_magnitude_mm * direction;
      sim.outliers.push_back(static_cast<int>(i));
    }
    sim.X_tracker_receiver.push_back(measured);
  }
  return sim;
}

}  // namespace

PivotSimulation SimulatePivoting(const PivotSimulationOptions& options) {
  if (options.num_poses < 1) throw std::invalid_argument("SimulatePivoting: num_poses < 1");
  MeasurementNoise noise(options.seed);
  // The stylus points down into the divot: receiver +z (toward the tip) along tracker -z.
  const Eigen::Matrix3d R_down = AxisAngle(Eigen::Vector3d::UnitX(), calib::kPi);
  std::vector<Eigen::Matrix3d> rotations;
  const double cos_max = std::cos(options.max_tilt_rad);
  for (int i = 0; i < options.num_poses; ++i) {
    const double azimuth = noise.Uniform(-calib::kPi, calib::kPi);
    const double tilt = std::acos(noise.Uniform(cos_max, 1.0));
    const double spin = noise.Uniform(-options.max_spin_rad, options.max_spin_rad);
    const Eigen::Vector3d tilt_axis(std::cos(azimuth), std::sin(azimuth), 0.0);
    rotations.push_back(AxisAngle(tilt_axis, tilt) * R_down *
                        AxisAngle(Eigen::Vector3d::UnitZ(), spin));
  }
  return Measure(options, rotations, noise);
}

PivotSimulation SimulateSingleAxisPivoting(const PivotSimulationOptions& options) {
  if (options.num_poses < 1) {
    throw std::invalid_argument("SimulateSingleAxisPivoting: num_poses < 1");
  }
  MeasurementNoise noise(options.seed);
  const Eigen::Matrix3d R_down = AxisAngle(Eigen::Vector3d::UnitX(), calib::kPi);
  std::vector<Eigen::Matrix3d> rotations;
  for (int i = 0; i < options.num_poses; ++i) {
    const double angle = noise.Uniform(-options.max_tilt_rad, options.max_tilt_rad);
    rotations.push_back(AxisAngle(Eigen::Vector3d::UnitX(), angle) * R_down);
  }
  PivotSimulationOptions noiseless = options;
  noiseless.orientation_noise_rad = 0.0;  // noise would add a tiny spread about other axes
  return Measure(noiseless, rotations, noise);
}

}  // namespace colocate::sim
