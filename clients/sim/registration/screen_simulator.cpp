#include "clients/sim/registration/screen_simulator.hpp"

#include <cmath>
#include <stdexcept>

#include "clients/sim/registration/noise.hpp"

namespace colocate::sim {

ScreenSimulation SimulateScreenTouches(const ScreenSimulationOptions& options) {
  MeasurementNoise noise(options.seed);
  ScreenSimulation sim;
  sim.X_screen_phantom.linear() =
      AxisAngle(options.phantom_rotation_axis, options.phantom_rotation_rad);
  sim.X_screen_phantom.translation() = options.p_screen_phantom;
  const Eigen::Isometry3d X_phantom_screen = sim.X_screen_phantom.inverse();
  const std::pair<const char*, calib::ScreenCorner> corners[] = {
      {"lower_left", calib::ScreenCorner::kLowerLeft},
      {"lower_right", calib::ScreenCorner::kLowerRight},
      {"upper_right", calib::ScreenCorner::kUpperRight},
      {"upper_left", calib::ScreenCorner::kUpperLeft}};
  auto touch = [&](const std::string& label, const Eigen::Vector2d& p_screen) {
    calib::ScreenTouch t;
    t.p_screen_mm = p_screen;
    t.p_phantom = X_phantom_screen * Eigen::Vector3d(p_screen.x(), p_screen.y(), 0.0) +
                  noise.Gaussian3(options.touch_noise_mm);
    sim.labels.push_back(label);
    sim.touches.push_back(t);
  };
  for (const auto& [label, corner] : corners) {
    touch(label, calib::ScreenCornerPosition(corner, options.width_mm, options.height_mm));
  }
  for (int k = 0; k < options.extra_markers; ++k) {
    touch("marker" + std::to_string(k),
          Eigen::Vector2d(noise.Uniform(-0.45, 0.45) * options.width_mm,
                          noise.Uniform(-0.45, 0.45) * options.height_mm));
  }
  return sim;
}

WorldSimulation SimulateWorldDefinitions(const WorldSimulationOptions& options) {
  if (options.definitions < 1) {
    throw std::invalid_argument("SimulateWorldDefinitions: need at least one definition");
  }
  MeasurementNoise noise(options.seed);
  WorldSimulation sim;
  sim.X_screen_world.linear() =
      Eigen::AngleAxisd(options.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  sim.X_screen_world.translation() = options.p_screen_origin;
  const Eigen::Vector3d x_local = options.axis_length_mm * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d y_local =
      options.axis_length_mm *
      Eigen::Vector3d(std::cos(options.axis_angle_rad), std::sin(options.axis_angle_rad), 0.0);
  for (int i = 0; i < options.definitions; ++i) {
    const Eigen::Vector3d o =
        sim.X_screen_world.translation() + noise.Gaussian3(options.touch_noise_mm);
    const Eigen::Vector3d x =
        sim.X_screen_world * x_local + noise.Gaussian3(options.touch_noise_mm);
    const Eigen::Vector3d y =
        sim.X_screen_world * y_local + noise.Gaussian3(options.touch_noise_mm);
    sim.definitions.push_back({o, x - o, y - o});
  }
  return sim;
}

Eigen::Vector2d ProjectorDistortion::Apply(const Eigen::Vector2d& ideal_mm) const {
  const Eigen::Vector2d keyed = (keystone * ideal_mm.homogeneous()).hnormalized();
  return keyed * (1.0 + radial_k_per_mm2 * keyed.squaredNorm());
}

ProjectorGridSimulation SimulateProjectorGrid(const ProjectorGridOptions& options) {
  if (options.columns < 2 || options.rows < 2) {
    throw std::invalid_argument("SimulateProjectorGrid: need at least 2 columns and 2 rows");
  }
  MeasurementNoise noise(options.seed);
  ProjectorGridSimulation sim;
  // Keystone: y-dependent horizontal scale, about (1 + keystone) at the top edge.
  sim.distortion.keystone << 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0,
      -options.keystone / (options.height_mm / 2.0), 1.0;
  const double corner_radius_sq =
      (options.width_mm * options.width_mm + options.height_mm * options.height_mm) / 4.0;
  sim.distortion.radial_k_per_mm2 =
      options.corner_radial_displacement_mm / std::sqrt(corner_radius_sq) / corner_radius_sq;
  for (int r = 0; r < options.rows; ++r) {
    for (int c = 0; c < options.columns; ++c) {
      const Eigen::Vector2d ideal((double(c) / (options.columns - 1) - 0.5) * options.width_mm,
                                  (double(r) / (options.rows - 1) - 0.5) * options.height_mm);
      calib::GridCorrespondence g;
      g.ideal_mm = ideal;
      const Eigen::Vector3d n = noise.Gaussian3(options.reading_noise_mm);
      g.measured_mm = sim.distortion.Apply(ideal) + n.head<2>();
      sim.grid.push_back(g);
    }
  }
  return sim;
}

}  // namespace colocate::sim
