#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "storage/measurements.hpp"

namespace colocate::storage {

using Json = nlohmann::json;

// What a result calibrates; names as `colocate solve --kind` spells them.
enum class ResultKind { kPhantom, kTracker, kPivot, kTouch, kView, kWorld, kScreen, kProjector };
constexpr int kResultKindCount = 8;

// Whom a result applies to. A device result is the workbench default; user results follow the
// user into every application; application results are the application's default for everyone;
// user+application results are the most specific.
enum class Scope { kDevice, kUser, kApplication, kUserApplication };

// Lifecycle: a result is stored as a candidate (or directly active); activation retires the
// previously active result of the same slot; a retired result can be re-activated.
enum class ResultStatus { kCandidate, kActive, kRetired };

// The slot a result belongs to. Exactly one result per slot is active at a time (enforced by a
// unique index in the database). Invariants, checked on store: `workbench` and `device` are set
// exactly for Scope::kDevice; `user` for kUser and kUserApplication; `application` for
// kApplication and kUserApplication; `eye` only for ResultKind::kView (a view result without an
// eye is the combined head result: head frame and eye separation).
struct ResultSlot {
  ResultKind kind = ResultKind::kPhantom;
  Scope scope = Scope::kDevice;
  std::string workbench;
  std::string device;
  std::string user;
  std::string application;
  std::optional<Eye> eye;
};

// A calibration result with where it came from. The JSON members vary by kind (they are stored
// as JSON text; every number must be finite); rms_mm and sample_count are typed columns for
// filtering. Times are integer microseconds since the Unix epoch, UTC.
struct ResultRecord {
  std::int64_t id = 0;  // assigned on store
  ResultSlot slot;
  Json estimate = Json::object();
  Json uncertainty = Json::object();
  Json metrics = Json::object();
  Json solver_options = Json::object();
  std::optional<double> rms_mm;
  std::int64_t sample_count = 0;
  std::vector<std::string> source_sessions;  // session names the result was computed from
  std::string requested_by;
  std::int64_t created_us = 0;
  ResultStatus status = ResultStatus::kCandidate;
  std::string status_reason;                // why it is a candidate / was retired (schema v2)
  std::optional<std::int64_t> replaced_id;  // the result this one replaced when last activated
  // Provenance (schema v3): the upstream results this one was computed with, by kind (e.g. a
  // tracker result from raw joint readings: {phantom: 12}). Empty for a result from
  // pre-composed measurements, which is never stale.
  std::map<ResultKind, std::int64_t> inputs;
  // Derived when read, never stored: some upstream result, an input or an input's input, is no
  // longer active (an upstream stage was re-calibrated or rolled back since), so this result was
  // computed with a superseded one, directly or through a stage that was.
  bool stale = false;
  // Derived when read, never stored: the device a pivot or touch result's source sessions were
  // recorded with, when they all name one ("" otherwise, and for other kinds). HotspotTool reads
  // it: it is the tool a user's or an application's hotspot belongs to.
  std::string tool;
  // Derived when read by Reader::History and Reader::GetResult, never stored: the actor of the
  // newest audit entry that changed this result (its store, an activation or rollback that made
  // it active or replaced it, its retirement). With DDS-Security the server writes the
  // authenticated certificate subject there, so the history names who did it.
  std::string lifecycle_actor;
};

// The tool a pivot or touch result's hotspot belongs to (HotspotMsg.tool): the slot's device for
// a device result; for a user's or an application's, the device its sessions were recorded with
// (ResultRecord::tool), or "stylus" when that is not one device (a result stored without
// sessions, or one pooling sessions of several devices, which a user or application scope may).
std::string HotspotTool(const ResultRecord& r);

// One administrator change (store, activate, rollback, retire), as the audit log keeps it.
struct AuditEntry {
  std::int64_t id = 0;
  std::int64_t at_us = 0;
  std::string actor;
  std::string action;  // "store", "activate", "rollback", "retire"
  std::int64_t result_id = 0;
  std::optional<std::int64_t> previous_result_id;
  std::string reason;
};

// A state-changing request (a solve, an activation, a rollback) as its requester numbered it.
// Stored in the same transaction as the change it made, so that a resend, even after the server
// crashed or restarted before its reply got out, is answered from the record and never run
// again: at-most-once across restarts. Invariant: requester is a valid name, request_id > 0,
// service one of "solve", "activate", "rollback"; outcome is a JSON object (what the reply said
// besides the result ids; storage keeps it as given). Records are kept kRequestRetentionUs.
struct RequestMark {
  std::string requester;  // the client id (the authenticated identity once DDS-Security is on)
  std::int64_t request_id = 0;
  std::string service;
  Json outcome = Json::object();
};
inline constexpr std::int64_t kRequestRetentionUs = 24LL * 3600 * 1000000;  // one day

// What a recorded request did.
struct RequestRecord {
  RequestMark mark;
  std::int64_t at_us = 0;
  // The results it stored (solve, in order) or made active (activate, rollback).
  std::vector<std::int64_t> result_ids;
  std::optional<std::int64_t> previous_result_id;  // the one it retired (activate, rollback)
};

// History query: every set field narrows the result; unset fields match everything. Results
// come newest first (by id); page with `before_id` = the previous page's next_before_id.
struct HistoryFilter {
  std::optional<std::string> user;
  std::optional<std::string> application;
  std::optional<std::string> device;  // device name (any workbench)
  std::optional<ResultKind> kind;
  std::optional<ResultStatus> status;
  std::optional<std::int64_t> from_us;  // created_us >= from_us
  std::optional<std::int64_t> to_us;    // created_us < to_us
  std::optional<std::int64_t> before_id;
  int limit = 100;  // 1..10000
};

struct HistoryPage {
  std::vector<ResultRecord> results;
  std::optional<std::int64_t> next_before_id;  // set when more results may follow
};

// Profile lookup: a user's active parameters for an application on a workbench. For every
// slot, (kind, eye) and for pivot and touch (kind, tool) (HotspotTool: one hotspot per tool, so
// a workbench with two trackers gives two), the first active result of this chain is taken:
//   1. scope user+application (this user, this application),
//   2. scope user (this user, application-independent),
//   3. scope application (this application's default),
//   4. scope device (a device of the workbench: the workbench default).
// An unknown or absent application skips 1 and 3. View results are looked up per eye, so a user
// with only the left eye calibrated gets that eye (and the right eye only from a default, if one
// exists); a user's pivot for one tool outranks that tool's default only. Without a workbench,
// device defaults of every workbench are used, and two workbenches with a default for the same
// slot (and no result higher in the chain for it) is an error asking for the workbench.
struct ProfileQuery {
  std::string user;
  std::optional<std::string> application;
  std::optional<std::string> workbench;
};

struct ProfileEntry {
  ResultRecord result;
  Scope source = Scope::kDevice;  // the level of the fallback chain it came from
};

struct Profile {
  std::string user;
  std::optional<std::string> application;
  // Ordered by kind, then eye (none, left, right), then a hotspot's tool (by name).
  std::vector<ProfileEntry> entries;

  // The entry for a slot, or nullptr. A pivot or touch kind: the entry of the first tool by name
  // (FindHotspot names the tool).
  const ProfileEntry* Find(ResultKind kind, std::optional<Eye> eye = std::nullopt) const;
  // The pivot or touch entry of `tool` (HotspotTool), or nullptr.
  const ProfileEntry* FindHotspot(ResultKind kind, const std::string& tool) const;
};

// The profile of `user` ("" for an application's defaults alone) for `application` (nullopt:
// application-independent) made of `candidates`, active results of any scope, in any order: for
// every slot ((kind, eye); (kind, tool) for pivot and touch) the one of highest precedence in
// ProfileQuery's chain. Candidates of another user or application are the caller's to leave
// out. Throws std::invalid_argument for two candidates of one slot at its highest level present
// (two device defaults of one tool on two workbenches: name the workbench); candidates outranked
// in their slot never conflict.
// Reader::ActiveProfile is this over the database's active results.
Profile ComposeProfile(std::string user, std::optional<std::string> application,
                       const std::vector<const ResultRecord*>& candidates);

}  // namespace colocate::storage
