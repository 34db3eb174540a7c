#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace colocate::calib {

// One touch of a hotspot (e.g. the pinch spot C of a glove) to a precisely measured point:
// the receiver pose and the touched point, both in the tracker frame.
struct HotspotTouch {
  Eigen::Isometry3d X_tracker_receiver = Eigen::Isometry3d::Identity();
  Eigen::Vector3d p_tracker_target = Eigen::Vector3d::Zero();
};

// Options for CalibrateHotspotByTouch.
struct TouchHotspotOptions {
  // Touches needed at least. One determines the offset; two or more give a residual and a
  // standard deviation. Default 2.
  int min_touches = 2;  // values below 2 count as 2
  // Model error the residuals cannot show: the tracker distortion left after correction,
  // smooth, so correlated between touches close together (per-axis RMS, mm, and the distance
  // over which it decorrelates, a Gaussian kernel, mm), as PivotCalibrationOptions has it.
  // Added to the covariance as (1/n^2) sum_ij e^2 exp(-|p_i - p_j|^2 / (2 l^2)) R_i^T R_j.
  // Default 0 (none).
  double model_error_mm = 0.0;
  double model_error_length_mm = 80.0;

  // False with *error naming the field: a negative or non-finite model error, a non-positive
  // correlation length.
  bool IsValid(std::string* error) const;
};

// The hotspot offset c in the receiver frame from R_i c + p_i = q_i (q_i the touched points).
// The least-squares solution is the mean of R_i^T (q_i - p_i).
// Invariant: residuals_mm has num_touches entries; lengths in mm.
struct TouchHotspot {
  Eigen::Vector3d p_receiver_hotspot = Eigen::Vector3d::Zero();
  // Covariance of c (receiver frame, mm^2): see CalibrateHotspotByTouch.
  Eigen::Matrix3d covariance_mm2 = Eigen::Matrix3d::Zero();
  // sqrt(diag covariance_mm2), per receiver axis.
  Eigen::Vector3d hotspot_stddev_mm = Eigen::Vector3d::Zero();
  // residuals_mm[i] = |R_i c + p_i - q_i|.
  std::vector<double> residuals_mm;
  double rms_residual_mm = 0.0;  // sqrt(mean residuals_mm^2)
  double max_residual_mm = 0.0;
  int num_touches = 0;

  std::string Report() const;
};

// Throws std::invalid_argument naming the touch for non-finite values, a matrix that is not a
// rotation, or fewer than options.min_touches touches.
TouchHotspot CalibrateHotspotByTouch(const std::vector<HotspotTouch>& touches,
                                     const TouchHotspotOptions& options = {});

}  // namespace colocate::calib
