#pragma once

#include <optional>
#include <string>
#include <vector>

#include "calib/tracker/correction_table.hpp"
#include "calib/tracker/link_sample.hpp"
#include "calib/tracker/registration.hpp"
#include "calib/tracker/table_fit.hpp"

namespace colocate::calib {

// 0.01, 0.03, 0.1, 0.3, 1 and 3: a decade either way of the earlier fixed 0.2, in half-decade
// steps.
std::vector<double> DefaultSmoothingCandidates();

// Options of CalibrateTracker: the two stages' own options, and the held-out check.
struct TrackerCalibrationOptions {
  RegistrationOptions registration;
  TableFitOptions table;
  // Every holdout_every-th sample (0-based index % holdout_every == holdout_every - 1) is held
  // out of a second table fit, and the samples held out are corrected by that table: the
  // figure a table that only fits its own samples (no smoothing, cells smaller than the sample
  // spacing) cannot pass. Default 3; 0 turns the check off. 1 is refused (nothing to fit).
  int holdout_every = 3;
  // Whether the table's smoothing weight is chosen from the data (the default) or taken from
  // table.smoothing as given. Chosen by cross-validation inside the training samples (every
  // holdout_every-th of them held out, or every third when holdout_every is 0): the candidate
  // with the smallest held-out position RMS. The gate's held-out samples take no part in the
  // choice, so the gate stays an honest figure.
  bool choose_smoothing = true;
  // The candidates, each >= 0; must not be empty when choose_smoothing. Default
  // DefaultSmoothingCandidates().
  std::vector<double> smoothing_candidates = DefaultSmoothingCandidates();
  // The predicted error's growth away from the data is measured: the samples are split into a
  // checkerboard of cubes of this side, a table is fitted to one colour and corrects the other,
  // and the extrapolation term of the predicted error is scaled so that its mean square matches
  // the observed excess over the base error there (table.curvature_scale, never below 1).
  // Default 200 mm (four default cells: the held-out cubes reach 100 mm from the data, as far
  // as a margin and a gap between sampled boxes do). 0 turns it off (or give
  // table.curvature_scale other than 1). Costs one table fit.
  double extrapolation_block_mm = 200.0;
  // The registration's covariance includes the distortion left at the near-source samples
  // (NearSourceDistortion): the part the two poses absorb is invisible in the residuals, so the
  // white-noise covariance alone is too small (mean NEES/6 of X_phantom_transmitter 5.65 over 60
  // simulated workbenches, registration_uncertainty_test). When registration.near_distortion
  // declares none and this is true (the default), CalibrateTracker declares the correction the
  // fitted table applies at the near-source samples' reported positions: its per-axis RMS as
  // position_mm (the field the table sees there, which the registration left in the samples),
  // no rotation part (declared too, it made X_stylus_receiver's rotation twice as pessimistic),
  // correlated over registration.near_distortion.correlation_length_mm. False: the white-noise
  // covariance only (or the declared one as given).
  bool near_distortion_from_table = true;
  // The whole calibration's wall-clock budget (s), checked between its fits (after the
  // registration, before each cross-validation fit, the held-out fit, the curvature's and the
  // final one): past it CalibrateTracker throws SolveDeadlineExceeded naming where it was.
  // Default 600 (the demo's 4,000 samples take about 0.3 s, a 100k-node table some tens).
  double max_solve_seconds = 600.0;

  // The stages' own IsValid, holdout_every 0 or >= 2, (when choosing the smoothing) at least
  // one candidate, each finite and >= 0, and a budget > 0. False with *error naming the field.
  bool IsValid(std::string* error) const;
};

// One candidate of the smoothing choice: its cross-validated position RMS (mm) over `count`
// held-out training samples.
struct SmoothingTrial {
  double smoothing = 0.0;
  double heldout_rms_mm = 0.0;
  int count = 0;
};

// The result of a tracker calibration: the registration, the correction table and how well the
// table fits the samples it was built from (pose errors of the samples in the trusted region,
// in_table, against the link-implied poses, before and after correction).
// Invariant: table covers table_fit_options.regions (or the samples' bounding box).
struct TrackerCalibration {
  Registration registration;
  std::optional<CorrectionTable> table;  // always set by CalibrateTracker
  TableFitSummary table_fit;
  PoseErrorStats fit_before;  // raw readings of the samples in the trusted region
  PoseErrorStats fit_after;   // the same readings corrected
  std::size_t samples_outside_table = 0;
  // The held-out check (holdout_every > 0): the held-out samples in the trusted region of the
  // table fitted without them, raw and corrected by it, and how many fell beyond it.
  PoseErrorStats heldout_before;
  PoseErrorStats heldout_after;
  std::size_t heldout_outside_table = 0;
  // Why the held-out check could not be made (its table fit was refused); empty when it was.
  std::string heldout_unavailable;
  // The smoothing weight the table was fitted with, and how it was chosen (empty when given).
  double smoothing = 0.0;
  std::vector<SmoothingTrial> smoothing_trials;
  // The factor the block cross-validation gave the fitted curvature (1 when not measured), and
  // over how many corrected samples of the held-out cubes.
  double curvature_scale = 1.0;
  int curvature_scale_count = 0;
  // The per-axis RMS (mm) of the table's position correction at the near-source samples, the
  // near_distortion_from_table figure (computed whether or not it was declared); 0 when none.
  double near_source_correction_mm = 0.0;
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
                                    const TrackerCalibrationOptions& options);
// With the default options. (An overload, not a default argument: GCC 12 warns falsely about
// the temporary's vectors when it is built in the caller.)
TrackerCalibration CalibrateTracker(const std::vector<LinkSample>& samples);

// Corrects a reading and expresses it in the PHANToM base frame:
// X_phantom_receiver = X_phantom_transmitter * corrected X_transmitter_receiver. in_table as in
// CorrectionTableView::Correct (outside the table the reading is only re-expressed), and so is
// predicted_error_mm (the predicted position error of the corrected reading, mm).
struct PhantomFramePose {
  Eigen::Isometry3d X_phantom_receiver;
  bool in_table;
  double predicted_error_mm;
};
PhantomFramePose CorrectToPhantomFrame(const CorrectionTableView& table,
                                       const Eigen::Isometry3d& X_phantom_transmitter,
                                       const Eigen::Isometry3d& X_transmitter_receiver_measured);

}  // namespace colocate::calib
