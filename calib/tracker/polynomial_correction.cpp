#include "calib/tracker/polynomial_correction.hpp"

#include <Eigen/QR>
#include <stdexcept>
#include <string>

namespace colocate::calib {
namespace {

// The monomials x^a y^b z^c with a + b + c <= degree, in a fixed order.
void Monomials(int degree, const Eigen::Vector3d& u, double* out) {
  int t = 0;
  double xa = 1.0;
  for (int a = 0; a <= degree; ++a, xa *= u.x()) {
    double yb = 1.0;
    for (int b = 0; a + b <= degree; ++b, yb *= u.y()) {
      double zc = 1.0;
      for (int c = 0; a + b + c <= degree; ++c, zc *= u.z()) out[t++] = xa * yb * zc;
    }
  }
}

}  // namespace

int PolynomialCorrection::TermCount(int degree) {
  return (degree + 1) * (degree + 2) * (degree + 3) / 6;
}

PolynomialCorrection::PolynomialCorrection(int degree, const Eigen::Vector3d& centre_mm,
                                           double scale_mm, Eigen::MatrixXd coefficients)
    : degree_(degree),
      centre_mm_(centre_mm),
      scale_mm_(scale_mm),
      coefficients_(std::move(coefficients)) {
  if (degree_ < 1 || degree_ > 6) {
    throw std::invalid_argument("polynomial correction: degree must be 1..6, got " +
                                std::to_string(degree_));
  }
  if (!(scale_mm_ > 0.0) || coefficients_.rows() != TermCount(degree_) ||
      coefficients_.cols() != 6) {
    throw std::invalid_argument("polynomial correction: bad scale or coefficient matrix");
  }
}

Eigen::Matrix<double, 6, 1> PolynomialCorrection::Evaluate(
    const Eigen::Vector3d& p_transmitter) const {
  double terms[84];  // TermCount(6)
  Monomials(degree_, (p_transmitter - centre_mm_) / scale_mm_, terms);
  const Eigen::Map<const Eigen::VectorXd> m(terms, coefficients_.rows());
  return coefficients_.transpose() * m;
}

PolynomialCorrection FitPolynomialCorrection(const std::vector<DistortionSample>& samples,
                                             int degree) {
  if (degree < 1 || degree > 6) {
    throw std::invalid_argument("polynomial correction: degree must be 1..6, got " +
                                std::to_string(degree));
  }
  const int terms = PolynomialCorrection::TermCount(degree);
  if (samples.size() < 2 * static_cast<std::size_t>(terms)) {
    throw std::invalid_argument("polynomial correction: " + std::to_string(samples.size()) +
                                " samples for " + std::to_string(terms) +
                                " terms; at least twice as many are needed");
  }
  RequireFiniteSamples(samples);
  const Box3 box = BoundingBox(samples);
  const Eigen::Vector3d centre = 0.5 * (box.min_mm + box.max_mm);
  const double scale = std::max(1.0, 0.5 * (box.max_mm - box.min_mm).maxCoeff());
  Eigen::MatrixXd a(static_cast<Eigen::Index>(samples.size()), terms);
  Eigen::MatrixXd y(static_cast<Eigen::Index>(samples.size()), 6);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const DistortionSample& s = samples[i];
    double row[84];
    Monomials(degree, (s.p_transmitter_measured - centre) / scale, row);
    const auto r = static_cast<Eigen::Index>(i);
    for (int t = 0; t < terms; ++t) a(r, t) = row[t];
    y.row(r) << s.dp_mm.transpose(), s.rotation_vector_rad.transpose();
  }
  return PolynomialCorrection(degree, centre, scale, a.colPivHouseholderQr().solve(y));
}

}  // namespace colocate::calib
