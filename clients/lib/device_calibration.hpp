#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>

#include "calib/phantom/phantom_model.hpp"
#include "calib/registration/projector_correction.hpp"
#include "calib/tracker/correction_table.hpp"
#include "idl/colocate.h"
#include "storage/names.hpp"

// A workbench's device calibration as applications use it, decoded (and checked) from the
// DeviceState message the server publishes into calib/ value types.
namespace colocate::client {

// The tracker registration (paper 4.3): the transmitter in the PHANToM frame and the stylus
// receiver in the stylus frame, with standard deviations of (rx, ry, rz) rad, (tx, ty, tz) mm.
struct TrackerRegistration {
  Eigen::Isometry3d X_phantom_transmitter = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_stylus_receiver = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 1> std_dev_phantom_transmitter = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> std_dev_stylus_receiver = Eigen::Matrix<double, 6, 1>::Zero();
  std::int64_t result_id = 0;
};

// The screen registration (paper 4.1): the PHANToM base in the screen frame and the screen size.
struct ScreenCalibration {
  Eigen::Isometry3d X_screen_phantom = Eigen::Isometry3d::Identity();
  double width_mm = 0.0;
  double height_mm = 0.0;
  std::int64_t result_id = 0;
};

// The projector's linearisation (paper 4.1), screen frame: a point drawn at
// correction.Apply(p) appears at p, to within rms_mm (the fit's leave-one-out figure).
struct ProjectorCalibration {
  calib::ProjectorCorrection correction;
  double rms_mm = 0.0;
  std::int64_t result_id = 0;
};

// Every part is optional: a workbench is calibrated stage by stage.
struct DeviceCalibration {
  std::string workbench;
  // The calibrated DHH table and the joint-3 convention (full_estimate is not published: false).
  std::optional<calib::PhantomModel> phantom;
  std::int64_t phantom_result_id = 0;
  std::optional<TrackerRegistration> tracker_registration;
  // The distortion correction table (transmitter frame).
  std::optional<calib::CorrectionTable> tracker_correction;
  std::int64_t tracker_correction_result_id = 0;
  std::optional<ScreenCalibration> screen;
  std::optional<ProjectorCalibration> projector;
  std::int64_t revision = 0;  // as Profile::revision

  std::int64_t updated_us = 0;

  std::string ToString() const;
};

// Decodes and checks a published device state. Throws wire::WireError naming the field for a
// non-finite number, a non-unit quaternion, a correction table whose node count is not
// dims[0] * dims[1] * dims[2] (or more than max_correction_nodes: by default the most a server
// stores and publishes, storage::kMaxCorrectionNodes), a spacing <= 0 or dims < 2,
// a projector correction whose degree is outside 0..5, whose coefficients are not 2 x
// (d+1)(d+2)/2, whose scale is not > 0 or whose projective map is singular.
DeviceCalibration DecodeDeviceState(
    const DeviceState& message, std::size_t max_correction_nodes = storage::kMaxCorrectionNodes);

}  // namespace colocate::client
