#include "calib/phantom/phantom_calibration.hpp"
#include "calib/geometry/rotation.hpp"
#include "calib/solver/option_checks.hpp"
#include "calib/solver/small_problem.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

#include "calib/geometry/rigid_fit.hpp"
#include "calib/phantom/grid_point_cost.hpp"

namespace colocate::calib {
namespace {

std::string SampleName(std::size_t index) { return "sample " + std::to_string(index); }

std::map<int, std::vector<std::size_t>> SamplesByGrid(const std::vector<GridSample>& samples) {
  std::map<int, std::vector<std::size_t>> by_grid;
  for (std::size_t i = 0; i < samples.size(); ++i) by_grid[samples[i].grid].push_back(i);
  return by_grid;
}

// Rigid fit of each further grid's points to the tips the table predicts: X_grid1_grid.
std::map<int, Eigen::Isometry3d> FitGridPoses(const DhhParameters& table,
                                              const std::vector<GridSample>& samples,
                                              const PhantomCalibrationOptions& options) {
  std::map<int, Eigen::Isometry3d> poses;
  for (const auto& [grid, indices] : SamplesByGrid(samples)) {
    if (grid == 1) {
      poses[1] = Eigen::Isometry3d::Identity();
      continue;
    }
    if (static_cast<int>(indices.size()) < options.min_points_per_extra_grid) {
      throw std::invalid_argument("grid " + std::to_string(grid) + " has " +
                                  std::to_string(indices.size()) + " points, at least " +
                                  std::to_string(options.min_points_per_extra_grid) +
                                  " are needed (3 fix its pose)");
    }
    std::vector<Eigen::Vector3d> tips, points;
    for (const std::size_t i : indices) {
      tips.push_back(TipPosition(table, samples[i].psi_rad));
      points.push_back(samples[i].p_grid);
    }
    try {
      poses[grid] = FitRigid(tips, points).X_a_b;
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("grid " + std::to_string(grid) +
                                  ": cannot initialise its pose: " + e.what());
    }
  }
  return poses;
}

void CheckOrientationSpread(const DhhParameters& table, const std::vector<GridSample>& samples,
                            double min_spread_rad) {
  const Eigen::Matrix3d R_first = FramePose(table, samples.front().psi_rad, 6).linear();
  double spread = 0.0;
  for (const auto& s : samples) {
    spread =
        std::max(spread, RotationAngleBetween(R_first, FramePose(table, s.psi_rad, 6).linear()));
  }
  if (spread < min_spread_rad) {
    char buffer[200];
    std::snprintf(buffer, sizeof buffer,
                  "all probe orientations are nearly equal (spread %.2f deg, at least %.2f deg "
                  "needed): the probe offset cannot be told from the base position",
                  RadToDeg(spread), RadToDeg(min_spread_rad));
    throw std::invalid_argument(buffer);
  }
}

}  // namespace

// Aggregate Jacobian over the estimated table entries and the further grids' poses. Grid
// rotations are perturbations about the grid's own centroid (expressed in grid 1), which
// decouples them from the grid translation.
Eigen::MatrixXd AggregateJacobian(const DhhParameters& table, const ParameterMask& estimated,
                                  const std::map<int, Eigen::Isometry3d>& grid_poses,
                                  const std::vector<GridSample>& samples,
                                  std::vector<std::string>* names) {
  std::vector<int> table_columns;
  names->clear();
  for (int i = 0; i < kDhhParameterCount; ++i) {
    if (estimated[i]) {
      table_columns.push_back(i);
      names->push_back(DhhParameterName(i));
    }
  }
  std::map<int, int> grid_column;  // first column of each further grid's 6 pose columns
  std::map<int, Eigen::Vector3d> centroid;
  int columns = static_cast<int>(table_columns.size());
  for (const auto& [grid, indices] : SamplesByGrid(samples)) {
    if (grid == 1) continue;
    grid_column[grid] = columns;
    columns += 6;
    for (const char* axis : {"rx", "ry", "rz", "tx", "ty", "tz"}) {
      names->push_back("grid" + std::to_string(grid) + "." + axis);
    }
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const std::size_t i : indices) c += grid_poses.at(grid) * samples[i].p_grid;
    centroid[grid] = c / static_cast<double>(indices.size());
  }
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3 * static_cast<Eigen::Index>(samples.size()), columns);
  TipJacobian J_tip;
  for (std::size_t s = 0; s < samples.size(); ++s) {
    const Eigen::Index row = 3 * static_cast<Eigen::Index>(s);
    TipPositionAndJacobian(table, samples[s].psi_rad, &J_tip);
    for (std::size_t c = 0; c < table_columns.size(); ++c) {
      J.block<3, 1>(row, static_cast<Eigen::Index>(c)) = -J_tip.col(table_columns[c]);
    }
    const int grid = samples[s].grid;
    if (grid == 1) continue;
    const Eigen::Vector3d p = grid_poses.at(grid) * samples[s].p_grid;
    J.block<3, 3>(row, grid_column[grid]) = -Skew(p - centroid[grid]);
    J.block<3, 3>(row, grid_column[grid] + 3) = Eigen::Matrix3d::Identity();
  }
  return J;
}

namespace {

int TableIndexByName(const std::string& name) {
  for (int i = 0; i < kDhhParameterCount; ++i) {
    if (DhhParameterName(i) == name) return i;
  }
  return -1;
}

// Applies the unidentifiable-parameter policy until the scaled Jacobian has no null direction.
void ResolveUnidentifiable(const DhhParameters& table,
                           const std::map<int, Eigen::Isometry3d>& grid_poses,
                           const std::vector<GridSample>& samples,
                           const PhantomCalibrationOptions& options, ParameterMask* estimated,
                           PhantomCalibrationSummary* summary) {
  for (int round = 0; round < kDhhParameterCount; ++round) {
    std::vector<std::string> names;
    const Eigen::MatrixXd J = AggregateJacobian(table, *estimated, grid_poses, samples, &names);
    if (J.rows() < J.cols()) {
      throw std::invalid_argument(std::to_string(samples.size()) + " samples give " +
                                  std::to_string(J.rows()) + " residuals for " +
                                  std::to_string(J.cols()) + " unknowns");
    }
    const ObservabilityReport report = AnalyzeObservability(J, names, options.observability);
    if (report.unidentifiable.empty()) return;
    const UnidentifiableCombination& worst = report.unidentifiable.back();
    if (options.on_unidentifiable == UnidentifiablePolicy::kRefuse) {
      throw std::invalid_argument("the data cannot identify " + worst.ToString() +
                                  "; remove one of these from the estimated entries");
    }
    // Fix the table entry with the largest component; a grid-pose column cannot be fixed.
    int to_fix = -1;
    for (const auto& name : worst.names) {
      to_fix = TableIndexByName(name);
      if (to_fix >= 0) break;
    }
    if (to_fix < 0) {
      throw std::invalid_argument("the data cannot identify the pose of a grid: " +
                                  worst.ToString());
    }
    (*estimated)[to_fix] = false;
    summary->fixed_unidentifiable.push_back(DhhParameterName(to_fix));
    summary->warnings.push_back("unidentifiable: " + worst.ToString() + "; fixed " +
                                DhhParameterName(to_fix) + " at its model value");
  }
}

}  // namespace

void ValidateGridSamples(const std::vector<GridSample>& samples) {
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const GridSample& s = samples[i];
    if (s.grid < 1) {
      throw std::invalid_argument(SampleName(i) + ": grid " + std::to_string(s.grid) +
                                  " is invalid (grids are numbered from 1)");
    }
    static const char* kAxis[] = {"qx_mm", "qy_mm", "qz_mm"};
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(s.p_grid(k))) {
        throw std::invalid_argument(SampleName(i) + ": " + kAxis[k] + " is not finite");
      }
    }
    for (int j = 0; j < kJointCount; ++j) {
      if (!std::isfinite(s.psi_rad[j])) {
        throw std::invalid_argument(SampleName(i) + ": psi" + std::to_string(j + 1) +
                                    "_rad is not finite");
      }
    }
  }
  RefuseLikelyUnitMistakes(samples);
}

void RefuseJointReadingsInDegrees(const JointAngles& psi_rad, const std::string& what) {
  // No PHANToM joint turns a full turn from its reference: a reading beyond 2 pi rad is a
  // reading in degrees (or an encoder count), and fitting it would "calibrate" a wrong arm.
  for (int j = 0; j < kJointCount; ++j) {
    if (std::abs(psi_rad[j]) > 2.0 * kPi) {
      char text[256];
      std::snprintf(text, sizeof text,
                    "joint readings look like degrees: %s psi%d_rad = %.6g is beyond a full turn "
                    "(2 pi); give radians (psi*_rad)",
                    what.c_str(), j + 1, psi_rad[j]);
      throw std::invalid_argument(text);
    }
  }
}

void RefuseLikelyUnitMistakes(const std::vector<GridSample>& samples) {
  for (std::size_t i = 0; i < samples.size(); ++i) {
    RefuseJointReadingsInDegrees(samples[i].psi_rad, SampleName(i));
  }
  // A calibration grid spans hundreds of millimetres: points within a few millimetres of each
  // other are a grid given in metres.
  Eigen::Vector3d low = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d high = -low;
  for (const GridSample& s : samples) {
    low = low.cwiseMin(s.p_grid);
    high = high.cwiseMax(s.p_grid);
  }
  const double extent_mm = samples.empty() ? 0.0 : (high - low).maxCoeff();
  if (extent_mm > 0.0 && extent_mm < kMinGridExtentMm) {
    char text[256];
    std::snprintf(text, sizeof text,
                  "grid points look like metres: they span %.6g in all, a grid spans hundreds of "
                  "millimetres; give millimetres (q*_mm)",
                  extent_mm);
    throw std::invalid_argument(text);
  }
}

std::vector<double> PredictionDistances(const DhhParameters& table,
                                        const std::map<int, Eigen::Isometry3d>& grid_poses,
                                        const std::vector<GridSample>& samples) {
  std::vector<double> distances;
  distances.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto pose = grid_poses.find(samples[i].grid);
    if (pose == grid_poses.end()) {
      throw std::invalid_argument(SampleName(i) + ": grid " + std::to_string(samples[i].grid) +
                                  " has no estimated pose");
    }
    distances.push_back(
        (pose->second * samples[i].p_grid - TipPosition(table, samples[i].psi_rad)).norm());
  }
  return distances;
}

bool PhantomCalibrationOptions::IsValid(std::string* error) const {
  namespace c = option_checks;
  std::string why;
  return (!loss.robust() || c::Positive(loss.scale_mm, "loss.scale_mm", error)) &&
         c::Positive(outlier_factor, "outlier_factor", error) &&
         c::Positive(condition_warning, "condition_warning", error) &&
         c::NonNegative(min_orientation_spread_rad, "min_orientation_spread_rad", error) &&
         c::AtLeast(min_points_per_extra_grid, 3, "min_points_per_extra_grid", error) &&
         c::AtLeast(max_iterations, 1, "max_iterations", error) &&
         c::Positive(max_solve_seconds, "max_solve_seconds", error) &&
         (observability.IsValid(&why) || c::Fail("observability", why, error));
}

PhantomCalibrationSummary CalibratePhantom(const PhantomModel& model,
                                           const std::vector<GridSample>& samples,
                                           const PhantomCalibrationOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("PHANToM calibration: " + why);
  if (samples.empty()) throw std::invalid_argument("no samples");
  ValidateGridSamples(samples);
  const auto by_grid = SamplesByGrid(samples);
  if (by_grid.count(1) == 0) {
    throw std::invalid_argument("no sample on grid 1, which defines the reference frame");
  }
  for (const double v : model.table) {
    if (!std::isfinite(v)) throw std::invalid_argument("model table has a non-finite entry");
  }
  CheckOrientationSpread(model.table, samples, options.min_orientation_spread_rad);

  PhantomCalibrationSummary summary;
  summary.mode = options.mode;
  summary.nominal_table = model.table;
  summary.nominal_grid_poses = FitGridPoses(model.table, samples, options);
  summary.nominal =
      ComputeErrorMetrics(PredictionDistances(model.table, summary.nominal_grid_poses, samples));

  ParameterMask estimated = EstimatedMask(model, options.mode);
  ResolveUnidentifiable(model.table, summary.nominal_grid_poses, samples, options, &estimated,
                        &summary);
  summary.estimated = estimated;

  // Parameter blocks: the free table entries, and per further grid a quaternion (x, y, z, w)
  // and a translation.
  if (MaskedParameterNames(estimated).empty()) {
    throw std::invalid_argument("no table entry is estimated in mode " + ToString(options.mode));
  }
  const TableLayout layout(model.table, estimated);
  std::vector<double> free_values = layout.FreeValues(model.table);
  std::map<int, std::array<double, 4>> rotations;
  std::map<int, std::array<double, 3>> translations;
  for (const auto& [grid, X] : summary.nominal_grid_poses) {
    if (grid == 1) continue;
    const Eigen::Quaterniond q(X.linear());
    rotations[grid] = {q.x(), q.y(), q.z(), q.w()};
    translations[grid] = {X.translation().x(), X.translation().y(), X.translation().z()};
  }

  TableTrigCache trig_cache(layout, free_values.data());  // outlives the problem that calls it
  ceres::Problem::Options problem_options;
  if (!options.automatic_differentiation) problem_options.evaluation_callback = &trig_cache;
  ceres::Problem problem(problem_options);
  for (const auto& s : samples) {
    const bool has_pose = s.grid != 1;
    ceres::CostFunction* cost =
        MakeGridPointCost(s, has_pose, layout, options.automatic_differentiation, &trig_cache);
    if (has_pose) {
      problem.AddResidualBlock(cost, MakeCeresLoss(options.loss).release(), free_values.data(),
                               rotations[s.grid].data(), translations[s.grid].data());
    } else {
      problem.AddResidualBlock(cost, MakeCeresLoss(options.loss).release(), free_values.data());
    }
  }
  for (auto& [grid, q] : rotations) {
    problem.SetManifold(q.data(), new ceres::EigenQuaternionManifold);
  }

  ceres::Solver::Options solver_options;
  solver_options.minimizer_type = ceres::TRUST_REGION;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver_options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  solver_options.max_solver_time_in_seconds = kSolveDeadlineSeconds;
  solver_options.function_tolerance = 1e-10;
  solver_options.parameter_tolerance = 1e-10;
  ceres::Solver::Summary solver_summary;
  const auto start = std::chrono::steady_clock::now();
  ceres::Solve(solver_options, &problem, &solver_summary);
  summary.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary.iterations = static_cast<int>(solver_summary.iterations.size());
  summary.converged = solver_summary.termination_type == ceres::CONVERGENCE;
  summary.termination = solver_summary.message;
  if (!summary.converged) {
    // A solver that stops early gives no result (issue 12): the parameters are wherever the
    // iterations left them.
    throw std::invalid_argument(
        "PHANToM calibration: the solver stopped without converging after " +
        std::to_string(summary.iterations - 1) + " iterations (" + solver_summary.message +
        "); raise max_iterations or check the "
        "samples");
  }

  const DhhParameters table = layout.Assemble(free_values.data());
  summary.table = table;
  summary.grid_poses[1] = Eigen::Isometry3d::Identity();
  for (const auto& [grid, q] : rotations) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
    X.translation() =
        Eigen::Vector3d(translations[grid][0], translations[grid][1], translations[grid][2]);
    summary.grid_poses[grid] = X;
  }

  // Residuals, metrics and outliers at the solution.
  std::vector<double> distances;
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    SampleResidual r;
    r.index = static_cast<int>(i);
    r.grid = samples[i].grid;
    r.residual_mm =
        summary.grid_poses.at(r.grid) * samples[i].p_grid - TipPosition(table, samples[i].psi_rad);
    r.distance_mm = r.residual_mm.norm();
    r.outlier =
        options.loss.robust() && r.distance_mm > options.outlier_factor * options.loss.scale_mm;
    if (r.outlier) summary.outliers.push_back(r.index);
    // The a-posteriori noise is the inliers': an outlier the loss set aside would otherwise
    // inflate every standard deviation (a 30 mm slip tripled the tip's).
    if (!r.outlier) sum_sq += r.residual_mm.squaredNorm();
    distances.push_back(r.distance_mm);
    summary.residuals.push_back(r);
  }
  summary.calibrated = ComputeErrorMetrics(distances);

  std::vector<std::string> names;
  const Eigen::MatrixXd J =
      AggregateJacobian(table, estimated, summary.grid_poses, samples, &names);
  summary.observability = AnalyzeObservability(J, names, options.observability);
  const int dof =
      static_cast<int>(J.rows() - J.cols()) - 3 * static_cast<int>(summary.outliers.size());
  summary.residual_sigma_mm = dof > 0 ? std::sqrt(sum_sq / dof) : 0.0;
  if (summary.observability.condition_number > options.condition_warning) {
    char buffer[400];
    std::snprintf(buffer, sizeof buffer,
                  "condition number %.0f is above %.0f: the estimate is not reliable (weakest "
                  "direction: %s); %s",
                  summary.observability.condition_number, options.condition_warning,
                  summary.observability.weakest.ToString().c_str(),
                  by_grid.size() == 1 ? "add samples on a second grid at an angle to the first"
                                      : "add samples or vary the probe orientations more");
    summary.warnings.push_back(buffer);
  }

  if (options.compute_covariance && dof > 0) {
    ceres::Covariance::Options covariance_options;
    covariance_options.algorithm_type = ceres::DENSE_SVD;
    covariance_options.null_space_rank = -1;
    ceres::Covariance covariance(covariance_options);
    const double* block = free_values.data();
    const std::vector<std::pair<const double*, const double*>> blocks = {{block, block}};
    if (covariance.Compute(blocks, &problem)) {
      const int m = layout.free_count();
      Eigen::MatrixXd C(m, m);
      covariance.GetCovarianceBlock(block, block, C.data());  // symmetric: layout irrelevant
      const double sigma_sq = summary.residual_sigma_mm * summary.residual_sigma_mm;
      for (int c = 0; c < m; ++c) {
        summary.std_dev[layout.free_indices()[c]] = std::sqrt(std::max(0.0, C(c, c)) * sigma_sq);
      }
      summary.covariance_indices = layout.free_indices();
      summary.covariance = C * sigma_sq;
      summary.covariance_available = true;
    } else {
      summary.warnings.push_back("covariance could not be computed");
    }
  }
  return summary;
}

Eigen::Matrix3d TipCovariance(const PhantomCalibrationSummary& summary, const JointAngles& psi) {
  const auto m = static_cast<Eigen::Index>(summary.covariance_indices.size());
  if (!summary.covariance_available || summary.covariance.rows() != m ||
      summary.covariance.cols() != m) {
    throw std::invalid_argument("TipCovariance: the calibration has no covariance");
  }
  TipJacobian full;
  TipPositionAndJacobian(summary.table, psi, &full);
  Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, m);
  for (Eigen::Index c = 0; c < m; ++c) J.col(c) = full.col(summary.covariance_indices[c]);
  return J * summary.covariance * J.transpose();
}

std::string PhantomCalibrationSummary::FullReport() const {
  std::ostringstream out;
  char buffer[256];
  out << "PHANToM calibration (" << ToString(mode) << ")\n";
  out << "  nominal:    " << nominal.ToString() << "\n";
  out << "  calibrated: " << calibrated.ToString() << "\n";
  std::snprintf(buffer, sizeof buffer,
                "  estimated %zu table entries, condition number %.1f (%s scaling)\n",
                MaskedParameterNames(estimated).size(), observability.condition_number,
                ObservabilityReport::kScaling);
  out << buffer;
  std::snprintf(buffer, sizeof buffer, "  solver: %d iterations, %s, %.2f ms\n", iterations,
                converged ? "converged" : "NOT converged", solve_time_s * 1e3);
  out << buffer;
  if (!outliers.empty()) {
    out << "  outliers (sample index):";
    for (const int i : outliers) out << " " << i;
    out << "\n";
  }
  for (const auto& w : warnings) out << "  warning: " << w << "\n";
  return out.str();
}

}  // namespace colocate::calib
