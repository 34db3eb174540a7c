#pragma once

// Live observability guidance for a PHANToM grid calibration in progress (paper 4.2): how well
// the samples so far identify the table (the condition number of the scaled Jacobian, the
// paper's rule of thumb being 100, and its weakest direction), how uncertain the tip would be
// (the linearised covariance the declared placement noise gives, as the acceptance computes it
// after the solve), and which of the grid points not yet touched would lower the condition number
// most if touched next. Pure functions: no I/O.
#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <vector>

#include "calib/phantom/grid_sample.hpp"
#include "calib/phantom/observability.hpp"
#include "calib/phantom/phantom_model.hpp"

namespace colocate::calib {

// The kinematics a ranking is evaluated with: the nominal table of the model file, or the
// current estimate (CalibratePhantom on the samples so far), with the entries it estimates and
// the poses of the grids it knows (X_grid1_grid; grid 1, the identity, may be left out).
struct GridKinematics {
  DhhParameters table{};
  ParameterMask estimated{};
  std::map<int, Eigen::Isometry3d> grid_poses;
};

// Joint angles (table convention) that put the tip predicted by `table` on p_grid1, found by
// Newton on psi1..psi3 from `start` (psi4..psi6, the wrist, kept as in `start`: the user holds
// the stylus as before). Nothing when Newton does not converge within 1e-6 mm in 50 steps.
std::optional<JointAngles> ReachWithTable(const DhhParameters& table,
                                          const Eigen::Vector3d& p_grid1, const JointAngles& start);

// The ranking of candidate grid points by the condition number the samples would have with one
// more sample at each candidate.
struct GridPointRanking {
  ObservabilityReport now;             // of `samples` alone
  std::vector<double> condition_with;  // per candidate; infinity where it cannot be evaluated
  int best = -1;                       // the candidate with the lowest condition_with, or -1
};

// Ranks `candidates` (grid, p_grid and their psi_rad in the table convention, e.g. from
// ReachWithTable) by the condition number of AggregateJacobian over `samples` plus the candidate,
// at `kinematics`. A candidate of a grid without a pose in kinematics.grid_poses (other than grid
// 1) cannot be evaluated. Throws std::invalid_argument when `samples` hold a grid without a pose
// or give fewer residuals than unknowns.
GridPointRanking RankGridPoints(const GridKinematics& kinematics,
                                const std::vector<GridSample>& samples,
                                const std::vector<GridSample>& candidates);

// The tip's predicted uncertainty with `samples` (joint angles in the table convention), before
// any solve: the covariance of the estimated entries and the grid poses is
// placement_mm^2 (J^T J)^-1, J = AggregateJacobian at `kinematics` (3 rows per sample, each
// coordinate with the declared per-axis placement noise), and, as AcceptPhantomCalibration's
// tip_std_dev_mm does with the solved fit's covariance (TipCovariance), the tip covariance
// C_tip = J_tip C J_tip^T over the estimated entries at each sample's pose.
// tip_std_dev_mm: sqrt of the mean of tr(C_tip) over the samples (3D, mm); worst_axis_mm: the
// largest per-axis standard deviation at any sample. Both infinite when J^T J is singular (a
// relative eigenvalue below 1e-12: a direction the samples leave free) or there are fewer
// residuals than columns.
struct PredictedTipUncertainty {
  double tip_std_dev_mm = 0.0;
  double worst_axis_mm = 0.0;
};
// `at`: the poses the mean is over when not `samples` themselves (the acceptance averages over
// every sample, the estimate being the fit to the training ones).
// Throws std::invalid_argument for a non-positive placement_mm, no samples, or a sample's grid
// without a pose in kinematics.grid_poses (grid 1 needs none).
PredictedTipUncertainty PredictTipUncertainty(const GridKinematics& kinematics,
                                              const std::vector<GridSample>& samples,
                                              double placement_mm,
                                              const std::vector<GridSample>* at = nullptr);

}  // namespace colocate::calib
