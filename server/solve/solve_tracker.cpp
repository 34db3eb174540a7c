// The magnetic tracker's registration and distortion correction table as a server solve (paper
// 4.3), as `colocate tracker calibrate` and the demo run it.
#include <algorithm>
#include <cmath>
#include <optional>

#include "calib/geometry/rotation.hpp"
#include "calib/phantom/phantom_calibration.hpp"
#include "calib/phantom/phantom_model.hpp"
#include "calib/tracker/acceptance.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "idl/estimates/tracker_estimates.hpp"
#include "server/solve/solve_support.hpp"
#include "storage/names.hpp"

namespace colocate::server::solve_detail {
namespace {

// options_json.regions: [[xmin, ymin, zmin, xmax, ymax, zmax], ...] in the transmitter frame.
std::vector<calib::Box3> ParseRegions(const JobOptions& options) {
  std::vector<calib::Box3> regions;
  if (!options.Has("regions")) return regions;
  const estimates::Json& list = options.json().at("regions");
  if (!list.is_array())
    options.Fail("regions", "expected an array of [xmin,ymin,zmin,xmax,ymax,zmax]");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string key = "regions[" + std::to_string(i) + "]";
    const estimates::Json& box = list[i];
    if (!box.is_array() || box.size() != 6) options.Fail(key, "expected six numbers (mm)");
    double v[6];
    for (std::size_t k = 0; k < 6; ++k) {
      if (!box[k].is_number() || !std::isfinite(box[k].get<double>())) {
        options.Fail(key, "expected finite numbers");
      }
      v[k] = box[k].get<double>();
    }
    const calib::Box3 region{Eigen::Vector3d(v[0], v[1], v[2]), Eigen::Vector3d(v[3], v[4], v[5])};
    if ((region.min_mm.array() > region.max_mm.array()).any()) {
      options.Fail(key, "expected xmin,ymin,zmin,xmax,ymax,zmax with min <= max");
    }
    regions.push_back(region);
  }
  return regions;
}

}  // namespace

// Options (options_json): near_mm (default 300), min_near (20), spacing_mm (50), smoothing (0.2),
// min_support (2), regions (default: the samples' bounding box), noise (ParseNoise: its
// tracker_position_mm and tracker_orientation_deg, per axis, weigh the registration's residuals
// and are what its residual test is against; default the workbench's), position_sigma_mm and
// orientation_sigma_deg (the same two figures by their older names; given, they override
// noise's), holdout_every (3; 0 = no held-out check), near_distortion_mm,
// near_distortion_deg and near_distortion_length_mm (the distortion left at the near-source
// samples declared for the registration's covariance, calib::NearSourceDistortion: per-axis RMS
// position and rotation, correlation length 150 mm; not given, the table's correction at those
// samples, position only; either given, as given, 0 and 0 declaring none), max_solve_seconds
// (600: the whole solve's budget, cross-validation included; a failed solve past it),
// far_field_at_1m_mm and far_field_exponent (the workbench's declared far field, the RMS
// position error at 1 m from the transmitter and its growth with range, used instead of the one
// fitted to the samples for readings beyond the table: calib::TableFitOptions::
// declared_range_error; both or neither, exponent 0..8; default none).
// Activation: the held-out samples' corrected position RMS (every third sample held out of a
// second table fit, corrected by it) <= tracker_fit_rms_mm, their orientation RMS <=
// tracker_orientation_rms_deg, and the registration's residuals consistent with the declared
// tracker noise (chi-square over its N near-source samples, chi2/dof on 6 N - 12, tested with the
// effective dof of the shared distortion and stylus error, calib::TestRegistrationResiduals). Never
// the in-sample figure: a table that only reproduces its own samples (smoothing 0, small cells)
// passes that one, so with holdout_every 0 the result stays a candidate.
SolveOutcome SolveTracker(const ResolvedJob& job) {
  const JobOptions options(
      job.job->options_json,
      {"near_mm", "min_near", "spacing_mm", "smoothing", "min_support", "regions",
       "position_sigma_mm", "orientation_sigma_deg", "holdout_every", "margin_mm", "fade_mm",
       "near_distortion_mm", "near_distortion_deg", "near_distortion_length_mm", "noise",
       "max_solve_seconds", "far_field_at_1m_mm", "far_field_exponent"});
  calib::NoiseModel noise = ParseNoise(job, options);
  if ((!options.Has("position_sigma_mm") && !(noise.tracker_position_mm > 0.0)) ||
      (!options.Has("orientation_sigma_deg") && !(noise.tracker_orientation_rad > 0.0))) {
    const std::string why =
        "tracker_position_mm and tracker_orientation_deg must be > 0: they weigh the "
        "registration's residuals";
    if (!options.Has("noise")) {
      throw SolveFailure(SolveStatus::kInvalidArgument,
                         "the workbench's noise model (colocate-server --noise-model): " + why);
    }
    options.Fail("noise", why);
  }
  // position_sigma_mm and orientation_sigma_deg are the same figures by older names (a stored
  // result records both, equal): given both, they must agree.
  const auto agree = [&](const char* alias, const char* key, double value) {
    if (options.Has(alias) && options.Has("noise") && options.json().at("noise").contains(key) &&
        std::abs(options.Number(alias, value) - value) > 1e-9 * std::max(1.0, value)) {
      options.Fail(alias, std::string("differs from noise.") + key +
                              ": they are one figure (give one of them)");
    }
  };
  agree("position_sigma_mm", "tracker_position_mm", noise.tracker_position_mm);
  agree("orientation_sigma_deg", "tracker_orientation_deg",
        calib::RadToDeg(noise.tracker_orientation_rad));
  noise.tracker_position_mm = options.Positive("position_sigma_mm", noise.tracker_position_mm);
  noise.tracker_orientation_rad = calib::DegToRad(
      options.Positive("orientation_sigma_deg", calib::RadToDeg(noise.tracker_orientation_rad)));
  calib::TrackerCalibrationOptions calibration_options;
  auto& registration = calibration_options.registration;
  auto& table = calibration_options.table;
  registration.near_radius_mm = options.Positive("near_mm", registration.near_radius_mm);
  registration.min_near_samples = options.Integer("min_near", registration.min_near_samples, 1);
  registration.position_sigma_mm = noise.tracker_position_mm;
  registration.orientation_sigma_rad = noise.tracker_orientation_rad;
  calibration_options.max_solve_seconds =
      options.Positive("max_solve_seconds", calibration_options.max_solve_seconds);
  auto& near = registration.near_distortion;
  if (options.Has("near_distortion_mm") || options.Has("near_distortion_deg")) {
    calibration_options.near_distortion_from_table = false;
    near.position_mm = options.Number("near_distortion_mm", 0.0);
    if (!(near.position_mm >= 0.0)) options.Fail("near_distortion_mm", "expected a number >= 0");
    const double near_deg = options.Number("near_distortion_deg", 0.0);
    if (!(near_deg >= 0.0)) options.Fail("near_distortion_deg", "expected a number >= 0");
    near.rotation_rad = calib::DegToRad(near_deg);
  }
  near.correlation_length_mm =
      options.Positive("near_distortion_length_mm", near.correlation_length_mm);
  table.spacing_mm = options.Positive("spacing_mm", table.spacing_mm);
  // Given, the smoothing weight is used as it is; not given, it is chosen by cross-validation.
  calibration_options.choose_smoothing = !options.Has("smoothing");
  table.smoothing = options.Number("smoothing", table.smoothing);
  if (table.smoothing < 0.0) options.Fail("smoothing", "expected a number >= 0");
  table.min_node_support = options.Number("min_support", table.min_node_support);
  if (table.min_node_support < 0.0) options.Fail("min_support", "expected a number >= 0");
  table.regions = ParseRegions(options);
  table.margin_mm = options.Number("margin_mm", table.margin_mm);
  if (table.margin_mm < 0.0) options.Fail("margin_mm", "expected a number >= 0");
  table.fade_mm = options.Positive("fade_mm", table.fade_mm);
  if (options.Has("far_field_at_1m_mm") != options.Has("far_field_exponent")) {
    options.Fail(options.Has("far_field_at_1m_mm") ? "far_field_exponent" : "far_field_at_1m_mm",
                 "expected with the other: a far field is its size at 1 m and its exponent");
  }
  if (options.Has("far_field_at_1m_mm")) {
    table.declared_range_error.at_1m_mm = options.Positive("far_field_at_1m_mm", 0.0);
    table.declared_range_error.exponent = options.Number("far_field_exponent", 0.0);
    if (!(table.declared_range_error.exponent >= 0.0 &&
          table.declared_range_error.exponent <= 8.0)) {
      options.Fail("far_field_exponent", "expected a number in [0, 8]");
    }
  }
  // The stored form takes up to ~260 bytes a node (a full-precision one; zeros take less) (six
  // corrections, support, flag, predicted error); a table that could not be stored is refused
  // before it is fitted (minutes and gigabytes otherwise).
  table.max_nodes = storage::kMaxCorrectionNodes;
  calibration_options.holdout_every =
      options.Integer("holdout_every", calibration_options.holdout_every, 0);
  if (calibration_options.holdout_every == 1) {
    options.Fail("holdout_every", "expected 0 (no held-out check) or >= 2");
  }

  // Raw samples (joint readings) are chained through the active PHANToM result: the stylus
  // pose is computed with that table, and the result records it as its input.
  const std::vector<storage::TrackerLinkSample> measurements =
      MeasurementsOf<storage::TrackerLinkSample>(job);
  const bool raw = AllRawOrNone(
      job, measurements, [](const auto& m) { return m.has_joints; }, "tracker-link",
      "joint readings", "stylus pose");
  Upstream upstream;
  if (raw) {
    upstream = LoadUpstream(job, {storage::ResultKind::kPhantom},
                            job.where + ": tracker-link samples hold joint readings");
    for (std::size_t i = 0; i < measurements.size(); ++i) {
      RefuseJointReadingsInDegrees(job, i, measurements[i].psi_rad);
    }
  }
  std::vector<calib::LinkSample> samples;
  for (const auto& m : measurements) {
    const Eigen::Isometry3d X_phantom_stylus =
        raw ? calib::StylusPose(upstream.phantom_model, m.psi_rad) : ToIsometry(m.X_phantom_stylus);
    samples.push_back({X_phantom_stylus, ToIsometry(m.X_transmitter_receiver)});
  }
  calib::TrackerCalibration calibration = RunCalibration(
      job.where, [&] { return calib::CalibrateTracker(samples, calibration_options); });
  // Chained, the stylus poses share the table's error: its covariance moves the registration
  // (about 0.1-0.3 degree on the demo's workbench, some 2 mm at head level) where the variance
  // factor cannot see it.
  const bool stylus_pose_declared = raw && upstream.phantom_covariance.has_value();
  if (stylus_pose_declared) {
    calib::StylusPoseUncertainty stylus;
    stylus.parameter_covariance = upstream.phantom_covariance->matrix;
    for (const std::size_t i : calibration.registration.near_indices) {
      stylus.jacobians.push_back(calib::StylusPoseJacobian(
          upstream.phantom_model, measurements[i].psi_rad, upstream.phantom_covariance->indices));
    }
    RunCalibration(job.where, [&] {
      calib::DeclareStylusPoseUncertainty(samples, calibration_options.registration, stylus,
                                          &calibration.registration);
      return 0;
    });
  }
  const estimates::Json json =
      estimates::TrackerCalibrationToJson(calibration, calibration_options);

  storage::ResultRecord record = NewRecord(job);
  upstream.RecordInputs(record);
  record.estimate = ToStorageJson(json);
  record.uncertainty = ToStorageJson(estimates::Json{
      {"X_phantom_transmitter", json.at("registration").at("X_phantom_transmitter")},
      {"X_stylus_receiver", json.at("registration").at("X_stylus_receiver")},
      {"convention", json.at("registration").at("std_dev_convention")}});
  const bool heldout = calibration_options.holdout_every > 0;
  estimates::Json metrics = estimates::Json{
      {"registration_position_rms_mm", calibration.registration.residuals.position_rms_mm},
      {"registration_orientation_rms_deg",
       calib::RadToDeg(calibration.registration.residuals.orientation_rms_rad)},
      {"fit_before_position_rms_mm", calibration.fit_before.position_rms_mm},
      {"fit_after_position_rms_mm", calibration.fit_after.position_rms_mm},
      {"fit_after_orientation_rms_deg", calib::RadToDeg(calibration.fit_after.orientation_rms_rad)},
      {"smoothing", calibration.smoothing},
      {"samples_outside_table", calibration.samples_outside_table},
      {"heldout_before_position_rms_mm", calibration.heldout_before.position_rms_mm},
      {"heldout_position_rms_mm", calibration.heldout_after.position_rms_mm},
      {"heldout_orientation_rms_deg",
       calib::RadToDeg(calibration.heldout_after.orientation_rms_rad)},
      {"heldout_count", calibration.heldout_after.count},
      {"heldout_outside_table", calibration.heldout_outside_table}};
  calib::TrackerAcceptanceLimits limits;
  limits.max_position_rms_mm = job.thresholds->tracker_fit_rms_mm;
  limits.max_orientation_rms_rad = calib::DegToRad(job.thresholds->tracker_orientation_rms_deg);
  const calib::AcceptanceVerdict verdict = calib::AcceptTrackerCalibration(
      calibration, calibration_options.holdout_every, noise, limits);
  metrics["registration_chi2_per_dof"] = verdict.residual_test.chi2_per_dof;
  metrics["registration_chi2_critical_per_dof"] = verdict.residual_test.critical_per_dof;
  if (!heldout) {  // no held-out check: no held-out figures (zeros would read as perfect)
    for (const char* key :
         {"heldout_before_position_rms_mm", "heldout_position_rms_mm",
          "heldout_orientation_rms_deg", "heldout_count", "heldout_outside_table"}) {
      metrics.erase(key);
    }
  }
  record.metrics = ToStorageJson(metrics);
  estimates::Json solver_options{
      {"near_mm", registration.near_radius_mm},
      {"min_near", registration.min_near_samples},
      {"position_sigma_mm", registration.position_sigma_mm},
      {"orientation_sigma_deg", calib::RadToDeg(registration.orientation_sigma_rad)},
      {"spacing_mm", table.spacing_mm},
      // null when chosen from the data: a re-solve chooses again.
      {"smoothing",
       calibration_options.choose_smoothing ? estimates::Json() : estimates::Json(table.smoothing)},
      {"min_support", table.min_node_support},
      {"margin_mm", table.margin_mm},
      {"fade_mm", table.fade_mm},
      {"holdout_every", calibration_options.holdout_every},
      {"noise", NoiseToJson(noise)},
      {"regions", options.Has("regions") ? options.json().at("regions") : estimates::Json::array()},
      {"near_distortion_length_mm", registration.near_distortion.correlation_length_mm},
      {"max_solve_seconds", calibration_options.max_solve_seconds}};
  if (table.declared_range_error.Valid()) {
    solver_options["far_field_at_1m_mm"] = table.declared_range_error.at_1m_mm;
    solver_options["far_field_exponent"] = table.declared_range_error.exponent;
  }
  if (!calibration_options.near_distortion_from_table) {  // given: a re-solve declares the same
    solver_options["near_distortion_mm"] = registration.near_distortion.position_mm;
    solver_options["near_distortion_deg"] = options.Number("near_distortion_deg", 0.0);  // as given
  }
  record.solver_options = ToStorageJson(solver_options);
  record.sample_count = static_cast<std::int64_t>(samples.size());
  record.rms_mm = verdict.checks.front().value;  // the figure that decided activation
  ApplyStatus(record, verdict);

  SolveOutcome outcome;
  outcome.metrics = {
      {"registration_position_rms_mm", calibration.registration.residuals.position_rms_mm},
      {"registration_orientation_rms_rad", calibration.registration.residuals.orientation_rms_rad},
      {"fit_before_position_rms_mm", calibration.fit_before.position_rms_mm},
      {"fit_after_position_rms_mm", calibration.fit_after.position_rms_mm},
      {"fit_after_orientation_rms_rad", calibration.fit_after.orientation_rms_rad},
      {"near_sample_count", static_cast<double>(calibration.registration.near_indices.size())},
      {"registration_chi2_per_dof", verdict.residual_test.chi2_per_dof},
      {"sample_count", static_cast<double>(samples.size())}};
  if (heldout) {
    outcome.metrics.push_back(
        {"heldout_position_rms_mm", calibration.heldout_after.position_rms_mm});
    outcome.metrics.push_back(
        {"heldout_orientation_rms_rad", calibration.heldout_after.orientation_rms_rad});
  }
  if (calibration.samples_outside_table > 0) {
    outcome.warnings.push_back(std::to_string(calibration.samples_outside_table) +
                               " samples lie beyond the correction table's regions and margin");
  }
  std::vector<storage::ResultRecord> results;
  results.push_back(std::move(record));
  FinishOutcome(outcome, std::move(results), "tracker");
  return outcome;
}

}  // namespace colocate::server::solve_detail
