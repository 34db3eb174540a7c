#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "calib/geometry/rotation.hpp"
#include "calib/solver/robust_loss.hpp"

namespace colocate::calib {

// Options for CalibratePivot. Defaults are for a hand-pivoted stylus read by a magnetic tracker.
struct PivotCalibrationOptions {
  // Poses needed at least. Default 4 (3 is the algebraic minimum for rotations about two axes).
  int min_poses = 4;
  // The solve is refused when PivotCalibration::angular_spread_rad is below this. With residual
  // noise sigma per axis, the tip's standard deviation in its worst direction is about
  // sigma / (spread * sqrt(n)), so 10 degrees keeps a dozen poses at ~1 mm for ~1 mm noise.
  // Default 10 degrees.
  double min_angular_spread_rad = DegToRad(10.0);
  // Robust loss on each pose's residual length for the nonlinear refinement. Default none.
  RobustLoss loss;
  // Poses whose residual |R_i t + p_i - p| exceeds this are reported as outliers. 0 (default)
  // means 3 * loss.scale_mm with a robust loss and 3 * rms_residual_mm without one.
  double outlier_threshold_mm = 0.0;
  // Levenberg-Marquardt iterations of the refinement. Default 50.
  int max_iterations = 50;
  // Model error the residuals cannot show: the tracker distortion left after correction,
  // smooth over the sweep, so correlated between poses (per-axis RMS, mm, and the distance over
  // which it decorrelates, a Gaussian kernel, mm). Added to the covariance by the sandwich
  // (J^T J)^-1 J^T C J (J^T J)^-1, C_ij = e^2 exp(-|p_i - p_j|^2 / (2 l^2)) I. Default 0 (none):
  // the reported covariance is then the white-noise one, which real data shows 2-4x too small.
  double model_error_mm = 0.0;
  double model_error_length_mm = 80.0;

  // False with *error naming the field: min_poses < 3, a negative spread or threshold, a loss
  // scale that is not positive, fewer than 1 iteration, a negative model error or a
  // non-positive correlation length.
  bool IsValid(std::string* error) const;
};

// Result of pivot calibration: the stylus tip T in its receiver frame and the fixed pivot point
// in the tracker frame, from receiver poses taken while the tip rests in a divot.
// Model: R_i t + p_i = p for every pose i, with X_tracker_receiver[i] = (R_i, p_i).
// Invariant: every per-pose vector has num_poses entries; all lengths are in mm.
struct PivotCalibration {
  Eigen::Vector3d p_receiver_tip = Eigen::Vector3d::Zero();   // t (the refined estimate)
  Eigen::Vector3d p_tracker_pivot = Eigen::Vector3d::Zero();  // p (the refined estimate)
  Eigen::Vector3d tip_stddev_mm = Eigen::Vector3d::Zero();    // sqrt(diag cov t)
  Eigen::Vector3d pivot_stddev_mm = Eigen::Vector3d::Zero();  // sqrt(diag cov p)
  // Covariance of [t; p]: s^2 (sum_i w_i J_i^T J_i)^-1, J_i = [R_i  -I], w_i the robust weight
  // (1 without a robust loss), s^2 = sum over inliers |r_i|^2 / (3 n_inliers - 6), plus the
  // model error's sandwich term when PivotCalibrationOptions::model_error_mm > 0.
  Eigen::Matrix<double, 6, 6> covariance_mm2 = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Vector3d linear_p_receiver_tip = Eigen::Vector3d::Zero();   // before refinement
  Eigen::Vector3d linear_p_tracker_pivot = Eigen::Vector3d::Zero();  // before refinement

  // residuals_mm[i] = |R_i t + p_i - p|, the distance between the tip seen in pose i and the
  // pivot, at the refined estimate.
  std::vector<double> residuals_mm;
  // sqrt(mean_i residuals_mm[i]^2) over all poses: a root-mean-square of distances. Not the
  // mean distance, which is reported separately as mean_residual_mm.
  double rms_residual_mm = 0.0;
  double mean_residual_mm = 0.0;  // mean_i residuals_mm[i]
  double max_residual_mm = 0.0;   // max_i residuals_mm[i]
  // Indices of poses with residuals_mm[i] > outlier_threshold_mm, and the RMS over the others.
  std::vector<int> outliers;
  double outlier_threshold_mm = 0.0;
  double inlier_rms_residual_mm = 0.0;

  // sqrt(lambda_min((1/n) sum (R_i - Rbar)^T (R_i - Rbar))), Rbar the entrywise mean rotation:
  // the RMS displacement per mm of lever of the least-moved receiver direction. For small
  // rotations it is the RMS rotation angle (rad) about the axes perpendicular to that direction;
  // it is zero for a single static pose or rotations about one axis.
  double angular_spread_rad = 0.0;
  // sigma_max / sigma_min of the linear system [R_i  -I] [t; p] = -p_i.
  double linear_condition_number = 0.0;
  int num_poses = 0;
  int refinement_iterations = 0;
  std::string loss = "none";

  // Human-readable multi-line report with units.
  std::string Report() const;
};

// Solves the linear least squares R_i t - p = -p_i for (t, p), then refines it with Ceres (the
// same squares, or a robust loss). Throws std::invalid_argument naming the pose and the reason
// for a non-finite position, a matrix that is not a rotation, too few poses, or rotations
// whose angular spread is below options.min_angular_spread_rad.
PivotCalibration CalibratePivot(const std::vector<Eigen::Isometry3d>& X_tracker_receiver,
                                const PivotCalibrationOptions& options = {});

// The angular spread defined in PivotCalibration::angular_spread_rad (rotations assumed valid).
double RotationSpread(const std::vector<Eigen::Matrix3d>& rotations);

}  // namespace colocate::calib
