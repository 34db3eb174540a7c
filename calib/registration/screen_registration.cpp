#include "calib/registration/screen_registration.hpp"
#include "calib/geometry/covariance.hpp"
#include "calib/geometry/error_metrics.hpp"
#include "calib/geometry/rotation.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "calib/geometry/pose_validation.hpp"
#include "calib/geometry/rigid_fit.hpp"
#include "calib/solver/option_checks.hpp"

namespace colocate::calib {
namespace {

// The per-axis standard deviations from the covariance's diagonal.
void SetStdDevs(ScreenRegistration* registration) {
  for (int k = 0; k < 3; ++k) {
    registration->rotation_stddev_rad(k) = std::sqrt(std::max(0.0, registration->covariance(k, k)));
    registration->translation_stddev_mm(k) =
        std::sqrt(std::max(0.0, registration->covariance(k + 3, k + 3)));
  }
}

}  // namespace

Eigen::Vector2d ScreenCornerPosition(ScreenCorner corner, double width_mm, double height_mm) {
  const double x = width_mm / 2.0;
  const double y = height_mm / 2.0;
  switch (corner) {
    case ScreenCorner::kLowerLeft:
      return {-x, -y};
    case ScreenCorner::kLowerRight:
      return {x, -y};
    case ScreenCorner::kUpperRight:
      return {x, y};
    case ScreenCorner::kUpperLeft:
      return {-x, y};
  }
  return {0.0, 0.0};
}

ScreenCorner ParseScreenCorner(const std::string& text) {
  if (text == "lower_left" || text == "ll") return ScreenCorner::kLowerLeft;
  if (text == "lower_right" || text == "lr") return ScreenCorner::kLowerRight;
  if (text == "upper_right" || text == "ur") return ScreenCorner::kUpperRight;
  if (text == "upper_left" || text == "ul") return ScreenCorner::kUpperLeft;
  throw std::invalid_argument("'" + text +
                              "' is not a screen corner (expected lower_left, lower_right, "
                              "upper_right or upper_left)");
}

bool ScreenRegistrationOptions::IsValid(std::string* error) const {
  namespace c = option_checks;
  return c::AtLeast(min_touches, 3, "min_touches", error) &&
         c::Positive(max_distance_discrepancy_mm, "max_distance_discrepancy_mm", error);
}

ScreenRegistration RegisterScreen(const std::vector<ScreenTouch>& touches, double width_mm,
                                  double height_mm, const ScreenRegistrationOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("screen registration: " + why);
  if (!(std::isfinite(width_mm) && width_mm > 0.0) ||
      !(std::isfinite(height_mm) && height_mm > 0.0)) {
    throw std::invalid_argument("screen registration: width and height must be positive mm, got " +
                                std::to_string(width_mm) + " x " + std::to_string(height_mm));
  }
  const int n = static_cast<int>(touches.size());
  if (n < std::max(options.min_touches, 3)) {
    throw std::invalid_argument("screen registration: " + std::to_string(n) +
                                " touched points given, at least " +
                                std::to_string(std::max(options.min_touches, 3)) + " needed");
  }
  std::vector<Eigen::Vector3d> p_screen;
  std::vector<Eigen::Vector3d> p_phantom;
  for (int i = 0; i < n; ++i) {
    const std::string what = "touch " + std::to_string(i);
    if (!touches[i].p_screen_mm.allFinite()) {
      throw std::invalid_argument(what + " screen position: not finite");
    }
    RequireFinite(touches[i].p_phantom, what + " PHANToM position");
    p_screen.emplace_back(touches[i].p_screen_mm.x(), touches[i].p_screen_mm.y(), 0.0);
    p_phantom.push_back(touches[i].p_phantom);
  }
  ScreenRegistration result;
  result.width_mm = width_mm;
  result.height_mm = height_mm;
  result.num_touches = n;
  int worst_i = 0;
  int worst_j = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const double discrepancy =
          std::abs((p_phantom[i] - p_phantom[j]).norm() - (p_screen[i] - p_screen[j]).norm());
      if (discrepancy > result.max_distance_discrepancy_mm) {
        result.max_distance_discrepancy_mm = discrepancy;
        worst_i = i;
        worst_j = j;
      }
    }
  }
  if (result.max_distance_discrepancy_mm > options.max_distance_discrepancy_mm) {
    throw std::invalid_argument("screen registration: touches " + std::to_string(worst_i) +
                                " and " + std::to_string(worst_j) + " are " +
                                std::to_string(result.max_distance_discrepancy_mm) +
                                " mm further apart or closer than their screen positions (limit " +
                                std::to_string(options.max_distance_discrepancy_mm) +
                                " mm): check the width, height and corner labels");
  }
  RigidFitOptions fit_options;
  fit_options.min_conditioning = 1e-3;
  RigidFit fit;
  try {
    fit = FitRigid(p_screen, p_phantom, fit_options);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("screen registration: ") + e.what());
  }
  result.X_screen_phantom = fit.X_a_b;
  std::vector<double> out_of_plane_mm;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d registered = result.X_screen_phantom * p_phantom[i];
    result.residuals_mm.push_back((registered - p_screen[i]).norm());
    out_of_plane_mm.push_back(registered.z());
  }
  const ErrorMetrics metrics = ComputeErrorMetrics(result.residuals_mm);
  result.rms_residual_mm = metrics.rms_mm;
  result.max_residual_mm = metrics.max_mm;
  result.rms_out_of_plane_mm = RootMeanSquare(out_of_plane_mm);
  const double sum_sq = n * metrics.rms_mm * metrics.rms_mm;

  // Linearised covariance: residual r_i = R p_i + t - s_i, dr_i/d(dr) = -[R p_i]x, dr_i/d(dt) = I.
  const int dof = 3 * n - 6;
  if (dof > 0) {
    Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
    for (int i = 0; i < n; ++i) {
      Eigen::Matrix<double, 3, 6> J;
      J.leftCols<3>() = -Skew(result.X_screen_phantom.linear() * p_phantom[i]);
      J.rightCols<3>().setIdentity();
      information += J.transpose() * J;
    }
    // With so few residual components (6 for the four corners) s^2 is itself uncertain and the
    // estimate follows a Student t with dof degrees of freedom: its covariance is dof / (dof - 2)
    // times the scale s^2 (J^T J)^-1 (1.5 for four touches, 1.1 for eight). Without the factor
    // the four corners' mean NEES/6 was 1.72 (issue 12).
    const double t_factor = static_cast<double>(dof) / (dof - 2.0);  // dof >= 3 for n >= 3
    result.covariance = CovarianceFromInformation(
        information,
        t_factor * VarianceOfUnitWeight(sum_sq, 3 * n, 6, "screen registration covariance"),
        "screen registration covariance");
    result.covariance_white = result.covariance;
    SetStdDevs(&result);
  }
  return result;
}

void DeclareTouchedPointUncertainty(const std::vector<ScreenTouch>& touches,
                                    const TouchedPointUncertainty& points,
                                    ScreenRegistration* registration) {
  CheckCarriedCovariance(points.parameter_covariance, points.jacobians, touches.size(), "touches",
                         "screen registration: touched point uncertainty");
  const Eigen::Index K = points.parameter_covariance.rows();
  const Eigen::Matrix3d R = registration->X_screen_phantom.linear();
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, Eigen::Dynamic> B = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, K);
  for (std::size_t i = 0; i < touches.size(); ++i) {
    const Eigen::Matrix<double, 3, Eigen::Dynamic>& T = points.jacobians[i];
    Eigen::Matrix<double, 3, 6> J;
    J.leftCols<3>() = -Skew(R * touches[i].p_phantom);
    J.rightCols<3>().setIdentity();
    information += J.transpose() * J;
    B += J.transpose() * (R * T);
  }
  const Eigen::Matrix<double, 6, Eigen::Dynamic> M = -information.ldlt().solve(B);
  registration->sensitivity_touched_points = M;
  registration->covariance_touched_points = M * points.parameter_covariance * M.transpose();
  registration->covariance =
      registration->covariance_white + registration->covariance_touched_points;
  SetStdDevs(registration);
}

TouchedPointUncertainty RegisteredPointUncertainty(const ScreenRegistration& registration,
                                                   const std::vector<Eigen::Vector3d>& p_phantom,
                                                   const TouchedPointUncertainty& phantom_points) {
  const std::string what = "screen registration: registered point uncertainty";
  const Eigen::Index K = phantom_points.parameter_covariance.rows();
  if (K > 0 || !phantom_points.jacobians.empty()) {
    CheckCarriedCovariance(phantom_points.parameter_covariance, phantom_points.jacobians,
                           p_phantom.size(), "points", what);
  }
  const Eigen::Matrix<double, 6, Eigen::Dynamic>& M = registration.sensitivity_touched_points;
  if (M.cols() != K) {
    throw std::invalid_argument(what + ": sensitivity_touched_points is 6 x " +
                                std::to_string(M.cols()) + ", the points' parameters are " +
                                std::to_string(K) +
                                " (the registration was declared for other parameters)");
  }
  const Eigen::Matrix3d R = registration.X_screen_phantom.linear();
  TouchedPointUncertainty out;
  out.parameter_covariance = Eigen::MatrixXd::Zero(6 + K, 6 + K);
  out.parameter_covariance.topLeftCorner<6, 6>() = registration.covariance_white;
  out.parameter_covariance.bottomRightCorner(K, K) = phantom_points.parameter_covariance;
  for (std::size_t i = 0; i < p_phantom.size(); ++i) {
    RequireFinite(p_phantom[i], what + ": p_phantom[" + std::to_string(i) + "]");
    Eigen::Matrix<double, 3, 6> A;
    A.leftCols<3>() = -Skew(R * p_phantom[i]);
    A.rightCols<3>().setIdentity();
    Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, 6 + K);
    J.leftCols<6>() = A;
    if (K > 0) J.rightCols(K) = A * M + R * phantom_points.jacobians[i];
    out.jacobians.push_back(J);
  }
  return out;
}

std::string ScreenRegistration::Report() const {
  std::ostringstream out;
  out << "screen registration: " << num_touches << " touches, screen " << width_mm << " x "
      << height_mm << " mm\n"
      << "  residual |X_screen_phantom p - s|: rms " << rms_residual_mm << " mm, max "
      << max_residual_mm << " mm; out of plane rms " << rms_out_of_plane_mm << " mm\n"
      << "  max pair distance discrepancy " << max_distance_discrepancy_mm << " mm\n";
  return out.str();
}

double PredictedScreenPointStddevMm(const ScreenRegistration& registration,
                                    const Eigen::Vector3d& p_screen) {
  const Eigen::Vector3d lever = p_screen - registration.X_screen_phantom.translation();
  Eigen::Matrix<double, 3, 6> J;
  J.leftCols<3>() << 0.0, lever.z(), -lever.y(), -lever.z(), 0.0, lever.x(), lever.y(), -lever.x(),
      0.0;
  J.rightCols<3>() = Eigen::Matrix3d::Identity();
  return std::sqrt(std::max(0.0, (J * registration.covariance * J.transpose()).trace()));
}

double MaxScreenCornerStddevMm(const ScreenRegistration& registration) {
  double worst = 0.0;
  for (const ScreenCorner corner : {ScreenCorner::kLowerLeft, ScreenCorner::kLowerRight,
                                    ScreenCorner::kUpperRight, ScreenCorner::kUpperLeft}) {
    const Eigen::Vector2d c =
        ScreenCornerPosition(corner, registration.width_mm, registration.height_mm);
    worst = std::max(
        worst, PredictedScreenPointStddevMm(registration, Eigen::Vector3d(c.x(), c.y(), 0.0)));
  }
  return worst;
}

}  // namespace colocate::calib
