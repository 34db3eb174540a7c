#pragma once

// The declared measurement noise of a workbench's devices, and the chi-square test of a solve's
// residuals against it: the statistics a result is accepted by (residuals consistent with what
// the devices are known to do), instead of fixed millimetres.

#include <string>

namespace colocate::calib {

// Declared 1-sigma noise of the devices, each the standard deviation per axis (as data sheets
// state them; the 3D RMS is sqrt(3) times more). Defaults from the paper and the data sheets;
// configurable per solve (the server's `noise` option) and stored with every result that used
// it.
struct NoiseModel {
  // Tracker receiver position (mm). Default 0.76: the Fastrak's static accuracy, 0.03 in RMS.
  double tracker_position_mm = 0.76;
  // Tracker receiver orientation, per axis of the rotation vector (rad; `_deg` at the edges).
  // Default 0.15 degree (Fastrak).
  double tracker_orientation_rad = 0.15 * 3.14159265358979323846 / 180.0;
  // The calibrated PHANToM's probe tip on a target (mm). Default 0.6: the paper's "about 1 mm"
  // after calibration (section 6) as a 3D figure.
  double phantom_tip_mm = 0.6;
  // The PHANToM's probe placed on a grid point of the calibration grid (mm). Default 0.41: the
  // paper's apparatus, 0.5 +- 0.5 mm in 3D (a random direction, |N(0.5, 0.5)| long: a mean
  // square of 0.5 mm^2, a third of it per axis).
  double grid_placement_mm = 0.41;
  // A stylus tip resting in a pivot divot or on a touched point: its wobble (mm). Default 0.2.
  double tip_placement_mm = 0.2;
  // A marker on the screen, printed or projected (mm). Default 0.3: the paper's measurement
  // apparatus, 0.5 +- 0.5 mm in 3D.
  double marker_mm = 0.3;
  // A user's aim when covering a marker with the probe tip, the angle at the eye per axis
  // (rad). Default 0.0005 (about 1.7 arcmin, a little above visual acuity).
  double alignment_angle_rad = 0.0005;
  // The tracker distortion left after correction (mm): smooth, so correlated between readings
  // a few centimetres apart; readings further apart see different parts of it, so it shows in
  // a solve's residuals too. Default 0 (not declared); the tracker stage's held-out figure
  // bounds it. Pivot and touch solves add it to their covariance
  // (PivotCalibrationOptions::model_error_mm, TouchHotspotOptions::model_error_mm) and their
  // residual tests to each residual's variance (TestPivotResiduals, TestTouchResiduals).
  double residual_distortion_mm = 0.0;

  // Ceres-style validation: false with *error naming the field when a value is negative or
  // not finite, or when every value is zero (nothing to normalise by).
  bool IsValid(std::string* error) const;
};

// The upper p-quantile of the chi-square distribution with dof degrees of freedom
// (Wilson-Hilferty: at p = 0.001 about 1.7% above the exact value for 3 dof, less for more; a
// slightly lenient test).
// Throws std::invalid_argument for dof < 1 or p outside (0, 1).
double ChiSquareUpperQuantile(double p, int dof);

// A chi-square test of residuals against a noise model: chi2 the sum of squared normalised
// residuals, dof their degrees of freedom (residual components minus parameters).
// - consistent: chi2 is below the upper quantile at `significance` (the residuals are no
//   larger than the model allows; larger means a slip, an outlier or a wrong model);
// - far_below: chi2 / dof is below `far_below_ratio` (residuals less than a fifth of what the
//   model predicts by default: a unit mistake such as inches, or a noise model set too high).
struct ResidualTest {
  double chi2 = 0.0;
  int dof = 0;
  double chi2_per_dof = 0.0;
  double critical_per_dof = 0.0;  // the upper quantile / dof
  bool consistent = false;
  bool far_below = false;
  std::string ToString() const;  // "chi2/dof 1.07 (critical 1.58, 114 dof)"
};

// Options of the test. significance default 0.001 (one good result in a thousand is held back);
// far_below_ratio default 0.04 (residuals below a fifth of the model's RMS).
struct ResidualTestOptions {
  double significance = 0.001;
  double far_below_ratio = 0.04;

  // False with *error naming the field for a significance outside [1e-12, 0.5] or a ratio
  // outside [0, 1].
  bool IsValid(std::string* error) const;
};

// Throws std::invalid_argument for dof < 1, a negative or non-finite chi2, or bad options.
ResidualTest TestResiduals(double chi2, int dof, const ResidualTestOptions& options = {});

}  // namespace colocate::calib
