// Speed of the hotspot and view solvers and of the section 5 model. Baselines in the same run:
// the linear-only eye solve against the refined one, squares against a robust pivot loss.
#include <benchmark/benchmark.h>

#include "calib/registration/eye_calibration.hpp"
#include "calib/registration/pivot_calibration.hpp"
#include "calib/visual/visual_distortion.hpp"
#include "clients/sim/registration/pivot_simulator.hpp"
#include "clients/sim/registration/view_simulator.hpp"

namespace {

using namespace colocate;

void BM_PivotSquares(benchmark::State& state) {
  sim::PivotSimulationOptions options;
  options.num_poses = static_cast<int>(state.range(0));
  const auto sim = sim::SimulatePivoting(options);
  for (auto _ : state) benchmark::DoNotOptimize(calib::CalibratePivot(sim.X_tracker_receiver));
}
BENCHMARK(BM_PivotSquares)->Arg(12)->Arg(48)->Unit(benchmark::kMicrosecond);

void BM_PivotHuber(benchmark::State& state) {
  sim::PivotSimulationOptions options;
  options.num_poses = static_cast<int>(state.range(0));
  options.outlier_fraction = 0.15;
  const auto sim = sim::SimulatePivoting(options);
  calib::PivotCalibrationOptions solve;
  solve.loss = calib::ParseRobustLoss("huber:1.0");
  for (auto _ : state) {
    benchmark::DoNotOptimize(calib::CalibratePivot(sim.X_tracker_receiver, solve));
  }
}
BENCHMARK(BM_PivotHuber)->Arg(12)->Arg(48)->Unit(benchmark::kMicrosecond);

void BM_EyeLinearOnly(benchmark::State& state) {
  sim::ViewSimulationOptions options;
  options.num_alignments = static_cast<int>(state.range(0));
  const auto sim = sim::SimulateViewCalibration(options);
  calib::EyeCalibrationOptions solve;
  solve.refine = false;
  for (auto _ : state) benchmark::DoNotOptimize(calib::CalibrateEye(sim.alignments, solve));
}
BENCHMARK(BM_EyeLinearOnly)->Arg(12)->Arg(48)->Unit(benchmark::kMicrosecond);

void BM_EyeRefined(benchmark::State& state) {
  sim::ViewSimulationOptions options;
  options.num_alignments = static_cast<int>(state.range(0));
  const auto sim = sim::SimulateViewCalibration(options);
  for (auto _ : state) benchmark::DoNotOptimize(calib::CalibrateEye(sim.alignments));
}
BENCHMARK(BM_EyeRefined)->Arg(12)->Arg(48)->Unit(benchmark::kMicrosecond);

void BM_OrientationErrorMap(benchmark::State& state) {
  calib::DistortionGrid grid;
  grid.columns = grid.rows = static_cast<int>(state.range(0));
  const auto eyes = calib::ParallelEyes(0.0, 600.0, 64.0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(calib::OrientationErrorMap(grid, eyes, calib::DegToRad(10.0)));
  }
  state.SetItemsProcessed(state.iterations() * state.range(0) * state.range(0));
}
BENCHMARK(BM_OrientationErrorMap)->Arg(21)->Arg(101)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
