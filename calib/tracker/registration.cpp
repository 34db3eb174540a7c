#include "calib/tracker/registration.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "calib/geometry/covariance.hpp"
#include "calib/geometry/error_metrics.hpp"
#include "calib/geometry/rotation.hpp"
#include "calib/solver/option_checks.hpp"
#include "calib/solver/small_problem.hpp"
#include "calib/tracker/point_cells.hpp"

namespace colocate::calib {

bool NearSourceDistortion::IsValid(std::string* error) const {
  namespace c = option_checks;
  return c::NonNegative(position_mm, "position_mm", error) &&
         c::NonNegative(rotation_rad, "rotation_rad", error) &&
         c::Positive(correlation_length_mm, "correlation_length_mm", error) &&
         c::AtLeast(max_kernel_cells, 100, "max_kernel_cells", error);
}

bool RegistrationOptions::IsValid(std::string* error) const {
  namespace c = option_checks;
  std::string why;
  if (!near_distortion.IsValid(&why)) return c::Fail("near_distortion", why, error);
  return c::Positive(near_radius_mm, "near_radius_mm", error) &&
         c::AtLeast(min_near_samples, 3, "min_near_samples", error) &&
         c::Positive(position_sigma_mm, "position_sigma_mm", error) &&
         c::Positive(orientation_sigma_rad, "orientation_sigma_rad", error) &&
         (closed_form.IsValid(&why) || c::Fail("closed_form", why, error)) &&
         c::AtLeast(max_iterations, 1, "max_iterations", error);
}
namespace {

// Rotation matrix exp(w) * R0 for a rotation-vector perturbation w.
template <typename T>
Eigen::Matrix<T, 3, 3> PerturbedRotation(const T* w, const Eigen::Matrix3d& R0) {
  Eigen::Matrix<T, 3, 3> E;
  ceres::AngleAxisToRotationMatrix(w, ceres::ColumnMajorAdapter3x3(E.data()));
  return E * R0.cast<T>();
}

// Residual of one sample: (p_predicted - p_measured) / sigma_p and
// log(R_measured^T R_predicted) / sigma_r, where the prediction is
// X_phantom_transmitter^-1 * X_phantom_stylus * X_stylus_receiver. Each pose is parameterised by
// (w, t): rotation exp(w) * R0 and translation t.
struct LinkResidual {
  LinkResidual(const LinkSample& s, const Eigen::Matrix3d& R0_pt, const Eigen::Matrix3d& R0_sr,
               double sigma_p, double sigma_r)
      : sample(s),
        R0_phantom_transmitter(R0_pt),
        R0_stylus_receiver(R0_sr),
        inv_sigma_p(1.0 / sigma_p),
        inv_sigma_r(1.0 / sigma_r) {}

  template <typename T>
  bool operator()(const T* phantom_transmitter, const T* stylus_receiver, T* residual) const {
    using M3 = Eigen::Matrix<T, 3, 3>;
    using V3 = Eigen::Matrix<T, 3, 1>;
    const M3 R_pt = PerturbedRotation(phantom_transmitter, R0_phantom_transmitter);
    const M3 R_sr = PerturbedRotation(stylus_receiver, R0_stylus_receiver);
    const V3 t_pt(phantom_transmitter[3], phantom_transmitter[4], phantom_transmitter[5]);
    const V3 t_sr(stylus_receiver[3], stylus_receiver[4], stylus_receiver[5]);
    const M3 R_ps = sample.X_phantom_stylus.linear().cast<T>();
    const V3 t_ps = sample.X_phantom_stylus.translation().cast<T>();
    const M3 R_pred = R_pt.transpose() * R_ps * R_sr;
    const V3 p_pred = R_pt.transpose() * (R_ps * t_sr + t_ps - t_pt);
    const V3 p_meas = sample.X_transmitter_receiver_measured.translation().cast<T>();
    const M3 R_err = sample.X_transmitter_receiver_measured.linear().transpose().cast<T>() * R_pred;
    T w_err[3];
    ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(R_err.data()), w_err);
    for (int a = 0; a < 3; ++a) {
      residual[a] = (p_pred[a] - p_meas[a]) * T(inv_sigma_p);
      residual[3 + a] = w_err[a] * T(inv_sigma_r);
    }
    return true;
  }

  LinkSample sample;
  Eigen::Matrix3d R0_phantom_transmitter, R0_stylus_receiver;
  double inv_sigma_p, inv_sigma_r;
};

Eigen::Isometry3d ApplyParameters(const double* x, const Eigen::Matrix3d& R0) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = ExpRotation(Eigen::Vector3d(x[0], x[1], x[2])) * R0;
  X.translation() = Eigen::Vector3d(x[3], x[4], x[5]);
  return X;
}

// The weighted residual's Jacobian of one sample (6 x 12: the phantom_transmitter then the
// stylus_receiver perturbation) at the estimate, where the perturbations are zero.
Eigen::Matrix<double, 6, 12> WeightedJacobian(const LinkSample& sample,
                                              const Eigen::Isometry3d& X_phantom_transmitter,
                                              const Eigen::Isometry3d& X_stylus_receiver,
                                              const RegistrationOptions& options) {
  const ceres::AutoDiffCostFunction<LinkResidual, 6, 6, 6> cost(
      new LinkResidual(sample, X_phantom_transmitter.linear(), X_stylus_receiver.linear(),
                       options.position_sigma_mm, options.orientation_sigma_rad));
  double x_pt[6] = {0, 0, 0, 0, 0, 0}, x_sr[6] = {0, 0, 0, 0, 0, 0};
  Eigen::Map<Eigen::Vector3d>(x_pt + 3) = X_phantom_transmitter.translation();
  Eigen::Map<Eigen::Vector3d>(x_sr + 3) = X_stylus_receiver.translation();
  const double* parameters[2] = {x_pt, x_sr};
  double residual[6];
  Eigen::Matrix<double, 6, 6, Eigen::RowMajor> j_pt, j_sr;
  double* jacobians[2] = {j_pt.data(), j_sr.data()};
  cost.Evaluate(parameters, residual, jacobians);
  Eigen::Matrix<double, 6, 12> J;
  J << j_pt, j_sr;
  return J;
}

// d r / d s (6 x 6) of one sample's weighted residual at the estimate, s its stylus pose's
// perturbation (exp(dr) R, t + dt), by central differences.
Eigen::Matrix<double, 6, 6> StylusResidualJacobian(const LinkSample& sample,
                                                   const Registration& reg,
                                                   const RegistrationOptions& options) {
  constexpr double kStep = 1e-6;
  double x_pt[6] = {0, 0, 0, 0, 0, 0}, x_sr[6] = {0, 0, 0, 0, 0, 0};
  Eigen::Map<Eigen::Vector3d>(x_pt + 3) = reg.X_phantom_transmitter.translation();
  Eigen::Map<Eigen::Vector3d>(x_sr + 3) = reg.X_stylus_receiver.translation();
  const auto residual = [&](const Eigen::Matrix<double, 6, 1>& ds) {
    LinkSample moved = sample;
    moved.X_phantom_stylus.linear() = ExpRotation(ds.head<3>()) * sample.X_phantom_stylus.linear();
    moved.X_phantom_stylus.translation() += ds.tail<3>();
    const LinkResidual cost(moved, reg.X_phantom_transmitter.linear(),
                            reg.X_stylus_receiver.linear(), options.position_sigma_mm,
                            options.orientation_sigma_rad);
    Eigen::Matrix<double, 6, 1> r;
    cost(x_pt, x_sr, r.data());
    return r;
  };
  Eigen::Matrix<double, 6, 6> D;
  for (int k = 0; k < 6; ++k) {
    const Eigen::Matrix<double, 6, 1> step = Eigen::Matrix<double, 6, 1>::Unit(k) * kStep;
    D.col(k) = (residual(step) - residual(-step)) / (2.0 * kStep);
  }
  return D;
}

void SumCovariance(Registration* reg) {
  reg->covariance =
      reg->covariance_white + reg->covariance_near_distortion + reg->covariance_stylus_pose;
  reg->std_dev_phantom_transmitter = reg->covariance.diagonal().head<6>().cwiseSqrt();
  reg->std_dev_stylus_receiver = reg->covariance.diagonal().tail<6>().cwiseSqrt();
}

PoseErrorStats ResidualStats(const std::vector<LinkSample>& samples,
                             const std::vector<std::size_t>& indices,
                             const Eigen::Isometry3d& X_phantom_transmitter,
                             const Eigen::Isometry3d& X_stylus_receiver,
                             std::vector<Registration::SampleResidual>* per_sample = nullptr) {
  PoseErrorStats stats;
  for (const std::size_t i : indices) {
    const Eigen::Isometry3d predicted = ReceiverPoseFromStylus(
        X_phantom_transmitter, X_stylus_receiver, samples[i].X_phantom_stylus);
    const Eigen::Isometry3d& measured = samples[i].X_transmitter_receiver_measured;
    const double position_mm = (predicted.translation() - measured.translation()).norm();
    const double angle_rad = RotationAngleBetween(predicted.linear(), measured.linear());
    stats.Add(position_mm, angle_rad);
    if (per_sample != nullptr) {
      per_sample->push_back({i, position_mm, angle_rad, measured.translation(), {}});
    }
  }
  stats.Finish();
  return stats;
}

// A rotation whose quaternion was read w-first from a file that holds x, y, z, w (ROS, Unity,
// Eigen's coeffs()): the rotation the file meant.
Eigen::Matrix3d FromXyzwReadAsWxyz(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond read(R);
  return Eigen::Quaterniond(read.z(), read.w(), read.x(), read.y()).normalized().toRotationMatrix();
}

// The RMS orientation residual of the closed-form link over `samples`, or infinity when the
// closed form cannot be computed.
double ClosedFormOrientationRms(const std::vector<LinkSample>& samples,
                                const HandEyeOptions& options) {
  try {
    const HandEyeResult fit = SolveLinkClosedForm(samples, options);
    std::vector<std::size_t> all(samples.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    return ResidualStats(samples, all, fit.X_phantom_transmitter, fit.X_stylus_receiver)
        .orientation_rms_rad;
  } catch (const std::invalid_argument&) {
    return std::numeric_limits<double>::infinity();
  }
}

// Refuses link samples whose orientations only fit with one side's quaternions re-read in x, y,
// z, w order, naming the side, rather than registering with tens of degrees of residual.
void RefuseLikelyQuaternionOrder(const std::vector<LinkSample>& near, double given_rms_rad,
                                 const HandEyeOptions& options) {
  if (given_rms_rad < DegToRad(5.0)) return;  // plausible as given
  struct Variant {
    const char* side;
    bool tracker, stylus;
  };
  for (const Variant v : {Variant{"tracker", true, false}, Variant{"stylus", false, true},
                          Variant{"tracker and stylus", true, true}}) {
    std::vector<LinkSample> reordered = near;
    for (LinkSample& s : reordered) {
      if (v.tracker) {
        s.X_transmitter_receiver_measured.linear() =
            FromXyzwReadAsWxyz(s.X_transmitter_receiver_measured.linear());
      }
      if (v.stylus) s.X_phantom_stylus.linear() = FromXyzwReadAsWxyz(s.X_phantom_stylus.linear());
    }
    const double rms = ClosedFormOrientationRms(reordered, options);
    if (rms < DegToRad(5.0) && rms < given_rms_rad / 4.0) {
      char text[320];
      std::snprintf(text, sizeof text,
                    "%s quaternions look like x,y,z,w order (ROS, Unity): read w-first they leave "
                    "%.3g deg of orientation residual, re-read as x,y,z,w %.3g deg; the q columns "
                    "are w-first (qw, qx, qy, qz)",
                    v.side, RadToDeg(given_rms_rad), RadToDeg(rms));
      throw std::invalid_argument(text);
    }
  }
}

}  // namespace

Eigen::Isometry3d ReceiverPoseFromStylus(const Eigen::Isometry3d& X_phantom_transmitter,
                                         const Eigen::Isometry3d& X_stylus_receiver,
                                         const Eigen::Isometry3d& X_phantom_stylus) {
  return X_phantom_transmitter.inverse() * X_phantom_stylus * X_stylus_receiver;
}

Registration RegisterTracker(const std::vector<LinkSample>& given,
                             const RegistrationOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("registration: " + why);
  const std::vector<LinkSample> samples = ValidatedLinkSamples(given);
  RefuseLikelyUnitMistakes(samples);
  Registration reg;
  reg.near_radius_mm = options.near_radius_mm;
  std::vector<LinkSample> near;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (samples[i].X_transmitter_receiver_measured.translation().norm() <= options.near_radius_mm) {
      reg.near_indices.push_back(i);
      near.push_back(samples[i]);
    }
  }
  if (static_cast<int>(near.size()) < options.min_near_samples) {
    std::ostringstream msg;
    msg << "too few near-source samples: " << near.size() << " of " << samples.size()
        << " samples lie within " << options.near_radius_mm << " mm of the transmitter, at least "
        << options.min_near_samples
        << " are needed; take more samples close to the transmitter or raise the near radius";
    throw std::invalid_argument(msg.str());
  }
  reg.initial = SolveLinkClosedForm(near, options.closed_form);
  reg.initial_residuals = ResidualStats(
      samples, reg.near_indices, reg.initial.X_phantom_transmitter, reg.initial.X_stylus_receiver);
  RefuseLikelyQuaternionOrder(near, reg.initial_residuals.orientation_rms_rad, options.closed_form);

  Eigen::Matrix3d R0_pt = reg.initial.X_phantom_transmitter.linear();
  Eigen::Matrix3d R0_sr = reg.initial.X_stylus_receiver.linear();
  double x_pt[6] = {0, 0, 0, 0, 0, 0};
  double x_sr[6] = {0, 0, 0, 0, 0, 0};
  Eigen::Map<Eigen::Vector3d>(x_pt + 3) = reg.initial.X_phantom_transmitter.translation();
  Eigen::Map<Eigen::Vector3d>(x_sr + 3) = reg.initial.X_stylus_receiver.translation();

  // Two rounds: solve, then fold the rotation perturbations into R0 and evaluate the covariance
  // at w = 0, where the parameterisation is exactly the documented left perturbation.
  ceres::Solver::Summary summary;
  for (int round = 0; round < 2; ++round) {
    ceres::Problem problem;
    for (const LinkSample& s : near) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<LinkResidual, 6, 6, 6>(new LinkResidual(
              s, R0_pt, R0_sr, options.position_sigma_mm, options.orientation_sigma_rad)),
          nullptr, x_pt, x_sr);
    }
    if (round == 0) {
      ceres::Solver::Options solver_options;
      solver_options.linear_solver_type = ceres::DENSE_QR;
      solver_options.max_num_iterations = options.max_iterations;
      solver_options.function_tolerance = 1e-12;
      solver_options.gradient_tolerance = 1e-12;
      solver_options.parameter_tolerance = 1e-12;
      solver_options.max_solver_time_in_seconds = kSolveDeadlineSeconds;
      ceres::Solve(solver_options, &problem, &summary);
      if (!summary.IsSolutionUsable()) {
        throw std::runtime_error("registration: the solver failed: " + summary.BriefReport());
      }
      if (summary.termination_type != ceres::CONVERGENCE) {
        throw std::invalid_argument("registration: the solver stopped without converging after " +
                                    std::to_string(summary.iterations.size() - 1) +
                                    " iterations (" + summary.message +
                                    "); raise max_iterations or check the samples");
      }
      R0_pt = ExpRotation(Eigen::Vector3d(x_pt[0], x_pt[1], x_pt[2])) * R0_pt;
      R0_sr = ExpRotation(Eigen::Vector3d(x_sr[0], x_sr[1], x_sr[2])) * R0_sr;
      for (int a = 0; a < 3; ++a) x_pt[a] = x_sr[a] = 0.0;
      continue;
    }
    double cost = 0.0;
    problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
    const double dof = 6.0 * near.size() - 12.0;
    const double variance_factor = dof > 0 ? 2.0 * cost / dof : 1.0;
    ceres::Covariance::Options cov_options;
    cov_options.algorithm_type = ceres::DENSE_SVD;
    ceres::Covariance covariance(cov_options);
    const std::vector<std::pair<const double*, const double*>> blocks = {
        {x_pt, x_pt}, {x_sr, x_sr}, {x_pt, x_sr}};
    if (!covariance.Compute(blocks, &problem)) {
      throw std::runtime_error(
          "registration: the covariance is rank deficient; the samples do not determine both "
          "poses (rotate the stylus about more axes)");
    }
    Eigen::Matrix<double, 6, 6, Eigen::RowMajor> c_pt, c_sr, c_cross;
    covariance.GetCovarianceBlock(x_pt, x_pt, c_pt.data());
    covariance.GetCovarianceBlock(x_sr, x_sr, c_sr.data());
    covariance.GetCovarianceBlock(x_pt, x_sr, c_cross.data());
    reg.variance_factor = variance_factor;
    reg.covariance_white << c_pt, c_cross, c_cross.transpose(), c_sr;
    reg.covariance_white *= variance_factor;
    reg.covariance = reg.covariance_white;
    reg.std_dev_phantom_transmitter = reg.covariance.diagonal().head<6>().cwiseSqrt();
    reg.std_dev_stylus_receiver = reg.covariance.diagonal().tail<6>().cwiseSqrt();
  }
  reg.X_phantom_transmitter = ApplyParameters(x_pt, R0_pt);
  reg.X_stylus_receiver = ApplyParameters(x_sr, R0_sr);
  reg.iterations = static_cast<int>(summary.iterations.size());
  reg.solver_report = summary.BriefReport();
  reg.residuals = ResidualStats(samples, reg.near_indices, reg.X_phantom_transmitter,
                                reg.X_stylus_receiver, &reg.sample_residuals);
  if (options.near_distortion.Declared()) {
    DeclareNearSourceDistortion(samples, options, options.near_distortion, "given", &reg);
  }
  return reg;
}

void DeclareNearSourceDistortion(const std::vector<LinkSample>& samples,
                                 const RegistrationOptions& options,
                                 const NearSourceDistortion& distortion, const std::string& source,
                                 Registration* reg) {
  std::string why;
  if (!distortion.IsValid(&why)) {
    throw std::invalid_argument("registration: near_distortion: " + why);
  }
  reg->covariance_near_distortion.setZero();
  reg->near_distortion_cell_mm = 0.0;
  reg->near_distortion = distortion;
  reg->near_distortion_source = distortion.Declared() ? source : std::string();
  if (distortion.Declared() && reg->variance_factor > 0.0) {
    // The field moves reading i by (b_i, w_i) in the transmitter frame (position, left rotation
    // vector), which the weighted residual sees as -G_i (b_i, w_i), G_i = diag(I / sigma_p,
    // R_i^T / sigma_r) (the rotation residual is in the receiver's frame, R_i the reading's
    // rotation). The estimate moves by H^-1 J^T of that (H = J^T J), so its covariance is
    // H^-1 (sum_ij k_ij A_i^T A_j) H^-1 with A_i = diag(e_p I, e_r I) G_i^T J_i =
    // diag(e_p / sigma_p I, e_r / sigma_r R_i) J_i, k_ij the samples' correlation.
    const Eigen::Matrix<double, 12, 12> H_inverse = reg->covariance_white / reg->variance_factor;
    const double position_scale = distortion.position_mm / options.position_sigma_mm;
    const double rotation_scale = distortion.rotation_rad / options.orientation_sigma_rad;
    std::vector<Eigen::Matrix<double, 6, 12>> A;
    std::vector<Eigen::Vector3d> p;
    for (const std::size_t i : reg->near_indices) {
      const Eigen::Isometry3d& X = samples.at(i).X_transmitter_receiver_measured;
      const Eigen::Matrix<double, 6, 12> J = WeightedJacobian(
          samples.at(i), reg->X_phantom_transmitter, reg->X_stylus_receiver, options);
      Eigen::Matrix<double, 6, 12> Ai;
      Ai.topRows<3>() = position_scale * J.topRows<3>();
      Ai.bottomRows<3>() = rotation_scale * X.linear() * J.bottomRows<3>();
      A.push_back(Ai);
      p.push_back(X.translation());
    }
    // sum_ij k_ij A_i^T A_j over cells of samples (each its own up to max_kernel_cells).
    const double l2 = distortion.correlation_length_mm * distortion.correlation_length_mm;
    const PointCells cells =
        GroupIntoCells(p, static_cast<std::size_t>(distortion.max_kernel_cells));
    reg->near_distortion_cell_mm = cells.cell_mm;
    std::vector<Eigen::Matrix<double, 6, 12>> B(cells.centroid_mm.size(),
                                                Eigen::Matrix<double, 6, 12>::Zero());
    for (std::size_t i = 0; i < A.size(); ++i) B[cells.cell_of[i]] += A[i];
    Eigen::Matrix<double, 12, 12> middle = Eigen::Matrix<double, 12, 12>::Zero();
    for (std::size_t c = 0; c < B.size(); ++c) {
      Eigen::Matrix<double, 6, 12> shared = Eigen::Matrix<double, 6, 12>::Zero();
      for (std::size_t d = 0; d < B.size(); ++d) {
        const double k =
            std::exp(-(cells.centroid_mm[c] - cells.centroid_mm[d]).squaredNorm() / (2.0 * l2));
        if (k > 1e-9) shared += k * B[d];
      }
      middle.noalias() += B[c].transpose() * shared;
    }
    reg->covariance_near_distortion = H_inverse * middle * H_inverse;
  }
  SumCovariance(reg);
}

void DeclareStylusPoseUncertainty(const std::vector<LinkSample>& samples,
                                  const RegistrationOptions& options,
                                  const StylusPoseUncertainty& stylus, Registration* reg) {
  CheckCarriedCovariance(stylus.parameter_covariance, stylus.jacobians, reg->near_indices.size(),
                         "near-source samples", "registration: stylus pose uncertainty");
  const Eigen::Index K = stylus.parameter_covariance.rows();
  Eigen::Matrix<double, 12, Eigen::Dynamic> B =
      Eigen::Matrix<double, 12, Eigen::Dynamic>::Zero(12, K);
  reg->covariance_stylus_pose.setZero();
  if (!(reg->variance_factor > 0.0)) {  // a perfect fit: H^-1 is not recoverable from it
    SumCovariance(reg);
    return;
  }
  const std::size_t count = reg->near_indices.size();
  std::vector<Eigen::Matrix<double, 6, 12>> J(count);
  std::vector<Eigen::Matrix<double, 6, Eigen::Dynamic>> G(count);
  for (std::size_t n = 0; n < count; ++n) {
    const LinkSample& sample = samples.at(reg->near_indices[n]);
    J[n] = WeightedJacobian(sample, reg->X_phantom_transmitter, reg->X_stylus_receiver, options);
    G[n] = StylusResidualJacobian(sample, *reg, options) * stylus.jacobians[n];
    B += J[n].transpose() * G[n];
  }
  const Eigen::Matrix<double, 12, 12> H_inverse = reg->covariance_white / reg->variance_factor;
  const Eigen::Matrix<double, 12, Eigen::Dynamic> M = -H_inverse * B;
  // X_stylus_receiver is the receiver in the stylus frame of the table the poses came from, and
  // that frame moves with the table's error: by the mean body twist of the poses, (R_n^T dr_n,
  // R_n^T dt_n) per unit dp. The receiver's pose in it moves by (-w, t_sr x w - v) for a twist
  // (w, v); what the estimate's error against it is, is M's lower rows less that.
  Eigen::Matrix<double, 6, Eigen::Dynamic> twist =
      Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, K);
  for (std::size_t n = 0; n < count; ++n) {
    const Eigen::Matrix3d Rt =
        samples.at(reg->near_indices[n]).X_phantom_stylus.linear().transpose();
    twist.topRows<3>() += Rt * stylus.jacobians[n].topRows<3>() / static_cast<double>(count);
    twist.bottomRows<3>() += Rt * stylus.jacobians[n].bottomRows<3>() / static_cast<double>(count);
  }
  const Eigen::Vector3d t_sr = reg->X_stylus_receiver.translation();
  Eigen::Matrix<double, 6, Eigen::Dynamic> frame_motion(6, K);
  frame_motion.topRows<3>() = -twist.topRows<3>();
  frame_motion.bottomRows<3>() = Skew(t_sr) * twist.topRows<3>() - twist.bottomRows<3>();
  Eigen::Matrix<double, 12, Eigen::Dynamic> against_frame = M;
  against_frame.bottomRows<6>() -= frame_motion;
  reg->covariance_stylus_pose =
      against_frame * stylus.parameter_covariance * against_frame.transpose();
  // What the stylus error leaves in each residual after the fit: the weighted residual moves by
  // (G_n - J_n H^-1 B) dp, the registration taking up what the poses share (a common error of
  // the stylus frame's orientation is taken up by X_stylus_receiver whole). Back in mm and rad.
  reg->stylus_parameter_covariance = stylus.parameter_covariance;
  for (std::size_t n = 0; n < count; ++n) {
    Eigen::Matrix<double, 6, Eigen::Dynamic> left = G[n] + J[n] * M;
    left.topRows<3>() *= options.position_sigma_mm;
    left.bottomRows<3>() *= options.orientation_sigma_rad;
    reg->sample_residuals.at(n).stylus_jacobian = left;
  }
  SumCovariance(reg);
}

}  // namespace colocate::calib
