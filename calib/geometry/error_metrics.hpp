#pragma once

#include <string>
#include <vector>

namespace colocate::calib {

// Summary of 3D distances between measured and predicted points, in mm. Exactly:
//   rms_mm  = sqrt( (1/n) sum_i d_i^2 ),
//   mean_mm = (1/n) sum_i d_i,
//   max_mm  = max_i d_i,
// where d_i = || p_measured_i - p_predicted_i || is the Euclidean distance of sample i.
// With count == 0 every field is 0.
struct ErrorMetrics {
  int count = 0;
  double rms_mm = 0.0;
  double mean_mm = 0.0;
  double max_mm = 0.0;

  // "rms 0.84 mm, mean 0.71 mm, max 2.10 mm (n = 38)"
  std::string ToString() const;
};

ErrorMetrics ComputeErrorMetrics(const std::vector<double>& distances_mm);

}  // namespace colocate::calib
