#pragma once

// Whether a pivot, touch or eye calibration may be used (issue 12): its residuals consistent
// with the declared noise (residual_tests.hpp), the uncertainty of what the user cares about
// (the tip, the hotspot, the eye) below the stage's requirement, and the estimate plausible
// (within a tool's or a head's reach of its receiver). Likewise the frames: a screen
// registration's residual, a projector linearisation's residuals against the reading noise and
// the spread of a world frame's repeated origins. The server's solves and the offline
// `colocate hotspot pivot|touch`, `view eye`, `screen register|linearize` and `world frame`
// decide with these, so a result the command line writes as a candidate is one the service
// would keep a candidate.

#include <vector>

#include "calib/registration/eye_calibration.hpp"
#include "calib/registration/pivot_calibration.hpp"
#include "calib/registration/projector_linearization.hpp"
#include "calib/registration/screen_registration.hpp"
#include "calib/registration/touch_hotspot.hpp"
#include "calib/registration/world_frame.hpp"
#include "calib/solver/acceptance.hpp"
#include "calib/solver/noise_model.hpp"

namespace colocate::calib {

// The stages' limits, with the defaults the server's ActivationThresholds start from.
struct RegistrationAcceptanceLimits {
  // The largest per-axis standard deviation of a tip or hotspot offset (mm). Default 1.0.
  double max_tip_stddev_mm = 1.0;
  // A tip or hotspot lies within a tool's reach of its receiver (mm). Default 400: beyond it the
  // poses were not what the solve assumed (a pivot in inches, pooled landmarks).
  double max_tip_offset_mm = 400.0;
  // The largest per-axis standard deviation of an eye offset (mm). Default 3.0.
  double max_eye_stddev_mm = 3.0;
  // An eye lies within a head's reach of the head receiver (a receiver on the glasses or the
  // head band: ~50-120 mm). Default 150: beyond it the alignments were not chained.
  double max_eye_offset_mm = 150.0;
  // The largest RMS residual of a screen registration's touched points (mm). Default 2.0.
  double max_screen_rms_mm = 2.0;
  // The largest RMS distance of a world frame's repeated origins from their mean (mm).
  // Default 2.0.
  double max_world_origin_rms_mm = 2.0;
};

// Pivot: the residuals' chi-square (the inliers' when `robust`: a robust loss sets its outliers
// aside on purpose), checks "chi2_per_dof", "tip_stddev_mm", "tip_offset_mm". Throws
// std::invalid_argument when the test has no degrees of freedom.
AcceptanceVerdict AcceptPivot(const PivotCalibration& pivot, bool robust, const NoiseModel& noise,
                              const RegistrationAcceptanceLimits& limits = {});

// Touch: target_mm is the per-axis error of the touched points (the calibrated PHANToM tip, or a
// marker when given as coordinates); checks "chi2_per_dof", "hotspot_stddev_mm",
// "hotspot_offset_mm".
AcceptanceVerdict AcceptTouch(const TouchHotspot& hotspot, const NoiseModel& noise,
                              double target_mm, const RegistrationAcceptanceLimits& limits = {});

// Eye: the tip-to-sight-line residuals' chi-square; checks "chi2_per_dof", "eye_stddev_mm",
// "eye_offset_mm".
AcceptanceVerdict AcceptEye(const EyeCalibration& eye, const std::vector<EyeAlignment>& alignments,
                            const NoiseModel& noise,
                            const RegistrationAcceptanceLimits& limits = {});

// Screen: the touched points' RMS residual after the fit; one check "rms_residual_mm" against
// max_screen_rms_mm ("rms_residual_mm 2.53 > 2.00"). A fixed figure, not a chi-square: the
// residual holds the PHANToM's error at the touched points, which a stage upstream declares.
AcceptanceVerdict AcceptScreenRegistration(const ScreenRegistration& registration,
                                           const RegistrationAcceptanceLimits& limits = {});

// Projector linearisation: the grid's residuals after the correction against reading_mm, the
// per-axis error of reading an intersection against the sheet (TestProjectorResiduals); the
// two checks of ResidualChecks("chi2_per_dof"). Throws std::invalid_argument when the grid
// leaves the test no degrees of freedom, or for reading_mm <= 0.
AcceptanceVerdict AcceptProjectorLinearization(const std::vector<GridCorrespondence>& grid,
                                               const ProjectorLinearization& fit,
                                               double reading_mm);

// World frame: the spread of its definitions' origins (CombineWorldDefinitions); one check
// "origin_rms_mm" against max_world_origin_rms_mm. A single definition (spread 0) is taken as
// given.
AcceptanceVerdict AcceptWorldFrame(const CombinedWorldDefinition& definition,
                                   const RegistrationAcceptanceLimits& limits = {});

}  // namespace colocate::calib
