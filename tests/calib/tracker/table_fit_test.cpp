// Fitting the correction table to scattered samples.
#include "calib/tracker/table_fit.hpp"
#include "calib/geometry/error_metrics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

namespace colocate::calib {
namespace {

Eigen::Matrix<double, 6, 1> AffineField(const Eigen::Vector3d& p) {
  Eigen::Matrix<double, 6, 1> v;
  v << 3.0 + 0.05 * p.x() - 0.02 * p.z(), -1.0 + 0.03 * p.y(), 0.01 * (p.x() + p.y() + p.z()),
      1e-4 * p.y(), 0.002, -5e-5 * p.x();
  return v;
}

// Smooth, with a bump: roughly what a tracker's distortion looks like.
Eigen::Matrix<double, 6, 1> BumpyField(const Eigen::Vector3d& p) {
  const double g =
      std::exp(-(p - Eigen::Vector3d(100, 200, 300)).squaredNorm() / (2 * 90.0 * 90.0));
  Eigen::Matrix<double, 6, 1> v;
  v << 20.0 * std::pow(p.norm() / 1000.0, 4) + 6.0 * g, -4.0 * g + 0.01 * p.x(), 8.0 * g, 0.02 * g,
      -0.03 * g + 1e-5 * p.z(), 0.015 * g;
  return v;
}

template <typename F>
std::vector<DistortionSample> Scatter(const Box3& box, int count, double noise_mm, F field,
                                      std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<DistortionSample> samples;
  for (int i = 0; i < count; ++i) {
    DistortionSample s;
    s.p_transmitter_measured =
        box.min_mm +
        (box.max_mm - box.min_mm).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    const Eigen::Matrix<double, 6, 1> v = field(s.p_transmitter_measured);
    s.dp_mm = v.head<3>() + noise_mm * Eigen::Vector3d(n(rng), n(rng), n(rng));
    s.rotation_vector_rad = v.tail<3>() + noise_mm * 2e-3 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    samples.push_back(s);
  }
  return samples;
}

// The position errors (norms, mm) of the table's interpolation at the probes it covers.
template <typename Probes>
ErrorAccumulator InterpolationErrors(const CorrectionTableView& view, const Probes& probes) {
  ErrorAccumulator errors;
  for (const auto& p : probes) {
    double dp[3], w[3];
    if (!view.Interpolate(p.p_transmitter_measured.data(), dp, w)) continue;
    errors.Add((Eigen::Vector3d(dp[0], dp[1], dp[2]) - p.dp_mm).norm());
  }
  return errors;
}

const Box3 kBox{Eigen::Vector3d(-200, 100, 150), Eigen::Vector3d(200, 400, 400)};

TEST(TableFitTest, RecoversAnAffineFieldExactlyFromNoiseFreeSamples) {
  const auto samples = Scatter(kBox, 1500, 0.0, AffineField, 1);
  TableFitSummary summary;
  const CorrectionTable table = FitCorrectionTable(samples, {}, &summary);
  EXPECT_EQ(summary.samples_in_grid, samples.size());
  const CorrectionTableView view = table.View();
  const ErrorAccumulator errors =
      InterpolationErrors(view, Scatter(kBox, 500, 0.0, AffineField, 2));
  EXPECT_GT(errors.count(), 450);
  EXPECT_LT(errors.Max(), 1e-3);  // the smoothness term leaves affine fields alone
}

TEST(TableFitTest, AveragesNoiseAndFollowsABumpyField) {
  const auto samples = Scatter(kBox, 3000, 0.8 / std::sqrt(3.0), BumpyField, 3);
  const CorrectionTable table = FitCorrectionTable(samples);
  const CorrectionTableView view = table.View();
  const auto probes = Scatter(kBox, 2000, 0.0, BumpyField, 4);
  double sum_sq = 0.0, sum_sq_rot = 0.0;
  int used = 0;
  for (const auto& p : probes) {
    double dp[3], w[3];
    if (!view.Interpolate(p.p_transmitter_measured.data(), dp, w)) continue;
    ++used;
    sum_sq += (Eigen::Vector3d(dp[0], dp[1], dp[2]) - p.dp_mm).squaredNorm();
    sum_sq_rot += (Eigen::Vector3d(w[0], w[1], w[2]) - p.rotation_vector_rad).squaredNorm();
  }
  ASSERT_GT(used, 1800);
  // Samples are noisy at 0.8 mm RMS; the fitted table is well below that.
  EXPECT_LT(std::sqrt(sum_sq / used), 0.4);
  EXPECT_LT(std::sqrt(sum_sq_rot / used), 1e-3);
}

// Issue 12: a hole in the data inside a region box is corrected (the smoothness term carries
// the fit across it), with a predicted error that grows with the distance from the data.
TEST(TableFitTest, AHoleInTheDataIsCorrectedWithALargerPredictedError) {
  // Samples only in the lower half of the region box.
  Box3 lower = kBox;
  lower.max_mm.z() = 250.0;
  TableFitOptions options;
  options.regions = {kBox};
  TableFitSummary summary;
  const CorrectionTable table =
      FitCorrectionTable(Scatter(lower, 1500, 0.2, BumpyField, 5), options, &summary);
  EXPECT_LT(summary.supported_node_count, summary.node_count);
  const CorrectionTableView view = table.View();
  const Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  const Eigen::Vector3d high(0.0, 250.0, 380.0), low(0.0, 250.0, 200.0);
  const CorrectedPose at_high = view.Correct(high, q), at_low = view.Correct(low, q);
  EXPECT_TRUE(at_high.in_table);  // inside the region box: corrected and flagged so
  EXPECT_TRUE(at_low.in_table);
  EXPECT_NE(at_high.p_transmitter_receiver, high);
  std::printf("predicted error: %.2f mm among the samples, %.2f mm 130 mm above them\n",
              at_low.predicted_error_mm, at_high.predicted_error_mm);
  EXPECT_GT(at_high.predicted_error_mm, at_low.predicted_error_mm);
  // The truth there: the fit extrapolates the field's trend, not zero.
  const Eigen::Vector3d truth_high = BumpyField(high).head<3>();
  EXPECT_LT((at_high.p_transmitter_receiver - high - truth_high).norm(), truth_high.norm());
  // The nodes above the data hold no samples and are not anchored.
  const GridGeometry& g = table.grid();
  const int top = static_cast<int>(std::lround((kBox.max_mm.z() - g.origin_mm.z()) / g.spacing_mm));
  for (int i = 0; i < g.dims[0]; ++i) {
    const NodeCorrection& n = table.nodes()[g.NodeIndex(i, g.dims[1] / 2, top)];
    EXPECT_FALSE(n.supported);
    EXPECT_EQ(n.support, 0.0);
  }
}

// Issue 12: no tears. The correction is continuous along any path through and out of the
// grid; it is full within the margin, fades out beyond it, and is zero past the grid's edge.
TEST(TableFitTest, TheCorrectionIsContinuousEverywhereAndFadesOutBeyondTheMargin) {
  // Sparse on purpose: about one sample per cell, so many nodes have little support.
  const auto samples = Scatter(kBox, 250, 0.46, BumpyField, 11);
  TableFitOptions options;
  options.regions = {kBox};
  const CorrectionTable table = FitCorrectionTable(samples, options);
  const CorrectionTableView view = table.View();
  // The largest change of the node corrections between neighbouring nodes, per mm.
  const GridGeometry& g = table.grid();
  double slope = 0.0;
  for (int k = 0; k + 1 < g.dims[2]; ++k) {
    for (int j = 0; j + 1 < g.dims[1]; ++j) {
      for (int i = 0; i + 1 < g.dims[0]; ++i) {
        const Eigen::Vector3d& c = table.nodes()[g.NodeIndex(i, j, k)].dp_mm;
        for (const std::size_t n : {g.NodeIndex(i + 1, j, k), g.NodeIndex(i, j + 1, k),
                                    g.NodeIndex(i, j, k + 1), g.NodeIndex(i + 1, j + 1, k + 1)}) {
          slope = std::max(slope, (table.nodes()[n].dp_mm - c).norm() / g.spacing_mm);
        }
      }
    }
  }
  // Straight lines through the region and out of the grid on every side, in 0.5 mm steps: no
  // step changes the correction by more than the steepest node slope allows (a tear would
  // change it by the whole correction, many millimetres, in one step).
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d centre = 0.5 * (kBox.min_mm + kBox.max_mm);
  double worst_step = 0.0, largest = 0.0;
  int corrected_in_region = 0, in_region = 0;
  for (int line = 0; line < 60; ++line) {
    const Eigen::Vector3d direction = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    Eigen::Vector3d previous = Eigen::Vector3d::Zero();
    for (double t = 0.0; t <= 700.0; t += 0.5) {
      const Eigen::Vector3d p = centre + t * direction;
      double dp[3] = {0, 0, 0}, w[3];
      view.Interpolate(p.data(), dp, w);  // outside the grid: zero (the reading unchanged)
      const Eigen::Vector3d now(dp[0], dp[1], dp[2]);
      if (t > 0.0) worst_step = std::max(worst_step, (now - previous).norm());
      largest = std::max(largest, now.norm());
      previous = now;
      if (kBox.Contains(p)) {
        ++in_region;
        corrected_in_region += view.Correct(p, Eigen::Quaterniond::Identity()).in_table ? 1 : 0;
      }
    }
    EXPECT_EQ(previous, Eigen::Vector3d::Zero()) << "line " << line << " ends outside the grid";
  }
  std::printf("largest correction %.2f mm, largest change in a 0.5 mm step %.4f mm (bound %.4f)\n",
              largest, worst_step, 0.5 * std::sqrt(3.0) * slope);
  EXPECT_GT(largest, 5.0);  // there is a correction to tear
  EXPECT_LE(worst_step, 0.5 * std::sqrt(3.0) * slope + 1e-9);
  EXPECT_LT(worst_step, 0.1);
  EXPECT_EQ(corrected_in_region, in_region);  // every reading in the region is in_table
  // The fade: within the margin full, at its end none.
  const Eigen::Vector3d edge = kBox.max_mm + Eigen::Vector3d(0, 0, options.margin_mm);
  const Eigen::Vector3d beyond = edge + Eigen::Vector3d(0, 0, options.fade_mm + g.spacing_mm);
  EXPECT_TRUE(
      view.Correct(edge - Eigen::Vector3d(0, 0, 1), Eigen::Quaterniond::Identity()).in_table);
  EXPECT_FALSE(
      view.Correct(edge + Eigen::Vector3d(0, 0, 1), Eigen::Quaterniond::Identity()).in_table);
  double dp[3] = {1, 1, 1}, w[3];
  if (view.Interpolate(beyond.data(), dp, w)) {
    EXPECT_EQ(Eigen::Vector3d(dp[0], dp[1], dp[2]), Eigen::Vector3d::Zero());
  }
}

TEST(TableFitTest, CopesWithUnevenCoverage) {
  // Dense in one corner, sparse elsewhere: the sparse part is still fitted sensibly.
  auto samples = Scatter(Box3{kBox.min_mm, kBox.min_mm + Eigen::Vector3d(100, 100, 100)}, 2000,
                         0.46, BumpyField, 6);
  const auto sparse = Scatter(kBox, 600, 0.46, BumpyField, 7);
  samples.insert(samples.end(), sparse.begin(), sparse.end());
  const CorrectionTable table = FitCorrectionTable(samples);
  const CorrectionTableView view = table.View();
  const ErrorAccumulator errors =
      InterpolationErrors(view, Scatter(kBox, 1000, 0.0, BumpyField, 8));
  ASSERT_GT(errors.count(), 500);
  EXPECT_LT(errors.Rms(), 0.8);
}

TEST(TableFitTest, RefusesBadInput) {
  auto samples = Scatter(kBox, 100, 0.0, AffineField, 9);
  samples[42].dp_mm.x() = std::numeric_limits<double>::quiet_NaN();
  try {
    FitCorrectionTable(samples);
    FAIL() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("distortion sample 42"), std::string::npos) << e.what();
  }
  EXPECT_THROW(FitCorrectionTable({}), std::invalid_argument);
  TableFitOptions far_away;
  far_away.regions = {{Eigen::Vector3d(5000, 5000, 5000), Eigen::Vector3d(5100, 5100, 5100)}};
  EXPECT_THROW(FitCorrectionTable(Scatter(kBox, 100, 0.0, AffineField, 10), far_away),
               std::invalid_argument);
  TableFitOptions negative;
  negative.smoothing = -1.0;
  EXPECT_THROW(FitCorrectionTable(Scatter(kBox, 100, 0.0, AffineField, 10), negative),
               std::invalid_argument);
  TableFitOptions no_fade;
  no_fade.fade_mm = 0.0;  // a jump at the margin's edge
  try {
    FitCorrectionTable(Scatter(kBox, 100, 0.0, AffineField, 10), no_fade);
    ADD_FAILURE() << "fade_mm 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fade_mm"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace colocate::calib
