#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "calib/visual/colocation_prediction.hpp"
#include "idl/colocate.h"
#include "storage/results.hpp"

// The state the server publishes, built from what storage holds: a user's profile for an
// application (UserProfile) and a workbench's device state (DeviceState). The estimates are
// parsed from the JSON forms the solvers store (server/solve), so these functions are where
// that format is read back; a stored estimate that does not parse is reported by throwing
// std::runtime_error naming the result id and the key (the server logs it and skips the entry).
namespace colocate::server {

// The profile of `profile.user` for `profile.application` (empty key when none) on
// `workbench`, with every slot of storage's fallback chain: eye offsets (one eye may be absent),
// head frame and eye separation (the eye-less view result), hotspots (pivot and touch results;
// tool = storage::HotspotTool, one per (method, tool)), the world frame, and a
// ResultRefMsg for every entry (device-state kinds included), and the predicted colocation
// error (PredictedColocationFor). revision and updated_us are set
// by the caller's arguments. Estimate forms (idl/estimates): eye = EyeCalibrationToJson
// (eye_offset_mm, eye_offset_stddev_mm), head = HeadFrameToJson (head_origin_mm, head_rotation
// checked to be a rotation, eye_separation_mm), pivot = PivotCalibrationToJson (tip_offset_mm),
// touch = TouchHotspotToJson (hotspot_offset_mm), world = WorldFrameToJson whose parent must be
// "screen" (LocalFrameMsg is in the screen frame; another parent is an error).
// The prediction is evaluated over `geometry` (the workbench's viewing geometry,
// `--viewing-geometry`; default a seated user of the paper's workbench).
UserProfile ToWireProfile(const storage::Profile& profile, const std::string& workbench,
                          std::int64_t revision, std::int64_t updated_us,
                          const calib::ColocationGeometry& geometry = {});

// The colocation error predicted for the user of `msg` (calib::PredictColocation) from the
// results `profile` lists: the PHANToM's metrics.acceptance.tip_std_dev_mm, the screen's
// uncertainty (rotation_deg, translation_mm) and estimate translation_mm, the tracker's
// metrics.heldout_position_rms_mm and fit_after_orientation_rms_deg, the projector's
// metrics.leave_one_out_rms_mm, and msg's two eye offsets with their standard deviations. When a
// stage or a figure is missing, present is false and `missing` says which (never throws).
// Evaluated over `geometry`; predictions are cached by every input, the geometry included.
PredictedColocationMsg PredictedColocationFor(const storage::Profile& profile,
                                              const UserProfile& msg,
                                              const calib::ColocationGeometry& geometry = {});

// The device state of `workbench` from its active device-scope results (other results in the
// vector are ignored; should two devices of a kind both have one, the newest id wins): the
// PHANToM table (phantom; MODEL.json form, estimates::ParsePhantomModel), the tracker registration
// with its standard deviations and the correction table (tracker; TrackerCalibrationToJson,
// estimates::TrackerCalibrationFromJson), the screen registration (screen;
// ScreenRegistrationToJson: X_screen_phantom must be rigid, width_mm and height_mm positive).
// Absent parts have present = false.
DeviceState ToWireDeviceState(const std::string& workbench,
                              const std::vector<storage::ResultRecord>& active_results,
                              std::int64_t revision, std::int64_t updated_us);

// True when the two messages differ in anything but revision and updated_us (the server
// republishes a key only when it changed).
bool SameContent(const UserProfile& a, const UserProfile& b);
bool SameContent(const DeviceState& a, const DeviceState& b);

}  // namespace colocate::server
