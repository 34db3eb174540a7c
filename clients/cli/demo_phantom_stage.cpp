// Stage 1 of `colocate demo`: the PHANToM kinematic calibration, solved by the server.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "clients/cli/child_process.hpp"
#include "clients/cli/demo_stages.hpp"
#include "clients/cli/phantom_report.hpp"
#include "clients/io/phantom/phantom_files.hpp"
#include "clients/sim/phantom/grid_touch_sim.hpp"
#include "clients/sim/phantom/joint_stream_sim.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"

namespace colocate::cli {
namespace {

// The grid stage from the simulated arm: `colocate acquire --kind phantom-grid --auto --json`
// run as a child process, the simulated user reading its guidance and holding the probe on
// each point it names (sim::GridToucher, sim::MoveThenHoldArm: 60 ms moving, 150 ms still), the
// bench grid and then the perpendicular one, until the stage's requirement (the activation
// gate's figures, predicted) is met. Prints the guidance that moves the user to the second
// grid, the condition numbers with one grid and with both and the predicted tip sigma. Returns
// the samples taken.
std::size_t AcquireDemoGrids(DemoContext& context, const std::string& session) {
  sim::GridToucher toucher(context.simulated->phantom);
  sim::MoveThenHoldArm arm(context.simulated->phantom.data().samples.front().psi_rad);
  std::cout << "  acquiring the grids from the simulated arm on 127.0.0.1:" << arm.port()
            << " (`colocate acquire --kind phantom-grid --auto`, following its guidance)\n";
  const std::string log = (context.dir / "acquire-grid.log").string();
  ChildProcess acquire(
      WithDemoConnection(
          context, {"/proc/self/exe", "acquire", "--kind", "phantom-grid", "--session", session,
                    "--auto", "--json", "--no-solve", "--still-s", "0.1", "--grid",
                    (context.files_dir / "GRIDS.csv").string(), "--model",
                    (context.files_dir / "MODEL.json").string(), "--device", kDemoPhantom,
                    "--phantom", "tcp:127.0.0.1:" + std::to_string(arm.port())}),
      log);
  std::size_t samples = 0;
  nlohmann::json last;
  bool moved = false;
  for (std::string line; acquire.ReadLine(&line, std::chrono::milliseconds(120000));) {
    if (line.empty() || line[0] != '{') continue;
    const nlohmann::json e = nlohmann::json::parse(line);
    const std::string event = e.value("event", "");
    if (event == "sample") {
      ++samples;
      last = e;
    }
    if (event != "guidance" || e.value("message", "") == "requirement met") continue;
    if (!moved && e["move_to_grid"].is_number()) {
      moved = true;
      std::cout << "  guidance after " << samples << " samples: " << e.value("message", "") << "\n";
    }
    const auto q = e.at("next_q_mm").get<std::array<double, 3>>();
    const auto psi = toucher.Touch(e.value("next_point", -1), e.value("next_grid", 1),
                                   Eigen::Vector3d(q[0], q[1], q[2]));
    if (!psi)
      throw std::runtime_error("the simulated arm cannot reach the point the guidance names");
    arm.MoveTo(*psi);
  }
  const int code = acquire.WaitExit(std::chrono::milliseconds(30000));
  if (code != 0) {
    throw std::runtime_error("the grid acquisition failed (" + acquire.exit_description() +
                             "): " + LogTail(log, 5));
  }
  std::cout << "  " << samples << " samples; condition number "
            << Fixed(last.value("one_grid_condition", 0.0), 0, 0) << " with the bench grid alone, "
            << Fixed(last.value("condition_number", 0.0), 0, 0) << " with both ("
            << Fixed(last.value("gate_condition_number", 0.0), 0, 0)
            << " as the server fits it; gate " << Fixed(last.value("max_condition", 0.0), 0, 0)
            << "); predicted tip sigma " << Fixed(last.value("predicted_tip_stddev_mm", 0.0), 0, 2)
            << " mm (gate " << Fixed(last.value("tip_stddev_gate_mm", 0.0), 0, 2) << " mm)\n";
  return samples;
}

}  // namespace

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
  if (context.simulated_serial) {
    AcquireDemoGrids(context, session);
  } else {
    RecordDemoFile(context, session, storage::MeasurementKind::kPhantomGrid, kDemoPhantom, "",
                   "GRIDS.csv");
  }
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
