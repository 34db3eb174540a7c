#pragma once

#include <Eigen/Core>
#include <vector>

namespace colocate::calib {

// The touched points' own error, shared by every touch: they come from calibrated models
// upstream (the PHANToM's table, chained; for points in the screen frame also the screen
// registration) whose K parameters p have covariance `parameter_covariance` (K x K);
// `jacobians[i]` (3 x K) is d p_i / d p of touched point i, in the frame the stage takes the
// points in. The residuals see only what of that error varies between the touches; what the
// touches share moves the estimate unseen.
struct TouchedPointUncertainty {
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> jacobians;
  Eigen::MatrixXd parameter_covariance;
};

}  // namespace colocate::calib
