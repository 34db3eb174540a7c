#pragma once

#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

#include "calib/geometry/error_metrics.hpp"
#include "calib/geometry/rotation.hpp"
#include "calib/phantom/grid_sample.hpp"
#include "calib/phantom/observability.hpp"
#include "calib/phantom/phantom_model.hpp"
#include "calib/solver/robust_loss.hpp"

namespace colocate::calib {

// What to do when the data cannot identify an estimated parameter or combination.
enum class UnidentifiablePolicy {
  kFix,     // keep the dominant parameter of each null direction at its model value, warn by name
  kRefuse,  // throw std::invalid_argument naming the combination
};

// Options for CalibratePhantom. Defaults are the ones the command line uses.
struct PhantomCalibrationOptions {
  CalibrationMode mode = CalibrationMode::kFull;
  // Robust loss on each sample's 3D residual (ParseRobustLoss: "huber:1.0"). Default none.
  RobustLoss loss;
  // With a robust loss, samples whose final residual distance exceeds
  // outlier_factor * loss.scale_mm are listed as outliers. Default 3.
  double outlier_factor = 3.0;
  UnidentifiablePolicy on_unidentifiable = UnidentifiablePolicy::kFix;
  ObservabilityOptions observability;
  // The paper's rule of thumb: a condition number well over 100 means an unreliable fit. A
  // warning is issued above this. Default 100.
  double condition_warning = 100.0;
  // Refuse data whose stylus (frame 6) orientations all lie within this angle of each other:
  // the probe offset is then indistinguishable from a base translation. Default 10 deg.
  double min_orientation_spread_rad = DegToRad(10.0);
  // Each grid other than grid 1 needs at least this many points: three fix its own pose, the
  // rest inform the table. Default 4.
  int min_points_per_extra_grid = 4;
  // Levenberg-Marquardt iteration limit. Default 100.
  int max_iterations = 100;
  // Per-parameter standard deviations by ceres::Covariance (DENSE_SVD). Default true.
  bool compute_covariance = true;
  // Use automatic differentiation instead of the analytic Jacobian (the benchmark baseline).
  bool automatic_differentiation = false;
  // The whole calibration's wall-clock budget with its validation (s): CalibrateAndValidate
  // checks it between its fits (each k-fold fold, the final fit) and throws
  // SolveDeadlineExceeded naming where it was. Each Ceres solve has its own
  // kSolveDeadlineSeconds. Default 600 (a 60-sample grid pair solves in well under a second).
  double max_solve_seconds = 600.0;

  // False with *error naming the field: a budget that is not > 0, a loss scale that is not
  // positive, a non-positive outlier factor or condition threshold, a negative spread, fewer than 3
  // points per extra grid, fewer than 1 iteration, observability ratios outside (0, 1).
  bool IsValid(std::string* error) const;
};

// One sample's residual after the fit: measured grid point minus predicted tip, grid-1 frame.
struct SampleResidual {
  int index = 0;  // position in the input vector
  int grid = 1;
  Eigen::Vector3d residual_mm = Eigen::Vector3d::Zero();
  double distance_mm = 0.0;
  bool outlier = false;
};

// Everything a calibration produced. Angles in rad, lengths in mm.
struct PhantomCalibrationSummary {
  CalibrationMode mode = CalibrationMode::kFull;
  DhhParameters nominal_table{};
  DhhParameters table{};                             // the estimate
  ParameterMask estimated{};                         // entries actually estimated (after fixing)
  std::array<double, kDhhParameterCount> std_dev{};  // 0 for entries not estimated
  bool covariance_available = false;
  // The covariance of the estimated entries (mm^2, mm rad, rad^2), scaled by
  // residual_sigma_mm^2 (the a-posteriori noise, which includes model error where there is
  // some); rows and columns in the order of covariance_indices (table indices, ascending).
  // Marginal over the grid poses. Empty when covariance_available is false.
  std::vector<int> covariance_indices;
  Eigen::MatrixXd covariance;
  // X_grid1_grid for every grid in the data; grid 1 is the identity.
  std::map<int, Eigen::Isometry3d> grid_poses;
  std::map<int, Eigen::Isometry3d> nominal_grid_poses;  // rigid fits to nominal predictions

  ErrorMetrics nominal;     // nominal table, nominal grid poses, on the fitted samples
  ErrorMetrics calibrated;  // estimate, on the fitted samples
  std::vector<SampleResidual> residuals;
  std::vector<int> outliers;       // indices of samples flagged as outliers
  double residual_sigma_mm = 0.0;  // sqrt(sum|r|^2 / (3 n - parameters)) per coordinate, inliers

  ObservabilityReport observability;              // at the solution, over the estimated parameters
  std::vector<std::string> fixed_unidentifiable;  // parameters fixed by the policy
  std::vector<std::string> warnings;

  int iterations = 0;
  bool converged = false;
  std::string termination;  // Ceres' message
  double solve_time_s = 0.0;

  // Multi-line human-readable report (metrics, condition number, warnings).
  std::string FullReport() const;
};

// The aggregate Jacobian of equation (1) over the `estimated` table entries and the pose of every
// grid other than grid 1 in `samples` (6 columns each: a rotation about the grid's centroid,
// then a translation), at `table` and `grid_poses` (which must hold every such grid); 3 rows
// per sample. `names` receives the column names (DhhParameterName, "grid2.rx", ...). What the
// calibration analyses with AnalyzeObservability, and what live guidance evaluates.
Eigen::MatrixXd AggregateJacobian(const DhhParameters& table, const ParameterMask& estimated,
                                  const std::map<int, Eigen::Isometry3d>& grid_poses,
                                  const std::vector<GridSample>& samples,
                                  std::vector<std::string>* names);

// Calibrates the PHANToM table from grid samples by nonlinear least squares (equation (1)),
// estimating the entries of `options.mode` and the pose of every grid other than grid 1.
//
// Throws std::invalid_argument, naming the sample index and field, for non-finite values, a
// grid id below 1, no grid-1 sample, a grid with too few or collinear points, nearly equal probe
// orientations, fewer residuals than unknowns, and (with kRefuse) unidentifiable parameters.
PhantomCalibrationSummary CalibratePhantom(const PhantomModel& model,
                                           const std::vector<GridSample>& samples,
                                           const PhantomCalibrationOptions& options = {});

// The covariance (mm^2, grid-1 frame) of the tip the estimate predicts for joint angles `psi`
// (table convention): J C J^T with J the tip's Jacobian over the estimated entries. Throws
// std::invalid_argument when the summary has no covariance.
Eigen::Matrix3d TipCovariance(const PhantomCalibrationSummary& summary, const JointAngles& psi);

// Distances between each sample's grid point (mapped into the grid-1 frame by grid_poses) and
// the tip predicted by `table`. Throws std::invalid_argument for a grid without a pose.
std::vector<double> PredictionDistances(const DhhParameters& table,
                                        const std::map<int, Eigen::Isometry3d>& grid_poses,
                                        const std::vector<GridSample>& samples);

// Checks samples for non-finite values and grid ids, then RefuseLikelyUnitMistakes; throws
// naming the sample and field.
void ValidateGridSamples(const std::vector<GridSample>& samples);

// A calibration grid spans at least this much (mm) along some axis; less is a unit mistake.
inline constexpr double kMinGridExtentMm = 5.0;

// Refuses, naming the likely mistake rather than fitting it: joint readings beyond a full turn
// ("joint readings look like degrees: ...") and grid points spanning less than
// kMinGridExtentMm ("grid points look like metres: ..."). Throws std::invalid_argument.
void RefuseLikelyUnitMistakes(const std::vector<GridSample>& samples);

// The joint part of that check for one set of readings (`what` names it in the message, e.g.
// "sample 4"): a reading beyond a full turn is refused as degrees.
void RefuseJointReadingsInDegrees(const JointAngles& psi_rad, const std::string& what);

}  // namespace colocate::calib
