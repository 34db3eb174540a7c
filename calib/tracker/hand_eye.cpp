#include "calib/tracker/hand_eye.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "calib/geometry/rotation.hpp"
#include "calib/solver/option_checks.hpp"

namespace colocate::calib {
bool HandEyeOptions::IsValid(std::string* error) const {
  namespace c = option_checks;
  return c::NonNegative(min_rotation_spread_rad, "min_rotation_spread_rad", error) &&
         c::AtLeast(max_pairs, 2, "max_pairs", error);
}

HandEyeResult SolveLinkClosedForm(const std::vector<LinkSample>& samples,
                                  const HandEyeOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("hand-eye: " + why);
  const std::size_t n = samples.size();
  if (n < 3) {
    throw std::invalid_argument("hand-eye: need at least 3 samples, got " + std::to_string(n));
  }
  const std::size_t all_pairs = n * (n - 1) / 2;
  const std::size_t stride = std::max<std::size_t>(
      1, all_pairs / static_cast<std::size_t>(std::max(1, options.max_pairs)));

  Eigen::Matrix3d cross = Eigen::Matrix3d::Zero();    // sum beta alpha^T
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();  // sum alpha alpha^T
  struct Pair {
    Eigen::Isometry3d A, B;
  };
  std::vector<Pair> pairs;
  std::size_t counter = 0;
  std::size_t cross_pairs = 0;
  constexpr double kMaxPairAngleRad = 150.0 * kPi / 180.0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j, ++counter) {
      if (counter % stride != 0) continue;
      const Eigen::Isometry3d A =
          samples[j].X_phantom_stylus.inverse() * samples[i].X_phantom_stylus;
      const Eigen::Isometry3d B = samples[j].X_transmitter_receiver_measured.inverse() *
                                  samples[i].X_transmitter_receiver_measured;
      const Eigen::Vector3d alpha = LogRotation(A.linear());
      const Eigen::Vector3d beta = LogRotation(B.linear());
      // Near 180 degrees noise can flip the axis of one log and not the other's; such pairs
      // would pull the rotation estimate the wrong way, so only the spread check uses them.
      if (alpha.norm() < kMaxPairAngleRad && beta.norm() < kMaxPairAngleRad) {
        cross += beta * alpha.transpose();
        ++cross_pairs;
      }
      scatter += alpha * alpha.transpose();
      pairs.push_back({A, B});
    }
  }
  if (cross_pairs == 0) {
    throw std::invalid_argument(
        "link motion: every pair of samples is rotated by more than 150 deg relative to the "
        "other; sample intermediate orientations too");
  }
  HandEyeResult result;
  result.pair_count = static_cast<int>(pairs.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter / pairs.size());
  result.rotation_spread_first_rad = std::sqrt(std::max(0.0, eig.eigenvalues()[2]));
  result.rotation_spread_second_rad = std::sqrt(std::max(0.0, eig.eigenvalues()[1]));
  if (result.rotation_spread_second_rad < options.min_rotation_spread_rad) {
    std::ostringstream msg;
    msg << "degenerate link motion: over " << n << " samples the stylus orientations vary by "
        << RadToDeg(result.rotation_spread_first_rad) << " deg RMS about their main axis and "
        << RadToDeg(result.rotation_spread_second_rad) << " deg about a second axis (need at least "
        << RadToDeg(options.min_rotation_spread_rad)
        << " deg); the link cannot be determined: rotate the stylus about at least two different "
           "axes while sampling";
    throw std::invalid_argument(msg.str());
  }
  // alpha = R beta: R maximises trace(R^T sum alpha beta^T) = trace(R cross).
  const Eigen::Matrix3d R_stylus_receiver = ProjectToRotation(cross.transpose());

  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const Pair& p : pairs) {
    const Eigen::Matrix3d C = p.A.linear() - Eigen::Matrix3d::Identity();
    const Eigen::Vector3d d = R_stylus_receiver * p.B.translation() - p.A.translation();
    normal += C.transpose() * C;
    rhs += C.transpose() * d;
  }
  result.X_stylus_receiver.linear() = R_stylus_receiver;
  result.X_stylus_receiver.translation() = normal.ldlt().solve(rhs);

  Eigen::Matrix3d rotation_sum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d translation_sum = Eigen::Vector3d::Zero();
  for (const LinkSample& s : samples) {
    const Eigen::Isometry3d X =
        s.X_phantom_stylus * result.X_stylus_receiver * s.X_transmitter_receiver_measured.inverse();
    rotation_sum += X.linear();
    translation_sum += X.translation();
  }
  result.X_phantom_transmitter.linear() = ProjectToRotation(rotation_sum);
  result.X_phantom_transmitter.translation() = translation_sum / static_cast<double>(n);
  return result;
}

}  // namespace colocate::calib
