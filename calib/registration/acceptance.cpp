#include "calib/registration/acceptance.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "calib/geometry/rotation.hpp"
#include "calib/registration/residual_tests.hpp"
#include "calib/solver/option_checks.hpp"

namespace colocate::calib {
namespace {

AcceptanceVerdict Verdict(const ResidualTest& test, bool tracker,
                          std::vector<AcceptanceCheck> figures) {
  AcceptanceVerdict verdict;
  verdict.residual_test = test;
  verdict.checks = std::move(figures);
  for (auto& check : ResidualChecks("chi2_per_dof", test, tracker)) {
    verdict.checks.push_back(std::move(check));
  }
  return verdict;
}

void RequireValid(const RegistrationAcceptanceLimits& limits) {
  std::string why;
  if (!limits.IsValid(&why)) throw std::invalid_argument("acceptance limits: " + why);
}

}  // namespace

bool RegistrationAcceptanceLimits::IsValid(std::string* error) const {
  namespace c = option_checks;
  return c::Positive(max_tip_stddev_mm, "max_tip_stddev_mm", error) &&
         c::Positive(max_tip_offset_mm, "max_tip_offset_mm", error) &&
         c::Positive(max_eye_stddev_mm, "max_eye_stddev_mm", error) &&
         c::Positive(max_eye_offset_mm, "max_eye_offset_mm", error) &&
         c::Positive(max_screen_corner_stddev_mm, "max_screen_corner_stddev_mm", error) &&
         c::Positive(min_screen_size_mm, "min_screen_size_mm", error) &&
         c::AtLeastOther(max_screen_size_mm, min_screen_size_mm, "min_screen_size_mm",
                         "max_screen_size_mm", error) &&
         c::Positive(max_screen_phantom_distance_mm, "max_screen_phantom_distance_mm", error) &&
         c::Positive(max_world_point_stddev_mm, "max_world_point_stddev_mm", error) &&
         c::Positive(world_workspace_radius_mm, "world_workspace_radius_mm", error) &&
         c::Positive(max_world_y_adjustment_rad, "max_world_y_adjustment_rad", error) &&
         c::Positive(max_world_origin_offset_mm, "max_world_origin_offset_mm", error);
}

AcceptanceVerdict AcceptPivot(const PivotCalibration& pivot, bool robust, const NoiseModel& noise,
                              const RegistrationAcceptanceLimits& limits) {
  RequireValid(limits);
  PivotCalibration tested = pivot;
  if (robust) {
    tested.residuals_mm.clear();
    for (std::size_t i = 0; i < pivot.residuals_mm.size(); ++i) {
      const bool outlier = std::find(pivot.outliers.begin(), pivot.outliers.end(),
                                     static_cast<int>(i)) != pivot.outliers.end();
      if (!outlier) tested.residuals_mm.push_back(pivot.residuals_mm[i]);
    }
  }
  return Verdict(
      TestPivotResiduals(tested, noise), /*tracker=*/true,
      {CheckAtMost("tip_stddev_mm", pivot.tip_stddev_mm.maxCoeff(), limits.max_tip_stddev_mm),
       CheckAtMost("tip_offset_mm", pivot.p_receiver_tip.norm(), limits.max_tip_offset_mm)});
}

AcceptanceVerdict AcceptTouch(const TouchHotspot& hotspot, const NoiseModel& noise,
                              double target_mm, const RegistrationAcceptanceLimits& limits) {
  RequireValid(limits);
  return Verdict(TestTouchResiduals(hotspot, noise, target_mm), /*tracker=*/true,
                 {CheckAtMost("hotspot_stddev_mm", hotspot.hotspot_stddev_mm.maxCoeff(),
                              limits.max_tip_stddev_mm),
                  CheckAtMost("hotspot_offset_mm", hotspot.p_receiver_hotspot.norm(),
                              limits.max_tip_offset_mm)});
}

AcceptanceVerdict AcceptEye(const EyeCalibration& eye, const std::vector<EyeAlignment>& alignments,
                            const NoiseModel& noise, const RegistrationAcceptanceLimits& limits) {
  RequireValid(limits);
  return Verdict(
      TestEyeResiduals(eye, alignments, noise), /*tracker=*/false,
      {CheckAtMost("eye_stddev_mm", eye.eye_stddev_mm.maxCoeff(), limits.max_eye_stddev_mm),
       CheckAtMost("eye_offset_mm", eye.p_receiver_eye.norm(), limits.max_eye_offset_mm)});
}

namespace {

// value within [low, high]; the reason names the side it left by.
AcceptanceCheck CheckWithin(const std::string& name, double value, double low, double high,
                            const std::string& why) {
  if (value < low) {
    AcceptanceCheck check{name, value, low, false, ""};
    check.reason = name + " " + FormatAcceptanceFigure(value) + " < " +
                   FormatAcceptanceFigure(low) + ": " + why;
    return check;
  }
  return CheckAtMost(name, value, high, why);
}

}  // namespace

AcceptanceVerdict AcceptScreenRegistration(const ScreenRegistration& registration,
                                           const NoiseModel& noise,
                                           const RegistrationAcceptanceLimits& limits) {
  RequireValid(limits);
  const std::string size_why = "not the size of a display (another unit?)";
  return Verdict(
      TestScreenResiduals(registration, noise), /*tracker=*/false,
      {CheckAtMost("corner_stddev_mm", MaxScreenCornerStddevMm(registration),
                   limits.max_screen_corner_stddev_mm),
       CheckWithin("screen_width_mm", registration.width_mm, limits.min_screen_size_mm,
                   limits.max_screen_size_mm, size_why),
       CheckWithin("screen_height_mm", registration.height_mm, limits.min_screen_size_mm,
                   limits.max_screen_size_mm, size_why),
       CheckAtMost("phantom_distance_mm", registration.X_screen_phantom.translation().norm(),
                   limits.max_screen_phantom_distance_mm,
                   "the PHANToM base out of reach of the screen it touched")});
}

AcceptanceVerdict AcceptProjectorLinearization(const std::vector<GridCorrespondence>& grid,
                                               const ProjectorLinearization& fit,
                                               double reading_mm) {
  return Verdict(TestProjectorResiduals(grid, fit.correction, reading_mm), /*tracker=*/false, {});
}

AcceptanceVerdict AcceptWorldFrame(const CombinedWorldDefinition& definition,
                                   const WorldFrame& frame,
                                   const Eigen::Matrix<double, 6, 6>& covariance,
                                   const NoiseModel& noise,
                                   const RegistrationAcceptanceLimits& limits) {
  RequireValid(limits);
  std::vector<AcceptanceCheck> checks = {
      CheckAtMost("point_stddev_mm",
                  MaxWorldWorkspaceStddevMm(frame, covariance, limits.world_workspace_radius_mm),
                  limits.max_world_point_stddev_mm),
      CheckAtMost("y_adjustment_deg", RadToDeg(frame.y_adjustment_rad),
                  RadToDeg(limits.max_world_y_adjustment_rad),
                  "the y axis point is not on a line perpendicular to x"),
      CheckAtMost("origin_offset_mm", frame.origin().norm(), limits.max_world_origin_offset_mm,
                  "the origin is far off the workbench (another unit or frame?)")};
  if (definition.count < 2) {
    AcceptanceVerdict verdict;
    verdict.checks = std::move(checks);
    return verdict;
  }
  return Verdict(TestWorldResiduals(definition, noise), /*tracker=*/false, std::move(checks));
}

}  // namespace colocate::calib
