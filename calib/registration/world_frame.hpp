#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "calib/geometry/rotation.hpp"
#include "calib/registration/touched_point_uncertainty.hpp"

namespace colocate::calib {

enum class Handedness { kRight, kLeft };

// Options for ComputeWorldFrame.
struct WorldFrameOptions {
  // The two axis directions must be at least this far from parallel (and from anti-parallel).
  // Default 10 degrees.
  double min_axis_angle_rad = DegToRad(10.0);

  // False with *error naming the field for an angle outside [0, 90] degrees.
  bool IsValid(std::string* error) const;
};

// An application's local reference frame L defined in a parent frame (the screen frame S, or
// the tracker frame) by an origin, the directions of two axes and the handedness. The x axis is
// the given x direction, the y axis the given y direction made perpendicular to x
// (Gram-Schmidt), z = x cross y for a right-handed frame and -(x cross y) for a left-handed one.
// Invariant: the axes are orthonormal; det of X_parent_local.linear() is +1 (right) or -1 (left).
struct WorldFrame {
  // Maps local coordinates into the parent frame. Not a rotation when left-handed (det -1).
  Eigen::Affine3d X_parent_local = Eigen::Affine3d::Identity();
  Handedness handedness = Handedness::kRight;
  double input_axis_angle_rad = 0.0;  // angle between the given x and y directions
  // How far the given y direction was turned to make it perpendicular to x: |angle - 90 deg|.
  double y_adjustment_rad = 0.0;

  Eigen::Vector3d origin() const { return X_parent_local.translation(); }
  Eigen::Vector3d axis(int i) const { return X_parent_local.linear().col(i); }
  std::string Report() const;
};

// Throws std::invalid_argument for non-finite values, a zero-length axis, or axes closer to
// parallel than options.min_axis_angle_rad.
WorldFrame ComputeWorldFrame(const Eigen::Vector3d& p_parent_origin,
                             const Eigen::Vector3d& x_direction_parent,
                             const Eigen::Vector3d& y_direction_parent, Handedness handedness,
                             const WorldFrameOptions& options = {});

// One definition of a frame, as touched or typed: an origin and the directions of two axes (any
// length), in the parent frame.
struct WorldFrameDefinition {
  Eigen::Vector3d p_parent_origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d x_direction_parent = Eigen::Vector3d::UnitX();
  Eigen::Vector3d y_direction_parent = Eigen::Vector3d::UnitY();
};

// Several definitions of one frame (repeated touches) combined: the origins by their mean, each
// axis by the sum of its unit directions. origin_rms_mm is the RMS distance of the origins
// from their mean (0 for one definition): how well the repetitions agree.
struct CombinedWorldDefinition {
  WorldFrameDefinition definition;
  double origin_rms_mm = 0.0;
  int count = 0;
};

// Throws std::invalid_argument for no definitions, non-finite values or a zero-length axis,
// naming the definition ("world frame definition 2: x axis: zero length").
CombinedWorldDefinition CombineWorldDefinitions(
    const std::vector<WorldFrameDefinition>& definitions);

// The covariance of the frame that CombineWorldDefinitions and ComputeWorldFrame make of
// `definitions`, as the perturbation (exp(dr) L, t + dt) of X_parent_local (dr in rad about the
// parent's axes, dt in mm; ordered rx, ry, rz, tx, ty, tz): every origin, and every axis point
// (origin + direction) when axes_are_points, carries an independent error of point_stddev_mm
// per axis (the declared touch noise); directions given as directions are taken as exact.
// Linearised by central differences. Throws std::invalid_argument for point_stddev_mm < 0 or
// not finite, and as CombineWorldDefinitions and ComputeWorldFrame do.
Eigen::Matrix<double, 6, 6> WorldFrameCovariance(
    const std::vector<WorldFrameDefinition>& definitions, bool axes_are_points,
    double point_stddev_mm, Handedness handedness);

// The touched coordinates' effect on that frame: column 3 j + k is d (the perturbation, as
// WorldFrameCovariance orders it) / d (coordinate k of touched point j), the points ordered by
// definition, then origin, x axis point, y axis point (only the origins when not
// axes_are_points: the directions are taken as exact). 6 x 9 n or 6 x 3 n. Linearised by central
// differences. Throws as WorldFrameCovariance does.
Eigen::Matrix<double, 6, Eigen::Dynamic> WorldFrameJacobian(
    const std::vector<WorldFrameDefinition>& definitions, bool axes_are_points,
    Handedness handedness);

// What the touched points' shared error does to the frame (add it to WorldFrameCovariance's):
// G C_p G^T, G = sum_j WorldFrameJacobian_j points.jacobians[j], one Jacobian per touched point in
// WorldFrameJacobian's order. For points touched with the calibrated PHANToM and put in the
// screen frame through X_screen_phantom, p = (the registration's own error, the table's entries)
// and every point shares both: the frame's covariance without this term is too small (chained
// world frame NEES/6 1.32 over 100 frames at 0.5 mm touches, 10.7 at 0.1 mm; 0.96 and 1.05 with
// it). Throws std::invalid_argument naming the field for a Jacobian count other than the
// points', sizes that do not match the covariance, or non-finite values.
Eigen::Matrix<double, 6, 6> WorldFrameSharedCovariance(
    const std::vector<WorldFrameDefinition>& definitions, bool axes_are_points,
    Handedness handedness, const TouchedPointUncertainty& points);

// The predicted error (3D RMS, sqrt of the trace of its covariance, mm) of the point p_local of
// `frame` in the parent frame, from a WorldFrameCovariance.
double PredictedWorldPointStddevMm(const WorldFrame& frame,
                                   const Eigen::Matrix<double, 6, 6>& covariance,
                                   const Eigen::Vector3d& p_local);

// The largest PredictedWorldPointStddevMm over the frame's workspace as the acceptance sees it:
// its origin and the points radius_mm from it along each local axis, either way.
double MaxWorldWorkspaceStddevMm(const WorldFrame& frame,
                                 const Eigen::Matrix<double, 6, 6>& covariance, double radius_mm);

}  // namespace colocate::calib
