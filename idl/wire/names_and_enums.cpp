// Name and text contracts of the IDL, and the enumerations in both directions.
#include <string_view>

#include "idl/wire/wire.hpp"
#include "storage/names.hpp"

namespace colocate::wire {
namespace {

// Code points of a string already known to be valid UTF-8: every byte that does not continue
// a sequence starts one.
std::size_t CodePointCount(std::string_view value) {
  std::size_t count = 0;
  for (const char c : value) count += (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  return count;
}

void CheckUtf8Text(std::string_view value, const std::string& field, std::size_t max_chars,
                   bool allow_control) {
  // Four bytes per character at most: a longer string is too long whatever it holds, and is
  // refused before it is scanned.
  const std::string too_long = "longer than " + std::to_string(max_chars) + " characters";
  if (value.size() > 4 * max_chars) throw WireError(field, too_long);
  if (const auto at = storage::FirstInvalidUtf8(value); at != std::string_view::npos) {
    throw WireError(field, "not valid UTF-8 (byte " + std::to_string(at) + ")");
  }
  if (CodePointCount(value) > max_chars) throw WireError(field, too_long);
  for (std::size_t i = 0; i < value.size(); ++i) {
    const auto c = static_cast<unsigned char>(value[i]);
    if (c == 0 || (!allow_control && (c < 0x20 || c == 0x7F))) {
      throw WireError(field,
                      "control character " + std::to_string(c) + " at byte " + std::to_string(i));
    }
  }
}

template <typename Code>
std::uint32_t CheckedCode(Code code, std::uint32_t count, const std::string& field) {
  const auto value = static_cast<std::uint32_t>(code);
  if (value >= count) {
    throw WireError(field, "unknown value " + std::to_string(value) + " (known: 0.." +
                               std::to_string(count - 1) + ")");
  }
  return value;
}

}  // namespace

void CheckName(const std::string& value, const std::string& field, bool allow_empty) {
  if (value.empty()) {
    if (allow_empty) return;
    throw WireError(field, "empty name");
  }
  CheckUtf8Text(value, field, kMaxWireNameChars, /*allow_control=*/false);
}

void CheckText(const std::string& value, const std::string& field, std::size_t max_chars) {
  CheckUtf8Text(value, field, max_chars, /*allow_control=*/true);
}

std::string TruncateText(const std::string& text, std::size_t max_chars) {
  if (text.size() <= max_chars) return text;  // at most one character per byte
  std::size_t chars = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    // A continuation byte belongs to the character before it, unless it follows nothing
    // that starts a sequence (invalid UTF-8): then it counts on its own.
    const bool continues = (c & 0xC0) == 0x80 && i > 0 && chars > 0 &&
                           (static_cast<unsigned char>(text[i - 1]) & 0x80) != 0;
    if (!continues && chars++ == max_chars) return text.substr(0, i);
  }
  return text;
}

// The wire's limits are storage's limits or stricter (a UTF-8 character takes at most four
// bytes), so whatever a message passes its checks with, storage accepts: a refusal names the
// message's field, never a storage error after the request was taken on.
static_assert(kMaxWireNameChars * 4 <= storage::kMaxNameBytes);
static_assert(kMaxWireMessageChars * 4 <= storage::kMaxTextBytes);
static_assert(kMaxJsonChars * 4 <= storage::kMaxJsonBytes);

// The IDL enumerations list their values in the order of storage's enums (checked by the
// static_asserts), so the conversions are casts once the range is checked.
static_assert(MEASUREMENT_PROJECTOR_GRID + 1 == storage::kMeasurementKindCount);
static_assert(MEASUREMENT_EYE_ALIGNMENT ==
              static_cast<int>(storage::MeasurementKind::kEyeAlignment));
static_assert(RESULT_PROJECTOR + 1 == storage::kResultKindCount);
static_assert(RESULT_VIEW == static_cast<int>(storage::ResultKind::kView));
static_assert(SCOPE_USER_APPLICATION == static_cast<int>(storage::Scope::kUserApplication));
static_assert(LIFECYCLE_RETIRED == static_cast<int>(storage::ResultStatus::kRetired));
static_assert(EYE_RIGHT == static_cast<int>(storage::Eye::kRight));

MeasurementKindCode ToWire(storage::MeasurementKind kind) {
  return static_cast<MeasurementKindCode>(kind);
}
ResultKindCode ToWire(storage::ResultKind kind) { return static_cast<ResultKindCode>(kind); }
ScopeCode ToWire(storage::Scope scope) { return static_cast<ScopeCode>(scope); }
LifecycleCode ToWire(storage::ResultStatus status) { return static_cast<LifecycleCode>(status); }
EyeCode ToWire(storage::Eye eye) { return static_cast<EyeCode>(eye); }

storage::MeasurementKind FromWire(MeasurementKindCode code, const std::string& field) {
  return static_cast<storage::MeasurementKind>(
      CheckedCode(code, storage::kMeasurementKindCount, field));
}
storage::ResultKind FromWire(ResultKindCode code, const std::string& field) {
  return static_cast<storage::ResultKind>(CheckedCode(code, storage::kResultKindCount, field));
}
storage::Scope FromWire(ScopeCode code, const std::string& field) {
  return static_cast<storage::Scope>(CheckedCode(code, SCOPE_USER_APPLICATION + 1, field));
}
storage::ResultStatus FromWire(LifecycleCode code, const std::string& field) {
  return static_cast<storage::ResultStatus>(CheckedCode(code, LIFECYCLE_RETIRED + 1, field));
}
storage::Eye FromWire(EyeCode code, const std::string& field) {
  return static_cast<storage::Eye>(CheckedCode(code, EYE_RIGHT + 1, field));
}

}  // namespace colocate::wire
