// ToWireProfile: a user's profile for an application, from storage's fallback chain.
#include "calib/geometry/rotation.hpp"
#include "idl/estimates/registration_estimates.hpp"
#include "idl/wire/wire.hpp"
#include "server/publish/estimate_parsing.hpp"
#include "server/publish/state_messages.hpp"

namespace colocate::server {
namespace {

using internal::ParseEstimate;
using internal::ToArray;

// A view result of one eye (EyeCalibrationToJson): eye_offset_mm and, when stored,
// eye_offset_stddev_mm.
EyeOffsetMsg EyeOffsetFrom(const storage::ResultRecord& record) {
  return ParseEstimate(record, [&](const estimates::Json& j, const std::string& where) {
    EyeOffsetMsg msg;
    msg.present(true);
    msg.p_receiver_eye_mm(ToArray(estimates::RequireVector3(j, "eye_offset_mm", where)));
    if (j.contains("eye_offset_stddev_mm")) {
      msg.stddev_mm(ToArray(estimates::RequireVector3(j, "eye_offset_stddev_mm", where)));
    }
    msg.result_id(record.id);
    return msg;
  });
}

// The eye-less view result (HeadFrameToJson): head_origin_mm and head_rotation (columns are
// the head frame's axes in the receiver frame), eye_separation_mm.
void SetHeadFrame(const storage::ResultRecord& record, UserProfile& profile) {
  ParseEstimate(record, [&](const estimates::Json& j, const std::string& where) {
    Eigen::Isometry3d X_receiver_head = Eigen::Isometry3d::Identity();
    X_receiver_head.translation() = estimates::RequireVector3(j, "head_origin_mm", where);
    X_receiver_head.linear() = calib::ValidatedRotation(
        estimates::RequireMatrix(j, "head_rotation", 3, 3, where), where + ".head_rotation");
    const double separation_mm = estimates::RequireNumber(j, "eye_separation_mm", where);
    if (!(separation_mm > 0.0)) {
      throw std::runtime_error(where + ".eye_separation_mm: must be positive");
    }
    profile.has_head_frame(true);
    profile.X_receiver_head(internal::ToPoseMsg(X_receiver_head));
    profile.eye_separation_mm(separation_mm);
    return 0;
  });
}

// A pivot (PivotCalibrationToJson: tip_offset_mm) or touch (TouchHotspotToJson:
// hotspot_offset_mm) result. The tool is storage::HotspotTool: the result's device, or for a
// user's or an application's result the device its sessions were recorded with ("stylus" when
// unknown); a profile holds one hotspot per (method, tool).
HotspotMsg HotspotFrom(const storage::ResultRecord& record) {
  const bool pivot = record.slot.kind == storage::ResultKind::kPivot;
  const std::string key = pivot ? "tip_offset_mm" : "hotspot_offset_mm";
  const std::string stddev_key = pivot ? "tip_offset_stddev_mm" : "hotspot_offset_stddev_mm";
  return ParseEstimate(record, [&](const estimates::Json& j, const std::string& where) {
    HotspotMsg msg;
    msg.tool(storage::HotspotTool(record));
    msg.method(pivot ? RESULT_PIVOT : RESULT_TOUCH);
    msg.p_receiver_tip_mm(ToArray(estimates::RequireVector3(j, key, where)));
    if (j.contains(stddev_key))
      msg.stddev_mm(ToArray(estimates::RequireVector3(j, stddev_key, where)));
    msg.result_id(record.id);
    return msg;
  });
}

// A world result (WorldFrameToJson) in the screen frame: origin_mm, x/y/z_axis, handedness.
LocalFrameMsg WorldFrameFrom(const storage::ResultRecord& record) {
  return ParseEstimate(record, [&](const estimates::Json& j, const std::string& where) {
    const std::string parent = estimates::RequireString(j, "parent", where);
    if (parent != "screen") {
      throw std::runtime_error(where + ".parent: '" + parent +
                               "', but a profile's world frame is in the screen frame");
    }
    const std::string handedness = estimates::RequireString(j, "handedness", where);
    if (handedness != "right" && handedness != "left") {
      throw std::runtime_error(where + ".handedness: '" + handedness + "' (known: right, left)");
    }
    const bool left_handed = handedness == "left";
    Eigen::Matrix3d R_screen_local;
    R_screen_local.col(0) = estimates::RequireVector3(j, "x_axis", where);
    R_screen_local.col(1) = estimates::RequireVector3(j, "y_axis", where);
    R_screen_local.col(2) = estimates::RequireVector3(j, "z_axis", where);
    // A left-handed frame is a rotation with its z axis negated: check that rotation.
    // What is published is the nearest frame of that handedness, so that a client's check of the
    // same tolerance accepts every frame the server accepted.
    Eigen::Matrix3d proper = R_screen_local;
    if (left_handed) proper.col(2) = -proper.col(2);
    R_screen_local = calib::ValidatedRotation(proper, where + " axes (" + handedness + "-handed)");
    if (left_handed) R_screen_local.col(2) = -R_screen_local.col(2);
    LocalFrameMsg msg;
    msg.present(true);
    msg.p_screen_origin_mm(ToArray(estimates::RequireVector3(j, "origin_mm", where)));
    std::array<double, 9> rows{};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) rows[3 * r + c] = R_screen_local(r, c);
    }
    msg.R_screen_local(rows);
    msg.left_handed(left_handed);
    msg.result_id(record.id);
    return msg;
  });
}

ResultRefMsg RefFor(const storage::ProfileEntry& entry) {
  const storage::ResultRecord& r = entry.result;
  ResultRefMsg ref;
  ref.kind(wire::ToWire(r.slot.kind));
  ref.has_eye(r.slot.eye.has_value());
  ref.eye(wire::ToWire(r.slot.eye.value_or(storage::Eye::kLeft)));
  ref.source(wire::ToWire(entry.source));
  ref.result_id(r.id);
  ref.created_us(r.created_us);
  ref.stale(r.stale);
  return ref;
}

}  // namespace

UserProfile ToWireProfile(const storage::Profile& profile, const std::string& workbench,
                          std::int64_t revision, std::int64_t updated_us,
                          const calib::ColocationGeometry& geometry) {
  UserProfile msg;
  msg.user(profile.user);
  msg.application(profile.application.value_or(""));
  msg.workbench(workbench);
  for (const storage::ProfileEntry& entry : profile.entries) {
    const storage::ResultRecord& r = entry.result;
    switch (r.slot.kind) {
      case storage::ResultKind::kView:
        if (!r.slot.eye) {
          SetHeadFrame(r, msg);
        } else if (*r.slot.eye == storage::Eye::kLeft) {
          msg.left_eye(EyeOffsetFrom(r));
        } else {
          msg.right_eye(EyeOffsetFrom(r));
        }
        break;
      case storage::ResultKind::kPivot:
      case storage::ResultKind::kTouch:
        msg.hotspots().push_back(HotspotFrom(r));
        break;
      case storage::ResultKind::kWorld:
        msg.world_frame(WorldFrameFrom(r));
        break;
      case storage::ResultKind::kPhantom:
      case storage::ResultKind::kTracker:
      case storage::ResultKind::kScreen:
      case storage::ResultKind::kProjector:
        break;  // device state (ToWireDeviceState), listed in `results` only
    }
    msg.results().push_back(RefFor(entry));
  }
  msg.predicted_colocation(PredictedColocationFor(profile, msg, geometry));
  msg.revision(revision);
  msg.updated_us(updated_us);
  return msg;
}

bool SameContent(const UserProfile& a, const UserProfile& b) {
  UserProfile a_content = a;
  a_content.revision(b.revision());
  a_content.updated_us(b.updated_us());
  return a_content == b;
}

}  // namespace colocate::server
