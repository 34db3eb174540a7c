#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "calib/registration/eye_calibration.hpp"
#include "calib/registration/head_frame.hpp"
#include "calib/registration/pivot_calibration.hpp"
#include "calib/registration/projector_linearization.hpp"
#include "calib/registration/screen_registration.hpp"
#include "calib/registration/touch_hotspot.hpp"
#include "calib/registration/world_frame.hpp"
#include "idl/estimates/estimate_json.hpp"

// The stored forms of hotspot, view, world, screen and projector results (EYE.json, HOTSPOT.json,
// ... as files). Every form has "version" (estimate_json.hpp), "kind",
// the estimate, its standard deviation, the residual metrics (with "residual_metric" saying in
// words what the RMS is over) and "sample_count". Vectors are three-element arrays in mm,
// matrices arrays of rows.
namespace colocate::estimates {

// HOTSPOT.json: tip_offset_mm and pivot_mm (three-element arrays) with *_stddev_mm.
Json PivotCalibrationToJson(const calib::PivotCalibration& result);
// The hotspot of a touch calibration: hotspot_offset_mm with hotspot_offset_stddev_mm.
Json TouchHotspotToJson(const calib::TouchHotspot& result);
// EYE.json: eye_offset_mm (three-element array), its stddev and covariance. `eye` is "left",
// "right" or "unspecified".
Json EyeCalibrationToJson(const calib::EyeCalibration& result, const std::string& eye);

// What `colocate view head` needs from an EYE.json.
struct EyeOffsetFile {
  std::string eye = "unspecified";
  Eigen::Vector3d p_receiver_eye = Eigen::Vector3d::Zero();
  // From eye_offset_covariance_mm2, else diag(eye_offset_stddev_mm^2), else zero.
  Eigen::Matrix3d covariance_mm2 = Eigen::Matrix3d::Zero();
};
// Throws std::runtime_error naming `where` and the key for a missing or malformed eye_offset_mm.
// Other keys are allowed (the form may come from a newer version).
EyeOffsetFile EyeOffsetFromJson(const Json& json, const std::string& where);

Json HeadFrameToJson(const calib::HeadFrame& head, const EyeOffsetFile& left,
                     const EyeOffsetFile& right);
Json WorldFrameToJson(const calib::WorldFrame& frame, const std::string& parent);
Json ScreenRegistrationToJson(const calib::ScreenRegistration& result);
// How a screen registration chained through a PHANToM table moves with that table's estimated
// entries (calib::ScreenRegistration::sensitivity_touched_points), stored in the screen result's
// uncertainty under "touched_points_sensitivity":
//   {"phantom_result_id": 12, "indices": [0, ...], "matrix": [[...] x K] x 6}
// (rows rx, ry, rz rad, tx, ty, tz mm; columns the table entries `indices`, in the table's units,
// as the PHANToM result's covariance orders them). A stage that uses the registration with the
// same table (the world frame) counts the table's error once through it.
struct ScreenTableSensitivity {
  std::int64_t phantom_result_id = 0;
  std::vector<int> indices;
  Eigen::MatrixXd matrix;  // 6 x indices.size()
};
Json ScreenTableSensitivityToJson(const ScreenTableSensitivity& sensitivity);
// nullopt for an uncertainty without the key (not chained, or stored before it was). Throws
// std::runtime_error naming `where` and the field for a malformed one (a result id <= 0, table
// indices out of range or not ascending, a matrix not 6 x K or not finite).
std::optional<ScreenTableSensitivity> ScreenTableSensitivityFromUncertainty(
    const Json& uncertainty, const std::string& where);

Json ProjectorLinearizationToJson(const calib::ProjectorLinearization& result);
// Reads the correction back from a ProjectorLinearizationToJson file.
calib::ProjectorCorrection ProjectorCorrectionFromJson(const Json& json, const std::string& where);

}  // namespace colocate::estimates
