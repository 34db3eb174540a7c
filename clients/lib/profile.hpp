#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "idl/colocate.h"

// A user's calibration profile for one application as an application uses it: Eigen value
// types decoded (and checked) from the UserProfile message the server publishes.
namespace colocate::client {

// One eye's centre of projection in the head receiver frame (paper 4.4, e_L / e_R).
struct EyeOffset {
  Eigen::Vector3d p_receiver_eye = Eigen::Vector3d::Zero();  // mm
  Eigen::Vector3d stddev_mm = Eigen::Vector3d::Zero();
  std::int64_t result_id = 0;
};

// A tool's interaction hotspot: the tip in the tool's receiver frame.
struct Hotspot {
  std::string tool;
  ResultKindCode method = RESULT_PIVOT;                      // RESULT_PIVOT or RESULT_TOUCH
  Eigen::Vector3d p_receiver_tip = Eigen::Vector3d::Zero();  // mm
  Eigen::Vector3d stddev_mm = Eigen::Vector3d::Zero();
  std::int64_t result_id = 0;
};

// An application's local frame L in the screen frame. X_screen_local maps local coordinates
// into screen coordinates; its linear part is orthonormal with det +1, or det -1 when
// left_handed (so it is an Affine3d, not an Isometry3d).
struct LocalFrame {
  Eigen::Affine3d X_screen_local = Eigen::Affine3d::Identity();
  bool left_handed = false;
  std::int64_t result_id = 0;
};

// Which stored result filled a slot and from which level of the fallback chain (user+app, user,
// app, device).
struct ResultRef {
  ResultKindCode kind = RESULT_VIEW;
  std::optional<EyeCode> eye;
  ScopeCode source = SCOPE_DEVICE;
  std::int64_t result_id = 0;
  std::int64_t created_us = 0;
  // Computed with an upstream result that is no longer active (`colocate chain` shows which;
  // `Profile::HasStale` lets an application refuse such a profile).
  bool stale = false;
};

// The colocation error predicted for the user from every stage's declared uncertainty (the
// server's calib::PredictColocation over the workbench's viewing geometry): RMS and 95th
// percentile of the distance between the PHANToM tip and the point the user perceives, and each
// stage's share (the RMS with that stage's error alone), mm.
struct PredictedColocation {
  double rms_mm = 0.0;
  double p95_mm = 0.0;
  double phantom_mm = 0.0;
  double screen_mm = 0.0;
  double tracker_mm = 0.0;
  double eyes_mm = 0.0;
  double projector_mm = 0.0;
};

// A user's profile for an application. `application` is the application it is for: empty for
// the user's application-independent profile; `user` is empty only in an application's
// defaults (key ("", application)), which ProfileSubscription composes with the user's own
// profile for a pair without a key of its own (ComposeProfile). Either eye may be missing (a user
// with one eye calibrated so far); the head frame and eye separation exist once both eyes are
// calibrated.
struct Profile {
  std::string user;
  std::string application;  // "" = application-independent
  std::string workbench;
  std::optional<EyeOffset> left_eye;
  std::optional<EyeOffset> right_eye;
  std::optional<Eigen::Isometry3d> X_receiver_head;  // head frame H in the head receiver frame
  std::optional<double> eye_separation_mm;
  std::vector<Hotspot> hotspots;  // one per (method, tool): pivot before touch, each by tool
  std::optional<LocalFrame> world_frame;
  std::vector<ResultRef> results;
  // The predicted colocation error, or why there is none (predicted_colocation_missing: e.g.
  // "no active tracker result", "both eyes must be calibrated").
  std::optional<PredictedColocation> predicted_colocation;
  std::string predicted_colocation_missing;
  // Whether any result of the profile is stale (an application that must not draw with a
  // calibration computed from a superseded upstream stage refuses the profile).
  bool HasStale() const;
  // In a user's application-independent profile: the applications whose pair with this user
  // has a key of its own (ProfileSubscription waits for such an application's key instead of
  // composing it).
  std::vector<std::string> applications;
  // In a user's application-independent profile: the applications whose defaults are published
  // (ProfileSubscription waits for that key before composing).
  std::vector<std::string> application_defaults;
  // A composed profile: the revision of the application's defaults it holds (0: none). Its
  // `revision` is the larger of the two keys'; a change of either is an update.
  std::int64_t defaults_revision = 0;
  // Increases with every publication, across server restarts too: the server's start count
  // (epoch) in the high 32 bits, its change count (one counter for every key) in the low ones.
  // Printed as "epoch:change" (RevisionText). A composed profile has the larger of its two keys'.
  std::int64_t revision = 0;
  std::int64_t updated_us = 0;

  // The hotspot of `tool`, or nullptr. A profile holds at most one hotspot per (method, tool),
  // ordered by method then tool (the server's order, kept by ComposeProfile): a tool with both
  // gives its pivot hotspot, a tool with one its touch hotspot.
  const Hotspot* FindHotspot(const std::string& tool) const;
  // A few lines for people: eyes, separation, hotspots, world frame, revision.
  std::string ToString() const;
};

// Decodes and checks a published profile. Throws wire::WireError naming the field for a
// non-finite number, a non-unit quaternion, a world frame whose axes are not orthonormal (or
// whose determinant disagrees with left_handed), an out-of-range enumeration, or a predicted
// colocation figure that is not finite or negative.
Profile DecodeProfile(const UserProfile& message);

// A revision for people: "epoch:change" (the server's start count and its change count).
std::string RevisionText(std::int64_t revision);

}  // namespace colocate::client
