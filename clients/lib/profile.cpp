#include "clients/lib/profile.hpp"

#include <cmath>
#include <sstream>

#include "calib/geometry/rotation.hpp"
#include "clients/lib/message_checks.hpp"
#include "clients/lib/status_names.hpp"
#include "idl/wire/wire.hpp"
#include "storage/names.hpp"

namespace colocate::client {
namespace {

using detail::DecodePose;
using detail::Finite;
using detail::FiniteVector3;

// Enumerations arrive as any integer: refuse values outside the IDL's range by name.
template <class Code>
Code CheckedCode(Code code, int count, const std::string& field) {
  const int value = static_cast<int>(code);
  if (value < 0 || value >= count) {
    throw wire::WireError(field, "unknown value " + std::to_string(value));
  }
  return code;
}

std::optional<EyeOffset> DecodeEye(const EyeOffsetMsg& eye, const std::string& field) {
  if (!eye.present()) return std::nullopt;
  EyeOffset out;
  out.p_receiver_eye = FiniteVector3(eye.p_receiver_eye_mm(), field + ".p_receiver_eye_mm");
  out.stddev_mm = FiniteVector3(eye.stddev_mm(), field + ".stddev_mm");
  out.result_id = eye.result_id();
  return out;
}

LocalFrame DecodeLocalFrame(const LocalFrameMsg& frame, const std::string& field) {
  LocalFrame out;
  Eigen::Matrix3d R;
  for (int i = 0; i < 9; ++i) {
    R(i / 3, i % 3) =
        Finite(frame.R_screen_local()[i], field + ".R_screen_local[" + std::to_string(i) + "]");
  }
  const double det = R.determinant();
  if ((det < 0) != frame.left_handed()) {
    throw wire::WireError(field + ".R_screen_local", "determinant " + std::to_string(det) +
                                                         " contradicts left_handed = " +
                                                         (frame.left_handed() ? "true" : "false"));
  }
  // A left-handed frame is a rotation with its z axis negated: check that rotation, with the
  // project's one tolerance, and keep its nearest frame.
  if (frame.left_handed()) R.col(2) = -R.col(2);
  try {
    R = calib::ValidatedRotation(R, "columns");
  } catch (const std::invalid_argument& e) {
    throw wire::WireError(field + ".R_screen_local", e.what());
  }
  if (frame.left_handed()) R.col(2) = -R.col(2);
  out.X_screen_local.linear() = R;
  out.X_screen_local.translation() =
      FiniteVector3(frame.p_screen_origin_mm(), field + ".p_screen_origin_mm");
  out.left_handed = frame.left_handed();
  out.result_id = frame.result_id();
  return out;
}

}  // namespace

const Hotspot* Profile::FindHotspot(const std::string& tool) const {
  for (const auto& h : hotspots) {
    if (h.tool == tool) return &h;
  }
  return nullptr;
}

Profile DecodeProfile(const UserProfile& message) {
  // An application's defaults are published under user "" (server/core/state_publisher.hpp).
  wire::CheckName(message.application(), "application", /*allow_empty=*/true);
  wire::CheckName(message.user(), "user", /*allow_empty=*/!message.application().empty());
  wire::CheckName(message.workbench(), "workbench", /*allow_empty=*/true);
  Profile out;
  out.user = message.user();
  out.application = message.application();
  out.workbench = message.workbench();
  out.left_eye = DecodeEye(message.left_eye(), "left_eye");
  out.right_eye = DecodeEye(message.right_eye(), "right_eye");
  if (message.has_head_frame()) {
    out.X_receiver_head = DecodePose(message.X_receiver_head(), "X_receiver_head");
    const double e = Finite(message.eye_separation_mm(), "eye_separation_mm");
    if (e <= 0.0)
      throw wire::WireError("eye_separation_mm", "must be > 0, got " + std::to_string(e));
    out.eye_separation_mm = e;
  }
  if (message.hotspots().size() > 16) {
    throw wire::WireError("hotspots", "holds " + std::to_string(message.hotspots().size()) +
                                          " entries, more than 16");
  }
  for (std::size_t i = 0; i < message.hotspots().size(); ++i) {
    const auto& h = message.hotspots()[i];
    const std::string field = "hotspots[" + std::to_string(i) + "]";
    Hotspot hotspot;
    wire::CheckName(h.tool(), field + ".tool");
    hotspot.tool = h.tool();
    if (h.method() != RESULT_PIVOT && h.method() != RESULT_TOUCH) {
      throw wire::WireError(field + ".method", "expected pivot or touch, got " +
                                                   std::to_string(static_cast<int>(h.method())));
    }
    hotspot.method = h.method();
    hotspot.p_receiver_tip = FiniteVector3(h.p_receiver_tip_mm(), field + ".p_receiver_tip_mm");
    hotspot.stddev_mm = FiniteVector3(h.stddev_mm(), field + ".stddev_mm");
    hotspot.result_id = h.result_id();
    out.hotspots.push_back(hotspot);
  }
  if (message.world_frame().present()) {
    out.world_frame = DecodeLocalFrame(message.world_frame(), "world_frame");
  }
  if (message.results().size() > 32) {
    throw wire::WireError(
        "results", "holds " + std::to_string(message.results().size()) + " entries, more than 32");
  }
  for (std::size_t i = 0; i < message.results().size(); ++i) {
    const auto& r = message.results()[i];
    const std::string field = "results[" + std::to_string(i) + "]";
    ResultRef ref;
    ref.kind = CheckedCode(r.kind(), RESULT_PROJECTOR + 1, field + ".kind");
    if (r.has_eye()) ref.eye = CheckedCode(r.eye(), 2, field + ".eye");
    ref.source = CheckedCode(r.source(), 4, field + ".source");
    ref.result_id = r.result_id();
    ref.created_us = r.created_us();
    ref.stale = r.stale();
    out.results.push_back(ref);
  }
  if (message.applications().size() > storage::kMaxApplications) {
    throw wire::WireError("applications", "holds " + std::to_string(message.applications().size()) +
                                              " entries, more than " +
                                              std::to_string(storage::kMaxApplications));
  }
  for (std::size_t i = 0; i < message.applications().size(); ++i) {
    wire::CheckName(message.applications()[i], "applications[" + std::to_string(i) + "]");
    out.applications.push_back(message.applications()[i]);
  }
  if (message.application_defaults().size() > storage::kMaxApplications) {
    throw wire::WireError("application_defaults",
                          "holds " + std::to_string(message.application_defaults().size()) +
                              " entries, more than " + std::to_string(storage::kMaxApplications));
  }
  for (std::size_t i = 0; i < message.application_defaults().size(); ++i) {
    wire::CheckName(message.application_defaults()[i],
                    "application_defaults[" + std::to_string(i) + "]");
    out.application_defaults.push_back(message.application_defaults()[i]);
  }
  const PredictedColocationMsg& predicted = message.predicted_colocation();
  if (predicted.present()) {
    auto figure = [](double value, const char* name) {
      const std::string field = std::string("predicted_colocation.") + name;
      const double v = Finite(value, field);
      if (v < 0.0) throw wire::WireError(field, "must be >= 0, got " + std::to_string(v));
      return v;
    };
    PredictedColocation p;
    p.rms_mm = figure(predicted.rms_mm(), "rms_mm");
    p.p95_mm = figure(predicted.p95_mm(), "p95_mm");
    p.phantom_mm = figure(predicted.phantom_mm(), "phantom_mm");
    p.screen_mm = figure(predicted.screen_mm(), "screen_mm");
    p.tracker_mm = figure(predicted.tracker_mm(), "tracker_mm");
    p.eyes_mm = figure(predicted.eyes_mm(), "eyes_mm");
    p.projector_mm = figure(predicted.projector_mm(), "projector_mm");
    out.predicted_colocation = p;
  } else {
    out.predicted_colocation_missing = predicted.missing();
  }
  out.revision = message.revision();
  out.updated_us = message.updated_us();
  return out;
}

bool Profile::HasStale() const {
  for (const ResultRef& ref : results) {
    if (ref.stale) return true;
  }
  return false;
}

std::string RevisionText(std::int64_t revision) {
  return std::to_string(revision >> 32) + ":" + std::to_string(revision & 0xffffffffLL);
}

std::string Profile::ToString() const {
  std::ostringstream out;
  out.precision(4);
  out << std::fixed;
  out << "profile of user '" << user << "' for "
      << (application.empty() ? std::string("every application (application-independent)")
                              : "application '" + application + "'")
      << (workbench.empty() ? "" : " on " + workbench) << ", revision " << RevisionText(revision)
      << "\n";
  auto eye = [&](const char* name, const std::optional<EyeOffset>& e) {
    out << "  " << name << " eye: ";
    if (!e) {
      out << "not calibrated\n";
      return;
    }
    out << "p_receiver_eye_mm (" << e->p_receiver_eye.x() << ", " << e->p_receiver_eye.y() << ", "
        << e->p_receiver_eye.z() << ") stddev_mm (" << e->stddev_mm.x() << ", " << e->stddev_mm.y()
        << ", " << e->stddev_mm.z() << "), result " << e->result_id << "\n";
  };
  eye("left", left_eye);
  eye("right", right_eye);
  if (eye_separation_mm) out << "  eye separation: " << *eye_separation_mm << " mm\n";
  for (const auto& h : hotspots) {
    out << "  hotspot '" << h.tool << "' (" << (h.method == RESULT_TOUCH ? "touch" : "pivot")
        << "): p_receiver_tip_mm (" << h.p_receiver_tip.x() << ", " << h.p_receiver_tip.y() << ", "
        << h.p_receiver_tip.z() << "), result " << h.result_id << "\n";
  }
  if (world_frame) {
    const Eigen::Vector3d o = world_frame->X_screen_local.translation();
    out << "  world frame: origin_screen_mm (" << o.x() << ", " << o.y() << ", " << o.z() << ")"
        << (world_frame->left_handed ? ", left-handed" : ", right-handed") << ", result "
        << world_frame->result_id << "\n";
  } else {
    out << "  world frame: none\n";
  }
  if (predicted_colocation) {
    const PredictedColocation& p = *predicted_colocation;
    out.precision(2);
    out << "  predicted colocation error: rms " << p.rms_mm << " mm, 95% " << p.p95_mm
        << " mm (PHANToM " << p.phantom_mm << ", screen " << p.screen_mm << ", tracker "
        << p.tracker_mm << ", eyes " << p.eyes_mm << ", projector " << p.projector_mm << " mm)\n";
    out.precision(4);
  } else {
    out << "  predicted colocation error: none ("
        << (predicted_colocation_missing.empty() ? std::string("not published")
                                                 : predicted_colocation_missing)
        << ")\n";
  }
  for (const ResultRef& ref : results) {
    if (!ref.stale) continue;
    out << "  STALE: " << ResultKindName(ref.kind) << " result " << ref.result_id
        << " was computed with an upstream result that is no longer active (colocate chain)\n";
  }
  return out.str();
}

}  // namespace colocate::client
