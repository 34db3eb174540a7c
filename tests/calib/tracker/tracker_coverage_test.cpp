// Issue 12: the correction over all of the sampled regions, not only where every node has
// support. Held-out readings of a simulated workbench (known truth, fixed seeds) anywhere in the
// region boxes are corrected; none passes through with its full distortion (a tear in
// head-tracked graphics), and the predicted error of each reading is believable.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "calib/geometry/error_metrics.hpp"
#include "calib/tracker/polynomial_correction.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "clients/sim/tracker/tracker_sim.hpp"

namespace colocate::calib {
namespace {

struct Coverage {
  int readings = 0;                 // held-out readings inside the region boxes
  int passed = 0;                   // of which passed through uncorrected (in_table false)
  double worst_tear_mm = 0.0;       // the largest distortion a passed-through reading kept
  ErrorAccumulator raw, corrected;  // over all of them
  ErrorAccumulator polynomial;      // corrected by the polynomial baseline instead
  double predicted_sq = 0.0;        // sum of squared predicted errors
};

Coverage Measure(const TrackerCalibration& cal, const PolynomialCorrection& polynomial,
                 const sim::TrackerSimulation& heldout, const sim::TrackerSimOptions& options) {
  Coverage c;
  const CorrectionTableView view = cal.table->View();
  const Eigen::Isometry3d& X_pt = cal.registration.X_phantom_transmitter;
  for (const auto& s : heldout.samples) {
    const Eigen::Vector3d p_true_transmitter = s.X_transmitter_receiver_true.translation();
    if (!options.interaction_region.Contains(p_true_transmitter) &&
        !options.head_region.Contains(p_true_transmitter)) {
      continue;
    }
    const Eigen::Vector3d p_true =
        (heldout.truth.X_phantom_transmitter * s.X_transmitter_receiver_true).translation();
    const Eigen::Vector3d p_raw = (X_pt * s.sample.X_transmitter_receiver_measured).translation();
    const PhantomFramePose pose =
        CorrectToPhantomFrame(view, X_pt, s.sample.X_transmitter_receiver_measured);
    ++c.readings;
    c.raw.Add((p_raw - p_true).norm());
    const double error = (pose.X_phantom_receiver.translation() - p_true).norm();
    c.corrected.Add(error);
    c.predicted_sq += pose.predicted_error_mm * pose.predicted_error_mm;
    const Eigen::Vector3d p_measured = s.sample.X_transmitter_receiver_measured.translation();
    c.polynomial.Add(
        (X_pt * (p_measured + polynomial.Evaluate(p_measured).head<3>()) - p_true).norm());
    if (!pose.in_table) {
      ++c.passed;
      c.worst_tear_mm = std::max(c.worst_tear_mm, error);
    }
  }
  return c;
}

class TrackerCoverageTest : public ::testing::TestWithParam<int> {};

TEST_P(TrackerCoverageTest, EveryHeldOutReadingInTheRegionsIsCorrectedAndItsErrorPredicted) {
  // Default density (about 4 samples a cell) and a sparse one (about 1.5).
  const int per_region = GetParam();
  sim::TrackerSimOptions fit_options;
  fit_options.seed = 7;
  fit_options.interaction_samples = per_region;
  fit_options.head_samples = per_region;
  const std::vector<LinkSample> samples =
      sim::ReportedSamples(sim::SimulateTracker(fit_options).samples);
  const TrackerCalibration cal = CalibrateTracker(samples);
  // The baseline: a cubic polynomial fitted to the same samples with the same registration.
  std::vector<DistortionSample> distortion;
  for (const LinkSample& s : samples) {
    distortion.push_back(DistortionOf(s, cal.registration.X_phantom_transmitter,
                                      cal.registration.X_stylus_receiver));
  }
  const PolynomialCorrection cubic = FitPolynomialCorrection(distortion, 3);

  sim::TrackerSimOptions heldout_options = fit_options;
  heldout_options.sample_seed = 1007;
  heldout_options.near_samples = 100;
  heldout_options.interaction_samples = 1500;
  heldout_options.head_samples = 1500;
  const Coverage c = Measure(cal, cubic, sim::SimulateTracker(heldout_options), heldout_options);
  const double predicted_rms = std::sqrt(c.predicted_sq / c.readings);
  std::printf(
      "%d samples a region: %d held-out readings in the regions, %d passed through (worst kept "
      "%.1f mm); rms raw %.2f mm, corrected %.2f mm (max %.2f); predicted rms %.2f mm; cubic "
      "polynomial %.2f mm (max %.2f); smoothing %.2f\n",
      per_region, c.readings, c.passed, c.worst_tear_mm, c.raw.Rms(), c.corrected.Rms(),
      c.corrected.Max(), predicted_rms, c.polynomial.Rms(), c.polynomial.Max(), cal.smoothing);
  ASSERT_GT(c.readings, 2500);
  EXPECT_EQ(c.passed, 0);
  // Over all of them, far below the uncorrected error (the Fastrak's own 0.8 mm noise stays).
  EXPECT_LT(c.corrected.Rms(), 0.1 * c.raw.Rms());
  EXPECT_LT(c.corrected.Max(), 0.2 * c.raw.Max());
  // Better than the polynomial baseline of the same samples.
  EXPECT_LT(c.corrected.Rms(), c.polynomial.Rms());
  // The predicted error is the observed one to within a factor of 1.5 either way.
  EXPECT_GT(predicted_rms, c.corrected.Rms() / 1.5);
  EXPECT_LT(predicted_rms, c.corrected.Rms() * 1.5);
}

// Within the margin (up to 50 mm above the sampled box, at head level, where the distortion
// grows fastest) the correction continues the fitted trend: well below the raw error, and the
// predicted error says it is worse than inside. The table works in measured coordinates, so
// the margin is about where readings are reported.
TEST(TrackerMarginTest, ReadingsInTheMarginAreCorrectedAndPredictedWorse) {
  sim::TrackerSimOptions fit_options;
  fit_options.seed = 8;
  const TrackerCalibrationOptions options;
  const TrackerCalibration cal =
      CalibrateTracker(sim::ReportedSamples(sim::SimulateTracker(fit_options).samples), options);
  const Box3 sampled = cal.table->regions().at(0);  // the samples' measured bounding box

  sim::TrackerSimOptions slab = fit_options;
  slab.sample_seed = 1008;
  slab.near_samples = 0;
  slab.interaction_samples = 0;
  slab.head_samples = 4000;
  slab.head_region.max_mm.z() += 150.0;
  const sim::TrackerSimulation data = sim::SimulateTracker(slab);
  ErrorAccumulator raw, corrected;
  double predicted_sq = 0.0;
  const Eigen::Isometry3d& X_pt = cal.registration.X_phantom_transmitter;
  for (const auto& s : data.samples) {
    const Eigen::Vector3d p_measured = s.sample.X_transmitter_receiver_measured.translation();
    const double above = p_measured.z() - sampled.max_mm.z();
    if (above <= 0.0 || above > options.table.margin_mm) continue;
    const Eigen::Vector3d p_true =
        (data.truth.X_phantom_transmitter * s.X_transmitter_receiver_true).translation();
    const PhantomFramePose pose =
        CorrectToPhantomFrame(cal.table->View(), X_pt, s.sample.X_transmitter_receiver_measured);
    EXPECT_EQ(pose.in_table, sampled.Contains(Eigen::Vector3d(p_measured.x(), p_measured.y(),
                                                              sampled.max_mm.z())));
    raw.Add(((X_pt * s.sample.X_transmitter_receiver_measured).translation() - p_true).norm());
    corrected.Add((pose.X_phantom_receiver.translation() - p_true).norm());
    predicted_sq += pose.predicted_error_mm * pose.predicted_error_mm;
  }
  ASSERT_GT(raw.count(), 100);
  const double predicted_rms = std::sqrt(predicted_sq / raw.count());
  std::printf(
      "margin above the samples: %d readings; rms raw %.2f mm, corrected %.2f mm "
      "(max %.2f); predicted rms %.2f mm (%.2f mm next to the data)\n",
      raw.count(), raw.Rms(), corrected.Rms(), corrected.Max(), predicted_rms,
      cal.table_fit.base_error_mm);
  EXPECT_LT(corrected.Rms(), 0.2 * raw.Rms());
  EXPECT_GT(predicted_rms, cal.table_fit.base_error_mm);
  EXPECT_GT(predicted_rms, corrected.Rms() / 1.5);
  EXPECT_LT(predicted_rms, corrected.Rms() * 3.0);
}

// The smoothing weight is chosen from the data: noisier readings get a smoother table, and the
// chosen weight is the cross-validated best of the candidates.
TEST(TrackerSmoothingTest, TheWeightIsChosenByCrossValidationAndFollowsTheNoise) {
  double chosen[2] = {0.0, 0.0};
  int run = 0;
  for (const double noise_mm : {0.1, 3.0}) {
    sim::TrackerSimOptions o;
    o.seed = 9;
    o.interaction_samples = 1500;
    o.head_samples = 1500;
    o.position_noise_mm = noise_mm;
    const TrackerCalibration cal =
        CalibrateTracker(sim::ReportedSamples(sim::SimulateTracker(o).samples));
    ASSERT_EQ(cal.smoothing_trials.size(), DefaultSmoothingCandidates().size());
    const auto best = std::min_element(cal.smoothing_trials.begin(), cal.smoothing_trials.end(),
                                       [](const SmoothingTrial& a, const SmoothingTrial& b) {
                                         return a.heldout_rms_mm < b.heldout_rms_mm;
                                       });
    EXPECT_EQ(cal.smoothing, best->smoothing);
    EXPECT_EQ(cal.table_fit.sample_count, 3300u);  // the full fit uses every sample
    std::printf("noise %.1f mm: smoothing %.2f (", noise_mm, cal.smoothing);
    for (const SmoothingTrial& t : cal.smoothing_trials) {
      std::printf(" %.2f: %.3f mm", t.smoothing, t.heldout_rms_mm);
    }
    std::printf(" )\n");
    chosen[run++] = cal.smoothing;
  }
  EXPECT_GT(chosen[1], chosen[0]);
  // A weight given is used as given.
  TrackerCalibrationOptions given;
  given.choose_smoothing = false;
  given.table.smoothing = 0.7;
  sim::TrackerSimOptions o;
  o.seed = 9;
  const TrackerCalibration fixed =
      CalibrateTracker(sim::ReportedSamples(sim::SimulateTracker(o).samples), given);
  EXPECT_EQ(fixed.smoothing, 0.7);
  EXPECT_TRUE(fixed.smoothing_trials.empty());
  TrackerCalibrationOptions none;
  none.smoothing_candidates.clear();
  EXPECT_THROW(CalibrateTracker(sim::ReportedSamples(sim::SimulateTracker(o).samples), none),
               std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Densities, TrackerCoverageTest, ::testing::Values(2500, 900));

}  // namespace
}  // namespace colocate::calib
