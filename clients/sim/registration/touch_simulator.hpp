#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "calib/geometry/rotation.hpp"
#include "calib/registration/touch_hotspot.hpp"

namespace colocate::sim {

// Options of a simulated hotspot-by-touch calibration: a glove's receiver (R3) with the pinch
// spot C at an unknown offset, touched to precisely measured points. Tracker noise defaults as
// for pivoting; `target_noise_mm` is how well the user hits the point (default 0.5 mm).
struct TouchSimulationOptions {
  unsigned seed = 1;
  int num_touches = 8;
  Eigen::Vector3d p_receiver_hotspot{12.0, -38.0, 55.0};  // truth c, mm
  double position_noise_mm = 0.8;
  double orientation_noise_rad = calib::DegToRad(0.15);
  double target_noise_mm = 0.5;
  // Side of the cube the targets are spread over, centred 300 mm from the transmitter along z.
  // Default 400 mm (touches far apart); a small cube puts them where the residual distortion
  // is correlated between touches.
  double target_spread_mm = 400.0;
  // The tracker distortion left after correction, a smooth field over the receiver positions
  // (ResidualDistortionField: RMS per axis, mm). Default 0 (off).
  double residual_distortion_mm = 0.0;
};

struct TouchSimulation {
  std::vector<calib::HotspotTouch> touches;
  Eigen::Vector3d p_receiver_hotspot = Eigen::Vector3d::Zero();  // truth
};

// Deterministic for a given seed. Targets are spread over a cube, hands in any
// orientation within 60 degrees of upright.
TouchSimulation SimulateTouches(const TouchSimulationOptions& options);

}  // namespace colocate::sim
