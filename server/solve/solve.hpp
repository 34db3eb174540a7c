#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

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
  kNotFound,          // unknown session, or nothing to start from (no model, no other eye)
  kDegenerateData,    // the measurements do not determine the solution (calib refused them)
  kValidationFailed,  // solved, but at least one result stays a candidate (reason given)
  kInternalError,     // anything else (message says what)
};
const char* ToString(SolveStatus status);

// What to solve. Scope of the results follows user/application: neither -> device scope (the
// device of the sessions); user -> user; application -> application; both -> user+application.
// phantom, tracker and screen are device-only; view needs a user; world needs an application.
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

// Validation thresholds for activating a result (else it stays a candidate). Defaults are the
// product's accuracy target ("within a millimetre or two").
struct ActivationThresholds {
  double phantom_heldout_rms_mm = 2.0;  // every-third held-out tip distance RMS
  double tracker_fit_rms_mm = 2.0;      // corrected position RMS after the correction table
  double hotspot_rms_mm = 2.0;          // pivot/touch residual RMS
  double hotspot_max_stddev_mm = 1.0;   // largest tip standard deviation
  double eye_rms_mm = 3.0;              // eye-to-line RMS
  double eye_max_stddev_mm = 3.0;       // largest eye standard deviation
  double screen_rms_mm = 2.0;           // screen registration residual RMS
};

struct SolveOutcome {
  SolveStatus status = SolveStatus::kOk;
  std::string message;  // for errors: "<field or session>: <reason>"
  // The results to store, in order (for view: each eye solved, then the eye-less head result
  // when both eyes are known). status is kActive or kCandidate (with status_reason);
  // created_us 0 (the caller stamps it); requested_by and source_sessions filled.
  std::vector<storage::ResultRecord> results;
  // Figures of merit with the unit in the name (heldout_rms_mm, condition_number, ...).
  std::vector<std::pair<std::string, double>> metrics;
  std::vector<std::string> warnings;
};

// Runs `job` against the committed state `reader` sees. Never throws for bad input or bad data
// (that is an outcome); throws only std::bad_alloc and the like.
SolveOutcome Solve(storage::Reader& reader, const SolveJob& job,
                   const ActivationThresholds& thresholds = {});

}  // namespace colocate::server
