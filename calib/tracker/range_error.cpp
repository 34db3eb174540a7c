#include "calib/tracker/range_error.hpp"

#include <algorithm>
#include <cmath>

namespace colocate::calib {

RangeErrorModel FitRangeErrorModel(const std::vector<Eigen::Vector3d>& p_transmitter_mm,
                                   const std::vector<double>& dp_norm_mm, double floor_mm) {
  std::vector<double> x, y;
  for (std::size_t i = 0; i < p_transmitter_mm.size() && i < dp_norm_mm.size(); ++i) {
    const double r = p_transmitter_mm[i].norm() / 1000.0;
    if (!(dp_norm_mm[i] > floor_mm) || !(r > 0.0) || !std::isfinite(r)) continue;
    x.push_back(std::log(r));
    y.push_back(std::log(dp_norm_mm[i]));
  }
  RangeErrorModel model;
  if (x.size() < 8) return model;
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= x.size();
  my /= y.size();
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  // A range spread (standard deviation of log r) below 0.1: the slope is undetermined.
  if (sxx < 0.01 * x.size()) return model;
  // A slope below 1: the points do not show a growth with range (a local source, a metal
  // object, dominates them), and a power law through them would be extrapolated wrongly (the
  // demo's workbench: n clamped to 1 gave 6.9 mm at head level against about 2 mm real). No model.
  if (sxy / sxx < 1.0) return model;
  model.exponent = std::min(sxy / sxx, 8.0);
  // The scale that matches the mean square of |dp| (the RMS the predicted error stands for).
  double data2 = 0.0, unit2 = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    data2 += std::exp(2.0 * y[i]);
    unit2 += std::exp(2.0 * model.exponent * x[i]);
  }
  model.at_1m_mm = std::sqrt(data2 / unit2);
  return model;
}

}  // namespace colocate::calib
