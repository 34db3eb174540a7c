#include "calib/registration/eye_calibration.hpp"

#include "calib/geometry/error_metrics.hpp"
#include "calib/solver/option_checks.hpp"

#include "calib/solver/small_problem.hpp"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "calib/geometry/pose_validation.hpp"
#include "calib/registration/least_squares_covariance.hpp"

namespace colocate::calib {
namespace {

// Distance vector from the tip to the sight line through the marker and the eye:
// r = s - w (w . s) / |w|^2 with s = tip - marker, w = eye - marker.
struct TipToSightLine {
  TipToSightLine(const Eigen::Isometry3d& X_world_receiver, const Eigen::Vector3d& marker,
                 const Eigen::Vector3d& tip)
      : R(X_world_receiver.linear()), p(X_world_receiver.translation()), m(marker), q(tip) {}

  template <typename T>
  bool operator()(const T* eye, T* residual) const {
    const Eigen::Matrix<T, 3, 1> e(eye[0], eye[1], eye[2]);
    const Eigen::Matrix<T, 3, 1> w = R.cast<T>() * e + (p - m).cast<T>();
    const Eigen::Matrix<T, 3, 1> s = (q - m).cast<T>();
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual);
    r = s - w * (w.dot(s) / w.squaredNorm());
    return true;
  }

  Eigen::Matrix3d R;
  Eigen::Vector3d p, m, q;
};

double DistanceToLine(const Eigen::Vector3d& point, const Eigen::Vector3d& on_line,
                      const Eigen::Vector3d& unit_direction) {
  const Eigen::Vector3d v = point - on_line;
  return (v - unit_direction * unit_direction.dot(v)).norm();
}

}  // namespace

bool EyeCalibrationOptions::IsValid(std::string* error) const {
  namespace c = option_checks;
  return c::AtLeast(min_alignments, 2, "min_alignments", error) &&
         c::NonNegative(min_line_spread_rad, "min_line_spread_rad", error) &&
         c::NonNegative(min_marker_tip_distance_mm, "min_marker_tip_distance_mm", error) &&
         c::AtLeast(max_iterations, 1, "max_iterations", error) &&
         c::NonNegative(shared_tip_mm, "shared_tip_mm", error) &&
         c::NonNegative(shared_head_mm, "shared_head_mm", error) &&
         c::NonNegative(shared_frame_mm, "shared_frame_mm", error);
}

namespace {

EyeCalibration CalibrateFromAlignmentNoise(const std::vector<EyeAlignment>& alignments,
                                           const EyeCalibrationOptions& options) {
  const int n = static_cast<int>(alignments.size());
  const int needed = std::max(options.min_alignments, 2);
  if (n < needed) {
    throw std::invalid_argument("view calibration: " + std::to_string(n) +
                                " alignments given, at least " + std::to_string(needed) +
                                " needed");
  }
  std::vector<Eigen::Isometry3d> poses;
  std::vector<Eigen::Vector3d> directions;  // unit, marker -> tip, world frame
  Eigen::Matrix3d spread_matrix = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) {
    const std::string what = "alignment " + std::to_string(i);
    poses.push_back(ValidatedPose(alignments[i].X_world_receiver, what + " head pose"));
    RequireFinite(alignments[i].p_world_marker, what + " marker");
    RequireFinite(alignments[i].p_world_tip, what + " tool tip");
    const Eigen::Vector3d s = alignments[i].p_world_tip - alignments[i].p_world_marker;
    if (s.norm() < options.min_marker_tip_distance_mm) {
      throw std::invalid_argument(what + ": tool tip is " + std::to_string(s.norm()) +
                                  " mm from its marker, below the minimum " +
                                  std::to_string(options.min_marker_tip_distance_mm) +
                                  " mm: the line of sight is undetermined");
    }
    directions.push_back(s.normalized());
    const Eigen::Vector3d d_head = poses[i].linear().transpose() * directions[i];
    spread_matrix += Eigen::Matrix3d::Identity() - d_head * d_head.transpose();
  }
  EyeCalibration result;
  result.num_alignments = n;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> spread_eigen(spread_matrix / n);
  result.line_spread_rad = std::sqrt(std::max(0.0, spread_eigen.eigenvalues()(0)));
  if (!(result.line_spread_rad >= options.min_line_spread_rad)) {
    std::ostringstream message;
    message << "view calibration: the lines of sight are nearly parallel (in the head receiver "
               "frame): spread "
            << RadToDeg(result.line_spread_rad) << " deg is below the minimum "
            << RadToDeg(options.min_line_spread_rad)
            << " deg, so the eye's distance along them is undetermined. Align with markers "
               "spread across the screen, or turn the head between alignments";
    throw std::invalid_argument(message.str());
  }

  // Two constraints per line: u^T (R e + p - m) = 0 and v^T (R e + p - m) = 0 with u, v an
  // orthonormal basis perpendicular to the line, so each row's residual is a distance in mm.
  Eigen::MatrixXd A(2 * n, 3);
  Eigen::VectorXd b(2 * n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d& d = directions[i];
    const Eigen::Vector3d u = d.unitOrthogonal();
    const Eigen::Vector3d v = d.cross(u);
    const Eigen::Vector3d rhs = alignments[i].p_world_marker - poses[i].translation();
    A.row(2 * i) = u.transpose() * poses[i].linear();
    A.row(2 * i + 1) = v.transpose() * poses[i].linear();
    b(2 * i) = u.dot(rhs);
    b(2 * i + 1) = v.dot(rhs);
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  result.condition_number = svd.singularValues()(0) / svd.singularValues()(2);
  result.linear_p_receiver_eye = svd.solve(b);

  double eye[3] = {result.linear_p_receiver_eye.x(), result.linear_p_receiver_eye.y(),
                   result.linear_p_receiver_eye.z()};
  ceres::Problem problem;
  for (int i = 0; i < n; ++i) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<TipToSightLine, 3, 3>(
            new TipToSightLine(poses[i], alignments[i].p_world_marker, alignments[i].p_world_tip)),
        nullptr, eye);
  }
  if (options.refine) {
    result.refinement_iterations =
        SolveSmallProblem(problem, options.max_iterations, "view calibration");
  }
  result.p_receiver_eye = Eigen::Vector3d(eye[0], eye[1], eye[2]);
  // Each 3-vector residual is perpendicular to its sight line: two independent components.
  result.covariance_mm2 = EstimateCovariance(problem, {eye}, 2 * n);
  result.eye_stddev_mm = result.covariance_mm2.diagonal().cwiseSqrt();

  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p_world_eye = poses[i] * result.p_receiver_eye;
    const double eye_distance =
        DistanceToLine(p_world_eye, alignments[i].p_world_marker, directions[i]);
    const Eigen::Vector3d sight = (p_world_eye - alignments[i].p_world_marker).normalized();
    const double tip_distance =
        DistanceToLine(alignments[i].p_world_tip, alignments[i].p_world_marker, sight);
    result.eye_to_line_mm.push_back(eye_distance);
    result.tip_to_sight_line_mm.push_back(tip_distance);
  }
  const ErrorMetrics eye_metrics = ComputeErrorMetrics(result.eye_to_line_mm);
  result.rms_eye_to_line_mm = eye_metrics.rms_mm;
  result.max_eye_to_line_mm = eye_metrics.max_mm;
  result.rms_tip_to_sight_line_mm = RootMeanSquare(result.tip_to_sight_line_mm);
  return result;
}

// The eye's sensitivity to one error shared by every alignment: d p_receiver_eye / d shift for
// a shift of the tips, the head positions, or both, along each world axis (a difference
// quotient; the solve is all but linear over a few tenths of a millimetre).
Eigen::Matrix3d SharedErrorJacobian(const std::vector<EyeAlignment>& alignments,
                                    const EyeCalibrationOptions& options,
                                    const Eigen::Vector3d& p_receiver_eye, bool tip, bool head) {
  constexpr double kStepMm = 0.1;
  Eigen::Matrix3d J;
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<EyeAlignment> shifted = alignments;
    const Eigen::Vector3d step = kStepMm * Eigen::Vector3d::Unit(axis);
    for (EyeAlignment& a : shifted) {
      if (tip) a.p_world_tip += step;
      if (head) a.X_world_receiver.translation() += step;
    }
    J.col(axis) =
        (CalibrateFromAlignmentNoise(shifted, options).p_receiver_eye - p_receiver_eye) / kStepMm;
  }
  return J;
}

}  // namespace

EyeCalibration CalibrateEye(const std::vector<EyeAlignment>& alignments,
                            const EyeCalibrationOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("eye calibration: " + why);
  EyeCalibration result = CalibrateFromAlignmentNoise(alignments, options);
  const struct {
    double stddev_mm;
    bool tip, head;
  } shared[] = {{options.shared_tip_mm, true, false},
                {options.shared_head_mm, false, true},
                {options.shared_frame_mm, true, true}};
  for (const auto& s : shared) {
    if (s.stddev_mm == 0.0) continue;
    const Eigen::Matrix3d J =
        SharedErrorJacobian(alignments, options, result.p_receiver_eye, s.tip, s.head);
    result.shared_covariance_mm2 += s.stddev_mm * s.stddev_mm * J * J.transpose();
  }
  result.covariance_mm2 += result.shared_covariance_mm2;
  result.eye_stddev_mm = result.covariance_mm2.diagonal().cwiseSqrt();
  return result;
}

std::string EyeCalibration::Report() const {
  std::ostringstream out;
  out << "view calibration: " << num_alignments << " alignments, line spread "
      << RadToDeg(line_spread_rad) << " deg, condition number " << condition_number << "\n"
      << "  eye offset (head receiver frame) mm: " << p_receiver_eye.transpose() << "  (sd "
      << eye_stddev_mm.transpose() << ")\n"
      << "  eye-to-line distance: rms " << rms_eye_to_line_mm << " mm, max " << max_eye_to_line_mm
      << " mm; tip-to-sight-line rms " << rms_tip_to_sight_line_mm << " mm\n";
  return out.str();
}

}  // namespace colocate::calib
