#include "calib/registration/world_frame.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "calib/geometry/covariance.hpp"
#include "calib/geometry/error_metrics.hpp"
#include "calib/geometry/pose_validation.hpp"
#include "calib/geometry/rotation.hpp"
#include "calib/solver/option_checks.hpp"

namespace colocate::calib {

bool WorldFrameOptions::IsValid(std::string* error) const {
  return option_checks::Within(min_axis_angle_rad, 0.0, DegToRad(90.0), "min_axis_angle_rad",
                               error);
}

WorldFrame ComputeWorldFrame(const Eigen::Vector3d& p_parent_origin,
                             const Eigen::Vector3d& x_direction_parent,
                             const Eigen::Vector3d& y_direction_parent, Handedness handedness,
                             const WorldFrameOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("world frame: " + why);
  RequireFinite(p_parent_origin, "world frame origin");
  RequireFinite(x_direction_parent, "world frame x axis");
  RequireFinite(y_direction_parent, "world frame y axis");
  const double x_length = x_direction_parent.norm();
  const double y_length = y_direction_parent.norm();
  if (x_length < 1e-9) throw std::invalid_argument("world frame x axis: zero length");
  if (y_length < 1e-9) throw std::invalid_argument("world frame y axis: zero length");
  const Eigen::Vector3d x = x_direction_parent / x_length;
  const Eigen::Vector3d y_given = y_direction_parent / y_length;
  WorldFrame frame;
  frame.handedness = handedness;
  frame.input_axis_angle_rad = std::acos(std::clamp(x.dot(y_given), -1.0, 1.0));
  const double from_parallel =
      std::min(frame.input_axis_angle_rad, kPi - frame.input_axis_angle_rad);
  if (from_parallel < options.min_axis_angle_rad) {
    throw std::invalid_argument("world frame: the x and y axes are nearly parallel (" +
                                std::to_string(RadToDeg(frame.input_axis_angle_rad)) +
                                " deg apart; they must be at least " +
                                std::to_string(RadToDeg(options.min_axis_angle_rad)) +
                                " deg from parallel)");
  }
  frame.y_adjustment_rad = std::abs(frame.input_axis_angle_rad - kPi / 2.0);
  const Eigen::Vector3d y = (y_given - x * x.dot(y_given)).normalized();
  const Eigen::Vector3d z = handedness == Handedness::kRight ? x.cross(y) : -x.cross(y);
  frame.X_parent_local.linear().col(0) = x;
  frame.X_parent_local.linear().col(1) = y;
  frame.X_parent_local.linear().col(2) = z;
  frame.X_parent_local.translation() = p_parent_origin;
  return frame;
}

CombinedWorldDefinition CombineWorldDefinitions(
    const std::vector<WorldFrameDefinition>& definitions) {
  if (definitions.empty()) throw std::invalid_argument("world frame: no definition given");
  Eigen::Vector3d origin_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d x_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d y_sum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < definitions.size(); ++i) {
    const WorldFrameDefinition& d = definitions[i];
    const std::string where = "world frame definition " + std::to_string(i);
    RequireFinite(d.p_parent_origin, where + " origin");
    RequireFinite(d.x_direction_parent, where + " x axis");
    RequireFinite(d.y_direction_parent, where + " y axis");
    if (d.x_direction_parent.norm() == 0.0) {
      throw std::invalid_argument(where + ": x axis: zero length");
    }
    if (d.y_direction_parent.norm() == 0.0) {
      throw std::invalid_argument(where + ": y axis: zero length");
    }
    origin_sum += d.p_parent_origin;
    x_sum += d.x_direction_parent.normalized();
    y_sum += d.y_direction_parent.normalized();
  }
  CombinedWorldDefinition combined;
  combined.count = static_cast<int>(definitions.size());
  const double n = static_cast<double>(definitions.size());
  combined.definition.p_parent_origin = origin_sum / n;
  combined.definition.x_direction_parent = x_sum;
  combined.definition.y_direction_parent = y_sum;
  ErrorAccumulator spread;
  for (const auto& d : definitions) {
    spread.Add((d.p_parent_origin - combined.definition.p_parent_origin).norm());
  }
  combined.origin_rms_mm = spread.Rms();
  return combined;
}

std::string WorldFrame::Report() const {
  std::ostringstream out;
  out << "world frame (" << (handedness == Handedness::kRight ? "right" : "left")
      << "-handed): origin " << origin().transpose() << " mm\n"
      << "  x " << axis(0).transpose() << "\n  y " << axis(1).transpose() << "  (turned by "
      << RadToDeg(y_adjustment_rad) << " deg to be perpendicular)\n  z " << axis(2).transpose()
      << "\n";
  return out.str();
}

namespace {

WorldFrame FrameOf(const std::vector<WorldFrameDefinition>& definitions, Handedness handedness) {
  const CombinedWorldDefinition combined = CombineWorldDefinitions(definitions);
  WorldFrameOptions options;
  options.min_axis_angle_rad = 0.0;  // the caller's frame passed its own limit already
  return ComputeWorldFrame(combined.definition.p_parent_origin,
                           combined.definition.x_direction_parent,
                           combined.definition.y_direction_parent, handedness, options);
}

}  // namespace

Eigen::Matrix<double, 6, Eigen::Dynamic> WorldFrameJacobian(
    const std::vector<WorldFrameDefinition>& definitions, bool axes_are_points,
    Handedness handedness) {
  const WorldFrame nominal = FrameOf(definitions, handedness);
  const Eigen::Matrix3d L0_inverse = nominal.X_parent_local.linear().transpose();
  // The frame's perturbation when one input coordinate moves by `step`.
  auto perturbation = [&](std::size_t i, int point, int k, double step) {
    std::vector<WorldFrameDefinition> moved = definitions;
    WorldFrameDefinition& d = moved[i];
    if (point == 0) {
      d.p_parent_origin(k) += step;
      if (axes_are_points) {  // the axis points stay where they were touched
        d.x_direction_parent(k) -= step;
        d.y_direction_parent(k) -= step;
      }
    } else if (point == 1) {
      d.x_direction_parent(k) += step;
    } else {
      d.y_direction_parent(k) += step;
    }
    const WorldFrame frame = FrameOf(moved, handedness);
    Eigen::Matrix<double, 6, 1> delta;
    delta.head<3>() = LogRotation(frame.X_parent_local.linear() * L0_inverse);
    delta.tail<3>() = frame.origin() - nominal.origin();
    return delta;
  };
  constexpr double kStepMm = 1e-3;
  const int points = axes_are_points ? 3 : 1;
  Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian(
      6, 3 * points * static_cast<Eigen::Index>(definitions.size()));
  Eigen::Index column = 0;
  for (std::size_t i = 0; i < definitions.size(); ++i) {
    for (int point = 0; point < points; ++point) {
      for (int k = 0; k < 3; ++k) {
        jacobian.col(column++) =
            (perturbation(i, point, k, kStepMm) - perturbation(i, point, k, -kStepMm)) /
            (2.0 * kStepMm);
      }
    }
  }
  return jacobian;
}

Eigen::Matrix<double, 6, 6> WorldFrameCovariance(
    const std::vector<WorldFrameDefinition>& definitions, bool axes_are_points,
    double point_stddev_mm, Handedness handedness) {
  if (!(std::isfinite(point_stddev_mm) && point_stddev_mm >= 0.0)) {
    throw std::invalid_argument("world frame covariance: point_stddev_mm must be >= 0, got " +
                                std::to_string(point_stddev_mm));
  }
  const Eigen::Matrix<double, 6, Eigen::Dynamic> J =
      WorldFrameJacobian(definitions, axes_are_points, handedness);
  return point_stddev_mm * point_stddev_mm * J * J.transpose();
}

Eigen::Matrix<double, 6, 6> WorldFrameSharedCovariance(
    const std::vector<WorldFrameDefinition>& definitions, bool axes_are_points,
    Handedness handedness, const TouchedPointUncertainty& points) {
  const std::size_t count = definitions.size() * (axes_are_points ? 3 : 1);
  CheckCarriedCovariance(points.parameter_covariance, points.jacobians, count, "touched points",
                         "world frame: touched point uncertainty");
  const Eigen::Matrix<double, 6, Eigen::Dynamic> J =
      WorldFrameJacobian(definitions, axes_are_points, handedness);
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(6, points.parameter_covariance.rows());
  for (std::size_t j = 0; j < count; ++j) {
    G += J.middleCols<3>(3 * static_cast<Eigen::Index>(j)) * points.jacobians[j];
  }
  return G * points.parameter_covariance * G.transpose();
}

double PredictedWorldPointStddevMm(const WorldFrame& frame,
                                   const Eigen::Matrix<double, 6, 6>& covariance,
                                   const Eigen::Vector3d& p_local) {
  const Eigen::Vector3d lever = frame.X_parent_local.linear() * p_local;
  Eigen::Matrix<double, 3, 6> J;
  J.leftCols<3>() << 0.0, lever.z(), -lever.y(), -lever.z(), 0.0, lever.x(), lever.y(), -lever.x(),
      0.0;
  J.rightCols<3>() = Eigen::Matrix3d::Identity();
  return std::sqrt(std::max(0.0, (J * covariance * J.transpose()).trace()));
}

double MaxWorldWorkspaceStddevMm(const WorldFrame& frame,
                                 const Eigen::Matrix<double, 6, 6>& covariance, double radius_mm) {
  double worst = PredictedWorldPointStddevMm(frame, covariance, Eigen::Vector3d::Zero());
  for (int axis = 0; axis < 3; ++axis) {
    for (const double sign : {-1.0, 1.0}) {
      worst =
          std::max(worst, PredictedWorldPointStddevMm(
                              frame, covariance, sign * radius_mm * Eigen::Vector3d::Unit(axis)));
    }
  }
  return worst;
}

}  // namespace colocate::calib
