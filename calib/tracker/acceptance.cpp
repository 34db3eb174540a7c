#include "calib/tracker/acceptance.hpp"

#include <string>
#include <utility>

namespace colocate::calib {

AcceptanceVerdict AcceptTrackerCalibration(const TrackerCalibration& calibration, int holdout_every,
                                           const TrackerAcceptanceLimits& limits) {
  const bool heldout = holdout_every > 0;
  const PoseErrorStats& gated = heldout ? calibration.heldout_after : calibration.fit_after;
  const std::string name = heldout ? "heldout_position_rms_mm" : "fit_after_position_rms_mm";
  AcceptanceCheck check = CheckAtMost(name, gated.position_rms_mm, limits.max_position_rms_mm);
  if (heldout && !calibration.heldout_unavailable.empty()) {
    check.passed = false;
    check.reason =
        name + ": the held-out check was not possible: " + calibration.heldout_unavailable;
  } else if (gated.count == 0) {
    check.passed = false;
    check.reason = name + ": no " + (heldout ? "held-out " : "") +
                   "sample lies within the correction table's regions and margin";
  }
  AcceptanceVerdict verdict;
  verdict.checks.push_back(std::move(check));
  return verdict;
}

}  // namespace colocate::calib
