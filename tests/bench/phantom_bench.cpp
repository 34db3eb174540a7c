// One full PHANToM calibration of the paper's 57 samples (37 on the bench grid, 20 on the
// perpendicular grid), analytic Jacobian against the automatic-differentiation baseline in the
// same run. Report medians: run with --benchmark_repetitions=15 --benchmark_report_aggregates_only.
#include <benchmark/benchmark.h>

#include <stdexcept>

#include "calib/phantom/phantom_calibration.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"

namespace {

using namespace colocate;

struct Dataset {
  calib::PhantomModel model;
  std::vector<calib::GridSample> samples;
};

const Dataset& PaperDataset() {
  static const Dataset dataset = [] {
    sim::PhantomSimulatorOptions options;
    options.seed = 1;  // 37 + 20 reachable points
    const sim::PhantomSimulator simulator(options);
    Dataset d{simulator.data().model, simulator.data().samples};
    if (d.samples.size() != 57) throw std::runtime_error("expected the 57-sample data set");
    return d;
  }();
  return dataset;
}

void Calibrate(benchmark::State& state, bool automatic, bool covariance) {
  const Dataset& d = PaperDataset();
  calib::PhantomCalibrationOptions options;
  options.mode = calib::CalibrationMode::kFull;
  options.automatic_differentiation = automatic;
  options.compute_covariance = covariance;
  for (auto _ : state) {
    const calib::PhantomCalibrationSummary summary =
        calib::CalibratePhantom(d.model, d.samples, options);
    benchmark::DoNotOptimize(summary.calibrated.rms_mm);
  }
  state.counters["samples"] = static_cast<double>(d.samples.size());
}

void BM_FullCalibration_Analytic(benchmark::State& state) { Calibrate(state, false, false); }
void BM_FullCalibration_AutoDiff(benchmark::State& state) { Calibrate(state, true, false); }
void BM_FullCalibration_AnalyticWithCovariance(benchmark::State& state) {
  Calibrate(state, false, true);
}

void BM_TipJacobian(benchmark::State& state) {
  const Dataset& d = PaperDataset();
  calib::TipJacobian J;
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::Vector3d p =
        calib::TipPositionAndJacobian(d.model.table, d.samples[i++ % d.samples.size()].psi_rad, &J);
    benchmark::DoNotOptimize(p);
    benchmark::DoNotOptimize(J);
  }
}

BENCHMARK(BM_FullCalibration_Analytic)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FullCalibration_AutoDiff)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FullCalibration_AnalyticWithCovariance)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TipJacobian)->Unit(benchmark::kNanosecond);

}  // namespace

BENCHMARK_MAIN();
