#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "calib/solver/noise_model.hpp"
#include "storage/reader.hpp"
#include "storage/results.hpp"

// The server's solves: measurements read from storage, the calibration of calib/ run on them,
// and the results to store, each marked active when its validation passes the thresholds of its
// kind or a candidate with the reason. No DDS and no writes here: the caller stores the results
// (storage::Store::StoreResult) and replies.
namespace colocate::server {

enum class SolveStatus {
  kOk,                // solved; every result passed its thresholds (stored active)
  kInvalidArgument,   // malformed job: bad options_json/model_json, a session of another kind ...
  kNotFound,          // unknown session, or nothing to start from (no PHANToM model)
  kDegenerateData,    // the measurements do not determine the solution (calib refused them)
  kValidationFailed,  // solved, but at least one result stays a candidate (reason given)
  kInternalError,     // anything else (message says what)
};
const char* ToString(SolveStatus status);

// What to solve. Scope of the results follows user/application: neither -> device scope (the
// device of the sessions, which must then all share one device); user -> user; application ->
// application; both -> user+application. phantom, tracker, screen and projector are device-only;
// view needs a user; world needs an application. Sessions and the job's owner: a session recorded
// for a user (or application) only serves results of that same user (application): recorded for
// 'alice', it cannot become 'bob''s result nor a device default (refused, naming the session and
// suggesting the user). A session recorded without a user (application) may serve any scope. Every
// session must be of the workbench. Options (options_json keys) per kind are documented above each
// kind's solve in server/solve/solve_{phantom,tracker,hotspot,view,frames}.cpp; a summary:
//   phantom  validate ("every-third" default, "kfold:K", "none"), loss, on_unidentifiable,
//            condition_warning, outlier_factor, max_iterations, max_solve_seconds, noise,
//            and its acceptance limits
//   tracker  near_mm, min_near, spacing_mm, smoothing, min_support, regions, noise,
//            position_sigma_mm, orientation_sigma_deg, holdout_every, margin_mm, fade_mm,
//            near_distortion_*, max_solve_seconds
//   every kind that tests residuals takes noise (the workbench's model, key by key)
//   pivot    loss, min_spread_deg, outlier_threshold_mm, min_poses;   touch  min_touches
//   view     min_spread_deg, linear_only, min_alignments, min_marker_tip_distance_mm,
//            pupillometer_mm, tolerance_mm, up, right_axis
//   world    min_angle_deg;   screen  width_mm, height_mm, max_discrepancy_mm,
//            min_touches;   projector  degree, noise
struct SolveJob {
  storage::ResultKind kind = storage::ResultKind::kPhantom;
  std::vector<std::string> sessions;  // >= 1, each of the measurement kind of `kind`
  std::string workbench;              // every session must belong to it
  std::optional<std::string> user;
  std::optional<std::string> application;
  std::string mode = "full";  // PHANToM only: "offsets" or "full"
  // PHANToM only: MODEL.json text to start from; empty = the workbench's active PHANToM model.
  std::string model_json;
  // Solver options overriding the defaults, a JSON object (kinds document their keys, unknown
  // keys are refused); empty = none.
  std::string options_json;
  std::string requested_by;
};

// The most samples one solve reads (all its sessions together); more is refused as
// kInvalidArgument before anything is loaded, so a flood of recorded samples cannot exhaust the
// server's memory (the PHANToM observability analysis holds a dense 3n x p Jacobian). PHANToM
// 10,000 (the paper's grids have about 60 points); tracker 200,000 (a dense sweep of the
// workbench is ~5,000); the other kinds 10,000.
std::int64_t MaxSolveSamples(storage::ResultKind kind);

// Validation thresholds for activating a result (else it stays a candidate). Defaults are the
// product's accuracy target ("within a millimetre or two").
// Pivot, touch and view residuals are not gated here in millimetres: they are tested against
// the declared noise model (calib/solver/noise_model.hpp, the solves' `noise` option).
struct ActivationThresholds {
  double phantom_heldout_rms_mm = 2.0;       // every-third held-out tip distance RMS
  double tracker_fit_rms_mm = 2.0;           // held-out corrected position RMS
  double tracker_orientation_rms_deg = 1.0;  // held-out corrected orientation RMS
  double hotspot_max_stddev_mm = 1.0;        // largest tip standard deviation
  double eye_max_stddev_mm = 3.0;            // largest eye standard deviation
  // Plausibility: an eye lies within a head's reach of the head receiver (a receiver on the
  // glasses or the head band: ~50-120 mm), a tip within a tool's reach of its receiver. Beyond
  // them the measurements were not what the solve assumed (unchained alignments, a pivot in
  // inches, pooled landmarks).
  double eye_max_offset_mm = 150.0;  // |p_receiver_eye|
  double tip_max_offset_mm = 400.0;  // |p_receiver_tip| of a pivot or touch hotspot
  // Predicted error (3D RMS) at the screen's corners from the registration's covariance; the
  // residuals themselves are tested against the declared noise (chi-square).
  double screen_corner_stddev_mm = 1.5;
  // Predicted error (3D RMS) over a world frame's workspace (origin and 150 mm along each axis)
  // from the declared touch noise; repeated origins are tested against it (chi-square).
  double world_point_stddev_mm = 3.0;
};

struct SolveOutcome {
  SolveStatus status = SolveStatus::kOk;
  std::string message;  // for errors: "<field or session>: <reason>"
  // The results to store, in order (for view: each eye solved, then the eye-less head result
  // when both eyes are known: solved now, or the other eye's active result of the same user;
  // with one eye only, that eye's result and a warning). status is kActive or kCandidate (with
  // status_reason "<figure> <value> > <threshold>");
  // created_us 0 (the caller stamps it); requested_by and source_sessions filled.
  std::vector<storage::ResultRecord> results;
  // Figures of merit with the unit in the name (heldout_rms_mm, condition_number, ...).
  // For view, per eye with the eye's name first (left_rms_eye_to_line_mm).
  std::vector<std::pair<std::string, double>> metrics;
  std::vector<std::string> warnings;  // observability, unidentifiable parameters, outliers, ...
};

// Runs `job` against the committed state `reader` sees. Never throws for bad input or bad data
// (that is an outcome); throws only std::bad_alloc and the like.
// workbench_noise is the workbench's declared device noise (ServerOptions::noise_model), which
// every solve's residual tests are against unless its `noise` option overrides a figure.
SolveOutcome Solve(storage::Reader& reader, const SolveJob& job,
                   const ActivationThresholds& thresholds = {},
                   const calib::NoiseModel& workbench_noise = {});

}  // namespace colocate::server
