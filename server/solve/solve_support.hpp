#pragma once

#include <Eigen/Geometry>
#include <array>
#include <initializer_list>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "calib/phantom/phantom_model.hpp"
#include "calib/registration/acceptance.hpp"
#include "calib/solver/noise_model.hpp"
#include "calib/solver/solve_deadline.hpp"
#include "calib/tracker/correction_table.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "idl/estimates/estimate_json.hpp"
#include "idl/estimates/phantom_estimates.hpp"
#include "server/solve/noise_model_file.hpp"
#include "server/solve/solve.hpp"
#include "storage/measurements.hpp"
#include "storage/reader.hpp"

// What the per-kind solves of server/solve share: the resolved job, the refusal type that becomes
// an outcome, option parsing, conversions from storage records and result building. Internal to
// server/solve (not installed, not used elsewhere).
namespace colocate::server::solve_detail {

// A refusal of the job, carried up to Solve() and turned into its outcome.
class SolveFailure : public std::runtime_error {
 public:
  SolveFailure(SolveStatus status, const std::string& message)
      : std::runtime_error(message), status_(status) {}
  SolveStatus status() const { return status_; }

 private:
  SolveStatus status_;
};

// A job whose sessions were found and checked (kind, workbench, scope, user and application),
// with their samples loaded in session order, then sequence order.
struct ResolvedJob {
  const SolveJob* job = nullptr;
  const ActivationThresholds* thresholds = nullptr;
  const calib::NoiseModel* noise = nullptr;  // the workbench's declared noise (ParseNoise)
  storage::Reader* reader = nullptr;
  std::vector<storage::SessionInfo> sessions;
  std::vector<storage::Sample> samples;
  storage::ResultSlot slot;  // the slot of the results (eye unset; view sets it per eye)
  // "session 'a'" or "sessions 'a', 'b'": the prefix of data errors.
  std::string where;
};

// Solver options of a job: a JSON object whose keys each kind documents. Unknown keys, wrong
// types and values out of range are refused as kInvalidArgument naming "options_json.<key>".
// A known key whose value is null is as if absent (what a stored result's solver_options
// records for an option not given).
class JobOptions {
 public:
  // Parses `text` (empty = no options) and refuses keys not in `known`.
  JobOptions(const std::string& text, std::initializer_list<std::string_view> known);

  double Number(const std::string& key, double fallback) const;
  // A number > 0.
  double Positive(const std::string& key, double fallback) const;
  int Integer(const std::string& key, int fallback, int min_value) const;
  std::string String(const std::string& key, const std::string& fallback) const;
  bool Bool(const std::string& key, bool fallback) const;
  std::optional<Eigen::Vector3d> Vector3(const std::string& key) const;
  std::optional<double> OptionalNumber(const std::string& key) const;
  const estimates::Json& json() const { return json_; }
  bool Has(const std::string& key) const { return json_.contains(key); }

  [[noreturn]] void Fail(const std::string& key, const std::string& reason) const;

 private:
  estimates::Json json_ = estimates::Json::object();
};

// The declared noise model of a solve: the workbench's (job.noise, `colocate-server
// --noise-model`; calib::NoiseModel's defaults when none), with options_json.noise's figures
// over it, an object of any of tracker_position_mm, tracker_orientation_deg, phantom_tip_mm,
// tip_placement_mm, grid_placement_mm, marker_mm, alignment_angle_deg and
// residual_distortion_mm (per-axis standard deviations; server/solve/noise_model_file.hpp).
// Refuses unknown keys and invalid values as options_json.noise.<key>.
calib::NoiseModel ParseNoise(const ResolvedJob& job, const JobOptions& options);
// The model as the result's solver_options record it (every field, degrees at the edge).
estimates::Json NoiseToJson(const calib::NoiseModel& noise);
// Storage records to geometry. Quaternions are normalised (storage accepts |q| within 1e-3).
Eigen::Isometry3d ToIsometry(const storage::PoseRecord& pose);
inline Eigen::Vector3d ToVector(const std::array<double, 3>& v) { return {v[0], v[1], v[2]}; }

// The samples' measurements of type T, in order.
template <typename T>
std::vector<T> MeasurementsOf(const ResolvedJob& job) {
  std::vector<T> out;
  out.reserve(job.samples.size());
  for (const auto& sample : job.samples) out.push_back(std::get<T>(sample.data));
  return out;
}

// Runs a calib/ call; its std::invalid_argument (degenerate or unusable geometry) becomes
// kDegenerateData "<where>: <message>".
template <typename F>
auto RunCalibration(const std::string& where, F&& calibrate) -> decltype(calibrate()) {
  try {
    return calibrate();
  } catch (const std::invalid_argument& e) {
    throw SolveFailure(SolveStatus::kDegenerateData, where + ": " + e.what());
  } catch (const calib::SolveDeadlineExceeded& e) {
    throw SolveFailure(SolveStatus::kDegenerateData, where + ": " + e.what());
  }
}

// An estimates:: (ordered) JSON value as a storage JSON value.
storage::Json ToStorageJson(const estimates::Json& json);
estimates::Json ToEstimateJson(const storage::Json& json);

// A result of the job's slot, its requested_by and source sessions filled, status candidate.
storage::ResultRecord NewRecord(const ResolvedJob& job);

// The upstream result a raw measurement form needs: the newest active device-scope result of
// `kind` on the job's workbench. Throws SolveFailure kNotFound naming the stage to calibrate
// first ("<why>: calibrate the PHANToM first (colocate solve --kind phantom): workbench 'b' has
// no active phantom result") when there is none.
// Throws SolveFailure kInvalidArgument when two devices of the workbench have an
// active result of `kind` (which one the measurements went through is not guessed).
storage::ResultRecord RequireActiveUpstream(const ResolvedJob& job, storage::ResultKind kind,
                                            const std::string& why);

// The PHANToM model a stored PHANToM result holds; SolveFailure kInternalError naming the result
// and the key when it does not parse.
calib::PhantomModel PhantomModelOf(const storage::ResultRecord& result);

// The active upstream results a raw measurement form composes, found and parsed once per solve.
// Each part is set only when LoadUpstream was asked for its kind.
struct Upstream {
  std::optional<storage::ResultRecord> phantom;
  calib::PhantomModel phantom_model;
  // The covariance of the table's estimated entries, where the result stores one.
  std::optional<estimates::PhantomParameterCovariance> phantom_covariance;
  std::optional<storage::ResultRecord> tracker;
  Eigen::Isometry3d X_phantom_transmitter = Eigen::Isometry3d::Identity();
  std::optional<calib::CorrectionTable> correction;  // transmitter frame
  std::optional<storage::ResultRecord> screen;
  Eigen::Isometry3d X_screen_phantom = Eigen::Isometry3d::Identity();

  // The probe tip in the PHANToM frame from joint readings as the device reports them.
  Eigen::Vector3d TipFromJoints(const std::array<double, 6>& psi_rad) const;
  // A raw tracker reading corrected by the table and expressed in the PHANToM frame.
  Eigen::Isometry3d PhantomFromRaw(const storage::PoseRecord& X_transmitter_receiver) const;
  // The same with whether the reading lies in the table and its predicted position error (mm):
  // outside the grid the reading passes uncorrected and the error is the uncorrected level at its
  // position (calib::TableTrust::FarErrorAt).
  calib::PhantomFramePose CorrectedFromRaw(const storage::PoseRecord& X_transmitter_receiver) const;
  // Lists every loaded result as an input of `record`.
  void RecordInputs(storage::ResultRecord& record) const;
};

// The active results of `kinds` (RequireActiveUpstream each, in the order given), parsed.
Upstream LoadUpstream(const ResolvedJob& job, std::initializer_list<storage::ResultKind> kinds,
                      const std::string& why);

// Refuses joint readings of sample `index` that look like degrees (calib's
// RefuseJointReadingsInDegrees) as kDegenerateData naming the job and the sample.
void RefuseJointReadingsInDegrees(const ResolvedJob& job, std::size_t index,
                                  const std::array<double, 6>& psi_rad);

// Whether the job's samples are in raw form: true when all are, false when none is. A job mixing
// the forms is refused (kInvalidArgument): pre-composed samples went through upstream results the
// result could not name. The refusal reads "<where>: 3 raw (<raw_as>) and 2 pre-composed
// (<composed_as>) <form> samples: ...".
template <typename T, typename IsRaw>
bool AllRawOrNone(const ResolvedJob& job, const std::vector<T>& measurements, IsRaw is_raw,
                  const std::string& form, const std::string& raw_as,
                  const std::string& pre_composed_as) {
  std::size_t raw_count = 0;
  for (const T& m : measurements) raw_count += is_raw(m) ? 1 : 0;
  if (raw_count != 0 && raw_count != measurements.size()) {
    throw SolveFailure(SolveStatus::kInvalidArgument,
                       job.where + ": " + std::to_string(raw_count) + " raw (" + raw_as + ") and " +
                           std::to_string(measurements.size() - raw_count) + " pre-composed (" +
                           pre_composed_as + ") " + form +
                           " samples: solve each form from sessions of its own");
  }
  return raw_count != 0;
}

// One activation check: passes when value <= limit; else the reason "<name> <value> > <limit>".
struct Check {
  std::string name;
  double value = 0.0;
  double limit = 0.0;
};
// Sets record.status to kActive when every check passes, else kCandidate with the failing
// checks' reasons joined by "; " (prefixed by `label` when not empty).
void ApplyChecks(storage::ResultRecord& record, const std::vector<Check>& checks);

// The registration stages' limits from the server's ActivationThresholds.
calib::RegistrationAcceptanceLimits Limits(const ResolvedJob& job);

// Sets record.status (kActive when the verdict accepts, else kCandidate) and status_reason
// (the verdict's reasons) from a stage's verdict, nothing else.
void ApplyStatus(storage::ResultRecord& record, const calib::AcceptanceVerdict& verdict);

// ApplyStatus, and stores the residual test's chi2_per_dof and chi2_critical_per_dof in its
// metrics.
void ApplyVerdict(storage::ResultRecord& record, const calib::AcceptanceVerdict& verdict);

// "0.84" (three significant decimals at most, no trailing zeros beyond two).
std::string FormatFigure(double value);

// Adds `results` to `outcome` and sets its status: kOk when all are active, else
// kValidationFailed with the candidates' reasons in the message.
void FinishOutcome(SolveOutcome& outcome, std::vector<storage::ResultRecord> results,
                   const std::string& label = "");

// The per-kind solves (solve_phantom.cpp, solve_tracker.cpp, solve_hotspot.cpp, solve_view.cpp,
// solve_frames.cpp). Each throws SolveFailure for a refusal.
SolveOutcome SolvePhantom(const ResolvedJob& job);
SolveOutcome SolveTracker(const ResolvedJob& job);
SolveOutcome SolvePivot(const ResolvedJob& job);
SolveOutcome SolveTouch(const ResolvedJob& job);
SolveOutcome SolveView(const ResolvedJob& job);
SolveOutcome SolveWorld(const ResolvedJob& job);
SolveOutcome SolveScreen(const ResolvedJob& job);
SolveOutcome SolveProjector(const ResolvedJob& job);

}  // namespace colocate::server::solve_detail
