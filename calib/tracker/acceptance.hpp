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

// The checks, named for their figures: "heldout_position_rms_mm" (value the figure, limit
// max_position_rms_mm) and "heldout_orientation_rms_deg" (in degrees). Each fails with
// "<name> <value> > <limit>", or, in place of that, "<name>: the held-out check was not possible:
// <why>" (the held-out fit was refused), "<name>: no held-out sample lies within the correction
// table's regions and margin" (nothing to measure the table by), or "<name>: no held-out check
// (holdout_every 0; in sample <figure>)": a check that was not or could not be made is no pass
// (and then the orientation check is left out, the one reason saying why).
// holdout_every as the calibration was made with (TrackerCalibrationOptions::holdout_every).
AcceptanceVerdict AcceptTrackerCalibration(const TrackerCalibration& calibration, int holdout_every,
                                           const TrackerAcceptanceLimits& limits = {});

}  // namespace colocate::calib
