#include "calib/visual/colocation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace colocate::calib {
namespace {

// Where the ray from `eye` through `point` meets the screen z = 0 (equations 4 and 5 in 3D).
Eigen::Vector3d ScreenImage(const Eigen::Vector3d& eye, const Eigen::Vector3d& point,
                            const char* which) {
  const double dz = eye.z() - point.z();
  if (std::abs(dz) < 1e-9) {
    throw std::domain_error(std::string("the ") + which +
                            " modelled eye is level with the drawn point: its ray never meets "
                            "the screen");
  }
  const double t = eye.z() / dz;  // eye + t (point - eye) has z = 0
  return eye + t * (point - eye);
}

}  // namespace

PerceivedPoint3 PerceivedPointOnScreen(const StereoEyes& actual, const StereoEyes& modelled,
                                       const Eigen::Vector3d& p_screen_drawn,
                                       const DisplayMap& display) {
  Eigen::Vector3d G = ScreenImage(modelled.p_screen_left, p_screen_drawn, "left");
  Eigen::Vector3d H = ScreenImage(modelled.p_screen_right, p_screen_drawn, "right");
  if (display) {
    G << display(G.head<2>()), 0.0;
    H << display(H.head<2>()), 0.0;
    if (!G.allFinite() || !H.allFinite()) {
      throw std::domain_error("the display map put an image at a point that is not finite");
    }
  }
  const Eigen::Vector3d& A = actual.p_screen_left;
  const Eigen::Vector3d& D = actual.p_screen_right;
  if (A.z() == 0.0 || D.z() == 0.0) {
    throw std::domain_error("an actual eye lies on the screen surface");
  }
  // Closest points A + s u and D + t v of the rays u = G - A, v = H - D.
  const Eigen::Vector3d u = G - A, v = H - D, w = A - D;
  const double a = u.dot(u), b = u.dot(v), c = v.dot(v), d = u.dot(w), e = v.dot(w);
  const double denominator = a * c - b * b;
  if (!(std::abs(denominator) > 1e-12 * a * c)) {
    throw std::domain_error("the seen rays are parallel: the perceived point is at infinity");
  }
  const double s = (b * e - c * d) / denominator;
  const double t = (a * e - b * d) / denominator;
  const Eigen::Vector3d on_left = A + s * u, on_right = D + t * v;
  return {(on_left + on_right) / 2.0, (on_left - on_right).norm()};
}

PerceivedPoint3 PerceivedPointOnScreen(const StereoEyes& actual, const StereoEyes& modelled,
                                       const Eigen::Vector3d& p_screen_drawn) {
  return PerceivedPointOnScreen(actual, modelled, p_screen_drawn, DisplayMap());
}

double ColocationError(const StereoEyes& actual, const StereoEyes& modelled,
                       const Eigen::Vector3d& p_screen_tip_drawn,
                       const Eigen::Vector3d& p_screen_tip_true, const DisplayMap& display) {
  return (PerceivedPointOnScreen(actual, modelled, p_screen_tip_drawn, display).p_screen -
          p_screen_tip_true)
      .norm();
}

double ColocationError(const StereoEyes& actual, const StereoEyes& modelled,
                       const Eigen::Vector3d& p_screen_tip_drawn,
                       const Eigen::Vector3d& p_screen_tip_true) {
  return ColocationError(actual, modelled, p_screen_tip_drawn, p_screen_tip_true, DisplayMap());
}

std::string ColocationSummary::ToString() const {
  char text[128];
  std::snprintf(text, sizeof text, "rms %.2f mm, median %.2f mm, max %.2f mm (n = %d)",
                metrics.rms_mm, median_mm, metrics.max_mm, metrics.count);
  return text;
}

ColocationSummary SummarizeColocation(std::vector<double> errors_mm) {
  if (errors_mm.empty()) throw std::invalid_argument("SummarizeColocation: no errors");
  for (std::size_t i = 0; i < errors_mm.size(); ++i) {
    if (!std::isfinite(errors_mm[i])) {
      throw std::invalid_argument("SummarizeColocation: error " + std::to_string(i) +
                                  " is not finite");
    }
  }
  ColocationSummary summary;
  summary.metrics = ComputeErrorMetrics(errors_mm);
  std::sort(errors_mm.begin(), errors_mm.end());
  const std::size_t n = errors_mm.size();
  summary.median_mm =
      n % 2 == 1 ? errors_mm[n / 2] : (errors_mm[n / 2 - 1] + errors_mm[n / 2]) / 2.0;
  return summary;
}

}  // namespace colocate::calib
