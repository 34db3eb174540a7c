#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "calib/registration/projector_linearization.hpp"
#include "calib/registration/screen_registration.hpp"
#include "calib/registration/world_frame.hpp"

namespace colocate::sim {

// Options of a simulated screen registration: the calibrated PHANToM touches the four screen
// corners (and optionally extra markers at random screen positions). Noise: 0.5 mm per axis.
struct ScreenSimulationOptions {
  unsigned seed = 1;
  double width_mm = 1200.0;
  double height_mm = 900.0;
  int extra_markers = 0;
  double touch_noise_mm = 0.5;
  // Truth pose of the PHANToM base in the screen frame: mounted above the surface, turned.
  Eigen::Vector3d p_screen_phantom{40.0, 180.0, 650.0};
  Eigen::Vector3d phantom_rotation_axis{0.3, -1.0, 0.2};
  double phantom_rotation_rad = 2.6;
};

struct ScreenSimulation {
  std::vector<std::string> labels;  // "lower_left", ..., or "marker<k>"
  std::vector<calib::ScreenTouch> touches;
  Eigen::Isometry3d X_screen_phantom = Eigen::Isometry3d::Identity();  // truth
};

ScreenSimulation SimulateScreenTouches(const ScreenSimulationOptions& options);

// Options of a simulated world frame definition (paper 4.4): the calibrated PHANToM touches, on
// the screen surface, the frame's origin and one point on each of its x and y axes,
// `definitions` times, each touch within touch_noise_mm per axis of where it was meant. The
// default noise is the declared one (calib::TouchedScreenPointVariance of the default noise
// model: sqrt(0.6^2 + 0.3^2) mm per axis).
struct WorldSimulationOptions {
  unsigned seed = 1;
  int definitions = 1;
  double axis_length_mm = 150.0;
  double touch_noise_mm = 0.6708;
  // Truth: the frame's origin on the screen and its turn about the screen normal.
  Eigen::Vector3d p_screen_origin{120.0, -80.0, 0.0};
  double yaw_rad = 0.5;
  // The angle between the true x and y axes as touched (pi/2: perpendicular).
  double axis_angle_rad = 1.5707963267948966;
};

struct WorldSimulation {
  // As touched: origin, and x and y axis point minus origin (axes as points).
  std::vector<calib::WorldFrameDefinition> definitions;
  Eigen::Isometry3d X_screen_world = Eigen::Isometry3d::Identity();  // truth
};

WorldSimulation SimulateWorldDefinitions(const WorldSimulationOptions& options);

// A projector's distortion of the screen image: a keystone (projective) part and a radial cubic
// (pincushion for k > 0) about the image centre. Apply maps where a point is meant to be
// (ideal) to where it appears (measured).
struct ProjectorDistortion {
  Eigen::Matrix3d keystone = Eigen::Matrix3d::Identity();
  double radial_k_per_mm2 = 0.0;
  Eigen::Vector2d Apply(const Eigen::Vector2d& ideal_mm) const;
};

// Options of a simulated linearisation grid on a transparent sheet.
struct ProjectorGridOptions {
  unsigned seed = 1;
  double width_mm = 1200.0;
  double height_mm = 900.0;
  int columns = 13;
  int rows = 10;
  // Keystone: the top of the image wider by this fraction; radial: displacement at the corner.
  double keystone = 0.02;
  double corner_radial_displacement_mm = 6.0;
  double reading_noise_mm = 0.3;  // per axis, reading intersections against the sheet
};

struct ProjectorGridSimulation {
  std::vector<calib::GridCorrespondence> grid;
  ProjectorDistortion distortion;  // truth
};

ProjectorGridSimulation SimulateProjectorGrid(const ProjectorGridOptions& options);

}  // namespace colocate::sim
