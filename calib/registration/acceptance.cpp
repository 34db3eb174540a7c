#include "calib/registration/acceptance.hpp"

#include <algorithm>

#include "calib/registration/residual_tests.hpp"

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

}  // namespace

AcceptanceVerdict AcceptPivot(const PivotCalibration& pivot, bool robust, const NoiseModel& noise,
                              const RegistrationAcceptanceLimits& limits) {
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
  return Verdict(TestTouchResiduals(hotspot, noise, target_mm), /*tracker=*/true,
                 {CheckAtMost("hotspot_stddev_mm", hotspot.hotspot_stddev_mm.maxCoeff(),
                              limits.max_tip_stddev_mm),
                  CheckAtMost("hotspot_offset_mm", hotspot.p_receiver_hotspot.norm(),
                              limits.max_tip_offset_mm)});
}

AcceptanceVerdict AcceptEye(const EyeCalibration& eye, const std::vector<EyeAlignment>& alignments,
                            const NoiseModel& noise, const RegistrationAcceptanceLimits& limits) {
  return Verdict(
      TestEyeResiduals(eye, alignments, noise), /*tracker=*/false,
      {CheckAtMost("eye_stddev_mm", eye.eye_stddev_mm.maxCoeff(), limits.max_eye_stddev_mm),
       CheckAtMost("eye_offset_mm", eye.p_receiver_eye.norm(), limits.max_eye_offset_mm)});
}

AcceptanceVerdict AcceptScreenRegistration(const ScreenRegistration& registration,
                                           const RegistrationAcceptanceLimits& limits) {
  AcceptanceVerdict verdict;
  verdict.checks.push_back(
      CheckAtMost("rms_residual_mm", registration.rms_residual_mm, limits.max_screen_rms_mm));
  return verdict;
}

AcceptanceVerdict AcceptProjectorLinearization(const std::vector<GridCorrespondence>& grid,
                                               const ProjectorLinearization& fit,
                                               double reading_mm) {
  return Verdict(TestProjectorResiduals(grid, fit.correction, reading_mm), /*tracker=*/false, {});
}

AcceptanceVerdict AcceptWorldFrame(const CombinedWorldDefinition& definition,
                                   const RegistrationAcceptanceLimits& limits) {
  AcceptanceVerdict verdict;
  verdict.checks.push_back(
      CheckAtMost("origin_rms_mm", definition.origin_rms_mm, limits.max_world_origin_rms_mm));
  return verdict;
}

}  // namespace colocate::calib
