#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

namespace colocate::calib {

// How a magnetic tracker's uncorrected error grows with the range from its transmitter (the
// origin of the transmitter frame): RMS |dp| ~ at_1m_mm (r / 1 m)^exponent. Field distortion by
// nearby metal and the source's own field model both grow steeply with range, so beyond the data
// the raw error keeps growing at the rate the samples show, where a fixed "uncorrected level"
// (their RMS) would not. Fitted to the table's own fitted correction (noise averaged out), a pure
// function of the calibration data, unless the workbench declares one
// (TableFitOptions::declared_range_error). at_1m_mm 0: no model (too few or too close points).
struct RangeErrorModel {
  double at_1m_mm = 0.0;
  double exponent = 0.0;
  bool Valid() const { return at_1m_mm > 0.0; }
  // The modelled RMS raw error at p_transmitter (mm); 0 without a model. Inline: the
  // evaluator (correction_eval.hpp) calls it per reading outside the grid.
  double At(const Eigen::Vector3d& p_transmitter_mm) const noexcept {
    if (!Valid()) return 0.0;
    return at_1m_mm * std::pow(p_transmitter_mm.norm() / 1000.0, exponent);
  }
};

// Fits log |dp| = log a + n log r by least squares over the points whose |dp| is above
// floor_mm (the noise level: below it |dp| says little about the distortion), n at most 8,
// then rescales a so that the model's mean square over those points equals theirs.
// No model (at_1m_mm 0) for fewer than 8 points, a range spread below 10%, or a fitted slope
// below 1 (the points do not grow with range: a local disturbance dominates them).
RangeErrorModel FitRangeErrorModel(const std::vector<Eigen::Vector3d>& p_transmitter_mm,
                                   const std::vector<double>& dp_norm_mm, double floor_mm);

}  // namespace colocate::calib
