#pragma once

// Whether a pivot, touch or eye calibration may be used (issue 12): its residuals consistent
// with the declared noise (residual_tests.hpp), the uncertainty of what the user cares about
// (the tip, the hotspot, the eye) below the stage's requirement, and the estimate plausible
// (within a tool's or a head's reach of its receiver). Likewise the frames: a screen
// registration's and a world frame's touches against the declared touch noise, the predicted
// error at the screen's corners and over the world frame's workspace, their plausibility, and
// a projector linearisation's residuals against the reading noise. The server's solves and the
// offline `colocate hotspot pivot|touch`, `view eye`, `screen register|linearize` and `world frame`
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
  // Screen: the largest predicted error (3D RMS) of a point registered at one of the screen's
  // corners, from the registration's covariance (MaxScreenCornerStddevMm), mm. Default 1.5: the
  // colocation requirement is a millimetre or two, and the corners are where it is worst.
  double max_screen_corner_stddev_mm = 1.5;
  // Plausibility: the screen's width and height those of a display (mm). Default 100..3000:
  // outside, the size was given in another unit or is not this screen's.
  double min_screen_size_mm = 100.0;
  double max_screen_size_mm = 3000.0;
  // Plausibility: the PHANToM base within this distance of the screen centre (mm). Default
  // 2000: the arm reaches the surface it was registered on.
  double max_screen_phantom_distance_mm = 2000.0;
  // World: the largest predicted error (3D RMS) of a point of the frame's workspace (its origin
  // and the points world_workspace_radius_mm along each local axis, MaxWorldWorkspaceStddevMm),
  // mm. Default 3.0, over a workspace of radius 150 mm: a world frame's error moves an
  // application's visual and haptic objects together (both are placed through it), so it does
  // not part them; it misplaces them against the physical landmarks the frame was touched on.
  // One definition touched with the declared noise predicts about 2.2 mm at 150 mm.
  double max_world_point_stddev_mm = 3.0;
  double world_workspace_radius_mm = 150.0;
  // Plausibility: the given y axis at most this far from perpendicular to the x axis (rad;
  // `_deg` at the edges). Default 10 degrees: beyond, the axis points were not on the axes meant.
  double max_world_y_adjustment_rad = 10.0 * 3.14159265358979323846 / 180.0;
  // Plausibility: the origin within this distance of the parent frame's origin (the screen
  // centre), mm. Default 1500: an application's frame lies on or near the workbench.
  double max_world_origin_offset_mm = 1500.0;

  // False with *error naming the field for a limit that is not a finite number > 0, or a screen
  // size range with min above max. Every Accept* below throws std::invalid_argument for it.
  bool IsValid(std::string* error) const;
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

// Screen: (a) the touched points' residuals against the declared noise (TestScreenResiduals:
// the calibrated PHANToM tip and the marker or corner, noise.phantom_tip_mm and marker_mm), the
// checks "chi2_per_dof" and "chi2_per_dof_min"; (b) "corner_stddev_mm", the largest predicted
// error at the screen's corners, at most max_screen_corner_stddev_mm; (c) plausibility:
// "screen_width_mm" and "screen_height_mm" within the display sizes, "phantom_distance_mm" (the
// PHANToM base from the screen centre). Throws std::invalid_argument when the test has no
// degrees of freedom.
AcceptanceVerdict AcceptScreenRegistration(const ScreenRegistration& registration,
                                           const NoiseModel& noise,
                                           const RegistrationAcceptanceLimits& limits = {});

// Projector linearisation: the grid's residuals after the correction against reading_mm, the
// per-axis error of reading an intersection against the sheet (TestProjectorResiduals); the
// two checks of ResidualChecks("chi2_per_dof"). Throws std::invalid_argument when the grid
// leaves the test no degrees of freedom, or for reading_mm <= 0.
AcceptanceVerdict AcceptProjectorLinearization(const std::vector<GridCorrespondence>& grid,
                                               const ProjectorLinearization& fit,
                                               double reading_mm);

// World frame: (a) with several definitions, their origins' spread against the declared noise
// (TestWorldResiduals), "chi2_per_dof" and "chi2_per_dof_min" (one definition leaves nothing
// to test: it is judged by (b) and (c) alone); (b) "point_stddev_mm", the largest predicted
// error over the workspace from `covariance` (WorldFrameCovariance with the declared touch
// noise), at most max_world_point_stddev_mm; (c) plausibility: "y_adjustment_deg" (how far y
// was turned to be perpendicular to x) and "origin_offset_mm" (the origin from the parent's).
AcceptanceVerdict AcceptWorldFrame(const CombinedWorldDefinition& definition,
                                   const WorldFrame& frame,
                                   const Eigen::Matrix<double, 6, 6>& covariance,
                                   const NoiseModel& noise,
                                   const RegistrationAcceptanceLimits& limits = {});

}  // namespace colocate::calib
