// Stage 1 of `colocate demo`: the PHANToM kinematic calibration.
#include <iostream>

#include "calib/phantom/validation.hpp"
#include "clients/cli/demo_stages.hpp"
#include "clients/cli/phantom_report.hpp"
#include "clients/io/phantom/phantom_files.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"

namespace colocate::cli {
namespace {

storage::Json ToStorageJson(const io::Json& json) { return storage::Json::parse(json.dump()); }

std::vector<calib::GridSample> OnGrid(const std::vector<calib::GridSample>& samples, int grid) {
  std::vector<calib::GridSample> out;
  for (const auto& s : samples) {
    if (s.grid == grid) out.push_back(s);
  }
  return out;
}

}  // namespace

void RegisterDemoWorkbench(DemoContext& context) {
  context.store.AddWorkbench(context.workbench);
  context.store.AddDevice(context.workbench, storage::DeviceKind::kPhantom, kDemoPhantom);
  context.store.AddDevice(context.workbench, storage::DeviceKind::kTracker, kDemoTracker);
  context.store.AddDevice(context.workbench, storage::DeviceKind::kScreen, kDemoScreen);
}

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
  storage::SessionSpec session;
  session.name = "phantom-grids";
  session.kind = storage::MeasurementKind::kPhantomGrid;
  session.workbench = context.workbench;
  session.device = kDemoPhantom;
  session.client = "colocate-demo";
  session.started_us = storage::NowMicroseconds();
  const std::int64_t session_id = context.store.OpenSession(session);
  std::vector<storage::Sample> batch;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    storage::PhantomGridSample m;
    m.grid = samples[i].grid;
    m.q_mm = {samples[i].p_grid.x(), samples[i].p_grid.y(), samples[i].p_grid.z()};
    std::copy(samples[i].psi_rad.begin(), samples[i].psi_rad.end(), m.psi_rad.begin());
    batch.push_back({session_id, static_cast<std::int64_t>(i), session.started_us, m});
  }
  const storage::BatchReport report = context.store.RecordBatch(batch);
  context.store.EndSession(session_id, storage::NowMicroseconds());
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
    storage::ResultRecord record;
    record.slot.kind = storage::ResultKind::kPhantom;
    record.slot.scope = storage::Scope::kDevice;
    record.slot.workbench = context.workbench;
    record.slot.device = kDemoPhantom;
    const io::Json result = io::PhantomResultToJson(data.model, fit, options);
    record.estimate = ToStorageJson(result.at("model"));
    record.uncertainty = ToStorageJson(result.at("std_dev"));
    record.metrics =
        ToStorageJson({{"fit", result.at("metrics")}, {"validation", result.at("validation")}});
    record.solver_options = ToStorageJson(result.at("options"));
    record.solver_options["mode"] = calib::ToString(mode);
    record.rms_mm = fit.validation.calibrated.rms_mm;
    record.sample_count = static_cast<std::int64_t>(samples.size());
    record.source_sessions = {session.name};
    record.requested_by = "colocate-demo";
    record.created_us = storage::NowMicroseconds();
    record.status = mode == calib::CalibrationMode::kFull ? storage::ResultStatus::kActive
                                                          : storage::ResultStatus::kCandidate;
    if (mode == calib::CalibrationMode::kOffsets) {
      record.status_reason = "kept for comparison: the full calibration is more accurate";
    }
    context.store.StoreResult(record, "colocate-demo");
    if (mode == calib::CalibrationMode::kFull) {
      io::WriteJsonFile((context.dir / "phantom-result.json").string(), result);
    }
  }
  std::cout << "  stored: session '" << session.name << "' (" << report.stored
            << " samples), the offsets result as a candidate and the full result as active\n";
}

}  // namespace colocate::cli
