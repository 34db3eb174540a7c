#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "calib/geometry/rotation.hpp"

namespace colocate::calib {

// One alignment of view calibration: the user, looking with one eye, holds the PHANToM
// calibration tool tip so that it covers a physical marker on the screen. The eye then lies on
// the line through the marker and the tip. All three are in one common frame ("world": the
// tracker frame once tracker and PHANToM are registered).
struct EyeAlignment {
  Eigen::Isometry3d X_world_receiver = Eigen::Isometry3d::Identity();  // head receiver pose R2
  Eigen::Vector3d p_world_marker = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_world_tip = Eigen::Vector3d::Zero();
};

// Options for CalibrateEye.
struct EyeCalibrationOptions {
  // Alignments needed at least (two non-parallel lines fix a point). Default 3.
  int min_alignments = 3;
  // The solve is refused when EyeCalibration::line_spread_rad is below this: nearly parallel
  // lines leave the eye's position along them undetermined. Default 5 degrees.
  double min_line_spread_rad = DegToRad(5.0);
  // A tip closer than this to its marker gives no usable line direction. Default 20 mm.
  double min_marker_tip_distance_mm = 20.0;
  // Refine by minimising the tip-to-sight-line distances (the tool tip is where the measurement
  // noise is). Default true; false keeps the linear (eye-to-line) solution.
  bool refine = true;
  // Levenberg-Marquardt iterations of the refinement. Default 50.
  int max_iterations = 50;
  // Errors every alignment shares, which the residuals cannot show (model error: the upstream
  // stages' own errors, smooth over the few centimetres the alignments span), as per-axis
  // standard deviations in the alignments' frame, mm: the tool tip's (the PHANToM table's),
  // the head receiver's position (the corrected tracker's), and one moving tip and receiver
  // together (the registration of the frame both are expressed in; the markers stay). Each is
  // propagated through the solve (a difference quotient per axis) and added to covariance_mm2.
  // A shared tip error is magnified at the eye by |eye - marker| / |tip - marker|, some three
  // times at a workbench. Default 0: the covariance of the alignment noise alone.
  double shared_tip_mm = 0.0;
  double shared_head_mm = 0.0;
  double shared_frame_mm = 0.0;

  // False with *error naming the field: min_alignments < 2, a negative spread, distance or
  // shared error, fewer than 1 iteration.
  bool IsValid(std::string* error) const;
};

// The eye offset (centre of projection) in the head receiver frame, from alignments.
// Invariant: the per-alignment vectors have num_alignments entries; lengths in mm.
struct EyeCalibration {
  Eigen::Vector3d p_receiver_eye = Eigen::Vector3d::Zero();  // e_L or e_R (the final estimate)
  Eigen::Vector3d eye_stddev_mm = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance_mm2 = Eigen::Matrix3d::Zero();  // all of it: the noise's and shared
  // The part of covariance_mm2 from the shared errors of EyeCalibrationOptions (zero without
  // them): the other eye, calibrated with the same upstream stages, has much the same error, so
  // a consumer that uses both eyes (the predicted colocation error) treats it as common to both.
  Eigen::Matrix3d shared_covariance_mm2 = Eigen::Matrix3d::Zero();
  Eigen::Vector3d linear_p_receiver_eye = Eigen::Vector3d::Zero();  // linear least squares

  // eye_to_line_mm[i]: distance from the eye in the world, X_world_receiver[i] * p_receiver_eye, to
  // the line through marker i and tip i. rms_eye_to_line_mm = sqrt(mean eye_to_line_mm^2).
  std::vector<double> eye_to_line_mm;
  double rms_eye_to_line_mm = 0.0;
  double max_eye_to_line_mm = 0.0;
  // tip_to_sight_line_mm[i]: distance from tip i to the line through marker i and the eye (the
  // refined objective). rms_tip_to_sight_line_mm = sqrt(mean tip_to_sight_line_mm^2).
  std::vector<double> tip_to_sight_line_mm;
  double rms_tip_to_sight_line_mm = 0.0;

  // sqrt(lambda_min((1/n) sum (I - d_i d_i^T))) with d_i the line directions in the head
  // receiver frame: about the RMS angle (rad) of the lines from their mean direction; 0 when all
  // lines are parallel.
  double line_spread_rad = 0.0;
  // sigma_max / sigma_min of the 2n x 3 linear system (two unit constraint rows per line).
  double condition_number = 0.0;
  int num_alignments = 0;
  int refinement_iterations = 0;

  std::string Report() const;
};

// Solves the linear least squares of the two constraints per alignment (eye on the line), then
// refines. Throws std::invalid_argument naming the alignment and the reason for non-finite
// values, non-rotation matrices, tips on their markers, too few alignments, or lines whose
// spread is below options.min_line_spread_rad (all nearly parallel).
EyeCalibration CalibrateEye(const std::vector<EyeAlignment>& alignments,
                            const EyeCalibrationOptions& options = {});

}  // namespace colocate::calib
