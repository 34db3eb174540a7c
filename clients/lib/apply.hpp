#pragma once

#include <Eigen/Geometry>
#include <limits>
#include <optional>

#include "calib/phantom/forward_kinematics.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "clients/lib/device_calibration.hpp"
#include "clients/lib/profile.hpp"

// Applying a profile and a device calibration at run time: what a workbench application does
// for every tracker and PHANToM sample. Allocation-free; each function throws
// std::invalid_argument naming the missing part (an eye not calibrated, no tracker
// registration, no PHANToM table) or the non-finite input.
namespace colocate::client {

// Both eyes' positions in the frame of the head receiver's pose (the tracker or world frame):
// p_world_eye = X_world_receiver * p_receiver_eye. An eye not calibrated stays nullopt.
struct EyePositions {
  std::optional<Eigen::Vector3d> p_world_left_eye;
  std::optional<Eigen::Vector3d> p_world_right_eye;
};
EyePositions EyePositionsInWorld(const Profile& profile, const Eigen::Isometry3d& X_world_receiver);
// One eye; throws when that eye is not calibrated in the profile.
Eigen::Vector3d EyePositionInWorld(const Profile& profile, EyeCode eye,
                                   const Eigen::Isometry3d& X_world_receiver);

// A tool's hotspot in the frame of its receiver's pose: X_world_receiver * p_receiver_tip.
Eigen::Vector3d HotspotInWorld(const Hotspot& hotspot, const Eigen::Isometry3d& X_world_receiver);

// A tracker reading corrected by the correction table (when the device state has one; else
// passed through) and expressed in the PHANToM frame by the registration:
// X_phantom_receiver = X_phantom_transmitter * corrected(X_transmitter_receiver_measured).
// in_table is false beyond the table's regions and margin (or without a table);
// predicted_error_mm is the table's predicted position error of the corrected receiver (NaN
// without a table or with a legacy one). Throws without a registration.
calib::PhantomFramePose CorrectedReceiverPose(
    const DeviceCalibration& device, const Eigen::Isometry3d& X_transmitter_receiver_measured);

// The probe tip in the PHANToM reference frame (the calibrated table's frame, grid 1) from the
// joint readings as the device reports them (psi3 per the table's joint-3 convention).
// Throws without a PHANToM table or for a non-finite reading.
Eigen::Vector3d TipPositionFromJoints(const DeviceCalibration& device,
                                      const calib::JointAngles& readings_rad);

// A point of the screen frame in an application's local frame: X_screen_local^-1 * p_screen.
Eigen::Vector3d ScreenToLocal(const LocalFrame& frame, const Eigen::Vector3d& p_screen);

// The whole chain, from readings as the devices report them to the screen frame: what an
// application draws with (one call per tracker frame or PHANToM sample). Each throws
// std::invalid_argument naming the stage the workbench lacks (no screen registration, tracker
// registration or PHANToM table) or the non-finite reading.

// Both eyes in the screen frame from a raw head reading (corrected, registered, through
// X_screen_phantom); in_table and predicted_error_mm (of the head receiver's position, not
// counting the lever arm to the eyes) as CorrectedReceiverPose. An eye not calibrated stays
// nullopt.
struct ScreenEyes {
  std::optional<Eigen::Vector3d> p_screen_left_eye;
  std::optional<Eigen::Vector3d> p_screen_right_eye;
  bool in_table = false;
  double predicted_error_mm = std::numeric_limits<double>::quiet_NaN();
};
ScreenEyes EyesInScreen(const Profile& profile, const DeviceCalibration& device,
                        const Eigen::Isometry3d& X_transmitter_head_measured);

// The PHANToM's probe tip in the screen frame from joint readings as the device reports them.
Eigen::Vector3d PhantomTipInScreen(const DeviceCalibration& device,
                                   const calib::JointAngles& readings_rad);

// A tracked tool's hotspot in the screen frame from its receiver's raw reading.
// in_table and predicted_error_mm (of the tool receiver's position) as CorrectedReceiverPose.
struct ScreenToolTip {
  Eigen::Vector3d p_screen_tip = Eigen::Vector3d::Zero();
  bool in_table = false;
  double predicted_error_mm = std::numeric_limits<double>::quiet_NaN();
};
ScreenToolTip ToolTipInScreen(const Hotspot& hotspot, const DeviceCalibration& device,
                              const Eigen::Isometry3d& X_transmitter_tool_measured);

// Where to draw so that a point appears at p_screen_intended_mm (screen frame x, y, mm): through
// the projector's linearisation when the device state has one (corrected true), else the point
// itself. Throws for a non-finite point.
struct ProjectorPoint {
  Eigen::Vector2d p_screen_commanded_mm = Eigen::Vector2d::Zero();
  bool corrected = false;
};
ProjectorPoint PredistortForProjector(const DeviceCalibration& device,
                                      const Eigen::Vector2d& p_screen_intended_mm);

// The image position of a commanded screen point, in continuous pixel coordinates of a
// width_px x height_px image filling the registered screen: origin at the image's upper left
// corner, u right, v down, pixel (i, j) covering [i, i+1) x [j, j+1):
//   u_px = (x_mm / width_mm + 1/2) width_px,  v_px = (1/2 - y_mm / height_mm) height_px.
// Throws without a screen registration, for sizes <= 0 or a non-finite point.
Eigen::Vector2d ScreenToPixel(const DeviceCalibration& device,
                              const Eigen::Vector2d& p_screen_commanded_mm, int width_px,
                              int height_px);

// Both: the pixel to draw at so that the point appears at p_screen_intended_mm.
Eigen::Vector2d IntendedScreenPointToPixel(const DeviceCalibration& device,
                                           const Eigen::Vector2d& p_screen_intended_mm,
                                           int width_px, int height_px);

}  // namespace colocate::client
