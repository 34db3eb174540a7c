#include "calib/tracker/tracker_calibration.hpp"

#include <sstream>

#include "calib/geometry/rotation.hpp"

namespace colocate::calib {

DistortionSample DistortionOf(const LinkSample& sample,
                              const Eigen::Isometry3d& X_phantom_transmitter,
                              const Eigen::Isometry3d& X_stylus_receiver) {
  const Eigen::Isometry3d X_true =
      ReceiverPoseFromStylus(X_phantom_transmitter, X_stylus_receiver, sample.X_phantom_stylus);
  const Eigen::Isometry3d& X_meas = sample.X_transmitter_receiver_measured;
  DistortionSample d;
  d.p_transmitter_measured = X_meas.translation();
  d.dp_mm = X_true.translation() - X_meas.translation();
  d.rotation_vector_rad = LogRotation(X_true.linear() * X_meas.linear().transpose());
  return d;
}

TrackerCalibration CalibrateTracker(const std::vector<LinkSample>& samples,
                                    const TrackerCalibrationOptions& options) {
  TrackerCalibration result;
  result.registration = RegisterTracker(samples, options.registration);
  const Registration& reg = result.registration;
  std::vector<DistortionSample> distortion;
  distortion.reserve(samples.size());
  for (const LinkSample& s : samples) {
    distortion.push_back(DistortionOf(s, reg.X_phantom_transmitter, reg.X_stylus_receiver));
  }
  result.table = FitCorrectionTable(distortion, options.table, &result.table_fit);
  const CorrectionTableView view = result.table->View();
  for (const LinkSample& s : samples) {
    const Eigen::Isometry3d X_true = ReceiverPoseFromStylus(
        reg.X_phantom_transmitter, reg.X_stylus_receiver, s.X_phantom_stylus);
    const Eigen::Isometry3d& X_meas = s.X_transmitter_receiver_measured;
    const CorrectedPose c = view.Correct(X_meas.translation(), Eigen::Quaterniond(X_meas.linear()));
    if (!c.in_table) {
      ++result.samples_outside_table;
      continue;
    }
    result.fit_before.Add((X_meas.translation() - X_true.translation()).norm(),
                          RotationAngleBetween(X_meas.linear(), X_true.linear()));
    result.fit_after.Add(
        (c.p_transmitter_receiver - X_true.translation()).norm(),
        RotationAngleBetween(c.q_transmitter_receiver.toRotationMatrix(), X_true.linear()));
  }
  result.fit_before.Finish();
  result.fit_after.Finish();
  return result;
}

std::string TrackerCalibration::ToString() const {
  std::ostringstream out;
  out << registration.ToString() << table_fit.ToString() << "\n"
      << "  fit samples in usable cells, raw:       " << fit_before.ToString() << "\n"
      << "  fit samples in usable cells, corrected: " << fit_after.ToString() << "\n"
      << "  samples outside the usable table: " << samples_outside_table << "\n";
  return out.str();
}

PhantomFramePose CorrectToPhantomFrame(const CorrectionTableView& table,
                                       const Eigen::Isometry3d& X_phantom_transmitter,
                                       const Eigen::Isometry3d& X_transmitter_receiver_measured) {
  const CorrectedPose c =
      table.Correct(X_transmitter_receiver_measured.translation(),
                    Eigen::Quaterniond(X_transmitter_receiver_measured.linear()));
  Eigen::Isometry3d X_transmitter_receiver = Eigen::Isometry3d::Identity();
  X_transmitter_receiver.linear() = c.q_transmitter_receiver.normalized().toRotationMatrix();
  X_transmitter_receiver.translation() = c.p_transmitter_receiver;
  return {X_phantom_transmitter * X_transmitter_receiver, c.in_table};
}

}  // namespace colocate::calib
