#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "calib/geometry/rotation.hpp"
#include "calib/registration/eye_calibration.hpp"

namespace colocate::sim {

enum class EyeSide { kLeft, kRight };

// Options of a simulated view calibration. The world frame is the tracker frame; the screen is
// a tilted workbench surface in it; physical markers on the screen are precisely known. The
// user, one eye closed, moves the PHANToM tool tip until it covers a marker. Noise defaults:
// head receiver 0.8 mm / 0.15 deg per axis (Fastrak), tool tip 0.5 mm per axis (PHANToM).
struct ViewSimulationOptions {
  unsigned seed = 1;
  int num_alignments = 12;
  EyeSide eye = EyeSide::kLeft;
  // Truth eye offsets in the head receiver frame (x right, y up, z back), mm.
  Eigen::Vector3d p_receiver_left_eye{-31.6, -42.0, 24.0};
  Eigen::Vector3d p_receiver_right_eye{32.3, -41.2, 23.1};
  // Screen in the world frame: origin, tilt about world x. Defaults: 30 deg tilt.
  Eigen::Vector3d p_world_screen_centre{0.0, 0.0, 0.0};
  double screen_tilt_rad = calib::DegToRad(30.0);
  // Markers on a grid of this size (screen x, y), mm, markers_x by markers_y.
  double marker_area_width_mm = 600.0;
  double marker_area_height_mm = 400.0;
  int markers_x = 3;
  int markers_y = 3;
  // Nominal head receiver position in screen coordinates, and its random motion.
  Eigen::Vector3d p_screen_receiver{0.0, -150.0, 620.0};
  double head_position_jitter_mm = 60.0;                    // uniform +- per axis
  double head_rotation_jitter_rad = calib::DegToRad(10.0);  // uniform +- about each axis
  // The tip is held at this fraction of the way from the marker to the eye.
  double min_tip_fraction = 0.3;
  double max_tip_fraction = 0.6;
  double head_position_noise_mm = 0.8;
  double head_orientation_noise_rad = calib::DegToRad(0.15);
  double tip_noise_mm = 0.5;
};

struct ViewSimulation {
  std::vector<calib::EyeAlignment> alignments;               // measured (noisy)
  Eigen::Vector3d p_receiver_eye = Eigen::Vector3d::Zero();  // truth for the simulated eye
  Eigen::Vector3d p_receiver_left_eye = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_receiver_right_eye = Eigen::Vector3d::Zero();
  Eigen::Isometry3d X_world_screen = Eigen::Isometry3d::Identity();
};

// Deterministic for a given options.seed. Throws std::invalid_argument for num_alignments < 1
// or an empty marker grid.
ViewSimulation SimulateViewCalibration(const ViewSimulationOptions& options);

}  // namespace colocate::sim
