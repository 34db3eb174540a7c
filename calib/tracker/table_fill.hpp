#pragma once

#include <Eigen/Core>
#include <vector>

#include "calib/tracker/correction_grid.hpp"

namespace colocate::calib {

// Maps grid node indices to the table fit's unknowns; -1 for nodes without any sample nearby,
// which are left out of the solve (and filled by FillFromFit).
using UnknownIndex = std::vector<int>;

// Every node's six correction components: the fitted unknowns as solved, the others filled
// from them. The first layer around the fit continues its trend (linear extrapolation along each
// axis from the two fitted nodes behind it, averaged over the axes that have them: what the
// thin-plate term would do, and what the margin needs where the distortion grows fast). Beyond,
// the nearest filled value (a breadth-first sweep), smoothed by Gauss-Seidel sweeps of the
// six-neighbour average with the fitted and extrapolated nodes held fixed (a discrete harmonic
// fill: bounded, no overshoot). Node values of any kind give a continuous interpolant; the fill
// makes holes and the fade smooth.
Eigen::MatrixXd FillFromFit(const GridGeometry& g, const Eigen::MatrixXd& values,
                            const UnknownIndex& unknown);

}  // namespace colocate::calib
