#include "calib/solver/noise_model.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "calib/solver/option_checks.hpp"

namespace colocate::calib {
namespace {

// The standard normal upper p-quantile (Acklam's rational approximation, |error| < 1.2e-9).
double NormalUpperQuantile(double p) {
  const double q = 1.0 - p;  // the lower quantile of q
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double low = 0.02425;
  if (q < low) {
    const double t = std::sqrt(-2.0 * std::log(q));
    return (((((c[0] * t + c[1]) * t + c[2]) * t + c[3]) * t + c[4]) * t + c[5]) /
           ((((d[0] * t + d[1]) * t + d[2]) * t + d[3]) * t + 1.0);
  }
  if (q > 1.0 - low) {
    const double t = std::sqrt(-2.0 * std::log(1.0 - q));
    return -(((((c[0] * t + c[1]) * t + c[2]) * t + c[3]) * t + c[4]) * t + c[5]) /
           ((((d[0] * t + d[1]) * t + d[2]) * t + d[3]) * t + 1.0);
  }
  const double u = q - 0.5, r = u * u;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * u /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

bool Check(double value, const char* name, std::string* error) {
  if (std::isfinite(value) && value >= 0.0) return true;
  if (error != nullptr) *error = std::string(name) + ": expected a finite value >= 0";
  return false;
}

}  // namespace

bool NoiseModel::IsValid(std::string* error) const {
  if (!Check(tracker_position_mm, "tracker_position_mm", error) ||
      !Check(tracker_orientation_rad, "tracker_orientation_rad", error) ||
      !Check(phantom_tip_mm, "phantom_tip_mm", error) ||
      !Check(tip_placement_mm, "tip_placement_mm", error) ||
      !Check(grid_placement_mm, "grid_placement_mm", error) ||
      !Check(marker_mm, "marker_mm", error) ||
      !Check(alignment_angle_rad, "alignment_angle_rad", error) ||
      !Check(residual_distortion_mm, "residual_distortion_mm", error)) {
    return false;
  }
  if (tracker_position_mm + tracker_orientation_rad + phantom_tip_mm + tip_placement_mm +
          grid_placement_mm + marker_mm + alignment_angle_rad ==
      0.0) {
    if (error != nullptr) *error = "noise model: every figure is zero";
    return false;
  }
  return true;
}

double ChiSquareUpperQuantile(double p, int dof) {
  if (dof < 1) throw std::invalid_argument("chi-square: dof must be >= 1");
  if (!(p > 0.0 && p < 1.0)) throw std::invalid_argument("chi-square: p must be in (0, 1)");
  const double k = dof;
  const double z = NormalUpperQuantile(p);
  const double h = 2.0 / (9.0 * k);
  const double base = 1.0 - h + z * std::sqrt(h);
  return k * std::max(0.0, base * base * base);
}

bool ResidualTestOptions::IsValid(std::string* error) const {
  namespace c = option_checks;
  return c::Within(significance, 1e-12, 0.5, "significance", error) &&
         c::Within(far_below_ratio, 0.0, 1.0, "far_below_ratio", error);
}

ResidualTest TestResiduals(double chi2, int dof, const ResidualTestOptions& options) {
  if (dof < 1) {
    throw std::invalid_argument(
        "residual test: no degrees of freedom (more parameters than "
        "residual components)");
  }
  if (!(chi2 >= 0.0) || !std::isfinite(chi2)) {
    throw std::invalid_argument("residual test: chi2 must be finite and >= 0");
  }
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("residual test: " + why);
  ResidualTest t;
  t.chi2 = chi2;
  t.dof = dof;
  t.chi2_per_dof = chi2 / dof;
  t.critical_per_dof = ChiSquareUpperQuantile(options.significance, dof) / dof;
  t.consistent = t.chi2_per_dof <= t.critical_per_dof;
  t.far_below = t.chi2_per_dof < options.far_below_ratio;
  return t;
}

std::string ResidualTest::ToString() const {
  std::ostringstream out;
  out << std::setprecision(3) << "chi2/dof " << chi2_per_dof << " (critical " << critical_per_dof
      << ", " << dof << " dof)";
  return out.str();
}

}  // namespace colocate::calib
