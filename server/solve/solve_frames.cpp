// Frames as server solves (paper 4.1 and 4.4): an application's world frame from an origin and
// two axes, and the screen frame against the PHANToM base from touched corners or markers, as
// `colocate world frame`, `colocate screen register` and the demo run them.
#include <cmath>

#include "calib/registration/acceptance.hpp"
#include "calib/registration/projector_linearization.hpp"
#include "calib/registration/residual_tests.hpp"
#include "calib/registration/screen_registration.hpp"
#include "calib/registration/world_frame.hpp"
#include "idl/estimates/registration_estimates.hpp"
#include "server/solve/solve_support.hpp"

namespace colocate::server::solve_detail {

namespace {

// What the touched world points share, chained (calib::WorldFrameSharedCovariance's input), and
// which upstream errors it holds.
struct SharedWorldError {
  std::optional<calib::TouchedPointUncertainty> points;
  bool screen_registration = false;  // the registration's own error
  bool phantom_table = false;        // the table's entries, through the world's tips
  // The table's error counted through the screen's stored sensitivity to it (in part
  // cancelling); false: counted as independent of the registration's, which errs on the safe side.
  bool phantom_table_correlated = false;
};

// The registration's error and, where the PHANToM result stores its covariance, the table's. With
// the screen's sensitivity to that very result (touched_points_sensitivity, the same phantom
// result and entries) the registration contributes its touch noise alone (covariance_white) and
// the table's error is counted once through both; without it (a screen stored before it was, or
// chained through another table) the registration contributes its whole covariance and the
// world's tips their table error as independent of it. `joints` holds the touched points'
// readings in WorldFrameJacobian's order (origin, then the axis points when they are points).
SharedWorldError SharedWorldErrorOf(const ResolvedJob& job, const Upstream& upstream,
                                    const std::vector<std::array<double, 6>>& joints) {
  SharedWorldError shared;
  if (!upstream.screen || !upstream.screen->uncertainty.is_object()) return shared;
  const std::string where = "result " + std::to_string(upstream.screen->id) + " uncertainty";
  const estimates::Json uncertainty = ToEstimateJson(upstream.screen->uncertainty);
  const std::optional<estimates::ScreenTableSensitivity> sensitivity = RunCalibration(
      job.where,
      [&] { return estimates::ScreenTableSensitivityFromUncertainty(uncertainty, where); });
  const bool correlated = sensitivity && upstream.phantom && upstream.phantom_covariance &&
                          sensitivity->phantom_result_id == upstream.phantom->id &&
                          sensitivity->indices == upstream.phantom_covariance->indices &&
                          uncertainty.contains("covariance_white");
  const char* own = correlated                           ? "covariance_white"
                    : uncertainty.contains("covariance") ? "covariance"
                                                         : nullptr;
  if (own == nullptr) return shared;
  calib::ScreenRegistration registration;
  registration.X_screen_phantom = upstream.X_screen_phantom;
  registration.covariance_white = RunCalibration(
      job.where, [&] { return estimates::RequireMatrix(uncertainty, own, 6, 6, where); });
  calib::TouchedPointUncertainty tips;  // empty: the points exact in the PHANToM frame
  if (upstream.phantom_covariance) {
    const Eigen::Index K = static_cast<Eigen::Index>(upstream.phantom_covariance->indices.size());
    registration.sensitivity_touched_points =
        correlated ? sensitivity->matrix : Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, K);
    tips.parameter_covariance = upstream.phantom_covariance->matrix;
    for (const std::array<double, 6>& psi_rad : joints) {
      tips.jacobians.push_back(calib::StylusPoseJacobian(upstream.phantom_model, psi_rad,
                                                         upstream.phantom_covariance->indices)
                                   .bottomRows<3>());
    }
    shared.phantom_table = true;
    shared.phantom_table_correlated = correlated;
  }
  std::vector<Eigen::Vector3d> p_phantom;
  for (const std::array<double, 6>& psi_rad : joints) {
    p_phantom.push_back(upstream.TipFromJoints(psi_rad));
  }
  shared.points = RunCalibration(
      job.where, [&] { return calib::RegisteredPointUncertainty(registration, p_phantom, tips); });
  shared.screen_registration = true;
  return shared;
}

}  // namespace

// Options (options_json): min_angle_deg (default 10), noise (ParseNoise: phantom_tip_mm and
// marker_mm are the touched points' per-axis error). The points are in the screen frame (as
// storage::WorldPoints defines them), so the frame's parent is "screen". Each world sample is
// one definition (origin and two axes, as points on the axes or as directions); several samples
// (repeated touches) are averaged: origins by their mean, axes by the sum of their unit directions.
// All samples must agree on the handedness. Activation (calib::AcceptWorldFrame): with several
// samples their origins' spread consistent with the declared noise (chi-square); the predicted
// error over the frame's workspace <= world_point_stddev_mm; the axes nearly perpendicular as
// given and the origin on the workbench.
SolveOutcome SolveWorld(const ResolvedJob& job) {
  const JobOptions options(job.job->options_json, {"min_angle_deg", "noise"});
  const calib::NoiseModel noise = ParseNoise(job, options);
  if (!(calib::TouchedScreenPointVariance(noise) > 0.0)) {
    options.Fail("noise", "phantom_tip_mm or marker_mm must be > 0: they are the touches' error");
  }
  calib::WorldFrameOptions frame_options;
  frame_options.min_axis_angle_rad = calib::DegToRad(
      options.Number("min_angle_deg", calib::RadToDeg(frame_options.min_axis_angle_rad)));
  if (frame_options.min_axis_angle_rad < 0.0) options.Fail("min_angle_deg", "expected >= 0");

  // Raw samples: the three touched points as joint readings, through the active PHANToM table
  // and X_screen_phantom into the screen frame.
  std::vector<storage::WorldPoints> points = MeasurementsOf<storage::WorldPoints>(job);
  const bool raw = AllRawOrNone(
      job, points, [](const auto& m) { return m.has_joints; }, "world", "joint readings",
      "screen-frame points");
  const Upstream upstream =
      raw ? LoadUpstream(job, {storage::ResultKind::kPhantom, storage::ResultKind::kScreen},
                         job.where + ": world points are joint readings")
          : Upstream{};
  std::vector<std::array<double, 6>> raw_joints;  // per touched point, SharedWorldErrorOf's order
  for (std::size_t i = 0; raw && i < points.size(); ++i) {
    storage::WorldPoints& m = points[i];
    raw_joints.push_back(m.psi_origin_rad);
    if (points.front().axes_are_points) {
      raw_joints.push_back(m.psi_x_rad);
      raw_joints.push_back(m.psi_y_rad);
    }
    auto in_screen = [&](const std::array<double, 6>& psi_rad) {
      RefuseJointReadingsInDegrees(job, i, psi_rad);
      const Eigen::Vector3d p = upstream.X_screen_phantom * upstream.TipFromJoints(psi_rad);
      return std::array<double, 3>{p.x(), p.y(), p.z()};
    };
    m.p_origin_mm = in_screen(m.psi_origin_rad);
    m.x_axis = in_screen(m.psi_x_rad);
    m.y_axis = in_screen(m.psi_y_rad);
  }
  std::vector<calib::WorldFrameDefinition> definitions;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const storage::WorldPoints& m = points[i];
    const std::string where = job.where + ", sample " + std::to_string(i);
    if (m.left_handed != points.front().left_handed) {
      throw SolveFailure(SolveStatus::kInvalidArgument,
                         where + ": left_handed differs from sample 0");
    }
    if (m.axes_are_points != points.front().axes_are_points) {
      throw SolveFailure(SolveStatus::kInvalidArgument,
                         where + ": axes_are_points differs from sample 0");
    }
    const Eigen::Vector3d origin = ToVector(m.p_origin_mm);
    Eigen::Vector3d x = ToVector(m.x_axis);
    Eigen::Vector3d y = ToVector(m.y_axis);
    if (m.axes_are_points) {
      x -= origin;
      y -= origin;
    }
    if (x.norm() == 0.0 || y.norm() == 0.0) {
      throw SolveFailure(SolveStatus::kDegenerateData,
                         where + ": an axis point coincides with the origin");
    }
    definitions.push_back({origin, x, y});
  }
  const calib::CombinedWorldDefinition combined =
      RunCalibration(job.where, [&] { return calib::CombineWorldDefinitions(definitions); });
  const double n = static_cast<double>(points.size());
  const double origin_rms_mm = combined.origin_rms_mm;
  const calib::Handedness handedness =
      points.front().left_handed ? calib::Handedness::kLeft : calib::Handedness::kRight;
  const calib::WorldFrame frame = RunCalibration(job.where, [&] {
    return calib::ComputeWorldFrame(
        combined.definition.p_parent_origin, combined.definition.x_direction_parent,
        combined.definition.y_direction_parent, handedness, frame_options);
  });

  // Touched axis points carry the touch noise; axes given as directions are taken as exact.
  const bool axes_are_points = points.front().axes_are_points;
  Eigen::Matrix<double, 6, 6> covariance = RunCalibration(job.where, [&] {
    return calib::WorldFrameCovariance(definitions, axes_are_points,
                                       std::sqrt(calib::TouchedScreenPointVariance(noise)),
                                       handedness);
  });
  // Chained, every touched point shares the screen registration's error and the table's (world
  // NEES/6 1.32 without them over 100 chained frames, 10.7 with precise touches).
  const SharedWorldError shared =
      raw ? SharedWorldErrorOf(job, upstream, raw_joints) : SharedWorldError{};
  const double touches_stddev_mm =
      calib::MaxWorldWorkspaceStddevMm(frame, covariance, Limits(job).world_workspace_radius_mm);
  if (shared.points) {
    covariance += RunCalibration(job.where, [&] {
      return calib::WorldFrameSharedCovariance(definitions, axes_are_points, handedness,
                                               *shared.points);
    });
  }
  const calib::RegistrationAcceptanceLimits limits = Limits(job);
  const calib::AcceptanceVerdict verdict = RunCalibration(job.where, [&] {
    return calib::AcceptWorldFrame(combined, frame, covariance, noise, limits);
  });
  const double point_stddev_mm =
      calib::MaxWorldWorkspaceStddevMm(frame, covariance, limits.world_workspace_radius_mm);

  storage::ResultRecord record = NewRecord(job);
  upstream.RecordInputs(record);
  estimates::Json json = estimates::WorldFrameToJson(frame, "screen");
  json["sample_count"] = points.size();
  record.estimate = ToStorageJson(json);
  estimates::Json covariance_json = estimates::Json::array();
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) covariance_json.push_back(covariance(r, c));
  }
  record.uncertainty = ToStorageJson(
      estimates::Json{{"covariance_6x6", covariance_json},
                      {"covariance_order", "rx_rad,ry_rad,rz_rad,tx_mm,ty_mm,tz_mm"},
                      {"point_stddev_mm", point_stddev_mm},
                      {"point_stddev_touches_mm", touches_stddev_mm},
                      {"workspace_radius_mm", limits.world_workspace_radius_mm},
                      {"shared_error",
                       {{"screen_registration", shared.screen_registration},
                        {"phantom_table", shared.phantom_table},
                        {"phantom_table_correlated", shared.phantom_table_correlated}}}});
  record.metrics = ToStorageJson(estimates::Json{{"origin_rms_mm", origin_rms_mm},
                                                 {"y_adjustment_deg", json.at("y_adjustment_deg")},
                                                 {"point_stddev_mm", point_stddev_mm}});
  record.solver_options = ToStorageJson(
      estimates::Json{{"min_angle_deg", calib::RadToDeg(frame_options.min_axis_angle_rad)},
                      {"noise", NoiseToJson(noise)}});
  record.sample_count = static_cast<std::int64_t>(points.size());
  if (points.size() > 1) record.rms_mm = origin_rms_mm;
  if (points.size() > 1) {
    ApplyVerdict(record, verdict);
  } else {
    ApplyStatus(record, verdict);  // one definition: no residual test to record
  }

  SolveOutcome outcome;
  outcome.metrics = {{"origin_rms_mm", origin_rms_mm},
                     {"y_adjustment_rad", frame.y_adjustment_rad},
                     {"point_stddev_mm", point_stddev_mm},
                     {"sample_count", n}};
  if (points.size() > 1) {
    outcome.metrics.push_back({"chi2_per_dof", verdict.residual_test.chi2_per_dof});
    outcome.metrics.push_back({"chi2_critical_per_dof", verdict.residual_test.critical_per_dof});
  }
  if (frame.y_adjustment_rad > calib::DegToRad(10.0)) {
    outcome.warnings.push_back("the y axis was turned by " +
                               FormatFigure(calib::RadToDeg(frame.y_adjustment_rad)) +
                               " deg to be perpendicular to x: check the axis points");
  }
  std::vector<storage::ResultRecord> results;
  results.push_back(std::move(record));
  FinishOutcome(outcome, std::move(results), "world");
  return outcome;
}

// Options (options_json): width_mm and height_mm of the screen (default: the size the samples
// were recorded with, `colocate record --width-mm/--height-mm`; without one, twice the largest
// |x| and |y| of the touched screen positions, exact when the four corners are touched),
// max_discrepancy_mm (default 10), min_touches (default 3), noise (ParseNoise: phantom_tip_mm
// and marker_mm are the touched points' per-axis error). Activation
// (calib::AcceptScreenRegistration): the residuals consistent with the declared noise
// (chi-square, 3 n - 6 dof); the predicted error at the screen's corners <=
// screen_corner_stddev_mm; a display's size and the PHANToM within reach.
SolveOutcome SolveScreen(const ResolvedJob& job) {
  const JobOptions options(job.job->options_json,
                           {"width_mm", "height_mm", "max_discrepancy_mm", "min_touches", "noise"});
  const calib::NoiseModel noise = ParseNoise(job, options);
  if (!(calib::TouchedScreenPointVariance(noise) > 0.0)) {
    options.Fail("noise", "phantom_tip_mm or marker_mm must be > 0: they are the touches' error");
  }
  calib::ScreenRegistrationOptions registration_options;
  registration_options.max_distance_discrepancy_mm =
      options.Positive("max_discrepancy_mm", registration_options.max_distance_discrepancy_mm);
  registration_options.min_touches =
      options.Integer("min_touches", registration_options.min_touches, 3);

  // Raw points (joint readings) are the probe tip of the active PHANToM result.
  const std::vector<storage::ScreenPoint> measurements = MeasurementsOf<storage::ScreenPoint>(job);
  const bool raw = AllRawOrNone(
      job, measurements, [](const auto& m) { return m.has_joints; }, "screen", "joint readings",
      "PHANToM-frame points");
  const Upstream upstream = raw ? LoadUpstream(job, {storage::ResultKind::kPhantom},
                                               job.where + ": screen points are joint readings")
                                : Upstream{};
  std::vector<calib::ScreenTouch> touches;
  double max_x = 0.0, max_y = 0.0;
  for (std::size_t i = 0; i < measurements.size(); ++i) {
    const storage::ScreenPoint& m = measurements[i];
    if (raw) RefuseJointReadingsInDegrees(job, i, m.psi_rad);
    calib::ScreenTouch touch;
    touch.p_screen_mm = Eigen::Vector2d(m.p_screen_mm[0], m.p_screen_mm[1]);
    touch.p_phantom = raw ? upstream.TipFromJoints(m.psi_rad) : ToVector(m.p_phantom_mm);
    max_x = std::max(max_x, std::abs(touch.p_screen_mm.x()));
    max_y = std::max(max_y, std::abs(touch.p_screen_mm.y()));
    touches.push_back(touch);
  }
  // The size measured at recording: every sample that carries one must carry the same.
  std::optional<std::array<double, 2>> recorded_size;
  for (std::size_t i = 0; i < measurements.size(); ++i) {
    const std::array<double, 2>& size = measurements[i].screen_size_mm;
    if (size[0] == 0.0 && size[1] == 0.0) continue;
    if (recorded_size && *recorded_size != size) {
      std::string session;
      for (const auto& s : job.sessions) {
        if (s.id == job.samples[i].session_id) session = s.spec.name;
      }
      throw SolveFailure(SolveStatus::kInvalidArgument,
                         "session '" + session + "' seq " + std::to_string(job.samples[i].seq) +
                             ": recorded with a " + FormatFigure(size[0]) + " x " +
                             FormatFigure(size[1]) + " mm screen, an earlier sample with " +
                             FormatFigure((*recorded_size)[0]) + " x " +
                             FormatFigure((*recorded_size)[1]) + " mm");
    }
    recorded_size = size;
  }
  const double width_mm = options.Positive("width_mm", recorded_size ? (*recorded_size)[0]
                                                       : max_x > 0.0 ? 2.0 * max_x
                                                                     : 1.0);
  const double height_mm = options.Positive("height_mm", recorded_size ? (*recorded_size)[1]
                                                         : max_y > 0.0 ? 2.0 * max_y
                                                                       : 1.0);
  calib::ScreenRegistration registration = RunCalibration(job.where, [&] {
    return calib::RegisterScreen(touches, width_mm, height_mm, registration_options);
  });
  // Chained, the touched tips share the table's error: its covariance moves the registration
  // where the residuals cannot see it (screen NEES/6 1.57 without it over 50 workbenches).
  if (raw && upstream.phantom_covariance) {
    calib::TouchedPointUncertainty points;
    points.parameter_covariance = upstream.phantom_covariance->matrix;
    for (const storage::ScreenPoint& m : measurements) {
      points.jacobians.push_back(calib::StylusPoseJacobian(upstream.phantom_model, m.psi_rad,
                                                           upstream.phantom_covariance->indices)
                                     .bottomRows<3>());
    }
    RunCalibration(job.where, [&] {
      calib::DeclareTouchedPointUncertainty(touches, points, &registration);
      return 0;
    });
  }

  const calib::AcceptanceVerdict verdict = RunCalibration(
      job.where, [&] { return calib::AcceptScreenRegistration(registration, noise, Limits(job)); });
  const double corner_stddev_mm = calib::MaxScreenCornerStddevMm(registration);

  storage::ResultRecord record = NewRecord(job);
  upstream.RecordInputs(record);
  const estimates::Json json = estimates::ScreenRegistrationToJson(registration);
  record.estimate = ToStorageJson(json);
  estimates::Json uncertainty = json.at("std_dev");
  if (registration.sensitivity_touched_points.cols() > 0) {
    // For the world frame, which uses this registration with the same table.
    uncertainty["touched_points_sensitivity"] = estimates::ScreenTableSensitivityToJson(
        {upstream.phantom->id, upstream.phantom_covariance->indices,
         registration.sensitivity_touched_points});
  }
  record.uncertainty = ToStorageJson(uncertainty);
  record.metrics = ToStorageJson(
      estimates::Json{{"rms_residual_mm", registration.rms_residual_mm},
                      {"max_residual_mm", registration.max_residual_mm},
                      {"rms_out_of_plane_mm", registration.rms_out_of_plane_mm},
                      {"max_distance_discrepancy_mm", registration.max_distance_discrepancy_mm},
                      {"corner_stddev_mm", corner_stddev_mm}});
  record.solver_options = ToStorageJson(
      estimates::Json{{"width_mm", width_mm},
                      {"height_mm", height_mm},
                      {"max_discrepancy_mm", registration_options.max_distance_discrepancy_mm},
                      {"min_touches", registration_options.min_touches},
                      {"noise", NoiseToJson(noise)}});
  record.rms_mm = registration.rms_residual_mm;
  record.sample_count = registration.num_touches;
  ApplyVerdict(record, verdict);

  SolveOutcome outcome;
  outcome.metrics = {{"rms_residual_mm", registration.rms_residual_mm},
                     {"max_residual_mm", registration.max_residual_mm},
                     {"rms_out_of_plane_mm", registration.rms_out_of_plane_mm},
                     {"max_distance_discrepancy_mm", registration.max_distance_discrepancy_mm},
                     {"corner_stddev_mm", corner_stddev_mm},
                     {"chi2_per_dof", verdict.residual_test.chi2_per_dof},
                     {"chi2_critical_per_dof", verdict.residual_test.critical_per_dof},
                     {"sample_count", static_cast<double>(registration.num_touches)}};
  std::vector<storage::ResultRecord> results;
  results.push_back(std::move(record));
  FinishOutcome(outcome, std::move(results), "screen");
  return outcome;
}

// The most polynomial degree a projector result may have: the device state carries up to 21
// terms per axis (ProjectorCorrectionMsg.coefficients, 42 values).
constexpr int kMaxProjectorDegree = 5;

// Options (options_json): degree (of the polynomial after the projective map, 0..5, default 3)
// and noise (ParseNoise; its marker_mm is the per-axis error of reading an intersection against
// the sheet). The stage has no upstream: the grid is read on the screen surface itself.
// Activation: the fit's residuals consistent with marker_mm (chi-square, 2 n - parameters dof)
// and not far below it. rms_mm is the leave-one-out figure, the error at a point the fit did not
// see.
SolveOutcome SolveProjector(const ResolvedJob& job) {
  const JobOptions options(job.job->options_json, {"degree", "noise"});
  const calib::NoiseModel noise = ParseNoise(job, options);
  if (!(noise.marker_mm > 0.0)) {
    options.Fail("noise", "marker_mm must be > 0: it is the projector grid's reading error");
  }
  calib::ProjectorLinearizationOptions fit_options;
  fit_options.polynomial_degree = options.Integer("degree", fit_options.polynomial_degree, 0);
  if (fit_options.polynomial_degree > kMaxProjectorDegree) {
    options.Fail("degree", "at most " + std::to_string(kMaxProjectorDegree) + ", got " +
                               std::to_string(fit_options.polynomial_degree));
  }
  std::vector<calib::GridCorrespondence> grid;
  for (const auto& m : MeasurementsOf<storage::ProjectorGridPoint>(job)) {
    calib::GridCorrespondence g;
    g.measured_mm = Eigen::Vector2d(m.p_measured_mm[0], m.p_measured_mm[1]);
    g.ideal_mm = Eigen::Vector2d(m.p_ideal_mm[0], m.p_ideal_mm[1]);
    grid.push_back(g);
  }
  const calib::ProjectorLinearization fit =
      RunCalibration(job.where, [&] { return calib::FitProjectorCorrection(grid, fit_options); });
  const calib::AcceptanceVerdict verdict = RunCalibration(
      job.where, [&] { return calib::AcceptProjectorLinearization(grid, fit, noise.marker_mm); });
  const calib::ResidualTest& test = verdict.residual_test;

  storage::ResultRecord record = NewRecord(job);
  record.estimate = ToStorageJson(estimates::ProjectorLinearizationToJson(fit));
  record.uncertainty =
      ToStorageJson(estimates::Json{{"leave_one_out_rms_mm", fit.leave_one_out_rms_mm}});
  record.metrics =
      ToStorageJson(estimates::Json{{"rms_uncorrected_mm", fit.rms_uncorrected_mm},
                                    {"rms_projective_mm", fit.rms_projective_mm},
                                    {"rms_corrected_mm", fit.rms_corrected_mm},
                                    {"max_corrected_mm", fit.max_corrected_mm},
                                    {"leave_one_out_rms_mm", fit.leave_one_out_rms_mm}});
  record.solver_options = ToStorageJson(
      estimates::Json{{"degree", fit_options.polynomial_degree}, {"noise", NoiseToJson(noise)}});
  record.rms_mm = fit.leave_one_out_rms_mm;
  record.sample_count = fit.num_points;
  ApplyVerdict(record, verdict);

  SolveOutcome outcome;
  outcome.metrics = {{"rms_uncorrected_mm", fit.rms_uncorrected_mm},
                     {"rms_corrected_mm", fit.rms_corrected_mm},
                     {"leave_one_out_rms_mm", fit.leave_one_out_rms_mm},
                     {"max_corrected_mm", fit.max_corrected_mm},
                     {"chi2_per_dof", test.chi2_per_dof},
                     {"chi2_critical_per_dof", test.critical_per_dof},
                     {"sample_count", static_cast<double>(fit.num_points)}};
  std::vector<storage::ResultRecord> results;
  results.push_back(std::move(record));
  FinishOutcome(outcome, std::move(results), "projector");
  return outcome;
}

}  // namespace colocate::server::solve_detail
