#pragma once

// The simulated user's hand in a guided PHANToM grid acquisition: where the arm's joints are when
// the probe tip is held on the grid point the guidance names. Used by the tests of `colocate
// acquire --kind phantom-grid` and by `colocate demo --devices simulated-serial`.
#include <Eigen/Core>
#include <map>
#include <optional>
#include <random>

#include "clients/sim/phantom/phantom_simulator.hpp"

namespace colocate::sim {

// Touches of a PhantomSimulator's grid points. Invariant: the simulator outlives it.
// The first touch of a point is the simulator's own sample of it (its placement error
// included); a later one is another reach of the true point with the stylus turned otherwise
// (0.3 mm placement noise per axis, seeded).
class GridToucher {
 public:
  explicit GridToucher(const PhantomSimulator& phantom, std::uint32_t seed = 5)
      : phantom_(phantom), rng_(seed) {}
  // The joint readings (as the device reports them) of the tip held on p_grid of `grid`, the
  // point the guidance calls `point`; nothing when the arm cannot reach it.
  std::optional<calib::JointAngles> Touch(int point, int grid, const Eigen::Vector3d& p_grid);
  // How often each point (the guidance's index) was touched.
  const std::map<int, int>& touches() const { return touches_; }

 private:
  const PhantomSimulator& phantom_;
  std::mt19937 rng_;
  std::map<int, int> touches_;
};

}  // namespace colocate::sim
