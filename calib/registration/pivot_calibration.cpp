#include "calib/registration/pivot_calibration.hpp"
#include "calib/geometry/covariance.hpp"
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

namespace colocate::calib {
namespace {

// r = R t + p_i - p, with analytic Jacobians dr/dt = R, dr/dp = -I.
class PivotResidual : public ceres::SizedCostFunction<3, 3, 3> {
 public:
  explicit PivotResidual(const Eigen::Isometry3d& X) : R_(X.linear()), p_(X.translation()) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const Eigen::Vector3d> t(parameters[0]);
    const Eigen::Map<const Eigen::Vector3d> pivot(parameters[1]);
    Eigen::Map<Eigen::Vector3d> r(residuals);
    r = R_ * t + p_ - pivot;
    if (jacobians != nullptr) {
      using RowMajor = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
      if (jacobians[0] != nullptr) {
        Eigen::Map<RowMajor> dr_dt(jacobians[0]);
        dr_dt = R_;
      }
      if (jacobians[1] != nullptr) {
        Eigen::Map<RowMajor> dr_dp(jacobians[1]);
        dr_dp = -RowMajor::Identity();
      }
    }
    return true;
  }

 private:
  Eigen::Matrix3d R_;
  Eigen::Vector3d p_;
};

}  // namespace

double RotationSpread(const std::vector<Eigen::Matrix3d>& rotations) {
  if (rotations.empty()) return 0.0;
  Eigen::Matrix3d mean = Eigen::Matrix3d::Zero();
  for (const auto& R : rotations) mean += R;
  mean /= static_cast<double>(rotations.size());
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  for (const auto& R : rotations) M += (R - mean).transpose() * (R - mean);
  M /= static_cast<double>(rotations.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(M);
  return std::sqrt(std::max(0.0, eigen.eigenvalues()(0)));
}

bool PivotCalibrationOptions::IsValid(std::string* error) const {
  namespace c = option_checks;
  return c::AtLeast(min_poses, 3, "min_poses", error) &&
         c::NonNegative(min_angular_spread_rad, "min_angular_spread_rad", error) &&
         (!loss.robust() || c::Positive(loss.scale_mm, "loss.scale_mm", error)) &&
         c::NonNegative(outlier_threshold_mm, "outlier_threshold_mm", error) &&
         c::AtLeast(max_iterations, 1, "max_iterations", error) &&
         c::NonNegative(model_error_mm, "model_error_mm", error) &&
         c::Positive(model_error_length_mm, "model_error_length_mm", error);
}

PivotCalibration CalibratePivot(const std::vector<Eigen::Isometry3d>& X_tracker_receiver,
                                const PivotCalibrationOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("pivot calibration: " + why);
  const int n = static_cast<int>(X_tracker_receiver.size());
  if (n < std::max(options.min_poses, 3)) {
    throw std::invalid_argument("pivot calibration: " + std::to_string(n) +
                                " poses given, at least " +
                                std::to_string(std::max(options.min_poses, 3)) + " needed");
  }
  const std::vector<Eigen::Isometry3d> poses = ValidatedPoses(X_tracker_receiver, "pose");

  PivotCalibration result;
  result.num_poses = n;
  result.loss = options.loss.ToString();
  std::vector<Eigen::Matrix3d> rotations;
  for (const auto& X : poses) rotations.push_back(X.linear());
  result.angular_spread_rad = RotationSpread(rotations);
  if (!(result.angular_spread_rad >= options.min_angular_spread_rad)) {
    std::ostringstream message;
    message << "pivot calibration: the rotations do not span enough: angular spread "
            << RadToDeg(result.angular_spread_rad) << " deg is below the minimum "
            << RadToDeg(options.min_angular_spread_rad)
            << " deg (the spread is the RMS rotation about the least-excited axes; static poses "
               "or rotations about a single axis give 0). Tilt the stylus about two different "
               "axes, by 20 deg or more each way";
    throw std::invalid_argument(message.str());
  }

  // Linear least squares: [R_i  -I] [t; p] = -p_i.
  Eigen::MatrixXd A(3 * n, 6);
  Eigen::VectorXd b(3 * n);
  for (int i = 0; i < n; ++i) {
    A.block<3, 3>(3 * i, 0) = poses[i].linear();
    A.block<3, 3>(3 * i, 3) = -Eigen::Matrix3d::Identity();
    b.segment<3>(3 * i) = -poses[i].translation();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd sigma = svd.singularValues();
  result.linear_condition_number = sigma(0) / sigma(sigma.size() - 1);
  const Eigen::VectorXd x = svd.solve(b);
  result.linear_p_receiver_tip = x.head<3>();
  result.linear_p_tracker_pivot = x.tail<3>();

  // Nonlinear refinement (the robust loss makes it nonlinear; with plain squares it confirms
  // the linear solution and gives the covariance).
  double t[3] = {x(0), x(1), x(2)};
  double p[3] = {x(3), x(4), x(5)};
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  const std::unique_ptr<ceres::LossFunction> loss = MakeCeresLoss(options.loss);
  for (const auto& X : poses) problem.AddResidualBlock(new PivotResidual(X), loss.get(), t, p);
  result.refinement_iterations =
      SolveSmallProblem(problem, options.max_iterations, "pivot calibration");
  result.p_receiver_tip = Eigen::Vector3d(t[0], t[1], t[2]);
  result.p_tracker_pivot = Eigen::Vector3d(p[0], p[1], p[2]);

  for (const auto& X : poses) {
    result.residuals_mm.push_back(
        (X.linear() * result.p_receiver_tip + X.translation() - result.p_tracker_pivot).norm());
  }
  const ErrorMetrics metrics = ComputeErrorMetrics(result.residuals_mm);
  result.rms_residual_mm = metrics.rms_mm;
  result.mean_residual_mm = metrics.mean_mm;
  result.max_residual_mm = metrics.max_mm;
  result.outlier_threshold_mm =
      options.outlier_threshold_mm > 0.0
          ? options.outlier_threshold_mm
          : 3.0 * (options.loss.robust() ? options.loss.scale_mm : result.rms_residual_mm);
  ErrorAccumulator inlier_residuals;
  for (int i = 0; i < n; ++i) {
    if (result.residuals_mm[i] > result.outlier_threshold_mm) {
      result.outliers.push_back(i);
    } else {
      inlier_residuals.Add(result.residuals_mm[i]);
    }
  }
  const int inliers = inlier_residuals.count();
  result.inlier_rms_residual_mm = inlier_residuals.Rms();

  // Covariance s^2 (sum_i w_i J_i^T J_i)^-1 with J_i = [R_i  -I], w_i the robust loss weight at
  // the solution (1 for squares) and s^2 from the inliers only, so that rejected poses neither
  // count as information nor inflate the noise estimate.
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix<double, 3, 6> J;
    J << poses[i].linear(), -Eigen::Matrix3d::Identity();
    information += RobustWeight(options.loss, result.residuals_mm[i]) * J.transpose() * J;
  }
  if (!(options.model_error_mm >= 0.0) || !std::isfinite(options.model_error_mm) ||
      !(options.model_error_length_mm > 0.0) || !std::isfinite(options.model_error_length_mm)) {
    throw std::invalid_argument(
        "pivot calibration: model_error_mm must be >= 0 and "
        "model_error_length_mm > 0, both finite");
  }
  if (3 * inliers - 6 <= 0) {
    throw std::invalid_argument("pivot calibration: only " + std::to_string(inliers) +
                                " inlier poses, too few for a variance estimate");
  }
  const double inlier_sum_sq = inliers * inlier_residuals.Rms() * inlier_residuals.Rms();
  const double variance =
      VarianceOfUnitWeight(inlier_sum_sq, 3 * inliers, 6, "pivot calibration covariance");
  result.covariance_mm2 =
      CovarianceFromInformation(information, variance, "pivot calibration covariance");
  if (options.model_error_mm > 0.0) {
    // The correlated error b_i of the receiver positions moves the estimate by
    // -(J^T W J)^-1 J^T W b: its covariance is the sandwich over the kernel of b.
    const Eigen::Matrix<double, 6, 6> inverse =
        CovarianceFromInformation(information, 1.0, "pivot calibration covariance");
    Eigen::Matrix<double, 6, 6> middle = Eigen::Matrix<double, 6, 6>::Zero();
    const double e2 = options.model_error_mm * options.model_error_mm;
    const double l2 = options.model_error_length_mm * options.model_error_length_mm;
    for (int i = 0; i < n; ++i) {
      Eigen::Matrix<double, 3, 6> Ji;
      Ji << poses[i].linear(), -Eigen::Matrix3d::Identity();
      Ji *= RobustWeight(options.loss, result.residuals_mm[i]);
      for (int j = 0; j < n; ++j) {
        const double r2 = (poses[i].translation() - poses[j].translation()).squaredNorm();
        const double k = e2 * std::exp(-r2 / (2.0 * l2));
        if (k < 1e-12 * e2) continue;
        Eigen::Matrix<double, 3, 6> Jj;
        Jj << poses[j].linear(), -Eigen::Matrix3d::Identity();
        Jj *= RobustWeight(options.loss, result.residuals_mm[j]);
        middle += k * Ji.transpose() * Jj;
      }
    }
    result.covariance_mm2 += inverse * middle * inverse;
  }
  for (int k = 0; k < 3; ++k) {
    result.tip_stddev_mm(k) = std::sqrt(result.covariance_mm2(k, k));
    result.pivot_stddev_mm(k) = std::sqrt(result.covariance_mm2(3 + k, 3 + k));
  }
  return result;
}

std::string PivotCalibration::Report() const {
  std::ostringstream out;
  out << "pivot calibration: " << num_poses << " poses, loss " << loss << ", angular spread "
      << RadToDeg(angular_spread_rad) << " deg, linear condition number " << linear_condition_number
      << "\n"
      << "  tip offset t (receiver frame) mm: " << p_receiver_tip.transpose() << "  (sd "
      << tip_stddev_mm.transpose() << ")\n"
      << "  pivot p (tracker frame) mm:       " << p_tracker_pivot.transpose() << "  (sd "
      << pivot_stddev_mm.transpose() << ")\n"
      << "  residual |R_i t + p_i - p|: rms " << rms_residual_mm << " mm, mean " << mean_residual_mm
      << " mm, max " << max_residual_mm << " mm\n"
      << "  outliers (> " << outlier_threshold_mm << " mm): " << outliers.size();
  if (!outliers.empty()) {
    out << " (poses";
    for (const int i : outliers) out << " " << i;
    out << "), inlier rms " << inlier_rms_residual_mm << " mm";
  }
  out << "\n";
  return out.str();
}

}  // namespace colocate::calib
