// Tracker distortion correction: ns per corrected pose (the six-tetrahedra evaluator against a
// straightforward trilinear baseline, same table, same queries, same run), the time to build a
// table from ~5,300 samples against a cubic polynomial fitted to the same samples (the classic
// baseline; held-out accuracy of both as counters), the cost of choosing the smoothing weight
// by cross-validation, and the memory of the table.
//
// Run: build-*/tests/bench/tracker_bench --benchmark_repetitions=9
//        --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "calib/geometry/error_metrics.hpp"
#include "calib/geometry/rotation.hpp"
#include "calib/tracker/polynomial_correction.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "clients/sim/tracker/tracker_sim.hpp"

namespace {

using namespace colocate;

struct Fixture {
  Fixture() {
    sim::TrackerSimOptions options;
    options.seed = 1;
    const sim::TrackerSimulation data = sim::SimulateTracker(options);
    samples = sim::ReportedSamples(data.samples);
    calibration = calib::CalibrateTracker(samples);
    for (const auto& s : samples) {
      distortion.push_back(calib::DistortionOf(s, calibration.registration.X_phantom_transmitter,
                                               calibration.registration.X_stylus_receiver));
    }
    // Queries: held-out readings of the same workbench in the interaction and head regions,
    // shuffled so that consecutive queries hit different cells (as several receivers would).
    sim::TrackerSimOptions heldout = options;
    heldout.sample_seed = 99;
    heldout.near_samples = 0;
    heldout.interaction_samples = 2048;
    heldout.head_samples = 2048;
    for (const auto& s : sim::SimulateTracker(heldout).samples) {
      positions.push_back(s.sample.X_transmitter_receiver_measured.translation());
      orientations.emplace_back(s.sample.X_transmitter_receiver_measured.linear());
      true_positions.push_back(s.X_transmitter_receiver_true.translation());
    }
  }
  std::vector<calib::LinkSample> samples;
  std::vector<calib::DistortionSample> distortion;
  calib::TrackerCalibration calibration;
  std::vector<Eigen::Vector3d> positions;
  std::vector<Eigen::Quaterniond> orientations;
  std::vector<Eigen::Vector3d> true_positions;  // transmitter frame
};

// The held-out RMS position error (mm, transmitter frame) of a correction dp(p_measured).
template <typename Correction>
double HeldOutRms(const Fixture& f, Correction dp) {
  calib::ErrorAccumulator e;
  for (std::size_t i = 0; i < f.positions.size(); ++i) {
    e.Add((f.positions[i] + dp(f.positions[i]) - f.true_positions[i]).norm());
  }
  return e.Rms();
}

const Fixture& GetFixture() {
  static const Fixture fixture;
  return fixture;
}

// The straightforward way: floor, eight corners, trilinear weights in double from the owning
// table's NodeCorrection array, and the rotation through Eigen's AngleAxis. Same outside-table
// policy (the table's usable-cell flags).
calib::CorrectedPose CorrectTrilinear(const calib::CorrectionTable& table, const Eigen::Vector3d& p,
                                      const Eigen::Quaterniond& q) {
  const calib::GridGeometry& g = table.grid();
  const Eigen::Vector3d u = (p - g.origin_mm) / g.spacing_mm;
  int c[3];
  Eigen::Vector3d f;
  for (int a = 0; a < 3; ++a) {
    if (!(u[a] >= 0.0 && u[a] <= g.dims[a] - 1)) return {p, q, false, 0.0};
    c[a] = std::min(static_cast<int>(std::floor(u[a])), g.dims[a] - 2);
    f[a] = u[a] - c[a];
  }
  if (!table.CellUsable(g.CellIndex(c[0], c[1], c[2]))) return {p, q, false, 0.0};
  Eigen::Vector3d dp = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
  for (int corner = 0; corner < 8; ++corner) {
    const int i = corner & 1, j = (corner >> 1) & 1, k = (corner >> 2) & 1;
    const double weight = (i ? f[0] : 1 - f[0]) * (j ? f[1] : 1 - f[1]) * (k ? f[2] : 1 - f[2]);
    const calib::NodeCorrection& n = table.nodes()[g.NodeIndex(c[0] + i, c[1] + j, c[2] + k)];
    dp += weight * n.dp_mm;
    w += weight * n.rotation_vector_rad;
  }
  return {p + dp, Eigen::Quaterniond(calib::ExpRotation(w)) * q, true, 0.0};
}

void BM_CorrectTetrahedral(benchmark::State& state) {
  const Fixture& f = GetFixture();
  const calib::CorrectionTableView view = f.calibration.table->View();
  const std::size_t n = f.positions.size();
  std::size_t i = 0, in_table = 0;
  for (auto _ : state) {
    const calib::CorrectedPose c = view.Correct(f.positions[i], f.orientations[i]);
    benchmark::DoNotOptimize(c);
    in_table += c.in_table;
    i = i + 1 == n ? 0 : i + 1;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["in_table_fraction"] = static_cast<double>(in_table) / state.iterations();
}
BENCHMARK(BM_CorrectTetrahedral);

void BM_CorrectTrilinearBaseline(benchmark::State& state) {
  const Fixture& f = GetFixture();
  const calib::CorrectionTable& table = *f.calibration.table;
  const std::size_t n = f.positions.size();
  std::size_t i = 0, in_table = 0;
  for (auto _ : state) {
    const calib::CorrectedPose c = CorrectTrilinear(table, f.positions[i], f.orientations[i]);
    benchmark::DoNotOptimize(c);
    in_table += c.in_table;
    i = i + 1 == n ? 0 : i + 1;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["in_table_fraction"] = static_cast<double>(in_table) / state.iterations();
}
BENCHMARK(BM_CorrectTrilinearBaseline);

// Fitting the table alone (registration done) from every sample of the data set.
void BM_BuildTable(benchmark::State& state) {
  const Fixture& f = GetFixture();
  std::size_t evaluator_bytes = 0, total_bytes = 0, nodes = 0, supported = 0;
  for (auto _ : state) {
    const calib::CorrectionTable table = calib::FitCorrectionTable(f.distortion);
    benchmark::DoNotOptimize(table.nodes().data());
    evaluator_bytes = table.EvaluatorBytes();
    total_bytes = table.TotalBytes();
    nodes = table.nodes().size();
    supported = table.SupportedNodeCount();
  }
  state.counters["samples"] = static_cast<double>(f.distortion.size());
  state.counters["nodes"] = static_cast<double>(nodes);
  state.counters["supported_nodes"] = static_cast<double>(supported);
  state.counters["evaluator_KiB"] = evaluator_bytes / 1024.0;
  state.counters["table_total_KiB"] = total_bytes / 1024.0;
  const calib::CorrectionTableView view = f.calibration.table->View();
  state.counters["heldout_rms_mm"] = HeldOutRms(f, [&](const Eigen::Vector3d& p) {
    double dp[3] = {0.0, 0.0, 0.0}, w[3] = {0.0, 0.0, 0.0};
    view.Interpolate(p.data(), dp, w);  // outside the grid: no correction
    return Eigen::Vector3d(dp[0], dp[1], dp[2]);
  });
}
BENCHMARK(BM_BuildTable)->Unit(benchmark::kMillisecond);

// The baseline: a cubic polynomial per component over the same samples.
void BM_FitCubicPolynomial(benchmark::State& state) {
  const Fixture& f = GetFixture();
  for (auto _ : state) {
    const calib::PolynomialCorrection cubic = calib::FitPolynomialCorrection(f.distortion, 3);
    benchmark::DoNotOptimize(&cubic);
  }
  const calib::PolynomialCorrection cubic = calib::FitPolynomialCorrection(f.distortion, 3);
  state.counters["heldout_rms_mm"] = HeldOutRms(
      f, [&](const Eigen::Vector3d& p) { return Eigen::Vector3d(cubic.Evaluate(p).head<3>()); });
}
BENCHMARK(BM_FitCubicPolynomial)->Unit(benchmark::kMillisecond);

// The whole calibration: near-source selection, closed form, Ceres refinement with covariance,
// distortion of every sample, table fit and fit metrics.
void BM_CalibrateTracker(benchmark::State& state) {
  const Fixture& f = GetFixture();
  for (auto _ : state) {
    const calib::TrackerCalibration c = calib::CalibrateTracker(f.samples);
    benchmark::DoNotOptimize(c.table->nodes().data());
  }
  state.counters["samples"] = static_cast<double>(f.samples.size());
}
BENCHMARK(BM_CalibrateTracker)->Unit(benchmark::kMillisecond);

// The same with the smoothing weight given (no cross-validation): the choice's cost.
void BM_CalibrateTrackerGivenSmoothing(benchmark::State& state) {
  const Fixture& f = GetFixture();
  calib::TrackerCalibrationOptions options;
  options.choose_smoothing = false;
  for (auto _ : state) {
    const calib::TrackerCalibration c = calib::CalibrateTracker(f.samples, options);
    benchmark::DoNotOptimize(c.table->nodes().data());
  }
}
BENCHMARK(BM_CalibrateTrackerGivenSmoothing)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
