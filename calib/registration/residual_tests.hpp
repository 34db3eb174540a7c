#pragma once

// The chi-square tests of the registration solves against the declared noise model: what each
// residual should be, given the devices that produced it, and whether the observed residuals
// are consistent with that (calib/solver/noise_model.hpp).

#include <vector>

#include "calib/registration/eye_calibration.hpp"
#include "calib/registration/pivot_calibration.hpp"
#include "calib/registration/projector_linearization.hpp"
#include "calib/registration/screen_registration.hpp"
#include "calib/registration/touch_hotspot.hpp"
#include "calib/registration/world_frame.hpp"
#include "calib/solver/noise_model.hpp"

namespace colocate::calib {

// The expected per-axis variance (mm^2) of a tracked point at lever `lever_mm` from its
// receiver: the position noise plus the orientation noise swept over the lever (a rotation
// vector error of s per axis moves the point by s |lever| sqrt(2) in 3D, sqrt(2/3) per axis).
double TrackedPointVariance(const NoiseModel& noise, double lever_mm);

// The per-axis variance (mm^2) of a point on the screen surface (a corner, a marker, a world
// frame's origin or axis point) touched with the calibrated PHANToM's probe:
// phantom_tip^2 (the calibrated tip on a target) + marker^2 (where the point itself is).
double TouchedScreenPointVariance(const NoiseModel& noise);

// Screen registration: r_i = X_screen_phantom p_i - (x_i, y_i, 0), three components each of
// variance TouchedScreenPointVariance; dof = 3 n - 6 (the six of the rigid pose). Throws
// std::invalid_argument without degrees of freedom or when the model predicts 0.
ResidualTest TestScreenResiduals(const ScreenRegistration& registration, const NoiseModel& noise,
                                 const ResidualTestOptions& options = {});

// World frame, repeated definitions: the origins about their mean, three components each of
// variance TouchedScreenPointVariance; dof = 3 (n - 1) (sum |o_i - mean|^2 = n origin_rms^2).
// The axis points are not tested (a repeated touch of "a point on the x axis" need not be the
// same point). Throws std::invalid_argument for fewer than two definitions.
ResidualTest TestWorldResiduals(const CombinedWorldDefinition& combined, const NoiseModel& noise,
                                const ResidualTestOptions& options = {});

// Pivot: r_i = R_i t + p_i - p, three components each of variance
// TrackedPointVariance(|t|) + tip_placement^2 + residual_distortion^2 (an upper bound: the fit
// absorbs the distortion the poses share); dof = 3 n - 6. Throws std::invalid_argument
// without degrees of freedom.
ResidualTest TestPivotResiduals(const PivotCalibration& pivot, const NoiseModel& noise,
                                const ResidualTestOptions& options = {});

// Touch: r_i = R_i c + p_i - q_i, per-axis variance TrackedPointVariance(|c|) +
// tip_placement^2 + target_mm^2 + residual_distortion^2 (target_mm: the per-axis error of the
// touched points, the calibrated PHANToM tip or the given coordinates); dof = 3 n - 3.
ResidualTest TestTouchResiduals(const TouchHotspot& hotspot, const NoiseModel& noise,
                                double target_mm, const ResidualTestOptions& options = {});

// Eye alignment i: the tip's distance from the sight line through marker M_i and the eye E_i
// (the refined objective, two components). With D = |E_i - M_i| and d = |P_i - M_i|, the
// per-axis variance across the line is
//   phantom_tip^2 + marker^2 (1 - d/D)^2 + head^2 (d/D)^2 + (aim (D - d))^2,
// head^2 = TrackedPointVariance(|e|): the tip's own error, the marker's and the eye's carried
// to the tip, and the user's aim. dof = 2 n - 3. The eye-to-line distance grows with D/d; this
// does not, which is why it is the figure tested.
ResidualTest TestEyeResiduals(const EyeCalibration& eye,
                              const std::vector<EyeAlignment>& alignments, const NoiseModel& noise,
                              const ResidualTestOptions& options = {});

// Projector linearisation: r_i = C(m_i) - ideal_i, two components each of variance
// reading_mm^2 (the per-axis error of reading intersection i against the sheet, whose lines are
// taken as exact; C's Jacobian is within a few percent of the identity for a projector, so the
// reading error carries through unscaled); dof = 2 n - 8 for the projective map alone, else
// 2 n - (2 + 2 T), T = (d+1)(d+2)/2: the polynomial's constant and linear terms are an affine map
// already, so of the projective map only its two projective parameters add to the polynomial's. A
// degree too low for the raster's bends leaves residuals the reading noise cannot explain. Throws
// std::invalid_argument without degrees of freedom or for reading_mm <= 0.
ResidualTest TestProjectorResiduals(const std::vector<GridCorrespondence>& grid,
                                    const ProjectorCorrection& correction, double reading_mm,
                                    const ResidualTestOptions& options = {});

}  // namespace colocate::calib
