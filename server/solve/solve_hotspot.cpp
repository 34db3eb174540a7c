// Interaction hotspots as server solves (paper 4.4): the stylus tip by pivoting and a hotspot by
// touching known points, as `colocate hotspot pivot|touch` and the demo run them.
#include <algorithm>

#include "calib/registration/pivot_calibration.hpp"
#include "calib/registration/residual_tests.hpp"
#include "calib/registration/touch_hotspot.hpp"
#include "idl/estimates/registration_estimates.hpp"
#include "server/solve/solve_support.hpp"

namespace colocate::server::solve_detail {

// Options (options_json): loss ("none", "huber:S", "cauchy:S"), min_spread_deg (default 10),
// outlier_threshold_mm (default 0: 3 x loss scale or 3 x rms), min_poses (default 4), noise
// (ParseNoise). Activation: the residuals consistent with the noise model (chi-square, over the
// inliers with a robust loss) and not far below it, the largest tip standard deviation
// <= hotspot_max_stddev_mm and the tip within tip_max_offset_mm of the receiver.
SolveOutcome SolvePivot(const ResolvedJob& job) {
  const JobOptions options(job.job->options_json, {"loss", "min_spread_deg", "outlier_threshold_mm",
                                                   "min_poses", "noise"});
  const calib::NoiseModel noise = ParseNoise(job, options);
  calib::PivotCalibrationOptions pivot_options;
  pivot_options.model_error_mm = noise.residual_distortion_mm;
  try {
    pivot_options.loss = calib::ParseRobustLoss(options.String("loss", "none"));
  } catch (const std::invalid_argument& e) {
    options.Fail("loss", e.what());
  }
  pivot_options.min_angular_spread_rad = calib::DegToRad(
      options.Number("min_spread_deg", calib::RadToDeg(pivot_options.min_angular_spread_rad)));
  if (pivot_options.min_angular_spread_rad < 0.0) options.Fail("min_spread_deg", "expected >= 0");
  pivot_options.outlier_threshold_mm = options.Number("outlier_threshold_mm", 0.0);
  if (pivot_options.outlier_threshold_mm < 0.0) {
    options.Fail("outlier_threshold_mm", "expected >= 0");
  }
  pivot_options.min_poses = options.Integer("min_poses", pivot_options.min_poses, 3);

  // Raw readings are corrected with the active tracker result and solved in the PHANToM frame
  // (the tip offset in the receiver frame does not depend on the frame; the correction does).
  const std::vector<storage::PivotPose> measurements = MeasurementsOf<storage::PivotPose>(job);
  const bool raw = AllRawOrNone(
      job, measurements, [](const auto& m) { return m.raw; }, "pivot", "tracker readings",
      "corrected poses");
  const Upstream upstream = raw ? LoadUpstream(job, {storage::ResultKind::kTracker},
                                               job.where + ": pivot poses are raw tracker readings")
                                : Upstream{};
  std::vector<Eigen::Isometry3d> poses;
  for (const auto& m : measurements) {
    poses.push_back(raw ? upstream.PhantomFromRaw(m.X_transmitter_receiver)
                        : ToIsometry(m.X_transmitter_receiver));
  }
  const calib::PivotCalibration pivot =
      RunCalibration(job.where, [&] { return calib::CalibratePivot(poses, pivot_options); });

  storage::ResultRecord record = NewRecord(job);
  upstream.RecordInputs(record);
  estimates::Json json = estimates::PivotCalibrationToJson(pivot);
  if (raw) {
    json["frames"] =
        "tip_offset_mm in the stylus receiver frame, pivot_mm in the PHANToM frame (raw readings "
        "corrected and registered with the input tracker result)";
  }
  record.estimate = ToStorageJson(json);
  record.uncertainty =
      ToStorageJson(estimates::Json{{"tip_offset_stddev_mm", json.at("tip_offset_stddev_mm")},
                                    {"pivot_stddev_mm", json.at("pivot_stddev_mm")},
                                    {"covariance_mm2", json.at("covariance_mm2")}});
  record.metrics =
      ToStorageJson(estimates::Json{{"rms_residual_mm", pivot.rms_residual_mm},
                                    {"inlier_rms_residual_mm", pivot.inlier_rms_residual_mm},
                                    {"max_residual_mm", pivot.max_residual_mm},
                                    {"angular_spread_deg", json.at("angular_spread_deg")},
                                    {"outlier_count", pivot.outliers.size()}});
  record.solver_options = ToStorageJson(
      estimates::Json{{"loss", pivot_options.loss.ToString()},
                      {"min_spread_deg", calib::RadToDeg(pivot_options.min_angular_spread_rad)},
                      {"outlier_threshold_mm", pivot_options.outlier_threshold_mm},
                      {"min_poses", pivot_options.min_poses},
                      {"noise", NoiseToJson(noise)}});
  record.rms_mm = pivot.rms_residual_mm;
  record.sample_count = pivot.num_poses;
  const double max_stddev = pivot.tip_stddev_mm.maxCoeff();
  // With a robust loss the outliers are down-weighted on purpose: the test is of the inliers.
  const calib::AcceptanceVerdict verdict = RunCalibration(job.where, [&] {
    return calib::AcceptPivot(pivot, pivot_options.loss.robust(), noise, Limits(job));
  });
  ApplyVerdict(record, verdict);
  const calib::ResidualTest& test = verdict.residual_test;

  SolveOutcome outcome;
  outcome.metrics = {{"rms_residual_mm", pivot.rms_residual_mm},
                     {"chi2_per_dof", test.chi2_per_dof},
                     {"chi2_critical_per_dof", test.critical_per_dof},
                     {"inlier_rms_residual_mm", pivot.inlier_rms_residual_mm},
                     {"max_residual_mm", pivot.max_residual_mm},
                     {"tip_stddev_mm", max_stddev},
                     {"angular_spread_rad", pivot.angular_spread_rad},
                     {"outlier_count", static_cast<double>(pivot.outliers.size())},
                     {"sample_count", static_cast<double>(pivot.num_poses)}};
  if (!pivot.outliers.empty()) {
    outcome.warnings.push_back(
        std::to_string(pivot.outliers.size()) + " poses have residuals above " +
        FormatFigure(pivot.outlier_threshold_mm) +
        " mm (the tip slipped?); they are listed in the estimate's outliers");
  }
  std::vector<storage::ResultRecord> results;
  results.push_back(std::move(record));
  FinishOutcome(outcome, std::move(results), "pivot");
  return outcome;
}

// Options (options_json): min_touches (default 2), noise (ParseNoise). Activation: the residuals
// consistent with the noise model (chi-square; the touched points as precise as the calibrated
// PHANToM tip, or as a marker when given as coordinates) and not far below it, the largest
// hotspot standard deviation <= hotspot_max_stddev_mm and the hotspot within tip_max_offset_mm
// of the receiver.
SolveOutcome SolveTouch(const ResolvedJob& job) {
  const JobOptions options(job.job->options_json, {"min_touches", "noise"});
  const calib::NoiseModel noise = ParseNoise(job, options);
  calib::TouchHotspotOptions touch_options;
  touch_options.min_touches = options.Integer("min_touches", touch_options.min_touches, 2);
  touch_options.model_error_mm = noise.residual_distortion_mm;

  // Raw readings are corrected with the active tracker result and the touches solved in the
  // PHANToM frame: points given as joint readings are the calibrated probe tip there, points
  // given in the transmitter frame are registered into it.
  const std::vector<storage::TouchPoint> measurements = MeasurementsOf<storage::TouchPoint>(job);
  const bool raw = AllRawOrNone(
      job, measurements, [](const auto& m) { return m.raw; }, "touch", "tracker readings",
      "corrected poses");
  bool has_joints = false;
  for (const auto& m : measurements) has_joints = has_joints || m.has_joints;
  Upstream upstream;
  if (raw && has_joints) {
    upstream =
        LoadUpstream(job, {storage::ResultKind::kPhantom, storage::ResultKind::kTracker},
                     job.where + ": touch points are joint readings and raw tracker readings");
  } else if (raw) {
    upstream = LoadUpstream(job, {storage::ResultKind::kTracker},
                            job.where + ": touch poses are raw tracker readings");
  }
  std::vector<calib::HotspotTouch> touches;
  for (std::size_t i = 0; i < measurements.size(); ++i) {
    const storage::TouchPoint& m = measurements[i];
    if (!raw) {
      touches.push_back({ToIsometry(m.X_transmitter_receiver), ToVector(m.p_touched_mm)});
      continue;
    }
    if (m.has_joints) RefuseJointReadingsInDegrees(job, i, m.psi_rad);
    touches.push_back({upstream.PhantomFromRaw(m.X_transmitter_receiver),
                       m.has_joints ? upstream.TipFromJoints(m.psi_rad)
                                    : upstream.X_phantom_transmitter * ToVector(m.p_touched_mm)});
  }
  const calib::TouchHotspot hotspot = RunCalibration(
      job.where, [&] { return calib::CalibrateHotspotByTouch(touches, touch_options); });

  storage::ResultRecord record = NewRecord(job);
  upstream.RecordInputs(record);
  const estimates::Json json = estimates::TouchHotspotToJson(hotspot);
  record.estimate = ToStorageJson(json);
  record.uncertainty = ToStorageJson(
      estimates::Json{{"hotspot_offset_stddev_mm", json.at("hotspot_offset_stddev_mm")}});
  record.metrics = ToStorageJson(estimates::Json{{"rms_residual_mm", hotspot.rms_residual_mm},
                                                 {"max_residual_mm", hotspot.max_residual_mm}});
  record.solver_options = ToStorageJson(
      estimates::Json{{"min_touches", touch_options.min_touches}, {"noise", NoiseToJson(noise)}});
  record.rms_mm = hotspot.rms_residual_mm;
  record.sample_count = hotspot.num_touches;
  const double max_stddev = hotspot.hotspot_stddev_mm.maxCoeff();
  const calib::AcceptanceVerdict verdict = RunCalibration(job.where, [&] {
    return calib::AcceptTouch(hotspot, noise, has_joints ? noise.phantom_tip_mm : noise.marker_mm,
                              Limits(job));
  });
  ApplyVerdict(record, verdict);
  const calib::ResidualTest& test = verdict.residual_test;

  SolveOutcome outcome;
  outcome.metrics = {{"rms_residual_mm", hotspot.rms_residual_mm},
                     {"chi2_per_dof", test.chi2_per_dof},
                     {"chi2_critical_per_dof", test.critical_per_dof},
                     {"max_residual_mm", hotspot.max_residual_mm},
                     {"hotspot_stddev_mm", max_stddev},
                     {"sample_count", static_cast<double>(hotspot.num_touches)}};
  std::vector<storage::ResultRecord> results;
  results.push_back(std::move(record));
  FinishOutcome(outcome, std::move(results), "touch");
  return outcome;
}

}  // namespace colocate::server::solve_detail
