// Registration's and PoseErrorStats' text: what `colocate tracker calibrate` and the server's
// logs print.
#include <cmath>
#include <sstream>

#include "calib/geometry/rotation.hpp"
#include "calib/tracker/registration.hpp"  // IWYU pragma: associated

namespace colocate::calib {

void PoseErrorStats::Add(double position_error_mm, double angle_rad) {
  position_.Add(position_error_mm);
  angle_.Add(angle_rad);
  count = static_cast<std::size_t>(position_.count());
  position_max_mm = position_.Max();
  orientation_max_rad = angle_.Max();
}

void PoseErrorStats::Finish() {
  position_rms_mm = position_.Rms();
  orientation_rms_rad = angle_.Rms();
}

std::string PoseErrorStats::ToString() const {
  std::ostringstream out;
  out.precision(3);
  out << std::fixed << "n=" << count << "  position rms " << position_rms_mm << " max "
      << position_max_mm << " mm,  orientation rms " << RadToDeg(orientation_rms_rad) << " max "
      << RadToDeg(orientation_max_rad) << " deg";
  return out.str();
}

std::string Registration::ToString() const {
  std::ostringstream out;
  out.precision(3);
  out << std::fixed;
  auto pose = [&](const char* name, const Eigen::Isometry3d& X,
                  const Eigen::Matrix<double, 6, 1>& sd) {
    const Eigen::Vector3d w = LogRotation(X.linear());
    out << "  " << name << ": translation_mm [" << X.translation().transpose() << "] (sd "
        << sd.tail<3>().transpose() << "), rotation_vector_deg [" << (w * RadToDeg(1.0)).transpose()
        << "] (sd " << (sd.head<3>() * RadToDeg(1.0)).transpose() << ")\n";
  };
  out << "registration from " << near_indices.size() << " near-source samples (within "
      << near_radius_mm << " mm of the transmitter), " << iterations << " iterations\n";
  pose("X_phantom_transmitter", X_phantom_transmitter, std_dev_phantom_transmitter);
  pose("X_stylus_receiver", X_stylus_receiver, std_dev_stylus_receiver);
  if (near_distortion_cell_mm > near_distortion.correlation_length_mm) {
    out << "  note: the near-source field's pair sums were taken over cells of "
        << near_distortion_cell_mm << " mm, wider than its correlation length ("
        << near_distortion.correlation_length_mm
        << " mm): its share of the covariance is approximate; raise max_kernel_cells ("
        << near_distortion.max_kernel_cells << ") for a closer one\n";
  }
  out << "  residuals at the closed-form guess: " << initial_residuals.ToString() << "\n";
  out << "  residuals after the fit:            " << residuals.ToString() << "\n";
  return out.str();
}

}  // namespace colocate::calib
