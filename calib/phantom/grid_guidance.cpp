#include "calib/phantom/grid_guidance.hpp"

#include <Eigen/LU>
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

}  // namespace colocate::calib
