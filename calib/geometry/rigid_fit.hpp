#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace colocate::calib {

// Result of a least-squares rigid fit (absolute orientation, Umeyama 1991 without scale).
// Invariant: X_a_b.linear() is a proper rotation (det = +1).
struct RigidFit {
  // Maps points of frame b into frame a: p_a ≈ X_a_b * p_b.
  Eigen::Isometry3d X_a_b = Eigen::Isometry3d::Identity();
  // sqrt(mean ||X_a_b * p_b - p_a||^2) over the point pairs, in the points' unit (mm).
  double rms_residual = 0.0;
  // Ratio of the second to the first singular value of the centred cross-covariance. Near zero
  // means the points are nearly collinear and the rotation about their line is undetermined.
  double conditioning = 0.0;
};

// Options for FitRigid.
struct RigidFitOptions {
  // Minimum number of point pairs (at least 3 for a unique rotation).
  int min_points = 3;
  // The fit is refused when the points are this close to collinear: the second singular value of
  // the centred point spread, relative to the first, must be at least this. Default 1e-6.
  double min_conditioning = 1e-6;

  // False with *error naming the field for fewer than 3 points or a conditioning outside [0, 1].
  bool IsValid(std::string* error) const;
};

// Finds the rigid transform X_a_b minimising sum ||X_a_b * points_b[i] - points_a[i]||^2.
// Throws std::invalid_argument naming the problem for mismatched sizes, fewer than
// options.min_points pairs, non-finite coordinates, or (nearly) collinear points.
RigidFit FitRigid(const std::vector<Eigen::Vector3d>& points_a,
                  const std::vector<Eigen::Vector3d>& points_b,
                  const RigidFitOptions& options = {});

}  // namespace colocate::calib
