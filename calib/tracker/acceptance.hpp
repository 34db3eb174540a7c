#pragma once

// Whether a tracker calibration may be used (issue 12): the corrected position error of samples
// the correction table did not see (every holdout_every-th sample held out of a second fit),
// never the in-sample fit when a held-out figure exists, below the stage's requirement. The
// server's tracker solve and the offline `colocate tracker calibrate` decide with this, so a
// result the command line writes as a candidate is one the service would keep a candidate.

#include "calib/solver/acceptance.hpp"
#include "calib/tracker/tracker_calibration.hpp"

namespace colocate::calib {

// The tracker stage's limit, with the default the server's ActivationThresholds start from.
struct TrackerAcceptanceLimits {
  // The largest corrected position RMS (mm): held out, or in-sample when holdout_every is 0.
  // Default 2.0 (the product's "within a millimetre or two").
  double max_position_rms_mm = 2.0;
};

// One check, named for its figure: "heldout_position_rms_mm" (holdout_every > 0) or
// "fit_after_position_rms_mm" (0), value the figure, limit max_position_rms_mm. It fails with
// "<name> <value> > <limit>", or, in place of that, "<name>: the held-out check was not
// possible: <why>" (the held-out fit was refused) or "<name>: no [held-out ]sample lies within
// the correction table's regions and margin" (nothing to measure the table by): a check that
// could not be made is no pass. holdout_every as the calibration was made with
// (TrackerCalibrationOptions::holdout_every).
AcceptanceVerdict AcceptTrackerCalibration(const TrackerCalibration& calibration, int holdout_every,
                                           const TrackerAcceptanceLimits& limits = {});

}  // namespace colocate::calib
