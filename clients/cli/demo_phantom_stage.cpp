// Stage 1 of `colocate demo`: the PHANToM kinematic calibration, solved by the server.
#include <iostream>

#include "clients/cli/demo_stages.hpp"
#include "clients/cli/phantom_report.hpp"
#include "clients/io/phantom/phantom_files.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"

namespace colocate::cli {

void RunPhantomStage(DemoContext& context) {
  std::cout << "\n[PHANToM] kinematic calibration (paper sections 4.2 and 6)\n";
  // The simulated workbench's PHANToM: its GRIDS.csv and MODEL.json, and its truth.
  const sim::PhantomSimulatorOptions& sim_options = context.simulated->phantom_options;
  const sim::PhantomSimulator& simulator = context.simulated->phantom;
  const sim::SimulatedPhantomData& data = simulator.data();
  std::size_t bench = 0;
  for (const auto& s : data.samples) bench += s.grid == 1 ? 1 : 0;
  std::cout << "  simulated PHANToM 3.0L: " << bench << " of "
            << sim_options.bench_columns * sim_options.bench_rows
            << " bench grid points reachable, " << data.samples.size() - bench
            << " on the perpendicular grid; placement error 0.5 +- 0.5 mm\n";

  const std::string session = "phantom-grids";
  RecordDemoFile(context, session, storage::MeasurementKind::kPhantomGrid, kDemoPhantom, "",
                 "GRIDS.csv");
  const io::Json model = io::ReadJsonFile((context.files_dir / "MODEL.json").string());

  const int truth_poses = 200;
  auto truth_rms = [&](const calib::DhhParameters& table) {
    return calib::ComputeErrorMetrics(simulator.TruthDistances(table, truth_poses, 7)).rms_mm;
  };
  double truth_after[2] = {0.0, 0.0};
  double heldout_after[2] = {0.0, 0.0};
  double nominal_heldout = 0.0;
  const CalibrationModeCode modes[2] = {CALIBRATION_MODE_OFFSETS, CALIBRATION_MODE_FULL};
  for (int k = 0; k < 2; ++k) {
    client::SolveSpec spec;
    spec.kind = storage::ResultKind::kPhantom;
    spec.sessions = {session};
    spec.mode = modes[k];
    spec.model_json = model.dump();
    const client::SolveOutcome outcome =
        SolveDemo(context, spec, k == 0 ? "the encoder offsets" : "the full DHH table");
    const calib::PhantomModel estimate =
        estimates::ParsePhantomModel(io::Json::parse(outcome.estimate_json), "solve reply");
    truth_after[k] = truth_rms(estimate.table);
    heldout_after[k] = Metric(outcome, "heldout_rms_mm").value_or(0.0);
    nominal_heldout = Metric(outcome, "nominal_heldout_rms_mm").value_or(nominal_heldout);
    if (k == 1) {
      std::cout << "  observability: condition number "
                << Fixed(Metric(outcome, "condition_number").value_or(0.0), 0, 0)
                << " with both grids (paper: 70; above 150 with the bench grid alone)\n";
    }
  }
  std::cout << "  every third sample held out, rms tip distance error (paper Figure 7):\n"
            << "    nominal " << Fixed(nominal_heldout, 0, 2) << " mm -> offsets "
            << Fixed(heldout_after[0], 0, 2) << " mm -> full " << Fixed(heldout_after[1], 0, 2)
            << " mm\n";
  std::cout << "  against the simulated truth (" << truth_poses
            << " random probe poses above the bench, noise-free), rms tip error:\n"
            << "    nominal " << Fixed(truth_rms(data.model.table), 0, 2) << " mm -> offsets "
            << Fixed(truth_after[0], 0, 2) << " mm -> full " << Fixed(truth_after[1], 0, 2)
            << " mm\n";
}

}  // namespace colocate::cli
