#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "storage/measurements.hpp"
#include "storage/results.hpp"
#include "storage/sessions.hpp"

// Text forms of the storage enums (as stored in the database and used on the command line) and
// the checks every string passes before it is stored.
namespace colocate::storage {

const char* ToString(MeasurementKind kind);  // "phantom-grid", "tracker-link", "pivot", ...
const char* ToString(ResultKind kind);       // "phantom", "tracker", "pivot", "touch", ...
const char* ToString(Scope scope);           // "device", "user", "application", "user+application"
const char* ToString(ResultStatus status);   // "candidate", "active", "retired"
const char* ToString(DeviceKind kind);       // "phantom", "tracker", "screen"
const char* ToString(Eye eye);               // "left", "right"

// Parsers throw std::invalid_argument "<what>: unknown ... 'x' (known: ...)".
MeasurementKind ParseMeasurementKind(std::string_view text, const std::string& what);
ResultKind ParseResultKind(std::string_view text, const std::string& what);
Scope ParseScope(std::string_view text, const std::string& what);
ResultStatus ParseResultStatus(std::string_view text, const std::string& what);
DeviceKind ParseDeviceKind(std::string_view text, const std::string& what);
Eye ParseEye(std::string_view text, const std::string& what);

// The position of a result kind in the calibration chain (the paper's order: phantom, screen,
// tracker, pivot and touch, view, world): a result is computed only from earlier stages.
int ChainOrder(ResultKind kind);

// The measurement kind a result kind is solved from: phantom <- phantom-grid, tracker <-
// tracker-link, view <- eye-alignment, and the others of the same name. Throws
// std::invalid_argument for a value outside the enumeration.
MeasurementKind MeasurementKindFor(ResultKind kind);

// Names (users, applications, workbenches, devices, sessions, clients, actors) are at most
// kMaxNameBytes bytes of valid UTF-8 without control characters, and not empty.
constexpr std::size_t kMaxNameBytes = 1024;
// Free text (reasons) is valid UTF-8 without NUL, at most kMaxTextBytes.
constexpr std::size_t kMaxTextBytes = 64 * 1024;
// A JSON member of a result, serialised, is at most kMaxJsonBytes.
constexpr std::size_t kMaxJsonBytes = 32 * 1024 * 1024;
// A stored tracker correction node takes up to this many bytes of JSON (a full-precision one;
// zeros take less; checked by tests/server/solve/solve_test): the solver refuses before fitting
// a table of more nodes than kMaxJsonBytes holds at that size, and the server publishes
// no table of more (DeviceState.tracker_correction.nodes; dds::kMaxDeviceStateBytes).
inline constexpr std::size_t kStoredBytesPerCorrectionNode = 280;
inline constexpr std::size_t kMaxCorrectionNodes = kMaxJsonBytes / kStoredBytesPerCorrectionNode;
// A database holds at most kMaxApplications applications: every published profile lists them
// all (UserProfile.applications, a sequence bounded at this number in idl/colocate.idl; a test
// of each side checks the edge), so one more would make every profile unpublishable.
constexpr std::size_t kMaxApplications = 1000;

// | ||q|| - 1 | above this refuses a stored pose's quaternion: calib::kRotationTolerance, the
// project's one rotation tolerance (storage cannot include calib/; idl/wire asserts they agree).
inline constexpr double kQuaternionNormTolerance = 1e-3;

// The byte offset of the first invalid UTF-8 sequence (overlong forms, surrogates and code points
// above U+10FFFF included), or npos: the one UTF-8 validator (storage's checks and the wire's).
std::size_t FirstInvalidUtf8(std::string_view s);

// Throw std::invalid_argument "<what>: <reason>" when the check fails.
void ValidateName(std::string_view value, const std::string& what);
void ValidateText(std::string_view value, const std::string& what);
// Checks the measurement: finite numbers, unit quaternions (kQuaternionNormTolerance), grid >= 1,
// index >= 0, direction axes not zero.
void ValidateMeasurement(const Measurement& m, const std::string& what);
// The same checks with messages relative to the measurement ("psi_rad[4]: ..."), for callers
// that add their own prefix only when a check fails.
void ValidateMeasurementFields(const Measurement& m);
// Serialises a JSON member compactly, refusing non-finite numbers and invalid UTF-8.
std::string SerializeJson(const Json& value, const std::string& what);

}  // namespace colocate::storage
