#pragma once

#include <Eigen/Core>

// The projector linearisation's correction as applications apply it (paper 4.1), apart from its
// fit (projector_linearization.hpp) so that the client library needs Eigen only.
namespace colocate::calib {

// The 2D correction from measured to ideal screen points: ideal = P(H(measured)), H a
// projective map (keystone of a tilted projector or mirror is exactly projective) and P = id +
// a polynomial of total degree d in normalised coordinates (the analogue raster's pincushion,
// barrel and S-shaped bends). Rendering through it pre-distorts each point so that it appears
// where it should. A few smooth parameters average the noise of the grid readings instead of
// interpolating it, as a per-cell bilinear or thin-plate map would.
// Invariant: coefficients has 2 rows and (d+1)(d+2)/2 columns (0 columns for d = 0).
struct ProjectorCorrection {
  Eigen::Matrix3d homography = Eigen::Matrix3d::Identity();  // measured -> projective-corrected
  int polynomial_degree = 0;
  Eigen::Vector2d centre_mm = Eigen::Vector2d::Zero();  // normalisation of the polynomial input
  double scale_mm = 1.0;
  Eigen::MatrixXd coefficients;  // row 0: x correction, row 1: y correction (mm)

  // Maps a measured screen point to its ideal position, in mm.
  Eigen::Vector2d Apply(const Eigen::Vector2d& measured_mm) const;
};

// The number of monomials of total degree <= `degree` in two variables ((d+1)(d+2)/2; 0 for
// d <= 0, the projective map alone).
int ProjectorTermCount(int degree);

// The monomials of u in ProjectorCorrection's order: by total degree, then falling power of x
// (1; x, y; x^2, xy, y^2; ...).
Eigen::VectorXd ProjectorMonomials(const Eigen::Vector2d& u, int degree);

}  // namespace colocate::calib
