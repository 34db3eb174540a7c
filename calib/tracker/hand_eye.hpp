#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "calib/tracker/link_sample.hpp"

namespace colocate::calib {

// Options of SolveLinkClosedForm.
struct HandEyeOptions {
  // The stylus must rotate about at least two different axes for the link to be determined:
  // the RMS angle of the pairwise relative rotations about their second principal axis must be
  // at least this. Default 5 degrees.
  double min_rotation_spread_rad = 5.0 * 3.14159265358979323846 / 180.0;
  // At most this many sample pairs are used (evenly spread over all pairs). Default 5000.
  int max_pairs = 5000;

  // False with *error naming the field for a negative or non-finite spread or fewer than 2 pairs.
  bool IsValid(std::string* error) const;
};

// Closed-form estimate of the tracker registration from rigid-link samples.
struct HandEyeResult {
  Eigen::Isometry3d X_phantom_transmitter = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_stylus_receiver = Eigen::Isometry3d::Identity();
  // RMS angle of the relative stylus rotations about their first and second principal axes.
  double rotation_spread_first_rad = 0.0;
  double rotation_spread_second_rad = 0.0;
  int pair_count = 0;
};

// Solves X_phantom_transmitter * X_transmitter_receiver_i = X_phantom_stylus_i * X_stylus_receiver
// for both unknown poses in closed form. For sample pairs (i, j) the relative motions
// A = X_stylus_j^-1 X_stylus_i and B = X_receiver_j^-1 X_receiver_i satisfy A X = X B with
// X = X_stylus_receiver (the hand-eye equation). Its rotation is the absolute orientation of
// the pairs' rotation vectors, log R_A = R_X log R_B (Park and Martin 1994), its translation the
// linear least-squares solution of (R_A - I) t_X = R_X t_B - t_A; X_phantom_transmitter is then
// the chordal mean of X_stylus_i X X_receiver_i^-1.
// Throws std::invalid_argument with a message naming the problem for fewer than 3 samples or a
// degenerate motion (all orientations equal, or rotation about a single axis only).
HandEyeResult SolveLinkClosedForm(const std::vector<LinkSample>& samples,
                                  const HandEyeOptions& options = {});

}  // namespace colocate::calib
