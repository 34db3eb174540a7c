#include "idl/estimates/registration_estimates.hpp"

#include <cmath>
#include <stdexcept>

#include "calib/geometry/rotation.hpp"
#include "idl/estimates/phantom_estimates.hpp"

namespace colocate::estimates {

Json PivotCalibrationToJson(const calib::PivotCalibration& r) {
  Json j;
  j["version"] = kFormVersion;
  j["kind"] = "hotspot_pivot";
  j["tip_offset_mm"] = Vector3ToJson(r.p_receiver_tip);
  j["tip_offset_stddev_mm"] = Vector3ToJson(r.tip_stddev_mm);
  j["pivot_mm"] = Vector3ToJson(r.p_tracker_pivot);
  j["pivot_stddev_mm"] = Vector3ToJson(r.pivot_stddev_mm);
  j["covariance_mm2"] = MatrixToJson(r.covariance_mm2);
  j["linear_tip_offset_mm"] = Vector3ToJson(r.linear_p_receiver_tip);
  j["linear_pivot_mm"] = Vector3ToJson(r.linear_p_tracker_pivot);
  j["frames"] = "tip_offset_mm in the stylus receiver frame, pivot_mm in the tracker frame";
  j["residual_metric"] =
      "rms_residual_mm = sqrt(mean over all poses of |R_i t + p_i - p|^2), a root mean square "
      "of distances; mean_residual_mm is the plain mean distance";
  j["rms_residual_mm"] = r.rms_residual_mm;
  j["mean_residual_mm"] = r.mean_residual_mm;
  j["max_residual_mm"] = r.max_residual_mm;
  j["residuals_mm"] = VectorToJson(r.residuals_mm);
  j["outlier_threshold_mm"] = r.outlier_threshold_mm;
  j["outliers"] = r.outliers;  // 0-based pose (data row) indices
  j["inlier_rms_residual_mm"] = r.inlier_rms_residual_mm;
  j["angular_spread_deg"] = calib::RadToDeg(r.angular_spread_rad);
  j["linear_condition_number"] = r.linear_condition_number;
  j["loss"] = r.loss;
  j["sample_count"] = r.num_poses;
  return j;
}

Json TouchHotspotToJson(const calib::TouchHotspot& r) {
  Json j;
  j["version"] = kFormVersion;
  j["kind"] = "hotspot_touch";
  j["hotspot_offset_mm"] = Vector3ToJson(r.p_receiver_hotspot);
  j["hotspot_offset_stddev_mm"] = Vector3ToJson(r.hotspot_stddev_mm);
  j["frames"] = "hotspot_offset_mm in the receiver frame";
  j["residual_metric"] =
      "rms_residual_mm = sqrt(mean over touches of |R_i c + p_i - q_i|^2), q_i the touched point";
  j["rms_residual_mm"] = r.rms_residual_mm;
  j["max_residual_mm"] = r.max_residual_mm;
  j["residuals_mm"] = VectorToJson(r.residuals_mm);
  j["sample_count"] = r.num_touches;
  return j;
}

Json EyeCalibrationToJson(const calib::EyeCalibration& r, const std::string& eye) {
  Json j;
  j["version"] = kFormVersion;
  j["kind"] = "view_eye";
  j["eye"] = eye;
  j["eye_offset_mm"] = Vector3ToJson(r.p_receiver_eye);
  j["eye_offset_stddev_mm"] = Vector3ToJson(r.eye_stddev_mm);
  j["eye_offset_covariance_mm2"] = MatrixToJson(r.covariance_mm2);
  // The part of the covariance from errors the other eye shares (upstream stages' own errors).
  j["eye_offset_shared_covariance_mm2"] = MatrixToJson(r.shared_covariance_mm2);
  j["linear_eye_offset_mm"] = Vector3ToJson(r.linear_p_receiver_eye);
  j["frames"] = "eye_offset_mm in the head receiver frame";
  j["residual_metric"] =
      "rms_eye_to_line_mm = sqrt(mean over alignments of the squared distance from the eye "
      "(head pose applied to eye_offset_mm) to the line through marker and tool tip); "
      "rms_tip_to_sight_line_mm likewise from the tip to the line through marker and eye";
  j["rms_eye_to_line_mm"] = r.rms_eye_to_line_mm;
  j["max_eye_to_line_mm"] = r.max_eye_to_line_mm;
  j["eye_to_line_mm"] = VectorToJson(r.eye_to_line_mm);
  j["rms_tip_to_sight_line_mm"] = r.rms_tip_to_sight_line_mm;
  j["line_spread_deg"] = calib::RadToDeg(r.line_spread_rad);
  j["condition_number"] = r.condition_number;
  j["sample_count"] = r.num_alignments;
  return j;
}

EyeOffsetFile EyeOffsetFromJson(const Json& j, const std::string& where) {
  if (!j.is_object()) throw std::runtime_error(where + ": expected a JSON object");
  RequireFormVersion(j, where);
  EyeOffsetFile eye;
  eye.p_receiver_eye = RequireVector3(j, "eye_offset_mm", where);
  if (j.contains("eye")) eye.eye = RequireString(j, "eye", where);
  if (j.contains("eye_offset_covariance_mm2")) {
    eye.covariance_mm2 = RequireMatrix(j, "eye_offset_covariance_mm2", 3, 3, where);
  } else if (j.contains("eye_offset_stddev_mm")) {
    eye.covariance_mm2 = RequireVector3(j, "eye_offset_stddev_mm", where).cwiseAbs2().asDiagonal();
  }
  return eye;
}

Json HeadFrameToJson(const calib::HeadFrame& head, const EyeOffsetFile& left,
                     const EyeOffsetFile& right) {
  Json j;
  j["version"] = kFormVersion;
  j["kind"] = "view_head";
  j["eye_separation_mm"] = head.eye_separation_mm;
  j["eye_separation_stddev_mm"] = head.eye_separation_stddev_mm;
  j["head_origin_mm"] = Vector3ToJson(head.X_receiver_head.translation());
  j["head_rotation"] = MatrixToJson(head.X_receiver_head.linear());
  j["frames"] =
      "head frame H in the head receiver frame: origin at the eyes' midpoint, columns of "
      "head_rotation are H's x (toward the right eye), y (up) and z axes";
  j["left_eye_offset_mm"] = Vector3ToJson(left.p_receiver_eye);
  j["right_eye_offset_mm"] = Vector3ToJson(right.p_receiver_eye);
  j["left_eye_in_head_mm"] = Vector3ToJson(head.X_receiver_head.inverse() * left.p_receiver_eye);
  j["right_eye_in_head_mm"] = Vector3ToJson(head.X_receiver_head.inverse() * right.p_receiver_eye);
  if (head.pupillometer_mm) {
    j["pupillometer_mm"] = *head.pupillometer_mm;
    j["pupillometer_difference_mm"] = head.pupillometer_difference_mm;
    j["pupillometer_consistent"] = head.pupillometer_consistent;
  }
  j["sample_count"] = 2;
  return j;
}

Json WorldFrameToJson(const calib::WorldFrame& frame, const std::string& parent) {
  Json j;
  j["version"] = kFormVersion;
  j["kind"] = "world_frame";
  j["parent"] = parent;
  j["handedness"] = frame.handedness == calib::Handedness::kRight ? "right" : "left";
  j["origin_mm"] = Vector3ToJson(frame.origin());
  j["x_axis"] = Vector3ToJson(frame.axis(0));
  j["y_axis"] = Vector3ToJson(frame.axis(1));
  j["z_axis"] = Vector3ToJson(frame.axis(2));
  j["matrix_parent_local"] = MatrixToJson(frame.X_parent_local.matrix());
  j["input_axis_angle_deg"] = calib::RadToDeg(frame.input_axis_angle_rad);
  j["y_adjustment_deg"] = calib::RadToDeg(frame.y_adjustment_rad);
  j["sample_count"] = 1;
  return j;
}

Json ScreenRegistrationToJson(const calib::ScreenRegistration& r) {
  Json j;
  j["version"] = kFormVersion;
  j["kind"] = "screen_registration";
  j["width_mm"] = r.width_mm;
  j["height_mm"] = r.height_mm;
  j["screen_frame"] =
      "origin at the screen centre, x right, y up along the surface, z toward the viewer";
  j["X_screen_phantom"] = MatrixToJson(r.X_screen_phantom.matrix());
  j["translation_mm"] = Vector3ToJson(r.X_screen_phantom.translation());
  const Eigen::Quaterniond q(r.X_screen_phantom.linear());
  j["rotation_wxyz"] = Json::array({q.w(), q.x(), q.y(), q.z()});
  j["std_dev"] = {{"rotation_deg", Vector3ToJson(r.rotation_stddev_rad * 180.0 / calib::kPi)},
                  {"translation_mm", Vector3ToJson(r.translation_stddev_mm)},
                  {"covariance", MatrixToJson(r.covariance)},
                  {"covariance_white", MatrixToJson(r.covariance_white)},
                  {"touched_points_declared", !r.covariance_touched_points.isZero(0.0)},
                  {"convention",
                   "X = (exp(dr) R, t + dt): rotation about the screen axes, absolute translation; "
                   "covariance of (dr rad, dt mm): covariance_white, nu / (nu - 2) s^2 (J^T J)^-1 "
                   "with s^2 = sum |residual|^2 / nu, nu = 3 n - 6, plus, chained, the touched "
                   "points' shared error (the PHANToM table's covariance carried to the "
                   "registration: touched_points_declared)"}};
  j["residual_metric"] =
      "rms_residual_mm = sqrt(mean over touches of |X_screen_phantom p_phantom - p_screen|^2)";
  j["rms_residual_mm"] = r.rms_residual_mm;
  j["max_residual_mm"] = r.max_residual_mm;
  j["residuals_mm"] = VectorToJson(r.residuals_mm);
  j["rms_out_of_plane_mm"] = r.rms_out_of_plane_mm;
  j["max_distance_discrepancy_mm"] = r.max_distance_discrepancy_mm;
  j["sample_count"] = r.num_touches;
  return j;
}

Json ScreenTableSensitivityToJson(const ScreenTableSensitivity& sensitivity) {
  return {{"phantom_result_id", sensitivity.phantom_result_id},
          {"indices", sensitivity.indices},
          {"matrix", MatrixToJson(sensitivity.matrix)}};
}

std::optional<ScreenTableSensitivity> ScreenTableSensitivityFromUncertainty(
    const Json& uncertainty, const std::string& where) {
  if (!uncertainty.is_object() || !uncertainty.contains("touched_points_sensitivity")) {
    return std::nullopt;
  }
  const Json& s = uncertainty.at("touched_points_sensitivity");
  const std::string at = where + ".touched_points_sensitivity";
  RejectUnknownKeys(s, {"phantom_result_id", "indices", "matrix"}, at);
  ScreenTableSensitivity out;
  if (!s.contains("phantom_result_id") || !s.at("phantom_result_id").is_number_integer() ||
      s.at("phantom_result_id").get<std::int64_t>() <= 0) {
    throw std::runtime_error(at + ".phantom_result_id: expected a result id > 0");
  }
  out.phantom_result_id = s.at("phantom_result_id").get<std::int64_t>();
  out.indices = RequireTableIndices(s, "indices", at);
  out.matrix = RequireMatrix(s, "matrix", 6, static_cast<int>(out.indices.size()), at);
  return out;
}

Json ProjectorLinearizationToJson(const calib::ProjectorLinearization& r) {
  Json j;
  j["version"] = kFormVersion;
  j["kind"] = "projector_linearization";
  j["model"] = "ideal = H(measured) + P((H(measured) - centre_mm) / scale_mm), P polynomial";
  j["homography"] = MatrixToJson(r.correction.homography);
  j["polynomial_degree"] = r.correction.polynomial_degree;
  j["centre_mm"] = Json::array({r.correction.centre_mm.x(), r.correction.centre_mm.y()});
  j["scale_mm"] = r.correction.scale_mm;
  j["coefficients_mm"] = MatrixToJson(r.correction.coefficients);
  j["residual_metric"] = "rms of |corrected - ideal| over the grid points, mm";
  j["rms_uncorrected_mm"] = r.rms_uncorrected_mm;
  j["rms_projective_mm"] = r.rms_projective_mm;
  j["rms_corrected_mm"] = r.rms_corrected_mm;
  j["max_corrected_mm"] = r.max_corrected_mm;
  j["leave_one_out_rms_mm"] = r.leave_one_out_rms_mm;
  j["sample_count"] = r.num_points;
  return j;
}

calib::ProjectorCorrection ProjectorCorrectionFromJson(const Json& j, const std::string& where) {
  RequireFormVersion(j, where);
  calib::ProjectorCorrection c;
  c.homography = RequireMatrix(j, "homography", 3, 3, where);
  const double degree = RequireNumber(j, "polynomial_degree", where);
  if (degree < 0 || degree != std::floor(degree)) {
    throw std::runtime_error(where + ".polynomial_degree: expected a non-negative integer");
  }
  if (degree > 5) {
    throw std::runtime_error(where +
                             ".polynomial_degree: at most 5 (the device state carries "
                             "21 terms per axis), got " +
                             std::to_string(degree));
  }
  c.polynomial_degree = static_cast<int>(degree);
  if (c.polynomial_degree > 0) {
    const int terms = calib::ProjectorTermCount(c.polynomial_degree);
    if (!j.contains("centre_mm") || !j.at("centre_mm").is_array() ||
        j.at("centre_mm").size() != 2 || !j.at("centre_mm")[0].is_number() ||
        !j.at("centre_mm")[1].is_number()) {
      throw std::runtime_error(where + ".centre_mm: expected an array of two numbers");
    }
    c.centre_mm =
        Eigen::Vector2d(j.at("centre_mm")[0].get<double>(), j.at("centre_mm")[1].get<double>());
    c.scale_mm = RequireNumber(j, "scale_mm", where);
    if (!(c.scale_mm > 0.0)) throw std::runtime_error(where + ".scale_mm: must be positive");
    c.coefficients = RequireMatrix(j, "coefficients_mm", 2, terms, where);
  }
  return c;
}

}  // namespace colocate::estimates
