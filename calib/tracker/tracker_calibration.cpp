#include "calib/tracker/tracker_calibration.hpp"
#include "calib/solver/solve_deadline.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "calib/geometry/error_metrics.hpp"
#include "calib/geometry/rotation.hpp"
#include "calib/solver/option_checks.hpp"

namespace colocate::calib {

std::vector<double> DefaultSmoothingCandidates() { return {0.01, 0.03, 0.1, 0.3, 1.0, 3.0}; }

bool TrackerCalibrationOptions::IsValid(std::string* error) const {
  std::string why;
  if (!registration.IsValid(&why)) return option_checks::Fail("registration", why, error);
  if (!table.IsValid(&why)) return option_checks::Fail("table", why, error);
  if (holdout_every < 0 || holdout_every == 1) {
    return option_checks::Fail(
        "holdout_every",
        "expected 0 (no held-out check) or >= 2, got " + std::to_string(holdout_every), error);
  }
  if (!option_checks::NonNegative(extrapolation_block_mm, "extrapolation_block_mm", error) ||
      !option_checks::Positive(max_solve_seconds, "max_solve_seconds", error)) {
    return false;
  }
  if (choose_smoothing) {
    if (smoothing_candidates.empty()) {
      return option_checks::Fail("smoothing_candidates", "empty (give at least one weight)", error);
    }
    for (const double w : smoothing_candidates) {
      if (!option_checks::NonNegative(w, "smoothing_candidates", error)) return false;
    }
  }
  return true;
}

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

namespace {

// The errors of samples `which` against their link-implied poses, raw and corrected by `view`
// (samples beyond its regions and margin, in_table false, are counted in *outside, not in the
// errors).
template <typename Which>
void EvaluateCorrection(const CorrectionTableView& view, const Registration& reg,
                        const std::vector<LinkSample>& samples, Which which, PoseErrorStats* before,
                        PoseErrorStats* after, std::size_t* outside) {
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!which(i)) continue;
    const LinkSample& s = samples[i];
    const Eigen::Isometry3d X_true = ReceiverPoseFromStylus(
        reg.X_phantom_transmitter, reg.X_stylus_receiver, s.X_phantom_stylus);
    const Eigen::Isometry3d& X_meas = s.X_transmitter_receiver_measured;
    const CorrectedPose c = view.Correct(X_meas.translation(), Eigen::Quaterniond(X_meas.linear()));
    if (!c.in_table) {
      ++*outside;
      continue;
    }
    before->Add((X_meas.translation() - X_true.translation()).norm(),
                RotationAngleBetween(X_meas.linear(), X_true.linear()));
    after->Add((c.p_transmitter_receiver - X_true.translation()).norm(),
               RotationAngleBetween(c.q_transmitter_receiver.toRotationMatrix(), X_true.linear()));
  }
  before->Finish();
  after->Finish();
}

// Cross-validates the smoothing weight on `training` (every k-th held out) and returns the
// trials; the chosen weight is the one of smallest held-out position RMS.
std::vector<SmoothingTrial> CrossValidateSmoothing(const std::vector<DistortionSample>& training,
                                                   const TableFitOptions& table_options,
                                                   const std::vector<double>& candidates,
                                                   std::size_t k, const SolveDeadline& deadline) {
  std::vector<DistortionSample> fit, check;
  for (std::size_t i = 0; i < training.size(); ++i) {
    (i % k == k - 1 ? check : fit).push_back(training[i]);
  }
  std::vector<SmoothingTrial> trials;
  for (const double smoothing : candidates) {
    deadline.Check("while cross-validating the smoothing (" + std::to_string(trials.size()) +
                   " of " + std::to_string(candidates.size()) + " weights tried)");
    TableFitOptions o = table_options;
    o.smoothing = smoothing;
    try {
      const CorrectionTable table = FitCorrectionTable(fit, o);
      const CorrectionTableView view = table.View();
      ErrorAccumulator errors;
      for (const DistortionSample& s : check) {
        const CorrectedPose c =
            view.Correct(s.p_transmitter_measured, Eigen::Quaterniond::Identity());
        if (!c.in_table) continue;
        errors.Add((c.p_transmitter_receiver - s.p_transmitter_measured - s.dp_mm).norm());
      }
      if (errors.count() > 0) trials.push_back({smoothing, errors.Rms(), errors.count()});
    } catch (const std::invalid_argument&) {
      // Too few samples for this split: no trial.
    }
  }
  return trials;
}

struct CurvatureScale {
  double scale = 1.0;
  int count = 0;
};

// The factor on the fitted curvature that makes the predicted error's extrapolation term match
// what is observed away from the data: a table fitted to the samples in the "even" cubes of a
// checkerboard of side block_mm corrects the samples in the "odd" ones, and
//   scale^2 = sum (e^2 - e0^2) / sum (predicted^2 - e0^2)
// over those in the table (e the corrected error against the sample, e0 the base error), at
// least 1 and at most 10. {1, 0} when the split leaves nothing to fit or to check.
CurvatureScale MeasureCurvatureScale(const std::vector<DistortionSample>& distortion,
                                     const TableFitOptions& table_options, double block_mm) {
  const Eigen::Vector3d origin = BoundingBox(distortion).min_mm;
  std::vector<DistortionSample> fit, check;
  for (const DistortionSample& s : distortion) {
    const Eigen::Vector3d cube = ((s.p_transmitter_measured - origin) / block_mm).array().floor();
    const long parity = static_cast<long>(cube.x() + cube.y() + cube.z());
    (parity % 2 == 0 ? fit : check).push_back(s);
  }
  CurvatureScale result;
  if (fit.empty() || check.empty()) return result;
  try {
    TableFitOptions o = table_options;
    o.curvature_scale = 1.0;
    o.fill_growth_scale = 0.0;  // the curvature term alone is what this measures
    const CorrectionTable table = FitCorrectionTable(fit, o);
    const CorrectionTableView view = table.View();
    const double e0_sq = table_options.base_error_mm * table_options.base_error_mm;
    double observed = 0.0, predicted = 0.0;
    for (const DistortionSample& s : check) {
      const CorrectedPose c =
          view.Correct(s.p_transmitter_measured, Eigen::Quaterniond::Identity());
      if (!c.in_table) continue;
      observed +=
          (c.p_transmitter_receiver - s.p_transmitter_measured - s.dp_mm).squaredNorm() - e0_sq;
      predicted += c.predicted_error_mm * c.predicted_error_mm - e0_sq;
      ++result.count;
    }
    if (result.count > 0 && predicted > 0.0 && observed > predicted) {
      result.scale = std::min(10.0, std::sqrt(observed / predicted));
    }
  } catch (const std::invalid_argument&) {
    result.count = 0;  // too few samples for this split
  }
  return result;
}

}  // namespace

TrackerCalibration CalibrateTracker(const std::vector<LinkSample>& samples,
                                    const TrackerCalibrationOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  const SolveDeadline deadline(options.max_solve_seconds);
  TrackerCalibration result;
  result.registration = RegisterTracker(samples, options.registration);
  deadline.Check("after the registration");
  const Registration& reg = result.registration;
  std::vector<DistortionSample> distortion;
  distortion.reserve(samples.size());
  for (const LinkSample& s : samples) {
    distortion.push_back(DistortionOf(s, reg.X_phantom_transmitter, reg.X_stylus_receiver));
  }
  // The regions of the full fit (the samples' box by default) serve the held-out fit too, so
  // held-out samples near its edge are not pushed outside by a smaller training box.
  TableFitOptions table_options = options.table;
  if (table_options.regions.empty()) table_options.regions = {BoundingBox(distortion)};

  // The smoothing weight, from the samples the gate does not hold out.
  if (options.choose_smoothing) {
    const std::size_t k =
        static_cast<std::size_t>(options.holdout_every > 0 ? options.holdout_every : 3);
    std::vector<DistortionSample> training;
    for (std::size_t i = 0; i < distortion.size(); ++i) {
      if (options.holdout_every == 0 || i % k != k - 1) training.push_back(distortion[i]);
    }
    result.smoothing_trials =
        CrossValidateSmoothing(training, table_options, options.smoothing_candidates, k, deadline);
    if (!result.smoothing_trials.empty()) {
      table_options.smoothing =
          std::min_element(result.smoothing_trials.begin(), result.smoothing_trials.end(),
                           [](const SmoothingTrial& a, const SmoothingTrial& b) {
                             return a.heldout_rms_mm < b.heldout_rms_mm;
                           })
              ->smoothing;
    }
  }
  result.smoothing = table_options.smoothing;

  // The held-out check first: its corrected RMS is the base of the full table's predicted
  // error, the figure that also counts the error of interpolating between samples.
  if (options.holdout_every > 0) {
    const std::size_t k = static_cast<std::size_t>(options.holdout_every);
    auto held_out = [k](std::size_t i) { return i % k == k - 1; };
    std::vector<DistortionSample> training;
    for (std::size_t i = 0; i < distortion.size(); ++i) {
      if (!held_out(i)) training.push_back(distortion[i]);
    }
    TableFitSummary training_fit;
    deadline.Check("before the held-out check's fit");
    try {
      const CorrectionTable training_table =
          FitCorrectionTable(training, table_options, &training_fit);
      EvaluateCorrection(training_table.View(), reg, samples, held_out, &result.heldout_before,
                         &result.heldout_after, &result.heldout_outside_table);
    } catch (const std::invalid_argument& e) {
      // The full fit stands; only its check could not be made (too few samples without the
      // held-out ones), which the caller must not take for a pass.
      result.heldout_unavailable = e.what();
    }
  }
  if (result.heldout_unavailable.empty() && result.heldout_after.count > 0 &&
      table_options.base_error_mm == 0.0) {
    table_options.base_error_mm = result.heldout_after.position_rms_mm;
  }
  if (options.extrapolation_block_mm > 0.0 && table_options.curvature_scale == 1.0) {
    deadline.Check("before the curvature's block fit");
    const CurvatureScale measured =
        MeasureCurvatureScale(distortion, table_options, options.extrapolation_block_mm);
    if (measured.count > 0) {
      table_options.curvature_scale = measured.scale;
      result.curvature_scale = measured.scale;
      result.curvature_scale_count = measured.count;
    }
  }
  deadline.Check("before the final table fit");
  result.table = FitCorrectionTable(distortion, table_options, &result.table_fit);
  {
    // The distortion the table sees where the registration's samples are.
    const CorrectionTableView view = result.table->View();
    ErrorAccumulator per_axis;
    for (const std::size_t i : reg.near_indices) {
      const Eigen::Vector3d p = samples[i].X_transmitter_receiver_measured.translation();
      const CorrectedPose c = view.Correct(p, Eigen::Quaterniond::Identity());
      per_axis.Add((c.p_transmitter_receiver - p).norm() / std::sqrt(3.0));
    }
    result.near_source_correction_mm = per_axis.count() > 0 ? per_axis.Rms() : 0.0;
  }
  if (options.near_distortion_from_table && !options.registration.near_distortion.Declared() &&
      result.near_source_correction_mm > 0.0) {
    NearSourceDistortion declared = options.registration.near_distortion;
    declared.position_mm = result.near_source_correction_mm;
    declared.rotation_rad = 0.0;
    DeclareNearSourceDistortion(ValidatedLinkSamples(samples), options.registration, declared,
                                "table: per-axis RMS of the correction at the " +
                                    std::to_string(reg.near_indices.size()) +
                                    " near-source samples",
                                &result.registration);
  }
  EvaluateCorrection(
      result.table->View(), reg, samples, [](std::size_t) { return true; }, &result.fit_before,
      &result.fit_after, &result.samples_outside_table);
  return result;
}

TrackerCalibration CalibrateTracker(const std::vector<LinkSample>& samples) {
  return CalibrateTracker(samples, TrackerCalibrationOptions());
}

std::string TrackerCalibration::ToString() const {
  std::ostringstream out;
  out << registration.ToString() << table_fit.ToString() << "\n"
      << "  fit samples in the trusted region, raw:       " << fit_before.ToString() << "\n"
      << "  fit samples in the trusted region, corrected: " << fit_after.ToString() << "\n"
      << "  samples beyond the regions and margin: " << samples_outside_table << "\n"
      << "  smoothing " << smoothing
      << (smoothing_trials.empty() ? " (given)" : " (chosen by cross-validation:");
  for (const SmoothingTrial& t : smoothing_trials) {
    out << " " << t.smoothing << " -> " << t.heldout_rms_mm << " mm;";
  }
  out << (smoothing_trials.empty() ? "" : ")") << "\n"
      << "  held-out samples in the trusted region, corrected by the table fitted without them: "
      << heldout_after.ToString() << " (" << heldout_outside_table << " outside)\n"
      << "  near-source distortion in the registration's covariance: "
      << (registration.near_distortion.Declared()
              ? std::to_string(registration.near_distortion.position_mm) + " mm per axis, " +
                    std::to_string(RadToDeg(registration.near_distortion.rotation_rad)) +
                    " deg, correlated over " +
                    std::to_string(registration.near_distortion.correlation_length_mm) + " mm (" +
                    registration.near_distortion_source + ")"
              : std::string("none"))
      << "\n"
      << "  predicted error away from the data: fitted curvature x " << curvature_scale << " ("
      << (curvature_scale_count > 0 ? "measured by a block cross-validation over " +
                                          std::to_string(curvature_scale_count) + " samples"
                                    : std::string("not measured"))
      << ")\n";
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
  return {X_phantom_transmitter * X_transmitter_receiver, c.in_table, c.predicted_error_mm};
}

}  // namespace colocate::calib
