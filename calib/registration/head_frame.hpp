#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "calib/geometry/rotation.hpp"

namespace colocate::calib {

// Options for ComputeHeadFrame. The defaults assume the head receiver is mounted with its x axis
// to the wearer's right and its y axis up (so -z is the viewing direction, as in OpenGL eye
// coordinates).
struct HeadFrameOptions {
  // Receiver-frame direction that is "up" for the wearer; H's y axis is this, made
  // perpendicular to the eye axis. Default +y.
  Eigen::Vector3d up_head_receiver = Eigen::Vector3d::UnitY();
  // Receiver-frame direction toward the wearer's right. The right eye must lie on this side of
  // the left eye, which catches swapped left/right inputs. Default +x.
  Eigen::Vector3d right_head_receiver = Eigen::Vector3d::UnitX();
  // Plausible adult eye separations; outside them the inputs are refused. Default 40..90 mm.
  double min_eye_separation_mm = 40.0;
  double max_eye_separation_mm = 90.0;
  // The up axis must be at least this far from the eye axis. Default 30 degrees.
  double min_up_to_eye_axis_angle_rad = DegToRad(30.0);
  // |calibrated - pupillometer| above this makes `pupillometer_consistent` false. Default 2 mm
  // (Table 1 gives 1-2 mm as the nominal accuracy of the eye separation).
  double pupillometer_tolerance_mm = 2.0;

  // False with *error naming the field for a zero or non-finite direction, separations that are
  // not 0 < min <= max, an angle outside (0, 90] degrees or a negative tolerance.
  bool IsValid(std::string* error) const;
};

// The head frame H and the eye separation e from the two eye offsets e_L, e_R in the head
// receiver frame R2. H has its origin at the midpoint of the eyes, x toward the right eye, y the
// receiver's up direction orthogonalised against x, z = x cross y; so the eyes are at
// (-e/2, 0, 0) and (+e/2, 0, 0) in H. Invariant: X_receiver_head.linear() is a rotation.
struct HeadFrame {
  Eigen::Isometry3d X_receiver_head = Eigen::Isometry3d::Identity();
  double eye_separation_mm = 0.0;           // e = |e_R - e_L|
  double eye_separation_stddev_mm = 0.0;    // propagated from the two offsets' covariances
  std::optional<double> pupillometer_mm;    // the separately measured separation, when given
  double pupillometer_difference_mm = 0.0;  // e - pupillometer
  bool pupillometer_consistent = true;      // |difference| <= tolerance

  std::string Report() const;
};

// Throws std::invalid_argument for non-finite inputs, a separation outside the plausible range,
// eyes swapped left for right, or an up axis nearly along the eye axis.
HeadFrame ComputeHeadFrame(const Eigen::Vector3d& p_receiver_left_eye,
                           const Eigen::Matrix3d& left_covariance_mm2,
                           const Eigen::Vector3d& p_receiver_right_eye,
                           const Eigen::Matrix3d& right_covariance_mm2,
                           std::optional<double> pupillometer_mm = std::nullopt,
                           const HeadFrameOptions& options = {});

}  // namespace colocate::calib
