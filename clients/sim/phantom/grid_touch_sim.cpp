#include "clients/sim/phantom/grid_touch_sim.hpp"

#include <Eigen/Geometry>

namespace colocate::sim {

std::optional<calib::JointAngles> GridToucher::Touch(int point, int grid,
                                                     const Eigen::Vector3d& p_grid) {
  const SimulatedPhantomData& data = phantom_.data();
  const bool first = touches_[point]++ == 0;
  if (first) {
    for (const auto& s : data.samples) {
      if (s.grid == grid && (s.p_grid - p_grid).norm() < 1e-6) return s.psi_rad;
    }
  }
  const auto pose = data.true_grid_poses.find(grid);
  if (pose == data.true_grid_poses.end()) return std::nullopt;
  const Eigen::Isometry3d& X = pose->second;
  std::normal_distribution<double> noise(0.0, 0.3);
  for (int attempt = 0; attempt < 20; ++attempt) {
    const Eigen::Vector3d p = X * p_grid + Eigen::Vector3d(noise(rng_), noise(rng_), noise(rng_));
    if (const auto reached = phantom_.Reach(p, X.linear().col(2), rng_)) {
      return phantom_.DeviceReadings(*reached);
    }
  }
  return std::nullopt;
}

}  // namespace colocate::sim
