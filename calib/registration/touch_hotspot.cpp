#include "calib/registration/touch_hotspot.hpp"
#include "calib/geometry/error_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "calib/geometry/pose_validation.hpp"
#include "calib/solver/option_checks.hpp"

namespace colocate::calib {

bool TouchHotspotOptions::IsValid(std::string* error) const {
  namespace c = option_checks;
  return c::NonNegative(model_error_mm, "model_error_mm", error) &&
         c::Positive(model_error_length_mm, "model_error_length_mm", error);
}

TouchHotspot CalibrateHotspotByTouch(const std::vector<HotspotTouch>& touches,
                                     const TouchHotspotOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("hotspot by touch: " + why);
  const int n = static_cast<int>(touches.size());
  // One touch fits exactly and would report zero uncertainty: two are the least that say anything.
  const int needed = std::max(options.min_touches, 2);
  if (n < needed) {
    throw std::invalid_argument("hotspot by touch: " + std::to_string(n) +
                                " touches given, at least " + std::to_string(needed) + " needed");
  }
  std::vector<Eigen::Vector3d> offsets;
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < n; ++i) {
    const std::string what = "touch " + std::to_string(i);
    poses.push_back(ValidatedPose(touches[i].X_tracker_receiver, what));
    RequireFinite(touches[i].p_tracker_target, what + " target point");
    offsets.push_back(poses.back().inverse() * touches[i].p_tracker_target);
  }
  TouchHotspot result;
  result.num_touches = n;
  for (const auto& c : offsets) result.p_receiver_hotspot += c;
  result.p_receiver_hotspot /= n;
  for (int i = 0; i < n; ++i) {
    result.residuals_mm.push_back(
        (poses[i] * result.p_receiver_hotspot - touches[i].p_tracker_target).norm());
  }
  const ErrorMetrics metrics = ComputeErrorMetrics(result.residuals_mm);
  result.rms_residual_mm = metrics.rms_mm;
  result.max_residual_mm = metrics.max_mm;

  // Covariance. Each touch gives the offset c_i = R_i^T (q_i - p_i), scattered about c by
  // white errors (the tracker's position noise and the placement of the hotspot on the target:
  // isotropic, so R_i^T leaves them unchanged; and the orientation noise times the lever |c|,
  // small for hand-held levers) and by the declared model error u_i = -R_i^T b_i, b_i the
  // distortion left at the receiver position p_i, with covariances K_ij = k_ij R_i^T R_j,
  // k_ij = e^2 exp(-|p_i - p_j|^2 / (2 l^2)). The mean c has the covariance
  //   s^2 / n I + C_model,  C_model = (1/n^2) sum_ij K_ij.
  // The residuals show the part of the model error that differs between touches: the expected
  // residual sum of squares is 3 (n - 1) s^2 + 3 n e^2 - n tr C_model, so that part is taken out
  // of s^2 before C_model is added (touches far apart, whose distortions are independent, keep
  // the covariance of their residuals; touches close together, which share it, get C_model).
  // s^2 pools all nu = 3 (n - 1) residual components, and with so few of them it is itself
  // uncertain: the estimate's distribution is then a Student t with nu degrees of freedom, whose
  // covariance is nu / (nu - 2) times its scale (3 for two touches, 1.1 for eight); reported as
  // such, the normalised error is 1 on average, not nu / (nu - 2).
  const int nu = 3 * (n - 1);
  double sum_sq = n * metrics.rms_mm * metrics.rms_mm;
  Eigen::Matrix3d model = Eigen::Matrix3d::Zero();
  if (options.model_error_mm > 0.0) {
    const double e2 = options.model_error_mm * options.model_error_mm;
    const double l2 = options.model_error_length_mm * options.model_error_length_mm;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const double r2 = (poses[i].translation() - poses[j].translation()).squaredNorm();
        model +=
            e2 * std::exp(-r2 / (2.0 * l2)) * poses[i].linear().transpose() * poses[j].linear();
      }
    }
    model /= static_cast<double>(n) * n;
    sum_sq = std::max(0.0, sum_sq - (3.0 * n * e2 - n * model.trace()));
  }
  const double white = sum_sq / nu / n * nu / (nu - 2.0);
  result.covariance_mm2 = white * Eigen::Matrix3d::Identity() + model;
  result.hotspot_stddev_mm = result.covariance_mm2.diagonal().cwiseSqrt();
  return result;
}

std::string TouchHotspot::Report() const {
  std::ostringstream out;
  out << "hotspot by touch: " << num_touches << " touches\n"
      << "  hotspot offset (receiver frame) mm: " << p_receiver_hotspot.transpose() << "  (sd "
      << hotspot_stddev_mm.transpose() << ")\n"
      << "  residual |R_i c + p_i - q_i|: rms " << rms_residual_mm << " mm, max " << max_residual_mm
      << " mm\n";
  return out.str();
}

}  // namespace colocate::calib
