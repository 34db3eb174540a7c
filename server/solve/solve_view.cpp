// View calibration as a server solve (paper 4.4): each eye's offset in the head receiver frame
// from alignments, then the head frame and eye separation once both eyes are known, as
// `colocate view eye|head` and the demo run them.
#include <algorithm>
#include <array>
#include <cmath>

#include "calib/registration/eye_calibration.hpp"
#include "calib/registration/head_frame.hpp"
#include "calib/registration/residual_tests.hpp"
#include "idl/estimates/registration_estimates.hpp"
#include "server/solve/solve_support.hpp"
#include "storage/names.hpp"

namespace colocate::server::solve_detail {
namespace {

struct ViewOptions {
  calib::EyeCalibrationOptions eye;
  calib::HeadFrameOptions head;
  std::optional<double> pupillometer_mm;
};

ViewOptions ParseOptions(const JobOptions& options) {
  ViewOptions out;
  out.eye.min_line_spread_rad = calib::DegToRad(
      options.Number("min_spread_deg", calib::RadToDeg(out.eye.min_line_spread_rad)));
  if (out.eye.min_line_spread_rad < 0.0) options.Fail("min_spread_deg", "expected >= 0");
  out.eye.refine = !options.Bool("linear_only", false);
  out.eye.min_alignments = options.Integer("min_alignments", out.eye.min_alignments, 2);
  out.eye.min_marker_tip_distance_mm =
      options.Positive("min_marker_tip_distance_mm", out.eye.min_marker_tip_distance_mm);
  out.pupillometer_mm = options.OptionalNumber("pupillometer_mm");
  if (out.pupillometer_mm && !(*out.pupillometer_mm > 0.0)) {
    options.Fail("pupillometer_mm", "expected a positive number of mm");
  }
  out.head.pupillometer_tolerance_mm =
      options.Positive("tolerance_mm", out.head.pupillometer_tolerance_mm);
  out.head.up_head_receiver = options.Vector3("up").value_or(out.head.up_head_receiver);
  out.head.right_head_receiver =
      options.Vector3("right_axis").value_or(out.head.right_head_receiver);
  if (out.head.up_head_receiver.norm() == 0.0) options.Fail("up", "expected a non-zero vector");
  if (out.head.right_head_receiver.norm() == 0.0) {
    options.Fail("right_axis", "expected a non-zero vector");
  }
  return out;
}

const char* EyeName(storage::Eye eye) { return storage::ToString(eye); }

// One eye's offset, solved now or taken from the user's active result.
struct KnownEye {
  estimates::EyeOffsetFile offset;
  bool active = false;                // solved now and passing, or an active stored result
  std::vector<std::string> sessions;  // where it came from
  std::int64_t sample_count = 0;
  std::optional<std::int64_t> stored_id;
};

// The other eye of the job's user from the active results (the user's own, application-specific
// or not; never a workbench default), or nothing.
std::optional<KnownEye> StoredEye(const ResolvedJob& job, storage::Eye eye) {
  storage::ProfileQuery query;
  query.user = *job.job->user;
  query.application = job.job->application;
  query.workbench = job.job->workbench;
  storage::Profile profile;
  try {
    profile = job.reader->ActiveProfile(query);
  } catch (const std::invalid_argument&) {
    return std::nullopt;  // a user or application without any result yet
  }
  const storage::ProfileEntry* entry = profile.Find(storage::ResultKind::kView, eye);
  if (entry == nullptr || (entry->source != storage::Scope::kUser &&
                           entry->source != storage::Scope::kUserApplication)) {
    return std::nullopt;
  }
  const std::string where = "result " + std::to_string(entry->result.id) + " estimate";
  const estimates::Json json = ToEstimateJson(entry->result.estimate);
  KnownEye known;
  try {
    known.offset = estimates::EyeOffsetFromJson(json, where);
    known.offset.eye = EyeName(eye);
  } catch (const std::exception& e) {
    throw SolveFailure(SolveStatus::kInternalError, std::string("the stored ") + EyeName(eye) +
                                                        " eye does not parse: " + e.what());
  }
  known.active = true;
  known.sessions = entry->result.source_sessions;
  known.sample_count = entry->result.sample_count;
  known.stored_id = entry->result.id;
  return known;
}

// A stored figure >= 0, or 0 when the result does not hold it (a result solved before it was
// stored): the shared error it would add is then left out, as before.
double StoredFigure(const storage::Json& json, std::initializer_list<const char*> path) {
  const storage::Json* at = &json;
  for (const char* key : path) {
    if (!at->is_object() || !at->contains(key)) return 0.0;
    at = &at->at(key);
  }
  if (!at->is_number()) return 0.0;
  const double value = at->get<double>();
  return std::isfinite(value) && value > 0.0 ? value : 0.0;
}

// The corrected tracker's held-out position RMS (3-D, mm): its error where the table holds.
double HeldOutHeadError(const Upstream& upstream) {
  return upstream.tracker ? StoredFigure(upstream.tracker->metrics, {"heldout_position_rms_mm"})
                          : 0.0;
}

// One head reading's share of the head error (3-D, mm): the held-out RMS where the reading lies
// in the table; beyond it (head level, which the link's samples do not reach: issue 11) the
// reading passes uncorrected, and the held-out RMS of corrected readings understates its error,
// so the table's own prediction for it is taken when larger: the uncorrected error level at the
// reading's position (TableTrust::FarErrorAt, the stored range model; a table stored without it
// gives its single far_error_mm, as before).
double HeadReadingError(const calib::PhantomFramePose& corrected, double heldout_mm) {
  if (corrected.in_table || !std::isfinite(corrected.predicted_error_mm)) return heldout_mm;
  return std::max(heldout_mm, corrected.predicted_error_mm);
}

// The upstream stages' own errors, which every alignment of a raw session shares and its
// residuals cannot show (issue 12: the reported uncertainty includes model error): the tool
// tip's from the PHANToM table (its tip sigma, a 3-D RMS) and the screen registration's, which
// moves tip and receiver together (its translation standard deviations). Per-axis figures for
// calib::EyeCalibrationOptions. The head receiver's is set per eye from its readings (the RMS of
// HeadReadingError, 3-D; its white part is counted again, which errs on the safe side).
void SetSharedErrors(const Upstream& upstream, calib::EyeCalibrationOptions& eye) {
  const double per_axis = 1.0 / std::sqrt(3.0);
  if (upstream.phantom) {
    eye.shared_tip_mm =
        StoredFigure(upstream.phantom->metrics, {"acceptance", "tip_std_dev_mm"}) * per_axis;
  }
  // The registration's touch noise alone where stored (covariance_white): its chained part is
  // the table's error, counted above as the tip's.
  if (upstream.screen && upstream.screen->uncertainty.is_object() &&
      upstream.screen->uncertainty.contains("covariance_white")) {
    const Eigen::MatrixXd white = estimates::RequireMatrix(
        ToEstimateJson(upstream.screen->uncertainty), "covariance_white", 6, 6,
        "result " + std::to_string(upstream.screen->id) + " uncertainty");
    eye.shared_frame_mm = std::sqrt(std::max(0.0, white.diagonal().tail<3>().sum() / 3.0));
  } else if (upstream.screen && upstream.screen->uncertainty.is_object() &&
             upstream.screen->uncertainty.contains("translation_mm") &&
             upstream.screen->uncertainty.at("translation_mm").is_array()) {
    double sum = 0.0;
    int count = 0;
    for (const auto& v : upstream.screen->uncertainty.at("translation_mm")) {
      if (v.is_number() && std::isfinite(v.get<double>())) {
        sum += v.get<double>() * v.get<double>();
        ++count;
      }
    }
    if (count == 3) eye.shared_frame_mm = std::sqrt(sum / 3.0);
  }
}

}  // namespace

// Options (options_json): min_spread_deg (default 5), linear_only (false), min_alignments (3),
// min_marker_tip_distance_mm (20), and for the head frame pupillometer_mm (none), tolerance_mm
// (2), up ([0,1,0]) and right_axis ([1,0,0]) in the head receiver frame.
// Results: one per eye present in the sessions (left first), then the eye-less head result when
// both eyes are known (the other eye solved now or the user's active result of that eye).
// noise (ParseNoise). Activation: the tip-to-sight-line residuals consistent with the noise model
// (chi-square, per alignment; the eye-to-line distance grows with the eye's distance from the
// markers and is reported only) and not far below it, the largest eye standard deviation <=
// eye_max_stddev_mm and the eye within eye_max_offset_mm of the receiver; the head result when both
// its eyes are active and the pupillometer (when given) agrees within tolerance_mm.
SolveOutcome SolveView(const ResolvedJob& job) {
  const JobOptions options(
      job.job->options_json,
      {"min_spread_deg", "linear_only", "min_alignments", "min_marker_tip_distance_mm",
       "pupillometer_mm", "tolerance_mm", "up", "right_axis", "noise"});
  const calib::NoiseModel noise = ParseNoise(job, options);
  ViewOptions view_options = ParseOptions(options);

  // Raw alignments are composed into the screen frame with the active results: the head
  // reading corrected and registered (tracker), the probe tip from the joint readings (PHANToM),
  // both through X_screen_phantom (screen); the marker is already on the screen.
  const std::vector<storage::EyeAlignment> measurements =
      MeasurementsOf<storage::EyeAlignment>(job);
  const bool raw = AllRawOrNone(
      job, measurements, [](const auto& m) { return m.raw; }, "eye-alignment",
      "head readings and joint readings", "one frame");
  const Upstream upstream =
      raw ? LoadUpstream(job,
                         {storage::ResultKind::kPhantom, storage::ResultKind::kScreen,
                          storage::ResultKind::kTracker},
                         job.where + ": eye alignments are raw readings")
          : Upstream{};
  if (raw) SetSharedErrors(upstream, view_options.eye);
  std::array<std::vector<calib::EyeAlignment>, 2> alignments;
  // Per eye: the sum of the squared head reading errors (HeadReadingError) and how many head
  // readings lie outside the tracker's table.
  std::array<double, 2> head_error_mm2{0.0, 0.0};
  std::array<int, 2> head_outside_table{0, 0};
  for (std::size_t i = 0; i < measurements.size(); ++i) {
    const storage::EyeAlignment& m = measurements[i];
    auto& eye_alignments = alignments[m.eye == storage::Eye::kLeft ? 0 : 1];
    if (!raw) {
      eye_alignments.push_back(
          {ToIsometry(m.X_frame_head), ToVector(m.p_marker_mm), ToVector(m.p_tip_mm)});
      continue;
    }
    RefuseJointReadingsInDegrees(job, i, m.psi_rad);
    const Eigen::Isometry3d& X_screen_phantom = upstream.X_screen_phantom;
    const calib::PhantomFramePose head = upstream.CorrectedFromRaw(m.X_frame_head);
    const int k = m.eye == storage::Eye::kLeft ? 0 : 1;
    const double head_error_mm = HeadReadingError(head, HeldOutHeadError(upstream));
    head_error_mm2[k] += head_error_mm * head_error_mm;
    if (!head.in_table) ++head_outside_table[k];
    eye_alignments.push_back({X_screen_phantom * head.X_phantom_receiver, ToVector(m.p_marker_mm),
                              X_screen_phantom * upstream.TipFromJoints(m.psi_rad)});
  }

  SolveOutcome outcome;
  std::vector<storage::ResultRecord> results;
  std::array<std::optional<KnownEye>, 2> known;
  for (const storage::Eye eye : {storage::Eye::kLeft, storage::Eye::kRight}) {
    const int k = eye == storage::Eye::kLeft ? 0 : 1;
    if (alignments[k].empty()) continue;
    const std::string name = EyeName(eye);
    calib::EyeCalibrationOptions eye_options = view_options.eye;
    if (raw) {
      eye_options.shared_head_mm =
          std::sqrt(head_error_mm2[k] / static_cast<double>(alignments[k].size()) / 3.0);
    }
    const calib::EyeCalibration calibration = RunCalibration(job.where + ", " + name + " eye", [&] {
      return calib::CalibrateEye(alignments[k], eye_options);
    });
    storage::ResultRecord record = NewRecord(job);
    upstream.RecordInputs(record);
    record.slot.eye = eye;
    const estimates::Json json = estimates::EyeCalibrationToJson(calibration, name);
    record.estimate = ToStorageJson(json);
    record.uncertainty = ToStorageJson(
        estimates::Json{{"eye_offset_stddev_mm", json.at("eye_offset_stddev_mm")},
                        {"eye_offset_covariance_mm2", json.at("eye_offset_covariance_mm2")}});
    record.metrics = ToStorageJson(
        estimates::Json{{"rms_eye_to_line_mm", calibration.rms_eye_to_line_mm},
                        {"max_eye_to_line_mm", calibration.max_eye_to_line_mm},
                        {"rms_tip_to_sight_line_mm", calibration.rms_tip_to_sight_line_mm},
                        {"line_spread_deg", json.at("line_spread_deg")},
                        {"condition_number", calibration.condition_number},
                        {"head_readings_outside_table", head_outside_table[k]}});
    record.solver_options = ToStorageJson(
        estimates::Json{{"min_spread_deg", calib::RadToDeg(eye_options.min_line_spread_rad)},
                        {"linear_only", !eye_options.refine},
                        {"min_alignments", eye_options.min_alignments},
                        {"min_marker_tip_distance_mm", eye_options.min_marker_tip_distance_mm},
                        {"shared_tip_mm", eye_options.shared_tip_mm},
                        {"shared_head_mm", eye_options.shared_head_mm},
                        {"shared_frame_mm", eye_options.shared_frame_mm},
                        {"noise", NoiseToJson(noise)}});
    record.rms_mm = calibration.rms_eye_to_line_mm;
    record.sample_count = calibration.num_alignments;
    const double max_stddev = calibration.eye_stddev_mm.maxCoeff();
    const calib::AcceptanceVerdict verdict = RunCalibration(job.where + ", " + name + " eye", [&] {
      return calib::AcceptEye(calibration, alignments[k], noise, Limits(job));
    });
    ApplyVerdict(record, verdict);
    const calib::ResidualTest& test = verdict.residual_test;
    outcome.metrics.push_back({name + "_chi2_per_dof", test.chi2_per_dof});
    outcome.metrics.push_back({name + "_rms_eye_to_line_mm", calibration.rms_eye_to_line_mm});
    outcome.metrics.push_back(
        {name + "_rms_tip_to_sight_line_mm", calibration.rms_tip_to_sight_line_mm});
    outcome.metrics.push_back({name + "_eye_stddev_mm", max_stddev});
    outcome.metrics.push_back({name + "_line_spread_rad", calibration.line_spread_rad});
    outcome.metrics.push_back({name + "_sample_count", calibration.num_alignments});
    KnownEye solved;
    solved.offset = {name, calibration.p_receiver_eye, calibration.covariance_mm2};
    solved.active = record.status == storage::ResultStatus::kActive;
    solved.sessions = job.job->sessions;
    solved.sample_count = calibration.num_alignments;
    known[k] = solved;
    results.push_back(std::move(record));
  }

  for (const storage::Eye eye : {storage::Eye::kLeft, storage::Eye::kRight}) {
    const int k = eye == storage::Eye::kLeft ? 0 : 1;
    if (!known[k]) known[k] = StoredEye(job, eye);
  }
  if (!known[0] || !known[1]) {
    const char* missing = known[0] ? "right" : "left";
    outcome.warnings.push_back(std::string("no ") + missing + " eye for user '" + *job.job->user +
                               "' yet: the head frame and eye separation follow when it is "
                               "solved");
    FinishOutcome(outcome, std::move(results), "view");
    return outcome;
  }

  const KnownEye& left = *known[0];
  const KnownEye& right = *known[1];
  std::string head_where = "head frame (left eye from ";
  head_where += left.stored_id ? "result " + std::to_string(*left.stored_id) : job.where;
  head_where += ", right eye from ";
  head_where += right.stored_id ? "result " + std::to_string(*right.stored_id) : job.where;
  head_where += ")";
  const calib::HeadFrame head = RunCalibration(head_where, [&] {
    return calib::ComputeHeadFrame(left.offset.p_receiver_eye, left.offset.covariance_mm2,
                                   right.offset.p_receiver_eye, right.offset.covariance_mm2,
                                   view_options.pupillometer_mm, view_options.head);
  });
  storage::ResultRecord record = NewRecord(job);
  upstream.RecordInputs(record);
  const estimates::Json json = estimates::HeadFrameToJson(head, left.offset, right.offset);
  record.estimate = ToStorageJson(json);
  record.uncertainty =
      ToStorageJson(estimates::Json{{"eye_separation_stddev_mm", head.eye_separation_stddev_mm}});
  record.metrics =
      ToStorageJson(estimates::Json{{"eye_separation_mm", head.eye_separation_mm},
                                    {"eye_separation_stddev_mm", head.eye_separation_stddev_mm}});
  record.solver_options = ToStorageJson(estimates::Json{
      {"pupillometer_mm", view_options.pupillometer_mm
                              ? estimates::Json(*view_options.pupillometer_mm)
                              : estimates::Json(nullptr)},
      {"tolerance_mm", view_options.head.pupillometer_tolerance_mm},
      {"up", estimates::Vector3ToJson(view_options.head.up_head_receiver)},
      {"right_axis", estimates::Vector3ToJson(view_options.head.right_head_receiver)}});
  record.source_sessions.clear();
  for (const KnownEye* eye : {&left, &right}) {
    for (const auto& s : eye->sessions) {
      if (std::find(record.source_sessions.begin(), record.source_sessions.end(), s) ==
          record.source_sessions.end()) {
        record.source_sessions.push_back(s);
      }
    }
  }
  record.sample_count = left.sample_count + right.sample_count;
  std::vector<Check> checks;
  if (head.pupillometer_mm) {
    checks.push_back({"pupillometer_difference_mm", std::abs(head.pupillometer_difference_mm),
                      view_options.head.pupillometer_tolerance_mm});
  }
  ApplyChecks(record, checks);
  std::string eye_reasons;
  if (!left.active) eye_reasons = "the left eye is a candidate";
  if (!right.active) {
    eye_reasons += (eye_reasons.empty() ? "" : "; ") + std::string("the right eye is a candidate");
  }
  if (!eye_reasons.empty()) {
    record.status = storage::ResultStatus::kCandidate;
    record.status_reason =
        record.status_reason.empty() ? eye_reasons : record.status_reason + "; " + eye_reasons;
  }
  outcome.metrics.push_back({"eye_separation_mm", head.eye_separation_mm});
  outcome.metrics.push_back({"eye_separation_stddev_mm", head.eye_separation_stddev_mm});
  if (head.pupillometer_mm) {
    outcome.metrics.push_back({"pupillometer_difference_mm", head.pupillometer_difference_mm});
  }
  results.push_back(std::move(record));
  FinishOutcome(outcome, std::move(results), "view");
  return outcome;
}

}  // namespace colocate::server::solve_detail
