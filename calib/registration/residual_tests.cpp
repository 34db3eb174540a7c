#include "calib/registration/residual_tests.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace colocate::calib {

double TrackedPointVariance(const NoiseModel& noise, double lever_mm) {
  const double swept = noise.tracker_orientation_rad * lever_mm;
  return noise.tracker_position_mm * noise.tracker_position_mm + (2.0 / 3.0) * swept * swept;
}

namespace {

// The declared tracker distortion left after correction, per axis: each reading's share of it
// differs from the others' as the receiver moves (a pivot's receiver sweeps a sphere of the
// tip's radius; touches are apart), so it adds to every residual's variance. Its full
// marginal variance is an upper bound: the fit absorbs the part the readings share.
double DistortionVariance(const NoiseModel& noise) {
  return noise.residual_distortion_mm * noise.residual_distortion_mm;
}

}  // namespace

ResidualTest TestPivotResiduals(const PivotCalibration& pivot, const NoiseModel& noise,
                                const ResidualTestOptions& options) {
  const double variance = TrackedPointVariance(noise, pivot.p_receiver_tip.norm()) +
                          noise.tip_placement_mm * noise.tip_placement_mm +
                          DistortionVariance(noise);
  if (!(variance > 0.0)) throw std::invalid_argument("pivot test: the noise model predicts 0");
  double chi2 = 0.0;
  for (const double r : pivot.residuals_mm) chi2 += r * r / variance;
  return TestResiduals(chi2, 3 * static_cast<int>(pivot.residuals_mm.size()) - 6, options);
}

double TouchedScreenPointVariance(const NoiseModel& noise) {
  return noise.phantom_tip_mm * noise.phantom_tip_mm + noise.marker_mm * noise.marker_mm;
}

ResidualTest TestScreenResiduals(const ScreenRegistration& registration, const NoiseModel& noise,
                                 const ResidualTestOptions& options) {
  const double variance = TouchedScreenPointVariance(noise);
  if (!(variance > 0.0)) {
    throw std::invalid_argument(
        "screen test: the noise model predicts 0 (phantom_tip_mm and marker_mm)");
  }
  double chi2 = 0.0;
  for (const double r : registration.residuals_mm) chi2 += r * r / variance;
  const int dof = 3 * static_cast<int>(registration.residuals_mm.size()) - 6;
  if (dof < 1)
    throw std::invalid_argument("screen test: fewer than three touches leave no degree of freedom");
  return TestResiduals(chi2, dof, options);
}

ResidualTest TestWorldResiduals(const CombinedWorldDefinition& combined, const NoiseModel& noise,
                                const ResidualTestOptions& options) {
  if (combined.count < 2) {
    throw std::invalid_argument("world test: one definition has no residual to test");
  }
  const double variance = TouchedScreenPointVariance(noise);
  if (!(variance > 0.0)) {
    throw std::invalid_argument(
        "world test: the noise model predicts 0 (phantom_tip_mm and marker_mm)");
  }
  const double chi2 = combined.count * combined.origin_rms_mm * combined.origin_rms_mm / variance;
  return TestResiduals(chi2, 3 * (combined.count - 1), options);
}

ResidualTest TestTouchResiduals(const TouchHotspot& hotspot, const NoiseModel& noise,
                                double target_mm, const ResidualTestOptions& options) {
  const double variance = TrackedPointVariance(noise, hotspot.p_receiver_hotspot.norm()) +
                          noise.tip_placement_mm * noise.tip_placement_mm + target_mm * target_mm +
                          DistortionVariance(noise);
  if (!(variance > 0.0)) throw std::invalid_argument("touch test: the noise model predicts 0");
  double chi2 = 0.0;
  for (const double r : hotspot.residuals_mm) chi2 += r * r / variance;
  return TestResiduals(chi2, 3 * static_cast<int>(hotspot.residuals_mm.size()) - 3, options);
}

ResidualTest TestEyeResiduals(const EyeCalibration& eye,
                              const std::vector<EyeAlignment>& alignments, const NoiseModel& noise,
                              const ResidualTestOptions& options) {
  if (alignments.size() != eye.tip_to_sight_line_mm.size()) {
    throw std::invalid_argument("eye test: " + std::to_string(alignments.size()) +
                                " alignments for " +
                                std::to_string(eye.tip_to_sight_line_mm.size()) + " residuals");
  }
  const double head = TrackedPointVariance(noise, eye.p_receiver_eye.norm());
  const double tip = noise.phantom_tip_mm * noise.phantom_tip_mm;
  const double marker = noise.marker_mm * noise.marker_mm;
  double chi2 = 0.0;
  for (std::size_t i = 0; i < alignments.size(); ++i) {
    const EyeAlignment& a = alignments[i];
    const Eigen::Vector3d p_eye = a.X_world_receiver * eye.p_receiver_eye;
    const double D = (p_eye - a.p_world_marker).norm();
    const double d = (a.p_world_tip - a.p_world_marker).norm();
    if (!(D > 0.0))
      throw std::invalid_argument("eye test: alignment " + std::to_string(i) +
                                  " has the eye on its marker");
    const double f = d / D;
    const double aim = noise.alignment_angle_rad * (D - d);
    const double variance = tip + marker * (1.0 - f) * (1.0 - f) + head * f * f + aim * aim;
    if (!(variance > 0.0)) throw std::invalid_argument("eye test: the noise model predicts 0");
    const double r = eye.tip_to_sight_line_mm[i];
    chi2 += r * r / variance;
  }
  return TestResiduals(chi2, 2 * static_cast<int>(alignments.size()) - 3, options);
}

ResidualTest TestProjectorResiduals(const std::vector<GridCorrespondence>& grid,
                                    const ProjectorCorrection& correction, double reading_mm,
                                    const ResidualTestOptions& options) {
  if (!(reading_mm > 0.0) || !std::isfinite(reading_mm)) {
    throw std::invalid_argument("projector test: reading_mm must be a positive number, got " +
                                std::to_string(reading_mm));
  }
  const int degree = correction.polynomial_degree;
  // The polynomial's constant and linear terms are an affine map of their own, which the
  // projective map's six affine parameters then add nothing to: with a polynomial the model
  // has 2 (the projective part) + 2 T parameters, without one the projective map's 8.
  const int parameters = degree <= 0 ? 8 : 2 + 2 * ProjectorTermCount(degree);
  const int dof = 2 * static_cast<int>(grid.size()) - parameters;
  if (dof < 1) {
    throw std::invalid_argument("projector test: " + std::to_string(grid.size()) +
                                " grid points leave no degrees of freedom for a degree-" +
                                std::to_string(degree) + " correction");
  }
  double chi2 = 0.0;
  for (const GridCorrespondence& g : grid) {
    chi2 +=
        (correction.Apply(g.measured_mm) - g.ideal_mm).squaredNorm() / (reading_mm * reading_mm);
  }
  return TestResiduals(chi2, dof, options);
}

}  // namespace colocate::calib
