// The PHANToM kinematic calibration as a server solve (paper 4.2 and 6), as
// `colocate phantom calibrate --validate every-third` and the demo run it.
#include <algorithm>

#include "calib/phantom/validation.hpp"
#include "idl/estimates/phantom_estimates.hpp"
#include "server/solve/solve_support.hpp"
#include "storage/names.hpp"

namespace colocate::server::solve_detail {
namespace {

// The model to start from: the job's MODEL.json, else the estimate of the workbench's active
// PHANToM result for the sessions' device (stored in MODEL.json form).
calib::PhantomModel StartingModel(const ResolvedJob& job, std::string* source) {
  if (!job.job->model_json.empty()) {
    estimates::Json json;
    try {
      json = estimates::Json::parse(job.job->model_json);
    } catch (const estimates::Json::exception& e) {  // syntax errors and number overflow
      throw SolveFailure(SolveStatus::kInvalidArgument,
                         "model_json: not valid JSON (" + std::string(e.what()) + ")");
    }
    try {
      *source = "model_json";
      return estimates::ParsePhantomModel(json, "model_json");
    } catch (const std::exception& e) {
      throw SolveFailure(SolveStatus::kInvalidArgument, e.what());
    }
  }
  storage::HistoryFilter filter;
  filter.kind = storage::ResultKind::kPhantom;
  filter.status = storage::ResultStatus::kActive;
  filter.device = job.slot.device;
  filter.limit = 10000;
  for (const auto& result : job.reader->History(filter).results) {
    if (result.slot.scope != storage::Scope::kDevice ||
        result.slot.workbench != job.job->workbench) {
      continue;
    }
    *source = "result " + std::to_string(result.id);
    return PhantomModelOf(result);
  }
  throw SolveFailure(SolveStatus::kNotFound, "model_json: a starting model is needed: workbench '" +
                                                 job.job->workbench +
                                                 "' has no active PHANToM result for device '" +
                                                 job.slot.device + "' (give a MODEL.json)");
}

calib::PhantomCalibrationOptions ParseOptions(const ResolvedJob& job, const JobOptions& options,
                                              calib::ValidationScheme* scheme) {
  calib::PhantomCalibrationOptions out;
  try {
    out.mode = calib::CalibrationModeFromString(job.job->mode);
  } catch (const std::invalid_argument&) {
    throw SolveFailure(SolveStatus::kInvalidArgument,
                       "mode: '" + job.job->mode + "' is not offsets or full");
  }
  try {
    out.loss = calib::ParseRobustLoss(options.String("loss", "none"));
  } catch (const std::invalid_argument& e) {
    options.Fail("loss", e.what());
  }
  const std::string validate = options.String("validate", calib::kDefaultPhantomValidation);
  try {
    *scheme = calib::ValidationSchemeFromString(validate);
  } catch (const std::invalid_argument& e) {
    options.Fail("validate", e.what());
  }
  const std::string policy = options.String("on_unidentifiable", "fix");
  if (policy != "fix" && policy != "refuse")
    options.Fail("on_unidentifiable", "expected fix or refuse");
  out.on_unidentifiable =
      policy == "fix" ? calib::UnidentifiablePolicy::kFix : calib::UnidentifiablePolicy::kRefuse;
  out.condition_warning = options.Positive("condition_warning", out.condition_warning);
  out.outlier_factor = options.Positive("outlier_factor", out.outlier_factor);
  out.max_iterations = options.Integer("max_iterations", out.max_iterations, 1);
  out.max_solve_seconds = options.Positive("max_solve_seconds", out.max_solve_seconds);
  return out;
}

// The acceptance options: the noise model's grid_placement_mm, the stage's held-out requirement
// and the gates' limits (calib/phantom/acceptance.hpp for their defaults).
calib::PhantomAcceptanceOptions ParseAcceptance(const ResolvedJob& job, const JobOptions& options,
                                                const calib::NoiseModel& noise) {
  calib::PhantomAcceptanceOptions out;
  out.grid_placement_mm = noise.grid_placement_mm;
  if (!(out.grid_placement_mm > 0.0))
    options.Fail("noise.grid_placement_mm", "must be > 0 for a PHANToM solve");
  out.heldout_rms_mm = job.thresholds->phantom_heldout_rms_mm;
  out.condition_limit = options.Positive("condition_limit", out.condition_limit);
  out.max_tip_std_dev_mm = options.Positive("max_tip_std_dev_mm", out.max_tip_std_dev_mm);
  out.length_tolerance_mm = options.Positive("length_tolerance_mm", out.length_tolerance_mm);
  out.angle_tolerance_rad = calib::DegToRad(
      options.Positive("angle_tolerance_deg", calib::RadToDeg(out.angle_tolerance_rad)));
  return out;
}

}  // namespace

// Options (options_json): validate ("every-third" (default), "kfold:K" or "none"), loss
// ("none", "huber:S", "cauchy:S"), on_unidentifiable ("fix" or "refuse"), condition_warning
// (default 100), outlier_factor (default 3), max_iterations (default 100), max_solve_seconds
// (600: the whole solve's budget with its validation, a failed solve past it), noise (ParseNoise;
// grid_placement_mm is the one a PHANToM solve uses), and the acceptance limits
// condition_limit (default 200), max_tip_std_dev_mm (1.0), length_tolerance_mm (10),
// angle_tolerance_deg (10). Activation: calib::AcceptPhantomCalibration.
SolveOutcome SolvePhantom(const ResolvedJob& job) {
  const JobOptions options(
      job.job->options_json,
      {"validate", "loss", "on_unidentifiable", "condition_warning", "outlier_factor",
       "max_iterations", "max_solve_seconds", "noise", "condition_limit", "max_tip_std_dev_mm",
       "length_tolerance_mm", "angle_tolerance_deg"});
  calib::ValidationScheme scheme;
  const calib::PhantomCalibrationOptions calibration_options = ParseOptions(job, options, &scheme);
  const calib::NoiseModel noise = ParseNoise(job, options);
  calib::PhantomAcceptanceOptions acceptance_options = ParseAcceptance(job, options, noise);
  std::string model_source;
  const calib::PhantomModel model = StartingModel(job, &model_source);

  // Joint readings are stored as the device reports them; the table wants psi3 relative.
  std::vector<calib::GridSample> samples;
  for (const auto& m : MeasurementsOf<storage::PhantomGridSample>(job)) {
    calib::GridSample s;
    if (m.grid > 1000000) {
      throw SolveFailure(SolveStatus::kInvalidArgument,
                         job.where + ": grid " + std::to_string(m.grid) + " is not a grid id");
    }
    s.grid = static_cast<int>(m.grid);
    s.p_grid = ToVector(m.q_mm);
    calib::JointAngles readings;
    std::copy(m.psi_rad.begin(), m.psi_rad.end(), readings.begin());
    s.psi_rad = calib::ToTableJointAngles(readings, model.joint3);
    samples.push_back(s);
  }

  const calib::ValidatedCalibration fit = RunCalibration(job.where, [&] {
    return calib::CalibrateAndValidate(model, samples, calibration_options, scheme);
  });
  const estimates::Json result = estimates::PhantomResultToJson(model, fit, calibration_options);
  const calib::PhantomAcceptance acceptance = RunCalibration(job.where, [&] {
    return calib::AcceptPhantomCalibration(model, samples, fit, acceptance_options);
  });

  storage::ResultRecord record = NewRecord(job);
  record.estimate = ToStorageJson(result.at("model"));
  record.uncertainty =
      ToStorageJson(estimates::PhantomUncertaintyToJson(result.at("std_dev"), fit.fit));
  record.metrics = ToStorageJson(
      estimates::Json{{"fit", result.at("metrics")},
                      {"validation", result.at("validation")},
                      {"mode", calib::ToString(fit.fit.mode)},
                      {"observability", result.at("observability")},
                      {"fixed_unidentifiable", result.at("fixed_unidentifiable")},
                      {"warnings", fit.fit.warnings},
                      {"starting_model", model_source},
                      {"acceptance", estimates::PhantomAcceptanceToJson(acceptance)},
                      {"chi2_per_dof", acceptance.residual_test.chi2_per_dof},
                      {"chi2_critical_per_dof", acceptance.residual_test.critical_per_dof}});
  record.solver_options = ToStorageJson(estimates::Json{
      {"mode", calib::ToString(calibration_options.mode)},
      {"validate", calib::ToString(scheme)},
      {"loss", calibration_options.loss.ToString()},
      {"on_unidentifiable",
       calibration_options.on_unidentifiable == calib::UnidentifiablePolicy::kFix ? "fix"
                                                                                  : "refuse"},
      {"condition_warning", calibration_options.condition_warning},
      {"outlier_factor", calibration_options.outlier_factor},
      {"max_iterations", calibration_options.max_iterations},
      {"starting_model", model_source},
      {"noise", NoiseToJson(noise)},
      {"condition_limit", acceptance_options.condition_limit},
      {"max_tip_std_dev_mm", acceptance_options.max_tip_std_dev_mm},
      {"length_tolerance_mm", acceptance_options.length_tolerance_mm},
      {"angle_tolerance_deg", calib::RadToDeg(acceptance_options.angle_tolerance_rad)}});
  record.sample_count = static_cast<std::int64_t>(samples.size());

  SolveOutcome outcome;
  const bool validated = scheme.kind != calib::ValidationScheme::Kind::kNone;
  record.status =
      acceptance.accepted() ? storage::ResultStatus::kActive : storage::ResultStatus::kCandidate;
  record.status_reason = acceptance.Reasons();
  if (validated) {
    record.rms_mm = fit.validation.calibrated.rms_mm;
    outcome.metrics = {{"heldout_rms_mm", fit.validation.calibrated.rms_mm},
                       {"heldout_mean_mm", fit.validation.calibrated.mean_mm},
                       {"heldout_max_mm", fit.validation.calibrated.max_mm},
                       {"nominal_heldout_rms_mm", fit.validation.nominal.rms_mm}};
  } else {
    record.rms_mm = fit.fit.calibrated.rms_mm;
  }
  outcome.metrics.push_back({"chi2_per_dof", acceptance.residual_test.chi2_per_dof});
  outcome.metrics.push_back({"tip_std_dev_mm", acceptance.tip_std_dev_mm});
  outcome.metrics.push_back({"fit_rms_mm", fit.fit.calibrated.rms_mm});
  outcome.metrics.push_back({"nominal_fit_rms_mm", fit.fit.nominal.rms_mm});
  outcome.metrics.push_back({"residual_sigma_mm", fit.fit.residual_sigma_mm});
  outcome.metrics.push_back({"condition_number", fit.fit.observability.condition_number});
  outcome.metrics.push_back({"sample_count", static_cast<double>(samples.size())});
  outcome.metrics.push_back({"outlier_count", static_cast<double>(fit.fit.outliers.size())});
  outcome.warnings = fit.fit.warnings;
  for (const auto& name : fit.fit.fixed_unidentifiable) {
    const std::string warning = "unidentifiable parameter fixed at its model value: " + name;
    if (std::find(outcome.warnings.begin(), outcome.warnings.end(), warning) ==
        outcome.warnings.end()) {
      outcome.warnings.push_back(warning);
    }
  }
  std::vector<storage::ResultRecord> results;
  results.push_back(std::move(record));
  FinishOutcome(outcome, std::move(results), "phantom");
  return outcome;
}

}  // namespace colocate::server::solve_detail
