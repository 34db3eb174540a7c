#pragma once

// Whether a tracker calibration may be used (issue 12): the corrected position and orientation
// errors of samples the correction table did not see (every holdout_every-th sample held out of a
// second fit) below the stage's requirement. The in-sample fit is never the gate: a table fitted
// without a held-out check (holdout_every 0) can say nothing of the readings between its samples
// (0.002 mm in sample, 10.9 mm held out, with smoothing 0 and 25 mm spacing) and stays a
// candidate. The server's tracker solve and the offline `colocate tracker calibrate` decide with
// this, so a result the command line writes as a candidate is one the service would keep a
// candidate.

#include "calib/geometry/rotation.hpp"
#include "calib/solver/acceptance.hpp"
#include "calib/solver/noise_model.hpp"
#include "calib/tracker/tracker_calibration.hpp"

namespace colocate::calib {

// The tracker stage's limits, with the defaults the server's ActivationThresholds start from.
struct TrackerAcceptanceLimits {
  // The largest corrected position RMS (mm), held out. Default 2.0 (the product's "within a
  // millimetre or two").
  double max_position_rms_mm = 2.0;
  // The largest corrected orientation RMS (rad), held out. Default 1 degree: the eyes sit some
  // 100 mm from the head receiver, where 1 degree moves them by 1.7 mm (the position limit); a
  // Fastrak corrected within its 0.15 degree noise reads 0.2-0.4 degree held out.
  double max_orientation_rms_rad = DegToRad(1.0);

  // False with *error naming the field for a limit that is not a finite number > 0.
  // AcceptTrackerCalibration throws std::invalid_argument for it.
  bool IsValid(std::string* error) const;
};

// The registration's residuals (its near-source samples after the fit) against the declared
// tracker noise: chi2 = sum_i |p_i|^2 / v_p,i + |w_i|^2 / v_r,i, p_i and w_i the position and
// rotation residuals of sample i, v its components' predicted variance: the noise model's
// per-axis tracker figures (tracker_position_mm, tracker_orientation_rad) squared, plus the
// near-source distortion the registration declared (per-axis RMS; none when not declared), plus
// the share of the calibrated PHANToM's error the declared stylus pose uncertainty leaves in it
// (Registration::SampleResidual::stylus_jacobian). chi2_per_dof is chi2 / (6 N - 12); the
// distortion and the stylus poses' error are shared between readings, so the test's degrees of
// freedom are the effective ones (Satterthwaite, from the residuals' predicted covariance; 6 N -
// 12 with white noise alone), which `dof` reports, and `chi2` is scaled to them (chi2 / (6 N -
// 12) * dof), so that chi2_per_dof and critical_per_dof compare as for any other test.
// With the table's figure as the declared distortion (CalibrateTracker's default), an error
// coherent over the near-source shell cannot be told from distortion and widens the test; a
// slip partway through a session, its samples spread over the shell, does not.
// A registration left with residuals much larger than the Fastrak's noise saw a slip of the
// rigid link, a bent stylus mount or data of another workbench; its poses would carry that
// error into every later stage. Throws std::invalid_argument for fewer than 3 near-source
// residuals, sizes that do not match or invalid options.
ResidualTest TestRegistrationResiduals(const Registration& registration, const NoiseModel& noise,
                                       const ResidualTestOptions& options = {});

// The checks, named for their figures: "heldout_position_rms_mm" (value the figure, limit
// max_position_rms_mm) and "heldout_orientation_rms_deg" (in degrees). Each fails with
// "<name> <value> > <limit>", or, in place of that, "<name>: the held-out check was not possible:
// <why>" (the held-out fit was refused), "<name>: no held-out sample lies within the correction
// table's regions and margin" (nothing to measure the table by), or "<name>: no held-out check
// (holdout_every 0; in sample <figure>)": a check that was not or could not be made is no pass
// (and then the orientation check is left out, the one reason saying why); then the
// registration's residual test (TestRegistrationResiduals; its figure in residual_test) as
// "registration_chi2_per_dof" and "registration_chi2_per_dof_min" (ResidualChecks), which
// fails, saying so, when the registration has no residuals to test.
// holdout_every as the calibration was made with (TrackerCalibrationOptions::holdout_every);
// noise the declared model the registration was weighted by.
AcceptanceVerdict AcceptTrackerCalibration(const TrackerCalibration& calibration, int holdout_every,
                                           const NoiseModel& noise,
                                           const TrackerAcceptanceLimits& limits = {});

}  // namespace colocate::calib
