#include "calib/tracker/acceptance.hpp"

#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "calib/solver/option_checks.hpp"

namespace colocate::calib {

namespace {

// One held-out check of `figure` (held out, or in sample when there is no held-out fit).
AcceptanceCheck HeldOutCheck(const std::string& name, double heldout, double in_sample,
                             double limit, const TrackerCalibration& calibration,
                             int holdout_every) {
  AcceptanceCheck check = CheckAtMost(name, heldout, limit);
  if (holdout_every <= 0) {
    check.value = in_sample;
    check.passed = false;
    std::ostringstream why;
    why << name << ": no held-out check (holdout_every 0; in sample " << std::fixed
        << std::setprecision(3) << in_sample
        << "): the fit's own samples say nothing of the readings between them";
    check.reason = why.str();
  } else if (!calibration.heldout_unavailable.empty()) {
    check.passed = false;
    check.reason =
        name + ": the held-out check was not possible: " + calibration.heldout_unavailable;
  } else if (calibration.heldout_after.count == 0) {
    check.passed = false;
    check.reason =
        name + ": no held-out sample lies within the correction table's regions and margin";
  }
  return check;
}

}  // namespace

bool TrackerAcceptanceLimits::IsValid(std::string* error) const {
  namespace c = option_checks;
  return c::Positive(max_position_rms_mm, "max_position_rms_mm", error) &&
         c::Positive(max_orientation_rms_rad, "max_orientation_rms_rad", error);
}

AcceptanceVerdict AcceptTrackerCalibration(const TrackerCalibration& calibration, int holdout_every,
                                           const TrackerAcceptanceLimits& limits) {
  std::string why;
  if (!limits.IsValid(&why)) throw std::invalid_argument("tracker acceptance: " + why);
  AcceptanceVerdict verdict;
  verdict.checks.push_back(HeldOutCheck("heldout_position_rms_mm",
                                        calibration.heldout_after.position_rms_mm,
                                        calibration.fit_after.position_rms_mm,
                                        limits.max_position_rms_mm, calibration, holdout_every));
  const bool measured = holdout_every > 0 && calibration.heldout_unavailable.empty() &&
                        calibration.heldout_after.count > 0;
  if (!measured) return verdict;  // no held-out figure at all: the one reason says why
  verdict.checks.push_back(HeldOutCheck(
      "heldout_orientation_rms_deg", RadToDeg(calibration.heldout_after.orientation_rms_rad),
      RadToDeg(calibration.fit_after.orientation_rms_rad), RadToDeg(limits.max_orientation_rms_rad),
      calibration, holdout_every));
  return verdict;
}

}  // namespace colocate::calib
