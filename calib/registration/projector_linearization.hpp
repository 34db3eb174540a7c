#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "calib/registration/projector_correction.hpp"

namespace colocate::calib {

// One grid intersection of projector linearisation (paper section 4.1): a transparent sheet with
// precise grid lines lies on the screen; the projector draws the same grid, and for each
// intersection we know where it was meant to be (ideal, the sheet's position) and where it was
// measured to appear. Both in the screen frame S, mm.
struct GridCorrespondence {
  Eigen::Vector2d measured_mm = Eigen::Vector2d::Zero();
  Eigen::Vector2d ideal_mm = Eigen::Vector2d::Zero();
};

// The most polynomial degree FitProjectorCorrection fits (66 terms per axis at 10).
inline constexpr int kMaxProjectorPolynomialDegree = 10;

// Options for FitProjectorCorrection.
struct ProjectorLinearizationOptions {
  // Degree of the polynomial applied after the projective map; 0 for the projective map only.
  // Default 3 (pincushion and barrel are cubic).
  int polynomial_degree = 3;
  // Leave-one-out cross-validation (n refits) for an honest error estimate. Default true.
  bool cross_validate = true;

  // False with *error naming the field for a degree outside 0..kMaxProjectorPolynomialDegree.
  bool IsValid(std::string* error) const;
};

// Result of the fit. Distances are |corrected - ideal| in mm over the grid points.
struct ProjectorLinearization {
  ProjectorCorrection correction;
  double rms_uncorrected_mm = 0.0;  // sqrt(mean |measured - ideal|^2)
  double rms_projective_mm = 0.0;   // after H only
  double rms_corrected_mm = 0.0;    // after P(H(.)), the fit residual
  double max_corrected_mm = 0.0;
  // sqrt(mean |correction fitted without point i, applied to point i - ideal_i|^2); 0 when not
  // computed.
  double leave_one_out_rms_mm = 0.0;
  int num_points = 0;

  std::string Report() const;
};

// Throws std::invalid_argument for non-finite points, a negative degree, fewer points than
// the model needs (4 for H, and (d+1)(d+2)/2 + 3 for the polynomial), or collinear points.
ProjectorLinearization FitProjectorCorrection(const std::vector<GridCorrespondence>& grid,
                                              const ProjectorLinearizationOptions& options = {});

// The projective map alone (normalised DLT), measured -> ideal. Same errors.
Eigen::Matrix3d FitHomography(const std::vector<GridCorrespondence>& grid);

}  // namespace colocate::calib
