#include "clients/sim/registration/view_simulator.hpp"

#include <stdexcept>

#include "clients/sim/registration/noise.hpp"

namespace colocate::sim {

ViewSimulation SimulateViewCalibration(const ViewSimulationOptions& options) {
  if (options.num_alignments < 1) {
    throw std::invalid_argument("SimulateViewCalibration: num_alignments < 1");
  }
  if (options.markers_x < 1 || options.markers_y < 1) {
    throw std::invalid_argument("SimulateViewCalibration: empty marker grid");
  }
  MeasurementNoise noise(options.seed);
  ViewSimulation sim;
  sim.p_receiver_left_eye = options.p_receiver_left_eye;
  sim.p_receiver_right_eye = options.p_receiver_right_eye;
  sim.p_receiver_eye =
      options.eye == EyeSide::kLeft ? options.p_receiver_left_eye : options.p_receiver_right_eye;
  sim.X_world_screen.linear() = AxisAngle(Eigen::Vector3d::UnitX(), -options.screen_tilt_rad);
  sim.X_world_screen.translation() = options.p_world_screen_centre;

  std::vector<Eigen::Vector3d> markers_screen;
  for (int j = 0; j < options.markers_y; ++j) {
    for (int i = 0; i < options.markers_x; ++i) {
      const double fx = options.markers_x == 1 ? 0.5 : double(i) / (options.markers_x - 1);
      const double fy = options.markers_y == 1 ? 0.5 : double(j) / (options.markers_y - 1);
      markers_screen.emplace_back((fx - 0.5) * options.marker_area_width_mm,
                                  (fy - 0.5) * options.marker_area_height_mm, 0.0);
    }
  }
  const double jitter = options.head_rotation_jitter_rad;
  for (int k = 0; k < options.num_alignments; ++k) {
    const Eigen::Vector3d p_screen_marker =
        markers_screen[static_cast<std::size_t>(k) % markers_screen.size()];
    // The head near its nominal place, facing the screen centre, turned a little at random.
    Eigen::Vector3d p_screen_receiver = options.p_screen_receiver;
    for (int a = 0; a < 3; ++a) {
      p_screen_receiver(a) +=
          noise.Uniform(-options.head_position_jitter_mm, options.head_position_jitter_mm);
    }
    const Eigen::Matrix3d R_screen_head =
        LookAt(p_screen_receiver, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY()) *
        AxisAngle(Eigen::Vector3d::UnitX(), noise.Uniform(-jitter, jitter)) *
        AxisAngle(Eigen::Vector3d::UnitY(), noise.Uniform(-jitter, jitter)) *
        AxisAngle(Eigen::Vector3d::UnitZ(), noise.Uniform(-jitter, jitter));
    Eigen::Isometry3d X_screen_head = Eigen::Isometry3d::Identity();
    X_screen_head.linear() = R_screen_head;
    X_screen_head.translation() = p_screen_receiver;
    const Eigen::Isometry3d X_world_receiver = sim.X_world_screen * X_screen_head;
    const Eigen::Vector3d p_world_marker = sim.X_world_screen * p_screen_marker;
    const Eigen::Vector3d p_world_eye = X_world_receiver * sim.p_receiver_eye;
    const double fraction = noise.Uniform(options.min_tip_fraction, options.max_tip_fraction);
    const Eigen::Vector3d p_world_tip = p_world_marker + fraction * (p_world_eye - p_world_marker);

    calib::EyeAlignment alignment;
    alignment.X_world_receiver = noise.NoisyPose(X_world_receiver, options.head_position_noise_mm,
                                                 options.head_orientation_noise_rad);
    alignment.p_world_marker = p_world_marker;
    alignment.p_world_tip = p_world_tip + noise.Gaussian3(options.tip_noise_mm);
    sim.alignments.push_back(alignment);
  }
  return sim;
}

}  // namespace colocate::sim
