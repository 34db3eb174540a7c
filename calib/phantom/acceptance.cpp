#include "calib/phantom/acceptance.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "calib/solver/option_checks.hpp"

namespace colocate::calib {
namespace {

// The largest per-axis standard deviation of a 3 x 3 covariance: sqrt of its largest eigenvalue.
double WorstAxisStdDev(const Eigen::Matrix3d& covariance) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, solver.eigenvalues().maxCoeff()));
}

// The entries a machined arm fixes: lengths and twists of rows 1-7. Not the base row (measured by
// hand), d1 (it slides along joint 1's axis with the base: the two are nearly one direction
// of the data), nor the gammas (encoder offsets set by a manual reset, and the probe's mounting
// angle about the stylus).
bool IsCheckedForPlausibility(int index) {
  if (index < DhhIndex(1, DhhEntry::kD) || index == DhhIndex(1, DhhEntry::kD)) return false;
  return index % kDhhEntriesPerRow != static_cast<int>(DhhEntry::kGamma);
}

void CheckPlausibility(const PhantomModel& model, const PhantomCalibrationSummary& fit,
                       const PhantomAcceptanceOptions& options,
                       std::vector<AcceptanceCheck>* checks) {
  for (int index = 0; index < kDhhParameterCount; ++index) {
    if (!fit.estimated[index] || !IsCheckedForPlausibility(index)) continue;
    const bool angle = DhhEntryIsAngle(index);
    const double change = std::abs(fit.table[index] - model.table[index]);
    const double limit = angle ? options.angle_tolerance_rad : options.length_tolerance_mm;
    if (change <= limit) continue;
    const std::string name = DhhParameterName(index);
    AcceptanceCheck check;
    check.name = name + (angle ? "_change_rad" : "_change_mm");
    check.value = change;
    check.limit = limit;
    check.reason = name + " moved " + FormatAcceptanceFigure(angle ? RadToDeg(change) : change) +
                   (angle ? " deg" : " mm") + " from the starting model (allowed " +
                   FormatAcceptanceFigure(angle ? RadToDeg(limit) : limit) +
                   (angle ? " deg" : " mm") +
                   "): not a machining tolerance; check the model file's rows, the joint-3 "
                   "convention and the grid ids";
    checks->push_back(check);
  }
}

}  // namespace

bool PhantomAcceptanceOptions::IsValid(std::string* error) const {
  using namespace option_checks;
  if (!Positive(grid_placement_mm, "grid_placement_mm", error) ||
      !Positive(heldout_rms_mm, "heldout_rms_mm", error) ||
      !Positive(max_tip_std_dev_mm, "max_tip_std_dev_mm", error) ||
      !Positive(condition_limit, "condition_limit", error) ||
      !Positive(length_tolerance_mm, "length_tolerance_mm", error) ||
      !Positive(angle_tolerance_rad, "angle_tolerance_rad", error)) {
    return false;
  }
  std::string why;
  if (!residual_test.IsValid(&why)) return Fail("residual_test", why, error);
  return true;
}

PhantomAcceptance AcceptPhantomCalibration(const PhantomModel& model,
                                           const std::vector<GridSample>& samples,
                                           const ValidatedCalibration& calibration,
                                           const PhantomAcceptanceOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("phantom acceptance: " + why);
  const PhantomCalibrationSummary& fit = calibration.fit;
  const ValidationReport& validation = calibration.validation;
  if (validation.held_out.size() != validation.distances_mm.size()) {
    throw std::invalid_argument(
        "phantom acceptance: " + std::to_string(validation.held_out.size()) +
        " held-out samples for " + std::to_string(validation.distances_mm.size()) + " distances");
  }
  PhantomAcceptance out;

  // The tip's predicted uncertainty over the poses the user sampled: what the workspace asks of
  // the estimate.
  // Without a covariance (Ceres could not compute one) nothing bounds the tip: a candidate.
  const auto tip_covariance = [&](const JointAngles& psi) -> Eigen::Matrix3d {
    return fit.covariance_available ? TipCovariance(fit, psi) : Eigen::Matrix3d::Zero();
  };
  double sum_trace = 0.0;
  for (const GridSample& sample : samples) {
    const Eigen::Matrix3d covariance = tip_covariance(sample.psi_rad);
    out.tip_std_dev_max_mm = std::max(out.tip_std_dev_max_mm, WorstAxisStdDev(covariance));
    sum_trace += covariance.trace();
  }
  out.tip_std_dev_mm = samples.empty() ? 0.0 : std::sqrt(sum_trace / samples.size());

  // Residuals against the noise: held out where there is a hold-out (the estimate did not see
  // them, so its own uncertainty adds to the placement noise), else the fit's.
  const double s2 = options.grid_placement_mm * options.grid_placement_mm;

  out.heldout = validation.scheme.kind != ValidationScheme::Kind::kNone;
  if (out.heldout) {
    // k-fold: each fold's fit saw (K-1)/K of the samples; its covariance is the full fit's
    // scaled by K/(K-1).
    const double scale = validation.scheme.kind == ValidationScheme::Kind::kKFold
                             ? validation.scheme.folds / (validation.scheme.folds - 1.0)
                             : 1.0;
    // Every held-out residual counts: no loss saw them, so none was set aside, and a probe that
    // slipped on a held-out point is exactly what this test is for.
    double chi2 = 0.0;
    int tested = 0;
    for (std::size_t k = 0; k < validation.held_out.size(); ++k) {
      const int index = validation.held_out[k];
      if (index < 0 || index >= static_cast<int>(samples.size())) {
        throw std::invalid_argument("phantom acceptance: held-out sample " + std::to_string(index) +
                                    " is not among the " + std::to_string(samples.size()) +
                                    " samples");
      }
      const double d = validation.distances_mm[k];
      const double tip_variance = scale * tip_covariance(samples[index].psi_rad).trace() / 3.0;
      chi2 += d * d / (s2 + tip_variance);
      ++tested;
    }
    if (tested < 1) throw std::invalid_argument("phantom acceptance: no held-out residual to test");
    out.residual_test = TestResiduals(chi2, 3 * tested, options.residual_test);
  } else {
    double sum_sq = 0.0;
    int tested = 0;
    for (const SampleResidual& r : fit.residuals) {
      if (r.outlier) {  // set aside by the robust loss on purpose
        ++out.outliers;
        continue;
      }
      sum_sq += r.residual_mm.squaredNorm();
      ++tested;
    }
    const int dof = 3 * tested - static_cast<int>(fit.observability.column_names.size());
    if (dof < 1)
      throw std::invalid_argument("phantom acceptance: the fit has no degrees of freedom");
    out.residual_test = TestResiduals(sum_sq / s2, dof, options.residual_test);
  }
  if (out.heldout) {
    out.checks.push_back(
        CheckAtMost("heldout_rms_mm", validation.calibrated.rms_mm, options.heldout_rms_mm,
                    "the calibrated arm misses held-out grid points by more than the "
                    "stage's requirement"));
  } else {
    out.checks.push_back({"validated", 0.0, 1.0, false,
                          "not validated (validate none): nothing was held out to judge the "
                          "estimate by"});
  }
  const std::string figure = out.heldout ? "heldout_chi2_per_dof" : "fit_chi2_per_dof";
  const std::string noise =
      "grid_placement_mm " + FormatAcceptanceFigure(options.grid_placement_mm);
  out.checks.push_back(
      CheckAtMost(figure, out.residual_test.chi2_per_dof, out.residual_test.critical_per_dof,
                  "the residuals are larger than the placement noise (" + noise +
                      ") and the estimate's uncertainty explain: a probe that slipped, "
                      "a sample on the wrong grid, or a noise model set too low"));
  AcceptanceCheck below{figure + "_min", out.residual_test.chi2_per_dof,
                        options.residual_test.far_below_ratio, !out.residual_test.far_below, ""};
  if (!below.passed) {
    below.reason = figure + " " + FormatAcceptanceFigure(below.value) + " < " +
                   FormatAcceptanceFigure(below.limit) +
                   ": the residuals are far smaller than the placement noise (" + noise +
                   ") predicts: a noise model set too high, or grid points in other units";
  }
  out.checks.push_back(below);

  if (!fit.covariance_available) {
    out.checks.push_back({"covariance", 0.0, 1.0, false,
                          "covariance: the fit gave none (compute_covariance off, or Ceres could "
                          "not compute it): the tip's uncertainty is unknown"});
  }
  out.checks.push_back(CheckAtMost("tip_std_dev_mm", out.tip_std_dev_mm, options.max_tip_std_dev_mm,
                                   "the data leave the tip uncertain somewhere in the sampled "
                                   "workspace; add samples there or on a second grid"));
  const ObservabilityReport& observability = fit.observability;
  out.checks.push_back(CheckAtMost(
      "condition_number", observability.condition_number, options.condition_limit,
      "the samples do not determine the table (weakest direction: " +
          observability.weakest.ToString() + "); " +
          (fit.grid_poses.size() <= 1 ? "add samples on a second grid at an angle to the first"
                                      : "add samples or vary the probe orientations more")));
  CheckPlausibility(model, fit, options, &out.checks);
  return out;
}

}  // namespace colocate::calib
