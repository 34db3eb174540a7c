// Shared parts of the server's solves: options, conversions and result building.
#include "server/solve/solve_support.hpp"

#include "calib/geometry/rotation.hpp"
#include "calib/phantom/phantom_calibration.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "idl/estimates/phantom_estimates.hpp"
#include "idl/estimates/tracker_estimates.hpp"
#include "storage/names.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

namespace colocate::server::solve_detail {
namespace {

const std::string kOptions = "options_json";

std::string KnownList(std::initializer_list<std::string_view> known) {
  std::string list;
  for (const auto& k : known) list += (list.empty() ? "" : ", ") + std::string(k);
  return list.empty() ? "none" : list;
}

}  // namespace

JobOptions::JobOptions(const std::string& text, std::initializer_list<std::string_view> known) {
  if (text.empty()) return;
  try {
    json_ = estimates::Json::parse(text);
  } catch (const estimates::Json::exception& e) {  // syntax errors and number overflow alike
    throw SolveFailure(SolveStatus::kInvalidArgument,
                       kOptions + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  if (!json_.is_object()) {
    throw SolveFailure(SolveStatus::kInvalidArgument, kOptions + ": expected a JSON object");
  }
  for (const auto& item : json_.items()) {
    bool found = false;
    for (const auto& k : known) found = found || item.key() == k;
    if (!found) {
      throw SolveFailure(SolveStatus::kInvalidArgument, kOptions + ": unknown key '" + item.key() +
                                                            "' (known: " + KnownList(known) + ")");
    }
  }
  // A stored result records an option that was not given as null (pupillometer_mm of a head
  // frame): re-solving with the stored options must mean the same as not giving it.
  for (auto it = json_.begin(); it != json_.end();) {
    it = it->is_null() ? json_.erase(it) : std::next(it);
  }
}

void JobOptions::Fail(const std::string& key, const std::string& reason) const {
  throw SolveFailure(SolveStatus::kInvalidArgument, kOptions + "." + key + ": " + reason);
}

std::optional<double> JobOptions::OptionalNumber(const std::string& key) const {
  if (!json_.contains(key)) return std::nullopt;
  const estimates::Json& v = json_.at(key);
  if (!v.is_number()) Fail(key, "expected a number");
  const double value = v.get<double>();
  if (!std::isfinite(value)) Fail(key, "expected a finite number");
  return value;
}

double JobOptions::Number(const std::string& key, double fallback) const {
  return OptionalNumber(key).value_or(fallback);
}

double JobOptions::Positive(const std::string& key, double fallback) const {
  const double value = Number(key, fallback);
  if (!(value > 0.0)) Fail(key, "expected a positive number, got " + FormatFigure(value));
  return value;
}

int JobOptions::Integer(const std::string& key, int fallback, int min_value) const {
  if (!json_.contains(key)) return fallback;
  const estimates::Json& v = json_.at(key);
  if (!v.is_number_integer()) Fail(key, "expected an integer");
  const auto value = v.get<std::int64_t>();
  if (value < min_value || value > std::numeric_limits<int>::max()) {
    Fail(key, "expected an integer of at least " + std::to_string(min_value) + ", got " +
                  std::to_string(value));
  }
  return static_cast<int>(value);
}

std::string JobOptions::String(const std::string& key, const std::string& fallback) const {
  if (!json_.contains(key)) return fallback;
  const estimates::Json& v = json_.at(key);
  if (!v.is_string()) Fail(key, "expected a string");
  return v.get<std::string>();
}

bool JobOptions::Bool(const std::string& key, bool fallback) const {
  if (!json_.contains(key)) return fallback;
  const estimates::Json& v = json_.at(key);
  if (!v.is_boolean()) Fail(key, "expected true or false");
  return v.get<bool>();
}

std::optional<Eigen::Vector3d> JobOptions::Vector3(const std::string& key) const {
  if (!json_.contains(key)) return std::nullopt;
  try {
    return estimates::RequireVector3(json_, key, kOptions);
  } catch (const std::exception& e) {
    throw SolveFailure(SolveStatus::kInvalidArgument, e.what());
  }
}

Eigen::Isometry3d ToIsometry(const storage::PoseRecord& pose) {
  Eigen::Quaterniond q(pose.q_wxyz[0], pose.q_wxyz[1], pose.q_wxyz[2], pose.q_wxyz[3]);
  q.normalize();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.toRotationMatrix();
  X.translation() = ToVector(pose.p_mm);
  return X;
}

storage::Json ToStorageJson(const estimates::Json& json) {
  return storage::Json::parse(json.dump());
}
estimates::Json ToEstimateJson(const storage::Json& json) {
  return estimates::Json::parse(json.dump());
}

storage::ResultRecord NewRecord(const ResolvedJob& job) {
  storage::ResultRecord record;
  record.slot = job.slot;
  record.source_sessions = job.job->sessions;
  record.requested_by = job.job->requested_by;
  record.status = storage::ResultStatus::kCandidate;
  return record;
}

calib::PhantomModel PhantomModelOf(const storage::ResultRecord& result) {
  const std::string where = "result " + std::to_string(result.id) + " estimate";
  try {
    return estimates::ParsePhantomModel(ToEstimateJson(result.estimate), where);
  } catch (const std::exception& e) {
    throw SolveFailure(SolveStatus::kInternalError,
                       std::string("the active PHANToM result does not parse: ") + e.what());
  }
}

storage::ResultRecord RequireActiveUpstream(const ResolvedJob& job, storage::ResultKind kind,
                                            const std::string& why) {
  storage::HistoryFilter filter;
  filter.kind = kind;
  filter.status = storage::ResultStatus::kActive;
  filter.limit = 10000;
  std::optional<storage::ResultRecord> found;
  const std::string stage = storage::ToString(kind);
  for (const auto& result : job.reader->History(filter).results) {  // newest first
    if (result.slot.scope != storage::Scope::kDevice ||
        result.slot.workbench != job.job->workbench) {
      continue;
    }
    if (found && found->slot.device != result.slot.device) {
      // Which device's calibration the measurements went through is not ours to guess.
      throw SolveFailure(SolveStatus::kInvalidArgument,
                         why + ": workbench '" + job.job->workbench + "' has active " + stage +
                             " results of two devices ('" + found->slot.device + "', '" +
                             result.slot.device + "'): roll one back first");
    }
    if (!found) found = result;
  }
  if (found) return *found;
  const std::string stage_name = kind == storage::ResultKind::kPhantom   ? "the PHANToM"
                                 : kind == storage::ResultKind::kTracker ? "the tracker"
                                 : kind == storage::ResultKind::kScreen  ? "the screen"
                                                                         : stage;
  throw SolveFailure(SolveStatus::kNotFound, why + ": calibrate " + stage_name +
                                                 " first (colocate solve --kind " + stage +
                                                 "): workbench '" + job.job->workbench +
                                                 "' has no active " + stage + " result");
}

Eigen::Vector3d Upstream::TipFromJoints(const std::array<double, 6>& psi_rad) const {
  return calib::TipPositionFromReadings(phantom_model, psi_rad);
}

Eigen::Isometry3d Upstream::PhantomFromRaw(
    const storage::PoseRecord& X_transmitter_receiver) const {
  return CorrectedFromRaw(X_transmitter_receiver).X_phantom_receiver;
}

calib::PhantomFramePose Upstream::CorrectedFromRaw(
    const storage::PoseRecord& X_transmitter_receiver) const {
  return calib::CorrectToPhantomFrame(correction->View(), X_phantom_transmitter,
                                      ToIsometry(X_transmitter_receiver));
}

void Upstream::RecordInputs(storage::ResultRecord& record) const {
  for (const auto* input : {&phantom, &tracker, &screen}) {
    if (*input) record.inputs[(*input)->slot.kind] = (*input)->id;
  }
}

void RefuseJointReadingsInDegrees(const ResolvedJob& job, std::size_t index,
                                  const std::array<double, 6>& psi_rad) {
  RunCalibration(job.where, [&] {
    calib::RefuseJointReadingsInDegrees(psi_rad, "sample " + std::to_string(index));
    return 0;
  });
}

Upstream LoadUpstream(const ResolvedJob& job, std::initializer_list<storage::ResultKind> kinds,
                      const std::string& why) {
  Upstream upstream;
  for (const storage::ResultKind kind : kinds) {
    if (kind != storage::ResultKind::kPhantom && kind != storage::ResultKind::kTracker &&
        kind != storage::ResultKind::kScreen) {
      throw std::logic_error(std::string("LoadUpstream: ") + storage::ToString(kind) +
                             " is not an upstream stage");
    }
    storage::ResultRecord result = RequireActiveUpstream(job, kind, why);
    if (result.stale) {
      // A result computed through it would be stale the moment it is stored.
      throw SolveFailure(SolveStatus::kInvalidArgument,
                         why + ": the active " + storage::ToString(kind) + " result " +
                             std::to_string(result.id) +
                             " is stale (computed with an upstream result that was replaced): "
                             "colocate rederive --kind " +
                             storage::ToString(kind) + " first");
    }
    const std::string where = "result " + std::to_string(result.id) + " estimate";
    const estimates::Json json = ToEstimateJson(result.estimate);
    try {
      estimates::RequireFormVersion(json, where);
      switch (kind) {
        case storage::ResultKind::kPhantom:
          upstream.phantom_model = PhantomModelOf(result);
          upstream.phantom_covariance = estimates::PhantomCovarianceFromUncertainty(
              ToEstimateJson(result.uncertainty),
              "result " + std::to_string(result.id) + " uncertainty");
          upstream.phantom = std::move(result);
          break;
        case storage::ResultKind::kTracker: {
          estimates::LoadedTrackerCalibration loaded =
              estimates::TrackerCalibrationFromJson(json, where);
          upstream.X_phantom_transmitter = loaded.X_phantom_transmitter;
          upstream.correction = std::move(loaded.table);
          upstream.tracker = std::move(result);
          break;
        }
        case storage::ResultKind::kScreen: {
          upstream.X_screen_phantom =
              estimates::RequireRigidMatrix(json, "X_screen_phantom", where);
          upstream.screen = std::move(result);
          break;
        }
        default:
          break;  // refused above
      }
    } catch (const SolveFailure&) {
      throw;
    } catch (const std::exception& e) {
      throw SolveFailure(SolveStatus::kInternalError, std::string("the active ") +
                                                          storage::ToString(kind) +
                                                          " result does not parse: " + e.what());
    }
  }
  return upstream;
}

// One format for every figure a reason names, the stages' verdicts' (calib) and the server's.
std::string FormatFigure(double value) { return calib::FormatAcceptanceFigure(value); }

void ApplyChecks(storage::ResultRecord& record, const std::vector<Check>& checks) {
  std::string reasons;
  for (const Check& check : checks) {
    if (check.value <= check.limit) continue;
    reasons += (reasons.empty() ? "" : "; ") + check.name + " " + FormatFigure(check.value) +
               " > " + FormatFigure(check.limit);
  }
  record.status =
      reasons.empty() ? storage::ResultStatus::kActive : storage::ResultStatus::kCandidate;
  record.status_reason = reasons;
}

calib::NoiseModel ParseNoise(const ResolvedJob& job, const JobOptions& options) {
  const calib::NoiseModel workbench = job.noise != nullptr ? *job.noise : calib::NoiseModel{};
  if (!options.Has("noise")) return workbench;
  try {
    return NoiseModelFromJson(options.json().at("noise"), workbench, kOptions + ".noise",
                              kOptions + ".noise.");
  } catch (const std::invalid_argument& e) {
    throw SolveFailure(SolveStatus::kInvalidArgument, e.what());
  }
}

estimates::Json NoiseToJson(const calib::NoiseModel& noise) { return NoiseModelToJson(noise); }

calib::RegistrationAcceptanceLimits Limits(const ResolvedJob& job) {
  calib::RegistrationAcceptanceLimits limits;
  limits.max_tip_stddev_mm = job.thresholds->hotspot_max_stddev_mm;
  limits.max_tip_offset_mm = job.thresholds->tip_max_offset_mm;
  limits.max_eye_stddev_mm = job.thresholds->eye_max_stddev_mm;
  limits.max_eye_offset_mm = job.thresholds->eye_max_offset_mm;
  limits.max_screen_corner_stddev_mm = job.thresholds->screen_corner_stddev_mm;
  limits.max_world_point_stddev_mm = job.thresholds->world_point_stddev_mm;
  return limits;
}

void ApplyStatus(storage::ResultRecord& record, const calib::AcceptanceVerdict& verdict) {
  record.status =
      verdict.accepted() ? storage::ResultStatus::kActive : storage::ResultStatus::kCandidate;
  record.status_reason = verdict.Reasons();
}

void ApplyVerdict(storage::ResultRecord& record, const calib::AcceptanceVerdict& verdict) {
  record.metrics["chi2_per_dof"] = verdict.residual_test.chi2_per_dof;
  record.metrics["chi2_critical_per_dof"] = verdict.residual_test.critical_per_dof;
  ApplyStatus(record, verdict);
}

void FinishOutcome(SolveOutcome& outcome, std::vector<storage::ResultRecord> results,
                   const std::string& label) {
  std::string message;
  for (const auto& r : results) {
    if (r.status == storage::ResultStatus::kActive) continue;
    std::string name = storage::ToString(r.slot.kind);
    if (r.slot.eye)
      name += std::string(" ") + storage::ToString(*r.slot.eye) + " eye";
    else if (r.slot.kind == storage::ResultKind::kView)
      name += " head";
    message += (message.empty() ? "" : "; ") + name + ": " + r.status_reason;
  }
  outcome.results = std::move(results);
  if (message.empty()) {
    outcome.status = SolveStatus::kOk;
  } else {
    outcome.status = SolveStatus::kValidationFailed;
    outcome.message = (label.empty() ? "" : label + ": ") + "kept as a candidate: " + message;
  }
}

}  // namespace colocate::server::solve_detail
