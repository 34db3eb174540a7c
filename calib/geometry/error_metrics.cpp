#include "calib/geometry/error_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace colocate::calib {

ErrorMetrics ComputeErrorMetrics(const std::vector<double>& distances_mm) {
  ErrorMetrics m;
  m.count = static_cast<int>(distances_mm.size());
  if (m.count == 0) return m;
  double sum = 0.0, sum_sq = 0.0;
  for (const double d : distances_mm) {
    sum += d;
    sum_sq += d * d;
    m.max_mm = std::max(m.max_mm, d);
  }
  m.mean_mm = sum / m.count;
  m.rms_mm = std::sqrt(sum_sq / m.count);
  return m;
}

std::string ErrorMetrics::ToString() const {
  char buffer[128];
  std::snprintf(buffer, sizeof buffer, "rms %.2f mm, mean %.2f mm, max %.2f mm (n = %d)", rms_mm,
                mean_mm, max_mm, count);
  return buffer;
}

}  // namespace colocate::calib
