#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "idl/colocate.h"
#include "storage/measurements.hpp"
#include "storage/names.hpp"
#include "storage/results.hpp"
#include "storage/sessions.hpp"

// Conversions between Colocate's DDS types (idl/colocate.idl) and storage's values, shared by the
// server and the client library, with the receiver-side checks of every contract the IDL cannot
// express (name lengths, sequence bounds, enum ranges, finite numbers, unit quaternions).
// No DDS entities here: plain values in, plain values out.
namespace colocate::wire {

// A message that breaks a contract. `field()` is the path of the offending field inside the
// message ("header.user", "phantom_grid_samples[3].record.psi_rad[4]"); what() is
// "<field>: <reason>". The server answers it with STATUS_INVALID_ARGUMENT and that message.
class WireError : public std::invalid_argument {
 public:
  WireError(const std::string& field, const std::string& reason)
      : std::invalid_argument(field + ": " + reason), field_(field) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

// Contracts of the IDL (see its header comment).
inline constexpr std::size_t kMaxWireNameChars = 64;       // sessions, users, apps, ...
inline constexpr std::size_t kMaxWireMessageChars = 1024;  // messages, reasons, actors
inline constexpr std::size_t kMaxBatchSamples = 1000;      // per MeasurementBatch
inline constexpr std::size_t kMaxSolveSessions = 32;       // SolveRequest.sessions
inline constexpr std::size_t kMaxJsonChars = 1 << 20;      // model_json, options_json
inline constexpr std::int32_t kMaxHistoryLimit = 1000;
inline constexpr std::size_t kMaxAuditEntries = 1000;  // ResultGetReply.audit

// Throws WireError(field, ...) unless `value` is 1..64 characters of valid UTF-8 without
// control characters (or empty when `allow_empty`).
void CheckName(const std::string& value, const std::string& field, bool allow_empty = false);
// Throws unless `value` is at most `max_chars` characters of valid UTF-8 without NUL.
void CheckText(const std::string& value, const std::string& field, std::size_t max_chars);

// The longest prefix of `text` with at most `max_chars` characters, cut on a character
// boundary, so a message shortened to its IDL limit stays valid UTF-8 (a byte substr may cut
// a character in two, which the receiver's CheckText then refuses). Text that is not valid
// UTF-8 is cut as well, and may stay invalid.
std::string TruncateText(const std::string& text, std::size_t max_chars);

// Enumerations. The From* functions throw WireError(field, "unknown value N") for an
// out-of-range value: a malformed message can carry any integer.
MeasurementKindCode ToWire(storage::MeasurementKind kind);
ResultKindCode ToWire(storage::ResultKind kind);
ScopeCode ToWire(storage::Scope scope);
LifecycleCode ToWire(storage::ResultStatus status);
EyeCode ToWire(storage::Eye eye);
storage::MeasurementKind FromWire(MeasurementKindCode code, const std::string& field);
storage::ResultKind FromWire(ResultKindCode code, const std::string& field);
storage::Scope FromWire(ScopeCode code, const std::string& field);
storage::ResultStatus FromWire(LifecycleCode code, const std::string& field);
storage::Eye FromWire(EyeCode code, const std::string& field);
// The measurement kind a result kind is solved from (phantom <- phantom-grid, view <-
// eye-alignment, ...).
using storage::MeasurementKindFor;  // storage/names.hpp

// Poses.
PoseMsg ToWire(const storage::PoseRecord& pose);
storage::PoseRecord FromWire(const PoseMsg& pose);

// The header of a batch for a session (user/application nullopt -> empty).
SessionHeader ToWireHeader(const storage::SessionSpec& spec);

// One sample as a client numbers it within its session.
struct WireSample {
  std::int64_t seq = 0;
  std::int64_t recorded_us = 0;
  storage::Measurement data;
};

// Appends `sample` (whose kind must be FromWire(batch.header().kind())) to the sequence of its
// kind, with session = batch.header().session(). Throws std::invalid_argument on a kind mismatch.
void AppendSample(MeasurementBatch& batch, const WireSample& sample);
// The number of samples in all seven sequences.
std::size_t SampleCount(const MeasurementBatch& batch);

// A batch as the server receives it, checked.
struct DecodedBatch {
  // From the header (user/application empty -> nullopt; client_id empty -> the batch's).
  storage::SessionSpec spec;
  std::vector<WireSample> samples;  // the samples that passed every check, in message order
  // Samples refused one by one (NaN, non-unit quaternion, negative seq or recorded_us, an
  // out-of-range eye, a session name other than the header's, a seq repeated within the batch:
  // the first sample with a seq is kept): (seq, "<path>: <reason>"), in message order, e.g.
  // (4, "phantom_grid_samples[3].record.psi_rad[4]: not a finite number").
  std::vector<std::pair<std::int64_t, std::string>> rejected;
};
// Throws WireError for a malformed batch as a whole: a bad name in the header or client_id, an
// out-of-range kind, a negative header.started_us, more than kMaxBatchSamples samples, a
// sequence other than the header's kind non-empty (sizes are checked before any sample is
// read). Sample-level problems go to `rejected` instead. Samples are checked with
// storage::ValidateMeasurementFields, so what passes here passes Store::RecordBatch.
DecodedBatch DecodeBatch(const MeasurementBatch& batch);

// History and administration.
// Throws WireError naming the field (names, limit 1..1000, enum ranges, from_us <= to_us).
storage::HistoryFilter FromWire(const HistoryRequest& request);
ResultSummaryMsg ToWireSummary(const storage::ResultRecord& record);
// The slot of a rollback request; throws WireError when the fields do not form a valid slot
// (e.g. scope device without workbench/device, eye for a kind other than view).
storage::ResultSlot SlotFromWire(const RollbackRequest& request);
// The result an activate request names; throws WireError naming the field: result_id <= 0,
// an actor that is not a name (empty allowed), a reason longer than kMaxWireMessageChars or not
// valid UTF-8.
std::int64_t ResultIdFromWire(const ActivateRequest& request);

// One stored result whole (service ResultGet).
struct FullResult {
  storage::ResultRecord record;            // estimate and uncertainty included
  std::vector<storage::AuditEntry> audit;  // the changes of this result, newest first
};
// A reply with status OK carrying `record` and its first kMaxAuditEntries audit entries.
ResultGetReply ToWireResult(const storage::ResultRecord& record,
                            const std::vector<storage::AuditEntry>& audit);
// A summary as a record (estimate and uncertainty left empty); throws WireError naming the
// field (enum ranges, names, non-finite rms, metrics/options JSON that is not an object).
storage::ResultRecord RecordFromWire(const ResultSummaryMsg& msg);
// The result of a ResultGet reply with status OK, checked as RecordFromWire does, plus the
// estimate (a JSON object), the uncertainty (any JSON) and each audit entry's action.
FullResult FromWire(const ResultGetReply& reply);

}  // namespace colocate::wire
