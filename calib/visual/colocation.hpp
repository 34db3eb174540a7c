#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "calib/geometry/error_metrics.hpp"

// Colocation: where the user sees the point an application draws, in three dimensions. Section 5
// of the paper (equations 2-5) in the screen frame (mm; the screen is z = 0, the viewer at
// z > 0): the application draws a point for the eyes where the calibrated chain puts them (the
// modelled eyes B, C), so its two images lie where the rays from B and C through the point meet
// the screen (G, H; equations 4 and 5); the user's actual eyes A, D see those images, and the
// perceived point F is where the rays A->G and D->H cross (equations 2 and 3). In three
// dimensions the two rays need not cross: F is the midpoint of their shortest connecting segment,
// and that segment's length (the vertical disparity a user must fuse) is reported with it.
namespace colocate::calib {

struct StereoEyes {
  Eigen::Vector3d p_screen_left = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_screen_right = Eigen::Vector3d::Zero();
};

struct PerceivedPoint3 {
  Eigen::Vector3d p_screen = Eigen::Vector3d::Zero();  // F
  double ray_gap_mm = 0.0;  // the shortest distance between the rays A->G and D->H
};

// F for `drawn` (screen frame) drawn for `modelled` eyes and seen by `actual` eyes. Throws
// std::domain_error naming the eye when a modelled eye is level with the drawn point (its ray
// never meets the screen), an actual eye is on the screen, or the seen rays are parallel (F at
// infinity).
PerceivedPoint3 PerceivedPointOnScreen(const StereoEyes& actual, const StereoEyes& modelled,
                                       const Eigen::Vector3d& p_screen_drawn);

// The display between what the application draws and what the user sees: where an image meant
// for screen point p (x, y, mm) appears on the screen. The identity is a perfect display; a
// projector's uncorrected distortion, or its residual after linearisation, is not.
using DisplayMap = std::function<Eigen::Vector2d(const Eigen::Vector2d&)>;

// As above, the two images displaced by `display` before the actual eyes see them.
PerceivedPoint3 PerceivedPointOnScreen(const StereoEyes& actual, const StereoEyes& modelled,
                                       const Eigen::Vector3d& p_screen_drawn,
                                       const DisplayMap& display);

// The colocation error of one tip position: the distance between the point the user perceives
// (the tip drawn where the calibrated chain puts it, for the modelled eyes, seen by the actual
// eyes) and the true tip, mm.
double ColocationError(const StereoEyes& actual, const StereoEyes& modelled,
                       const Eigen::Vector3d& p_screen_tip_drawn,
                       const Eigen::Vector3d& p_screen_tip_true);
// With the images displaced by `display`.
double ColocationError(const StereoEyes& actual, const StereoEyes& modelled,
                       const Eigen::Vector3d& p_screen_tip_drawn,
                       const Eigen::Vector3d& p_screen_tip_true, const DisplayMap& display);

// Colocation errors summarised: RMS, mean and max as every stage reports them (ErrorMetrics), and
// the median. Throws std::invalid_argument for no errors or a non-finite one.
struct ColocationSummary {
  ErrorMetrics metrics;
  double median_mm = 0.0;
  // "rms 1.23 mm, median 1.01 mm, max 3.40 mm (n = 1000)"
  std::string ToString() const;
};
ColocationSummary SummarizeColocation(std::vector<double> errors_mm);

}  // namespace colocate::calib
