#pragma once

// The baseline the correction table is measured against: one low-order polynomial per
// correction component over the whole sampled volume, fitted by linear least squares (the
// classic approach to magnetic tracker distortion before tables, e.g. Kindratenko's survey).
// Used by tests and benchmarks to show what the table gains; never by the service.

#include <Eigen/Core>
#include <vector>

#include "calib/tracker/table_fit.hpp"

namespace colocate::calib {

// A polynomial correction: dp_mm(p) and rotation_vector_rad(p), each component a polynomial of
// total degree <= degree in the normalised position (p - centre_mm) / scale_mm.
// Invariants: coefficients has one row per monomial and six columns; scale_mm > 0.
class PolynomialCorrection {
 public:
  PolynomialCorrection(int degree, const Eigen::Vector3d& centre_mm, double scale_mm,
                       Eigen::MatrixXd coefficients);
  // The six correction components at p_transmitter (mm): dp_mm then rotation_vector_rad.
  Eigen::Matrix<double, 6, 1> Evaluate(const Eigen::Vector3d& p_transmitter) const;
  int degree() const { return degree_; }
  // The number of monomials of total degree <= degree in three variables.
  static int TermCount(int degree);

 private:
  int degree_;
  Eigen::Vector3d centre_mm_;
  double scale_mm_;
  Eigen::MatrixXd coefficients_;
};

// Fits every component by least squares (QR). Throws std::invalid_argument for a degree outside
// 1..6, non-finite samples, or fewer samples than twice the number of terms.
PolynomialCorrection FitPolynomialCorrection(const std::vector<DistortionSample>& samples,
                                             int degree = 3);

}  // namespace colocate::calib
