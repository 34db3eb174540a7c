#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "calib/geometry/rotation.hpp"

namespace colocate::sim {

// Options of a simulated pivot calibration: a stylus with a tracker receiver, its tip resting in
// a divot, swept by hand over a cone. Noise defaults are the Polhemus Fastrak's static accuracy
// (0.8 mm and 0.15 deg RMS per axis).
struct PivotSimulationOptions {
  unsigned seed = 1;
  int num_poses = 24;
  Eigen::Vector3d p_receiver_tip{1.8, -2.4, 151.5};       // truth t, mm
  Eigen::Vector3d p_tracker_pivot{140.0, -210.0, 330.0};  // truth p, mm
  // Tilt away from the vertical, drawn area-uniformly on the cap up to this. Default 40 deg.
  double max_tilt_rad = calib::DegToRad(40.0);
  // Twist about the stylus axis, uniform in +-this. Default 60 deg.
  double max_spin_rad = calib::DegToRad(60.0);
  double position_noise_mm = 0.8;
  double orientation_noise_rad = calib::DegToRad(0.15);
  // Fraction of poses given a gross position error (the tip slipped out of the divot), and its
  // size. Defaults 0 and 15 mm.
  double outlier_fraction = 0.0;
  double outlier_magnitude_mm = 15.0;
  // What real pivot data has beyond white tracker noise (both default 0, off):
  // the tip's wobble in the divot, per pose, standard deviation per axis (mm); and the tracker
  // distortion left after correction, a smooth field over the receiver positions, sum of three
  // seeded sinusoids of 300 mm wavelength with this amplitude per axis (mm).
  double tip_placement_mm = 0.0;
  double residual_distortion_mm = 0.0;
};

// The simulated measurements and which poses were made outliers.
struct PivotSimulation {
  std::vector<Eigen::Isometry3d> X_tracker_receiver;  // measured (noisy)
  std::vector<int> outliers;
  Eigen::Vector3d p_receiver_tip = Eigen::Vector3d::Zero();   // truth
  Eigen::Vector3d p_tracker_pivot = Eigen::Vector3d::Zero();  // truth
};

// Deterministic for a given options.seed. Throws std::invalid_argument for num_poses < 1.
PivotSimulation SimulatePivoting(const PivotSimulationOptions& options);

// A pivot data set whose rotations are all about one axis (the tip traces a circle in a
// plane): the degenerate "coplanar" case the solver must refuse.
PivotSimulation SimulateSingleAxisPivoting(const PivotSimulationOptions& options);

}  // namespace colocate::sim
