#include "calib/registration/head_frame.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "calib/geometry/pose_validation.hpp"
#include "calib/geometry/rotation.hpp"
#include "calib/solver/option_checks.hpp"

namespace colocate::calib {
namespace {

bool UsableDirection(const Eigen::Vector3d& direction, const char* name, std::string* error) {
  return (direction.allFinite() && direction.norm() > 1e-9) ||
         option_checks::Fail(name, "expected a finite, non-zero direction", error);
}

}  // namespace

bool HeadFrameOptions::IsValid(std::string* error) const {
  namespace c = option_checks;
  return UsableDirection(up_head_receiver, "up_head_receiver", error) &&
         UsableDirection(right_head_receiver, "right_head_receiver", error) &&
         c::Positive(min_eye_separation_mm, "min_eye_separation_mm", error) &&
         c::AtLeastOther(max_eye_separation_mm, min_eye_separation_mm, "min_eye_separation_mm",
                         "max_eye_separation_mm", error) &&
         (min_up_to_eye_axis_angle_rad > 0.0 ||
          c::Fail("min_up_to_eye_axis_angle_rad", "expected an angle > 0", error)) &&
         c::Within(min_up_to_eye_axis_angle_rad, 0.0, DegToRad(90.0),
                   "min_up_to_eye_axis_angle_rad", error) &&
         c::NonNegative(pupillometer_tolerance_mm, "pupillometer_tolerance_mm", error);
}

HeadFrame ComputeHeadFrame(const Eigen::Vector3d& p_receiver_left_eye,
                           const Eigen::Matrix3d& left_covariance_mm2,
                           const Eigen::Vector3d& p_receiver_right_eye,
                           const Eigen::Matrix3d& right_covariance_mm2,
                           std::optional<double> pupillometer_mm, const HeadFrameOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("head frame: " + why);
  RequireFinite(p_receiver_left_eye, "left eye offset");
  RequireFinite(p_receiver_right_eye, "right eye offset");
  if (!left_covariance_mm2.allFinite() || !right_covariance_mm2.allFinite()) {
    throw std::invalid_argument("head frame: an eye offset covariance is not finite");
  }
  if (pupillometer_mm && !(std::isfinite(*pupillometer_mm) && *pupillometer_mm > 0.0)) {
    throw std::invalid_argument(
        "head frame: pupillometer separation must be a positive number "
        "of mm, got " +
        std::to_string(*pupillometer_mm));
  }
  const Eigen::Vector3d eye_axis = p_receiver_right_eye - p_receiver_left_eye;
  HeadFrame head;
  head.eye_separation_mm = eye_axis.norm();
  if (head.eye_separation_mm < options.min_eye_separation_mm ||
      head.eye_separation_mm > options.max_eye_separation_mm) {
    throw std::invalid_argument(
        "head frame: eye separation " + std::to_string(head.eye_separation_mm) +
        " mm is outside the plausible range " + std::to_string(options.min_eye_separation_mm) +
        ".." + std::to_string(options.max_eye_separation_mm) + " mm");
  }
  const Eigen::Vector3d x = eye_axis / head.eye_separation_mm;
  if (x.dot(options.right_head_receiver) <= 0.0) {
    throw std::invalid_argument(
        "head frame: the right eye is not to the right of the left eye (along the receiver's "
        "right axis): are the left and right eye offsets swapped?");
  }
  if (!options.up_head_receiver.allFinite() || options.up_head_receiver.norm() < 1e-9) {
    throw std::invalid_argument("head frame: the up axis must be a finite non-zero vector");
  }
  const Eigen::Vector3d up = options.up_head_receiver.normalized();
  const double up_angle = std::acos(std::min(1.0, std::abs(up.dot(x))));
  if (up_angle < options.min_up_to_eye_axis_angle_rad) {
    throw std::invalid_argument("head frame: the up axis is " + std::to_string(RadToDeg(up_angle)) +
                                " deg from the eye axis, below the minimum " +
                                std::to_string(RadToDeg(options.min_up_to_eye_axis_angle_rad)) +
                                " deg");
  }
  const Eigen::Vector3d y = (up - x * x.dot(up)).normalized();
  head.X_receiver_head.linear().col(0) = x;
  head.X_receiver_head.linear().col(1) = y;
  head.X_receiver_head.linear().col(2) = x.cross(y);
  head.X_receiver_head.translation() = 0.5 * (p_receiver_left_eye + p_receiver_right_eye);
  // de = x^T (d e_R - d e_L), the two estimates independent.
  head.eye_separation_stddev_mm =
      std::sqrt(std::max(0.0, x.dot((left_covariance_mm2 + right_covariance_mm2) * x)));
  if (pupillometer_mm) {
    head.pupillometer_mm = pupillometer_mm;
    head.pupillometer_difference_mm = head.eye_separation_mm - *pupillometer_mm;
    head.pupillometer_consistent =
        std::abs(head.pupillometer_difference_mm) <= options.pupillometer_tolerance_mm;
  }
  return head;
}

std::string HeadFrame::Report() const {
  std::ostringstream out;
  out << "head frame: eye separation " << eye_separation_mm << " mm (sd "
      << eye_separation_stddev_mm << " mm)\n"
      << "  H origin (head receiver frame) mm: " << X_receiver_head.translation().transpose()
      << "\n";
  if (pupillometer_mm) {
    out << "  pupillometer " << *pupillometer_mm << " mm, difference " << pupillometer_difference_mm
        << " mm: " << (pupillometer_consistent ? "consistent" : "INCONSISTENT") << "\n";
  }
  return out.str();
}

}  // namespace colocate::calib
