#pragma once

#include <optional>
#include <string>
#include <vector>

#include "calib/tracker/correction_table.hpp"
#include "calib/tracker/link_sample.hpp"
#include "calib/tracker/registration.hpp"
#include "calib/tracker/table_fit.hpp"

namespace colocate::calib {

// Options of CalibrateTracker: the two stages' own options.
struct TrackerCalibrationOptions {
  RegistrationOptions registration;
  TableFitOptions table;
};

// The result of a tracker calibration: the registration, the correction table and how well the
// table fits the samples it was built from (pose errors of the samples inside usable cells,
// against the link-implied poses, before and after correction).
// Invariant: table covers table_fit_options.regions (or the samples' bounding box).
struct TrackerCalibration {
  Registration registration;
  std::optional<CorrectionTable> table;  // always set by CalibrateTracker
  TableFitSummary table_fit;
  PoseErrorStats fit_before;  // raw readings of the samples in usable cells
  PoseErrorStats fit_after;   // the same readings corrected
  std::size_t samples_outside_table = 0;
  std::string ToString() const;
};

// The correction that maps a reading onto the link-implied pose, at the reading's position.
DistortionSample DistortionOf(const LinkSample& sample,
                              const Eigen::Isometry3d& X_phantom_transmitter,
                              const Eigen::Isometry3d& X_stylus_receiver);

// Registers the tracker (RegisterTracker), computes every sample's distortion with that
// registration and fits the correction table (FitCorrectionTable). Throws std::invalid_argument
// naming the problem for bad samples or options.
TrackerCalibration CalibrateTracker(const std::vector<LinkSample>& samples,
                                    const TrackerCalibrationOptions& options = {});

// Corrects a reading and expresses it in the PHANToM base frame:
// X_phantom_receiver = X_phantom_transmitter * corrected X_transmitter_receiver. in_table as in
// CorrectionTableView::Correct (outside the table the reading is only re-expressed).
struct PhantomFramePose {
  Eigen::Isometry3d X_phantom_receiver;
  bool in_table;
};
PhantomFramePose CorrectToPhantomFrame(const CorrectionTableView& table,
                                       const Eigen::Isometry3d& X_phantom_transmitter,
                                       const Eigen::Isometry3d& X_transmitter_receiver_measured);

}  // namespace colocate::calib
