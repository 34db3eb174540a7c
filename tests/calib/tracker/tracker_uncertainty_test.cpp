// Issue 12: reported uncertainty must match observed errors. Every corrected reading carries
// predicted_error_mm, which claims to be the RMS of its 3-D position error (the table's base
// error is the held-out corrected position RMS, a 3-D figure, and so is every other term). So
// for held-out readings with observed 3-D error e against the simulator's truth (PHANToM frame,
// through the estimated registration: what co-location sees), the normalised error squared
//   |e|^2 / predicted^2
// has mean 1 when the prediction is right (the NEES / 3 of the isotropic covariance
// (predicted^2 / 3) I). Over 50 seeded workbenches its mean over the held-out readings in the
// sampled regions must lie in [0.7, 1.4], and so must it in the gap between the sampled boxes
// (inside the table's region box, which is the samples' bounding box), in the margin (in_table:
// what an application trusts) and in the fade. Outside the grid the prediction must not be
// optimistic nor pessimistic: [0.7, 1.4] too, each reading predicted at its own position. The
// in_table part by distance from the sampled boxes is reported.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "calib/tracker/tracker_calibration.hpp"
#include "clients/sim/tracker/tracker_sim.hpp"

namespace colocate::calib {
namespace {

constexpr int kRuns = 50;

// Where a held-out reading lies: in the sampled boxes by its true position, otherwise by its
// measured position relative to the table's region boxes (what the table knows).
enum Zone { kSampled, kGap, kMargin, kFade, kOutside, kZones };
const char* const kZoneNames[kZones] = {"sampled regions", "gap (in the region box)",
                                        "margin (in_table)", "fade", "outside the grid"};
// The in_table readings outside the sampled boxes (gap and margin), by the distance of their
// measured position from the sampled boxes.
constexpr double kBinEdges[] = {25.0, 50.0, 100.0, 150.0};
constexpr int kBins = 5;

struct Normalised {
  int readings = 0;
  double sum = 0.0;           // sum of |e|^2 / predicted^2
  double error_sq = 0.0;      // sum of |e|^2
  double predicted_sq = 0.0;  // sum of predicted^2
  void Add(double e2, double p2) {
    ++readings;
    sum += e2 / p2;
    error_sq += e2;
    predicted_sq += p2;
  }
  double Mean() const { return sum / readings; }
  double ObservedRms() const { return std::sqrt(error_sq / readings); }
  double PredictedRms() const { return std::sqrt(predicted_sq / readings); }
};

double DistanceToBoxes(const Eigen::Vector3d& p, const std::vector<Box3>& boxes) {
  double best = 1e300;
  for (const Box3& b : boxes) {
    best = std::min(best, (b.min_mm - p).cwiseMax(p - b.max_mm).cwiseMax(0.0).norm());
  }
  return best;
}

Box3 Grown(Box3 box, double by_mm) {
  box.min_mm.array() -= by_mm;
  box.max_mm.array() += by_mm;
  return box;
}

struct Figures {
  Normalised zone[kZones];
  Normalised by_distance[kBins];
  std::vector<double> per_seed;         // the sampled regions' mean, per seed
  std::vector<double> curvature_scale;  // what CalibrateTracker's block cross-validation gave
  std::vector<double> range_exponent;   // the fitted growth of the raw error with range
};

Figures Measure() {
  Figures f;
  for (int seed = 1; seed <= kRuns; ++seed) {
    sim::TrackerSimOptions fit_options;
    fit_options.seed = static_cast<std::uint32_t>(600 + seed);
    const TrackerCalibration cal =
        CalibrateTracker(sim::ReportedSamples(sim::SimulateTracker(fit_options).samples));
    f.curvature_scale.push_back(cal.curvature_scale);
    f.range_exponent.push_back(cal.table_fit.range_error_exponent);
    const TableFitOptions table_options;  // CalibrateTracker's default margin and fade
    const double margin = table_options.margin_mm;
    const double fade = table_options.fade_mm;
    const std::vector<Box3> sampled = {fit_options.interaction_region, fit_options.head_region};

    // Fresh readings of the same workbench: in the sampled boxes, and in those boxes grown by
    // the margin and the fade.
    sim::TrackerSimOptions inside = fit_options;
    inside.sample_seed = static_cast<std::uint32_t>(6000 + seed);
    inside.near_samples = 0;
    inside.interaction_samples = 300;
    inside.head_samples = 300;
    sim::TrackerSimOptions around = inside;
    around.sample_seed = static_cast<std::uint32_t>(7000 + seed);
    around.interaction_region = Grown(fit_options.interaction_region, margin + fade);
    around.head_region = Grown(fit_options.head_region, margin + fade);

    const CorrectionTableView view = cal.table->View();
    const Eigen::Isometry3d& X_pt = cal.registration.X_phantom_transmitter;
    Normalised this_seed;
    for (const sim::TrackerSimulation& data :
         {sim::SimulateTracker(inside), sim::SimulateTracker(around)}) {
      for (const auto& s : data.samples) {
        const Eigen::Vector3d p_true_transmitter = s.X_transmitter_receiver_true.translation();
        const Eigen::Vector3d p_measured = s.sample.X_transmitter_receiver_measured.translation();
        const double d = DistanceToBoxes(p_measured, cal.table->regions());
        Zone zone = kOutside;
        if (DistanceToBoxes(p_true_transmitter, sampled) == 0.0) {
          zone = kSampled;
        } else if (d == 0.0) {
          zone = kGap;
        } else if (d <= margin) {
          zone = kMargin;
        } else if (d < margin + fade) {
          zone = kFade;
        }
        const Eigen::Vector3d p_true =
            (data.truth.X_phantom_transmitter * s.X_transmitter_receiver_true).translation();
        const PhantomFramePose pose =
            CorrectToPhantomFrame(view, X_pt, s.sample.X_transmitter_receiver_measured);
        const double e2 = (pose.X_phantom_receiver.translation() - p_true).squaredNorm();
        const double p2 = pose.predicted_error_mm * pose.predicted_error_mm;
        f.zone[zone].Add(e2, p2);
        if (zone == kSampled) this_seed.Add(e2, p2);
        if (zone == kGap || zone == kMargin) {
          const double from_data = DistanceToBoxes(p_measured, sampled);
          const int bin = static_cast<int>(
              std::upper_bound(std::begin(kBinEdges), std::end(kBinEdges), from_data) -
              std::begin(kBinEdges));
          f.by_distance[bin].Add(e2, p2);
        }
      }
    }
    f.per_seed.push_back(this_seed.Mean());
  }
  return f;
}

TEST(TrackerUncertaintyTest, ThePredictedErrorOfCorrectedReadingsMatchesTheObservedError) {
  const Figures f = Measure();
  std::printf(
      "corrected tracker readings, %d seeds: mean |e|^2 / predicted^2 (observed rms, "
      "predicted rms)\n",
      kRuns);
  for (int z = 0; z < kZones; ++z) {
    const Normalised& s = f.zone[z];
    if (s.readings == 0) continue;
    std::printf("  %-26s %6d readings: %5.2f (%.2f mm, %.2f mm)\n", kZoneNames[z], s.readings,
                s.Mean(), s.ObservedRms(), s.PredictedRms());
  }
  const auto [lo, hi] = std::minmax_element(f.per_seed.begin(), f.per_seed.end());
  std::printf("  sampled regions, per seed: %.2f to %.2f\n", *lo, *hi);
  const auto [scale_lo, scale_hi] =
      std::minmax_element(f.curvature_scale.begin(), f.curvature_scale.end());
  std::printf("  curvature scale from the block cross-validation: %.2f to %.2f\n", *scale_lo,
              *scale_hi);
  const auto [n_lo, n_hi] = std::minmax_element(f.range_exponent.begin(), f.range_exponent.end());
  std::printf("  raw error ~ r^n from the transmitter, fitted n: %.2f to %.2f\n", *n_lo, *n_hi);
  std::printf("  gap and margin by distance from the sampled boxes:\n");
  for (int b = 0; b < kBins; ++b) {
    const Normalised& s = f.by_distance[b];
    if (s.readings == 0) continue;
    std::printf("    %3.0f to %3.0f mm %6d readings: %5.2f (%.2f mm, %.2f mm)\n",
                b == 0 ? 0.0 : kBinEdges[b - 1], b < kBins - 1 ? kBinEdges[b] : 999.0, s.readings,
                s.Mean(), s.ObservedRms(), s.PredictedRms());
  }
  ASSERT_GT(f.zone[kSampled].readings, 20000);
  EXPECT_GE(f.zone[kSampled].Mean(), 0.7);
  EXPECT_LE(f.zone[kSampled].Mean(), 1.4);
  // Next to the data (within 25 mm of a sampled box) the prediction holds, and it still does
  // 25-50 mm out. (50-100 mm: 1.47, the fill's growth term starts one spacing from the
  // supported nodes; beyond 100 mm it is pessimistic, 0.7-0.8: calib/tracker/README.md.)
  ASSERT_GT(f.by_distance[0].readings, 1000);
  EXPECT_GE(f.by_distance[0].Mean(), 0.7);
  EXPECT_LE(f.by_distance[0].Mean(), 1.4);
  ASSERT_GT(f.by_distance[1].readings, 1000);
  EXPECT_GE(f.by_distance[1].Mean(), 0.7);
  EXPECT_LE(f.by_distance[1].Mean(), 1.4);
  // Where readings are flagged in_table beyond the sampled boxes, and where the correction
  // fades out, the prediction must be believed: the distortion keeps growing beyond the data,
  // and the predicted error with it (the fixed far error gave 2.66 and 3.17).
  for (const Zone z : {kGap, kMargin, kFade}) {
    SCOPED_TRACE(kZoneNames[z]);
    ASSERT_GT(f.zone[z].readings, 3000);
    EXPECT_GE(f.zone[z].Mean(), 0.7);
    EXPECT_LE(f.zone[z].Mean(), 1.4);
  }
  // Outside the grid (readings the distortion pushed beyond it) each reading is predicted the
  // uncorrected level at its own position (the range model the table stores): believable as
  // everywhere else (the fixed far error gave 14; the single largest level on the grid's edge
  // 0.71, pessimistic on average and far too pessimistic near the source).
  ASSERT_GT(f.zone[kOutside].readings, 500);
  EXPECT_GE(f.zone[kOutside].Mean(), 0.7);
  EXPECT_LE(f.zone[kOutside].Mean(), 1.4);
  // And the predicted RMS is the observed one within 20% (the edge's single level: 123 mm
  // predicted against 79 observed).
  EXPECT_NEAR(f.zone[kOutside].PredictedRms() / f.zone[kOutside].ObservedRms(), 1.0, 0.2);
}

}  // namespace
}  // namespace colocate::calib
