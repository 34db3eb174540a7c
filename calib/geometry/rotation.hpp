#pragma once

#include <Eigen/Geometry>
#include <string>

namespace colocate::calib {

// Degrees appear only at the edges (files, command lines); these convert at those edges.
constexpr double kPi = 3.14159265358979323846;
constexpr double DegToRad(double deg) { return deg * kPi / 180.0; }
constexpr double RadToDeg(double rad) { return rad * 180.0 / kPi; }

// Tolerances for accepting rotations read from outside (files, messages).
struct RotationTolerance {
  // | ||q|| - 1 | above this is refused rather than silently normalised. Default 1e-3.
  double quaternion_norm = 1e-3;
  // max |R^T R - I| entry and |det R - 1| above this are refused. Default 1e-3.
  double matrix_orthonormality = 1e-3;
};

// Builds a unit quaternion from w-first components, normalising away small rounding.
// Throws std::invalid_argument naming `what` when a component is not finite or the norm is off
// by more than the tolerance (a non-unit quaternion is a malformed input, not a rotation).
Eigen::Quaterniond QuaternionFromWxyz(double w, double x, double y, double z,
                                      const std::string& what,
                                      const RotationTolerance& tolerance = {});

// Checks that R is a proper rotation within tolerance and returns its nearest rotation (SVD
// projection). Throws std::invalid_argument naming `what` otherwise.
Eigen::Matrix3d ValidatedRotation(const Eigen::Matrix3d& R, const std::string& what,
                                  const RotationTolerance& tolerance = {});

// Angle of the rotation R_a^T R_b in radians, in [0, pi].
double RotationAngleBetween(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b);

}  // namespace colocate::calib
