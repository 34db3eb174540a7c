#include "calib/phantom/grid_guidance.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "calib/phantom/phantom_calibration.hpp"

namespace colocate::calib {

std::optional<JointAngles> ReachWithTable(const DhhParameters& table,
                                          const Eigen::Vector3d& p_grid1,
                                          const JointAngles& start) {
  JointAngles psi = start;
  TipJacobian J_table;
  for (int iteration = 0; iteration < 50; ++iteration) {
    const Eigen::Vector3d error = p_grid1 - TipPositionAndJacobian(table, psi, &J_table);
    if (error.norm() < 1e-6) return psi;
    // A joint reading enters the chain as its row's gamma does: d tip / d psi_j is gamma_j's
    // column.
    Eigen::Matrix3d J_arm;
    for (int j = 0; j < 3; ++j) J_arm.col(j) = J_table.col(DhhIndex(j + 1, DhhEntry::kGamma));
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(J_arm);
    if (!lu.isInvertible()) return std::nullopt;
    Eigen::Vector3d step = lu.solve(error);
    const double largest = step.cwiseAbs().maxCoeff();
    if (largest > 0.3) step *= 0.3 / largest;  // at most 0.3 rad a step: stay on one branch
    for (int j = 0; j < 3; ++j) psi[static_cast<std::size_t>(j)] += step(j);
  }
  return std::nullopt;
}

GridPointRanking RankGridPoints(const GridKinematics& kinematics,
                                const std::vector<GridSample>& samples,
                                const std::vector<GridSample>& candidates) {
  std::map<int, Eigen::Isometry3d> poses = kinematics.grid_poses;
  poses[1] = Eigen::Isometry3d::Identity();
  for (const GridSample& s : samples) {
    if (!poses.count(s.grid)) {
      throw std::invalid_argument("RankGridPoints: grid " + std::to_string(s.grid) +
                                  " of a sample has no pose");
    }
  }
  GridPointRanking ranking;
  std::vector<std::string> names;
  const Eigen::MatrixXd J =
      AggregateJacobian(kinematics.table, kinematics.estimated, poses, samples, &names);
  ranking.now = AnalyzeObservability(J, names);
  double best = std::numeric_limits<double>::infinity();
  std::vector<GridSample> with = samples;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    double condition = std::numeric_limits<double>::infinity();
    if (poses.count(candidates[c].grid)) {
      with.push_back(candidates[c]);
      std::vector<std::string> more;
      const Eigen::MatrixXd Jc =
          AggregateJacobian(kinematics.table, kinematics.estimated, poses, with, &more);
      with.pop_back();
      if (Jc.cols() == J.cols()) condition = AnalyzeObservability(Jc, more).condition_number;
    }
    ranking.condition_with.push_back(condition);
    if (condition < best) {
      best = condition;
      ranking.best = static_cast<int>(c);
    }
  }
  return ranking;
}

PredictedTipUncertainty PredictTipUncertainty(const GridKinematics& kinematics,
                                              const std::vector<GridSample>& samples,
                                              double placement_mm,
                                              const std::vector<GridSample>* at) {
  if (!(placement_mm > 0) || !std::isfinite(placement_mm)) {
    throw std::invalid_argument("PredictTipUncertainty: placement_mm must be positive, got " +
                                std::to_string(placement_mm));
  }
  if (samples.empty()) throw std::invalid_argument("PredictTipUncertainty: no samples");
  std::map<int, Eigen::Isometry3d> poses = kinematics.grid_poses;
  poses[1] = Eigen::Isometry3d::Identity();
  for (const GridSample& s : samples) {
    if (!poses.count(s.grid)) {
      throw std::invalid_argument("PredictTipUncertainty: grid " + std::to_string(s.grid) +
                                  " of a sample has no pose");
    }
  }
  std::vector<std::string> names;
  const Eigen::MatrixXd J =
      AggregateJacobian(kinematics.table, kinematics.estimated, poses, samples, &names);
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  if (J.rows() < J.cols()) return {kInfinity, kInfinity};
  // Inverted in the unit-column-norm scaling (as the condition number is), then unscaled.
  Eigen::VectorXd norms = J.colwise().norm().transpose();
  if ((norms.array() <= 0).any()) return {kInfinity, kInfinity};
  const Eigen::MatrixXd scaled = J * norms.cwiseInverse().asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(scaled.transpose() * scaled);
  const Eigen::VectorXd values = eigen.eigenvalues();
  if (!(values.minCoeff() > 1e-12 * values.maxCoeff())) return {kInfinity, kInfinity};
  const Eigen::MatrixXd inverse_scaled =
      eigen.eigenvectors() * values.cwiseInverse().asDiagonal() * eigen.eigenvectors().transpose();
  std::vector<int> table_columns;
  for (int i = 0; i < kDhhParameterCount; ++i) {
    if (kinematics.estimated[i]) table_columns.push_back(i);
  }
  const auto m = static_cast<Eigen::Index>(table_columns.size());
  const Eigen::VectorXd inverse_norms = norms.head(m).cwiseInverse();
  const Eigen::MatrixXd C = placement_mm * placement_mm * inverse_norms.asDiagonal() *
                            inverse_scaled.topLeftCorner(m, m) * inverse_norms.asDiagonal();
  PredictedTipUncertainty out;
  double sum_trace = 0.0;
  TipJacobian full;
  Eigen::Matrix<double, 3, Eigen::Dynamic> J_tip(3, m);
  const std::vector<GridSample>& poses_at = at ? *at : samples;
  if (poses_at.empty()) throw std::invalid_argument("PredictTipUncertainty: no poses");
  for (const GridSample& s : poses_at) {
    TipPositionAndJacobian(kinematics.table, s.psi_rad, &full);
    for (Eigen::Index c = 0; c < m; ++c) J_tip.col(c) = full.col(table_columns[c]);
    const Eigen::Matrix3d C_tip = J_tip * C * J_tip.transpose();
    sum_trace += C_tip.trace();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> axes(C_tip, Eigen::EigenvaluesOnly);
    out.worst_axis_mm =
        std::max(out.worst_axis_mm, std::sqrt(std::max(0.0, axes.eigenvalues().maxCoeff())));
  }
  out.tip_std_dev_mm = std::sqrt(sum_trace / static_cast<double>(poses_at.size()));
  return out;
}

}  // namespace colocate::calib
