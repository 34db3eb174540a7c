#include "clients/lib/apply.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace colocate::client {
namespace {

void RequireFinitePose(const Eigen::Isometry3d& X, const char* name) {
  if (!X.matrix().allFinite()) {
    throw std::invalid_argument(std::string(name) + " holds a value that is not finite");
  }
}

const Eigen::Isometry3d& ScreenPoseOf(const DeviceCalibration& device) {
  if (!device.screen) {
    throw std::invalid_argument("workbench '" + device.workbench + "' has no screen registration");
  }
  return device.screen->X_screen_phantom;
}

}  // namespace

EyePositions EyePositionsInWorld(const Profile& profile,
                                 const Eigen::Isometry3d& X_world_receiver) {
  RequireFinitePose(X_world_receiver, "X_world_receiver");
  EyePositions out;
  if (profile.left_eye) out.p_world_left_eye = X_world_receiver * profile.left_eye->p_receiver_eye;
  if (profile.right_eye) {
    out.p_world_right_eye = X_world_receiver * profile.right_eye->p_receiver_eye;
  }
  return out;
}

Eigen::Vector3d EyePositionInWorld(const Profile& profile, EyeCode eye,
                                   const Eigen::Isometry3d& X_world_receiver) {
  const std::optional<EyeOffset>& offset = eye == EYE_LEFT ? profile.left_eye : profile.right_eye;
  if (!offset) {
    throw std::invalid_argument(std::string("the ") + (eye == EYE_LEFT ? "left" : "right") +
                                " eye of user '" + profile.user + "' is not calibrated");
  }
  RequireFinitePose(X_world_receiver, "X_world_receiver");
  return X_world_receiver * offset->p_receiver_eye;
}

Eigen::Vector3d HotspotInWorld(const Hotspot& hotspot, const Eigen::Isometry3d& X_world_receiver) {
  RequireFinitePose(X_world_receiver, "X_world_receiver");
  return X_world_receiver * hotspot.p_receiver_tip;
}

calib::PhantomFramePose CorrectedReceiverPose(
    const DeviceCalibration& device, const Eigen::Isometry3d& X_transmitter_receiver_measured) {
  if (!device.tracker_registration) {
    throw std::invalid_argument("workbench '" + device.workbench + "' has no tracker registration");
  }
  RequireFinitePose(X_transmitter_receiver_measured, "X_transmitter_receiver_measured");
  const Eigen::Isometry3d& X_phantom_transmitter =
      device.tracker_registration->X_phantom_transmitter;
  if (device.tracker_correction) {
    return calib::CorrectToPhantomFrame(device.tracker_correction->View(), X_phantom_transmitter,
                                        X_transmitter_receiver_measured);
  }
  return {X_phantom_transmitter * X_transmitter_receiver_measured, false,
          std::numeric_limits<double>::quiet_NaN()};
}

Eigen::Vector3d TipPositionFromJoints(const DeviceCalibration& device,
                                      const calib::JointAngles& readings_rad) {
  if (!device.phantom) {
    throw std::invalid_argument("workbench '" + device.workbench + "' has no PHANToM table");
  }
  for (std::size_t i = 0; i < readings_rad.size(); ++i) {
    if (!std::isfinite(readings_rad[i])) {
      throw std::invalid_argument("joint reading psi" + std::to_string(i + 1) +
                                  "_rad is not finite");
    }
  }
  return calib::TipPositionFromReadings(*device.phantom, readings_rad);
}

ScreenEyes EyesInScreen(const Profile& profile, const DeviceCalibration& device,
                        const Eigen::Isometry3d& X_transmitter_head_measured) {
  const Eigen::Isometry3d& X_screen_phantom = ScreenPoseOf(device);
  const calib::PhantomFramePose head = CorrectedReceiverPose(device, X_transmitter_head_measured);
  const EyePositions eyes =
      EyePositionsInWorld(profile, X_screen_phantom * head.X_phantom_receiver);
  return {eyes.p_world_left_eye, eyes.p_world_right_eye, head.in_table, head.predicted_error_mm};
}

Eigen::Vector3d PhantomTipInScreen(const DeviceCalibration& device,
                                   const calib::JointAngles& readings_rad) {
  const Eigen::Isometry3d& X_screen_phantom = ScreenPoseOf(device);
  return X_screen_phantom * TipPositionFromJoints(device, readings_rad);
}

ScreenToolTip ToolTipInScreen(const Hotspot& hotspot, const DeviceCalibration& device,
                              const Eigen::Isometry3d& X_transmitter_tool_measured) {
  const Eigen::Isometry3d& X_screen_phantom = ScreenPoseOf(device);
  const calib::PhantomFramePose tool = CorrectedReceiverPose(device, X_transmitter_tool_measured);
  return {HotspotInWorld(hotspot, X_screen_phantom * tool.X_phantom_receiver), tool.in_table,
          tool.predicted_error_mm};
}

Eigen::Vector3d ScreenToLocal(const LocalFrame& frame, const Eigen::Vector3d& p_screen) {
  return frame.X_screen_local.inverse(Eigen::Affine) * p_screen;
}

ProjectorPoint PredistortForProjector(const DeviceCalibration& device,
                                      const Eigen::Vector2d& p_screen_intended_mm) {
  if (!p_screen_intended_mm.allFinite()) {
    throw std::invalid_argument("p_screen_intended_mm holds a value that is not finite");
  }
  if (!device.projector) return {p_screen_intended_mm, false};
  return {device.projector->correction.Apply(p_screen_intended_mm), true};
}

Eigen::Vector2d ScreenToPixel(const DeviceCalibration& device,
                              const Eigen::Vector2d& p_screen_commanded_mm, int width_px,
                              int height_px) {
  if (!device.screen) {
    throw std::invalid_argument("workbench '" + device.workbench + "' has no screen registration");
  }
  if (width_px <= 0 || height_px <= 0) {
    throw std::invalid_argument("width_px and height_px must be > 0, got " +
                                std::to_string(width_px) + " x " + std::to_string(height_px));
  }
  if (!p_screen_commanded_mm.allFinite()) {
    throw std::invalid_argument("p_screen_commanded_mm holds a value that is not finite");
  }
  return {(p_screen_commanded_mm.x() / device.screen->width_mm + 0.5) * width_px,
          (0.5 - p_screen_commanded_mm.y() / device.screen->height_mm) * height_px};
}

Eigen::Vector2d IntendedScreenPointToPixel(const DeviceCalibration& device,
                                           const Eigen::Vector2d& p_screen_intended_mm,
                                           int width_px, int height_px) {
  return ScreenToPixel(device,
                       PredistortForProjector(device, p_screen_intended_mm).p_screen_commanded_mm,
                       width_px, height_px);
}

}  // namespace colocate::client
