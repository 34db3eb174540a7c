#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

// The colocation error a user can expect, predicted from what each stage of the chain declares
// about its own error (issue 12: "propagate the uncertainty through the chain to the colocation
// error"). The paper's end product is that the PHANToM tip and the image the user sees of it
// meet; every stage's error moves one of the three things that decide where the user sees the
// tip (calib/visual/colocation.hpp): the drawn tip (PHANToM table, screen registration), the
// modelled eyes (tracker, eye offsets, screen registration) and the images on the screen
// (projector linearisation). The prediction draws those errors from their declared
// distributions over a viewing geometry and measures the distance between the perceived point
// and the tip, exactly as the demo measures it against a simulated truth: a Monte Carlo
// propagation with a fixed seed (so a profile published twice carries the same figure), not a
// linearisation, because equation (8)'s displacement depends on depth and eye geometry.
namespace colocate::calib {

// What each stage declares about its error, as the prediction consumes it. Every figure is a
// standard deviation or an RMS of a zero-mean error, mm or rad, finite and >= 0.
struct ChainUncertainty {
  // The drawn tip's error from the PHANToM table: sqrt(mean tr C_tip) over the workspace
  // (PhantomAcceptance::tip_std_dev_mm), a 3-D RMS spread evenly over the axes.
  double phantom_tip_mm = 0.0;
  // The screen registration X_screen_phantom = (exp(dr) R, t + dt): the covariance of
  // (dr rad about the screen axes, dt mm), ScreenRegistration::covariance (symmetric positive
  // semi-definite; rotation and translation are strongly correlated, since the PHANToM base the
  // rotation turns about, p_screen_phantom_mm, lies far from the touched screen).
  Eigen::Matrix<double, 6, 6> screen_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Vector3d p_screen_phantom_mm = Eigen::Vector3d::Zero();
  // The head receiver's pose as the corrected tracker gives it in the PHANToM frame: a 3-D RMS
  // position error (the tracker's held-out corrected RMS) spread evenly over the axes, and a
  // per-axis orientation standard deviation.
  double head_position_mm = 0.0;
  double head_orientation_rad = 0.0;
  // The eye offsets in the head receiver frame (paper 4.4) and their covariances, each split
  // into the eye's own part (its alignment noise: independent between the eyes) and the part
  // from errors both eyes share (EyeCalibration::shared_covariance_mm2: the upstream stages'
  // errors, common to the two eyes' calibrations). All symmetric positive semi-definite. Shared
  // errors matter less than independent ones: they move the perceived point by equation (8)'s
  // E_z / A_z, where a difference between the eyes changes the disparity and so the depth.
  Eigen::Vector3d p_receiver_left_eye_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_receiver_right_eye_mm = Eigen::Vector3d::Zero();
  Eigen::Matrix3d left_eye_covariance_mm2 = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d right_eye_covariance_mm2 = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d left_eye_shared_covariance_mm2 = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d right_eye_shared_covariance_mm2 = Eigen::Matrix3d::Zero();
  // The user's head frame H in the receiver frame (HeadFrame::X_receiver_head: origin between
  // the eyes, x toward the right eye, y up): how the receiver sits on this user's head, so that
  // the eyes face the screen whatever the mount. Must be rigid.
  Eigen::Isometry3d X_receiver_head = Eigen::Isometry3d::Identity();
  // Where an image appears on the screen against where it was meant: the linearisation's
  // leave-one-out RMS, a 2-D RMS spread evenly over x and y. The projector's residual
  // distortion is smooth, so the two images of one point move together.
  double projector_mm = 0.0;

  // False, with the first offending field and its value in *why, for a non-finite or negative
  // figure, a non-finite eye offset, a covariance that is not symmetric positive semi-definite,
  // or a head frame that is not rigid.
  bool IsValid(std::string* why) const;
};

// Where the prediction is evaluated: the viewing geometry in the screen frame (mm, the screen
// is z = 0, the viewer at z > 0). Head frames (the point between the eyes, facing the screen)
// and tips are drawn uniformly in boxes about their centres. The defaults describe a seated user of
// the paper's workbench: the head 620 mm in front of the screen and 150 mm below its centre, turned
// up to 10 degrees about x and y, and tips 130-230 mm in front of the screen over 400 x 280 mm, the
// PHANToM's reach there.
struct ColocationGeometry {
  Eigen::Vector3d p_screen_head_mm{0.0, -150.0, 620.0};
  Eigen::Vector3d head_half_extent_mm{60.0, 60.0, 60.0};
  double head_tilt_rad = 0.17453292519943295;  // 10 degrees
  Eigen::Vector3d p_screen_tip_mm{0.0, 0.0, 180.0};
  Eigen::Vector3d tip_half_extent_mm{200.0, 140.0, 50.0};
  int samples = 2000;     // Monte Carlo draws; the RMS's relative error is about 1/sqrt(2 n)
  unsigned seed = 20061;  // fixed: the same inputs give the same prediction

  // False, naming the field, for a non-finite entry, a negative extent or tilt, a tilt of 90
  // degrees or more, samples outside [10, 1000000], or a geometry that lets a head or a tip
  // reach the screen (z <= 0) or a tip reach the head.
  bool IsValid(std::string* why) const;
};

// The predicted colocation error: over the geometry, the distance between the point the user
// perceives and the tip. Each stage's share is the RMS with only that stage's error (the
// shares add roughly in quadrature to the total; the screen registration moves the tip and the
// eyes together, so its share is smaller than its own size).
struct ColocationPrediction {
  double rms_mm = 0.0;
  double p95_mm = 0.0;  // the 95th percentile
  double phantom_mm = 0.0;
  double screen_mm = 0.0;
  double tracker_mm = 0.0;
  double eyes_mm = 0.0;
  double projector_mm = 0.0;
  int samples = 0;

  // "rms 1.23 mm, 95% 2.10 mm (PHANToM 0.50, screen 0.20, tracker 0.80, eyes 0.60,
  // projector 0.10 mm)"
  std::string ToString() const;
};

// Throws std::invalid_argument naming the field for invalid inputs (IsValid), and
// std::domain_error when the geometry puts a modelled eye level with a drawn tip.
ColocationPrediction PredictColocation(const ChainUncertainty& uncertainty,
                                       const ColocationGeometry& geometry = {});

}  // namespace colocate::calib
