// Stage 1 of `colocate demo`: the PHANToM kinematic calibration.
#include <iostream>

#include "calib/phantom/validation.hpp"
#include "clients/cli/demo_stages.hpp"
#include "clients/cli/phantom_report.hpp"
#include "clients/io/phantom/phantom_files.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"

namespace colocate::cli {
namespace {

std::vector<calib::GridSample> OnGrid(const std::vector<calib::GridSample>& samples, int grid) {
  std::vector<calib::GridSample> out;
  for (const auto& s : samples) {
    if (s.grid == grid) out.push_back(s);
  }
  return out;
}

}  // namespace

void RunPhantomStage(DemoContext& context) {
  std::cout << "\n[PHANToM] kinematic calibration (paper sections 4.2 and 6)\n";
  sim::PhantomSimulatorOptions sim_options;
  sim_options.seed = context.seed;
  const sim::PhantomSimulator simulator(sim_options);
  const sim::SimulatedPhantomData& data = simulator.data();
  const std::vector<calib::GridSample>& samples = data.samples;  // relative joint 3
  const int bench_points = sim_options.bench_columns * sim_options.bench_rows;
  const std::size_t bench = OnGrid(samples, 1).size();
  std::cout << "  simulated PHANToM 3.0L: " << bench << " of " << bench_points
            << " bench grid points reachable, " << samples.size() - bench
            << " on the perpendicular grid; placement error 0.5 +- 0.5 mm\n";

  // Record the measurements as a session, in one durable batch.
  const std::string session = "phantom-grids";
  std::vector<storage::Measurement> measurements;
  for (const auto& sample : samples) {
    storage::PhantomGridSample m;
    m.grid = sample.grid;
    m.q_mm = {sample.p_grid.x(), sample.p_grid.y(), sample.p_grid.z()};
    std::copy(sample.psi_rad.begin(), sample.psi_rad.end(), m.psi_rad.begin());
    measurements.push_back(m);
  }
  const std::size_t stored =
      RecordDemoSession(context, session, storage::MeasurementKind::kPhantomGrid, kDemoPhantom,
                        std::nullopt, std::nullopt, measurements);
  io::WriteGridSamples((context.dir / "phantom-samples.csv").string(), samples);
  io::WriteJsonFile((context.dir / "phantom-model.json").string(),
                    io::PhantomModelToJson(data.model));

  calib::PhantomCalibrationOptions options;
  options.mode = calib::CalibrationMode::kFull;
  const calib::ValidationScheme every_third{calib::ValidationScheme::Kind::kEveryThird, 0};
  const auto fits = CalibrateBothModes(data.model, samples, options, every_third);
  std::cout << "\n";
  PrintPhantomComparison(std::cout, samples, data.model, fits, options.mode, false);

  // Observability on all samples: the bench grid alone against both grids.
  const auto bench_only = calib::CalibratePhantom(data.model, OnGrid(samples, 1), options);
  const auto both = calib::CalibratePhantom(data.model, samples, options);
  std::cout << "  observability (all samples): condition number "
            << Fixed(bench_only.observability.condition_number, 0, 0)
            << " with the bench grid alone, " << Fixed(both.observability.condition_number, 0, 0)
            << " with the perpendicular grid too (paper: above 150 against 70)\n";

  const int truth_poses = 200;
  auto truth_rms = [&](const calib::DhhParameters& table) {
    return calib::ComputeErrorMetrics(simulator.TruthDistances(table, truth_poses, 7)).rms_mm;
  };
  std::cout << "  against the simulated truth (" << truth_poses
            << " random probe poses above the bench, noise-free), rms tip error:\n"
            << "    nominal " << Fixed(truth_rms(data.model.table), 0, 2) << " mm -> offsets "
            << Fixed(truth_rms(fits.at(calib::CalibrationMode::kOffsets).fit.table), 0, 2)
            << " mm -> full "
            << Fixed(truth_rms(fits.at(calib::CalibrationMode::kFull).fit.table), 0, 2) << " mm\n";

  // Store both results; the full calibration becomes the workbench's active PHANToM table.
  for (const auto& [mode, fit] : fits) {
    const io::Json result = io::PhantomResultToJson(data.model, fit, options);
    DemoResult record;
    record.slot.kind = storage::ResultKind::kPhantom;
    record.slot.scope = storage::Scope::kDevice;
    record.slot.workbench = context.workbench;
    record.slot.device = kDemoPhantom;
    record.estimate = result.at("model");
    record.uncertainty = result.at("std_dev");
    record.metrics = {{"fit", result.at("metrics")},
                      {"validation", result.at("validation")},
                      {"mode", calib::ToString(mode)}};
    record.rms_mm = fit.validation.calibrated.rms_mm;
    record.sample_count = static_cast<std::int64_t>(samples.size());
    record.sessions = {session};
    record.active = mode == calib::CalibrationMode::kFull;
    if (!record.active)
      record.reason = "kept for comparison: the full calibration is more accurate";
    StoreDemoResult(context, record);
    if (record.active) io::WriteJsonFile((context.dir / "phantom-result.json").string(), result);
  }
  std::cout << "  stored: session '" << session << "' (" << stored
            << " samples), the offsets result as a candidate and the full result as active\n";
}

}  // namespace colocate::cli
