#include "storage/names.hpp"

#include <cmath>
#include <stdexcept>

namespace colocate::storage {
namespace {

template <typename Enum, std::size_t N>
Enum ParseEnum(std::string_view text, const char* const (&names)[N], const char* category,
               const std::string& what) {
  std::string known;
  for (std::size_t i = 0; i < N; ++i) {
    if (text == names[i]) return static_cast<Enum>(i);
    known += (i ? ", " : "") + std::string(names[i]);
  }
  throw std::invalid_argument(what + ": unknown " + category + " '" + std::string(text) +
                              "' (known: " + known + ")");
}

constexpr const char* kMeasurementKinds[] = {"phantom-grid", "tracker-link",  "pivot",
                                             "touch",        "eye-alignment", "world",
                                             "screen",       "projector-grid"};
constexpr const char* kResultKinds[] = {"phantom", "tracker", "pivot",  "touch",
                                        "view",    "world",   "screen", "projector"};
constexpr const char* kScopes[] = {"device", "user", "application", "user+application"};
constexpr const char* kStatuses[] = {"candidate", "active", "retired"};
constexpr const char* kDeviceKinds[] = {"phantom", "tracker", "screen", "projector"};
constexpr const char* kEyes[] = {"left", "right"};

void ValidateUtf8(std::string_view value, std::size_t max_bytes, bool allow_control,
                  const std::string& what) {
  if (value.size() > max_bytes) {
    throw std::invalid_argument(what + ": " + std::to_string(value.size()) +
                                " bytes exceeds the limit of " + std::to_string(max_bytes));
  }
  if (const auto at = FirstInvalidUtf8(value); at != std::string_view::npos) {
    throw std::invalid_argument(what + ": not valid UTF-8 (byte " + std::to_string(at) + ")");
  }
  for (std::size_t i = 0; i < value.size(); ++i) {
    const auto c = static_cast<unsigned char>(value[i]);
    if (c == 0 || (!allow_control && (c < 0x20 || c == 0x7F))) {
      throw std::invalid_argument(what + ": control character " + std::to_string(c) + " at byte " +
                                  std::to_string(i));
    }
  }
}

// Measurement checks build their messages only on failure (ingest runs them for every sample);
// the field path is relative to the measurement and prefixed by ValidateMeasurement.
template <std::size_t N>
void RequireFinite(const std::array<double, N>& values, const char* prefix, const char* field) {
  for (std::size_t i = 0; i < N; ++i) {
    if (!std::isfinite(values[i])) {
      throw std::invalid_argument(std::string(prefix) + field + "[" + std::to_string(i) +
                                  "]: not a finite number");
    }
  }
}

void ValidatePose(const PoseRecord& pose, const char* name) {
  RequireFinite(pose.p_mm, name, ".p_mm");
  RequireFinite(pose.q_wxyz, name, ".q_wxyz");
  const auto& q = pose.q_wxyz;
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (std::abs(norm - 1.0) > kQuaternionNormTolerance) {
    throw std::invalid_argument(std::string(name) + ".q_wxyz: quaternion is not unit (norm " +
                                std::to_string(norm) + ")");
  }
}

void RequireNonZero(const std::array<double, 3>& v, const char* field) {
  if (v[0] == 0.0 && v[1] == 0.0 && v[2] == 0.0) {
    throw std::invalid_argument(std::string(field) + ": zero direction");
  }
}

void RequireFiniteJson(const Json& value, const std::string& where) {
  if (value.is_number_float() && !std::isfinite(value.get<double>())) {
    throw std::invalid_argument(where + ": not a finite number");
  }
  if (value.is_object()) {
    for (const auto& [key, member] : value.items()) RequireFiniteJson(member, where + "." + key);
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) {
      RequireFiniteJson(value[i], where + "[" + std::to_string(i) + "]");
    }
  }
}

}  // namespace

int ChainOrder(ResultKind kind) {
  switch (kind) {
    case ResultKind::kProjector:
      return 0;
    case ResultKind::kPhantom:
      return 1;
    case ResultKind::kScreen:
      return 2;
    case ResultKind::kTracker:
      return 3;
    case ResultKind::kPivot:
    case ResultKind::kTouch:
      return 4;
    case ResultKind::kView:
      return 5;
    case ResultKind::kWorld:
      return 6;
  }
  throw std::invalid_argument("ChainOrder: a result kind outside the enumeration");
}

std::size_t FirstInvalidUtf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t length = 0;
    std::uint32_t code = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      length = 2, code = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      length = 3, code = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      length = 4, code = c & 0x07;
    } else {
      return i;
    }
    if (i + length > s.size()) return i;
    for (std::size_t k = 1; k < length; ++k) {
      const auto next = static_cast<unsigned char>(s[i + k]);
      if ((next & 0xC0) != 0x80) return i;
      code = (code << 6) | (next & 0x3F);
    }
    const std::uint32_t min_code = length == 2 ? 0x80 : length == 3 ? 0x800 : 0x10000;
    if (code < min_code || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) return i;
    i += length;
  }
  return std::string_view::npos;
}

const char* ToString(MeasurementKind kind) { return kMeasurementKinds[static_cast<int>(kind)]; }
const char* ToString(ResultKind kind) { return kResultKinds[static_cast<int>(kind)]; }
const char* ToString(Scope scope) { return kScopes[static_cast<int>(scope)]; }
const char* ToString(ResultStatus status) { return kStatuses[static_cast<int>(status)]; }
const char* ToString(DeviceKind kind) { return kDeviceKinds[static_cast<int>(kind)]; }
const char* ToString(Eye eye) { return kEyes[static_cast<int>(eye)]; }

MeasurementKind ParseMeasurementKind(std::string_view text, const std::string& what) {
  return ParseEnum<MeasurementKind>(text, kMeasurementKinds, "measurement kind", what);
}
ResultKind ParseResultKind(std::string_view text, const std::string& what) {
  return ParseEnum<ResultKind>(text, kResultKinds, "result kind", what);
}
Scope ParseScope(std::string_view text, const std::string& what) {
  return ParseEnum<Scope>(text, kScopes, "scope", what);
}
ResultStatus ParseResultStatus(std::string_view text, const std::string& what) {
  return ParseEnum<ResultStatus>(text, kStatuses, "status", what);
}
DeviceKind ParseDeviceKind(std::string_view text, const std::string& what) {
  return ParseEnum<DeviceKind>(text, kDeviceKinds, "device kind", what);
}
Eye ParseEye(std::string_view text, const std::string& what) {
  return ParseEnum<Eye>(text, kEyes, "eye", what);
}

void ValidateName(std::string_view value, const std::string& what) {
  if (value.empty()) throw std::invalid_argument(what + ": empty name");
  ValidateUtf8(value, kMaxNameBytes, /*allow_control=*/false, what);
}

void ValidateText(std::string_view value, const std::string& what) {
  ValidateUtf8(value, kMaxTextBytes, /*allow_control=*/true, what);
}

void ValidateMeasurementFields(const Measurement& m) {
  struct Visitor {
    void operator()(const PhantomGridSample& s) const {
      if (s.grid < 1) throw std::invalid_argument("grid: must be >= 1");
      RequireFinite(s.q_mm, "", "q_mm");
      RequireFinite(s.psi_rad, "", "psi_rad");
    }
    void operator()(const TrackerLinkSample& s) const {
      ValidatePose(s.X_phantom_stylus, "X_phantom_stylus");
      ValidatePose(s.X_transmitter_receiver, "X_transmitter_receiver");
      RequireFinite(s.psi_rad, "psi_rad", "");
    }
    void operator()(const PivotPose& s) const {
      ValidatePose(s.X_transmitter_receiver, "X_transmitter_receiver");
    }
    void operator()(const TouchPoint& s) const {
      ValidatePose(s.X_transmitter_receiver, "X_transmitter_receiver");
      RequireFinite(s.p_touched_mm, "", "p_touched_mm");
      RequireFinite(s.psi_rad, "psi_rad", "");
      if (s.has_joints && !s.raw) {
        // Joint readings put the point in the PHANToM frame; only a raw reading, which the
        // server corrects and registers, is in a frame that can be related to it.
        throw std::invalid_argument("has_joints: joint readings need the raw form (raw true)");
      }
    }
    void operator()(const EyeAlignment& s) const {
      ValidatePose(s.X_frame_head, "X_frame_head");
      RequireFinite(s.p_marker_mm, "", "p_marker_mm");
      RequireFinite(s.p_tip_mm, "", "p_tip_mm");
      RequireFinite(s.psi_rad, "psi_rad", "");
      if (s.raw && s.p_marker_mm[2] != 0.0) {
        throw std::invalid_argument(
            "p_marker_mm[2]: a raw alignment's marker lies on the screen surface (z = 0), got " +
            std::to_string(s.p_marker_mm[2]));
      }
    }
    void operator()(const WorldPoints& s) const {
      RequireFinite(s.p_origin_mm, "", "p_origin_mm");
      RequireFinite(s.x_axis, "", "x_axis");
      RequireFinite(s.y_axis, "", "y_axis");
      RequireFinite(s.psi_origin_rad, "psi_origin_rad", "");
      RequireFinite(s.psi_x_rad, "psi_x_rad", "");
      RequireFinite(s.psi_y_rad, "psi_y_rad", "");
      if (s.has_joints && !s.axes_are_points) {
        throw std::invalid_argument(
            "has_joints: joint readings are touched points: axes_are_points must be true");
      }
      if (!s.axes_are_points) {
        RequireNonZero(s.x_axis, "x_axis");
        RequireNonZero(s.y_axis, "y_axis");
      }
    }
    void operator()(const ScreenPoint& s) const {
      if (s.index < 0) throw std::invalid_argument("index: must be >= 0");
      RequireFinite(s.p_phantom_mm, "", "p_phantom_mm");
      RequireFinite(s.p_screen_mm, "", "p_screen_mm");
      RequireFinite(s.psi_rad, "psi_rad", "");
      RequireFinite(s.screen_size_mm, "", "screen_size_mm");
      const bool none = s.screen_size_mm[0] == 0.0 && s.screen_size_mm[1] == 0.0;
      if (!none && !(s.screen_size_mm[0] > 0.0 && s.screen_size_mm[1] > 0.0)) {
        throw std::invalid_argument(
            "screen_size_mm: width and height must both be positive, or both 0 (not given)");
      }
    }
    void operator()(const ProjectorGridPoint& s) const {
      RequireFinite(s.p_measured_mm, "", "p_measured_mm");
      RequireFinite(s.p_ideal_mm, "", "p_ideal_mm");
    }
  };
  std::visit(Visitor{}, m);
}

void ValidateMeasurement(const Measurement& m, const std::string& what) {
  try {
    ValidateMeasurementFields(m);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(what + "." + e.what());
  }
}

std::string SerializeJson(const Json& value, const std::string& what) {
  RequireFiniteJson(value, what);
  std::string text;
  try {
    text = value.dump();
  } catch (const Json::exception& e) {
    throw std::invalid_argument(what + ": cannot be stored as JSON (" + e.what() + ")");
  }
  if (text.size() > kMaxJsonBytes) {
    throw std::invalid_argument(what + ": " + std::to_string(text.size()) +
                                " bytes of JSON exceeds the limit of " +
                                std::to_string(kMaxJsonBytes));
  }
  return text;
}

MeasurementKind MeasurementKindFor(ResultKind kind) {
  switch (kind) {
    case ResultKind::kPhantom:
      return MeasurementKind::kPhantomGrid;
    case ResultKind::kTracker:
      return MeasurementKind::kTrackerLink;
    case ResultKind::kPivot:
      return MeasurementKind::kPivot;
    case ResultKind::kTouch:
      return MeasurementKind::kTouch;
    case ResultKind::kView:
      return MeasurementKind::kEyeAlignment;
    case ResultKind::kWorld:
      return MeasurementKind::kWorld;
    case ResultKind::kScreen:
      return MeasurementKind::kScreen;
    case ResultKind::kProjector:
      return MeasurementKind::kProjectorGrid;
  }
  throw std::invalid_argument("MeasurementKindFor: unknown result kind " +
                              std::to_string(static_cast<int>(kind)));
}

}  // namespace colocate::storage
