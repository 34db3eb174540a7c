#pragma once

// Whether a PHANToM calibration may be used (issue 12): accepted by statistics against the
// declared noise, by the uncertainty of what the user cares about (the tip over the sampled
// workspace) and by plausibility, never by an in-sample figure. The server's phantom solve and
// `colocate phantom calibrate` decide with this one function, so a result the command line
// calls a candidate is one the service would keep a candidate.

#include <string>
#include <vector>

#include "calib/phantom/validation.hpp"
#include "calib/solver/acceptance.hpp"
#include "calib/solver/noise_model.hpp"

namespace colocate::calib {

// Options of AcceptPhantomCalibration, with the defaults the server and the command line use.
struct PhantomAcceptanceOptions {
  // Per-axis noise of placing the probe on a grid point: NoiseModel::grid_placement_mm.
  double grid_placement_mm = NoiseModel{}.grid_placement_mm;
  // The chi-square test's significance and lower bound (ResidualTestOptions' defaults).
  ResidualTestOptions residual_test;
  // The stage's requirement on the held-out tip distance RMS (mm). Default 2.0: the
  // workbench's "within a millimetre or two".
  double heldout_rms_mm = 2.0;
  // The predicted tip uncertainty over the sampled workspace (mm, 3D): sqrt of the mean over
  // the sampled poses of tr(C_tip), C_tip the tip covariance the estimate's covariance gives
  // there. Default 1.0: half the requirement, so the estimate's own uncertainty takes at most a
  // quarter of its variance.
  double max_tip_std_dev_mm = 1.0;
  // The condition number of the scaled Jacobian (ObservabilityReport) above which the data do
  // not determine the table. Default 200. The paper rejected its bench-only grid at "larger
  // than 150" and accepted both grids at 70; with this project's Jacobi scaling and the grid
  // poses among the columns the same two arrangements measure 175-340 and 115-165 in the
  // simulated workbench (tilts 40-70 deg, seeds 1-8), so the paper's 100 is the warning
  // (PhantomCalibrationOptions::condition_warning) and 200 the refusal.
  double condition_limit = 200.0;
  // Plausibility against the starting model (Table 2's rows and the probe as designed): an
  // estimated length (a of rows 1-7, d of rows 2-7) within this of the model's (mm; default 10:
  // ten times a machining tolerance, far below a unit mistake), a twist (alpha, beta of rows
  // 1-7) within angle_tolerance_rad (default 10 degrees). Not checked: the base row (measured
  // by hand), d1 (it slides with the base along joint 1's axis, a weak direction of the data)
  // and the gammas (encoder offsets from a manual reset; the probe's mounting angle).
  double length_tolerance_mm = 10.0;
  double angle_tolerance_rad = DegToRad(10.0);

  // False with *error naming the field for a non-positive or non-finite value, or bad
  // residual-test options.
  bool IsValid(std::string* error) const;
};

// The verdict on one calibration. residual_test: the held-out residuals against what the noise
// and the estimate's own uncertainty predict, chi2 = sum_i d_i^2 / (s^2 + tr(C_tip,i) / 3), 3 dof
// per held-out sample (the fit's residuals, 3 n - p dof, when nothing was held out).
struct PhantomAcceptance : AcceptanceVerdict {
  bool heldout = false;             // residual_test is over held-out samples
  int outliers = 0;                 // fitted residuals a robust loss set aside (no hold-out only)
  double tip_std_dev_mm = 0.0;      // 3D, RMS over the sampled poses (the gated figure)
  double tip_std_dev_max_mm = 0.0;  // the worst axis at the worst sampled pose (reported)
};

// Decides on `calibration` of `samples` (joint angles in the table convention, the order
// CalibrateAndValidate was given) started from `model`. Throws std::invalid_argument for invalid
// options or a validation that does not match the samples. A fit without a covariance is a
// candidate (check "covariance"), not an error.
PhantomAcceptance AcceptPhantomCalibration(const PhantomModel& model,
                                           const std::vector<GridSample>& samples,
                                           const ValidatedCalibration& calibration,
                                           const PhantomAcceptanceOptions& options = {});

}  // namespace colocate::calib
