#pragma once

// The chained screen and world tests' workbench (clients/sim/workbench's arm and screen, without
// its other stages): seed's simulated PHANToM calibrated from its own grids, the bench screen and
// its markers touched with the arm (raw joint readings).
#include <memory>
#include <optional>
#include <vector>

#include "calib/registration/touched_point_uncertainty.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"
#include "clients/sim/workbench/raw_stage_sim.hpp"
#include "tests/calib/phantom/calibrated_table.hpp"

namespace colocate::calib::testing {

struct ChainedBench {
  sim::PhantomSimulatorOptions phantom_options;
  std::unique_ptr<sim::PhantomSimulator> phantom;
  sim::RawWorkbenchTruth truth;  // X_phantom_screen set
  std::vector<sim::RawScreenTouch> screen;
  std::optional<CalibratedTable> table;  // nothing (and a test failure) without a covariance
};

inline ChainedBench MakeChainedBench(int seed) {
  ChainedBench bench;
  bench.phantom_options.seed = static_cast<std::uint32_t>(seed);
  bench.phantom = std::make_unique<sim::PhantomSimulator>(bench.phantom_options);
  bench.truth.X_phantom_screen = sim::BenchScreenPose(bench.phantom_options);
  sim::RawScreenSimOptions screen_options;
  screen_options.seed = static_cast<std::uint32_t>(seed);
  bench.screen = sim::SimulateRawScreen(*bench.phantom, bench.truth, screen_options);
  bench.table = CalibrateFromGrids(*bench.phantom, seed);
  return bench;
}

// The calibrated table's covariance carried to the tips of the readings `psi` (the translation
// rows of StylusPoseJacobian), as the server's chained solves compose it.
inline TouchedPointUncertainty TipUncertainty(const CalibratedTable& table,
                                              const std::vector<JointAngles>& psi) {
  TouchedPointUncertainty points;
  points.parameter_covariance = table.fit.covariance;
  for (const JointAngles& p : psi) {
    points.jacobians.push_back(
        StylusPoseJacobian(table.model, p, table.fit.covariance_indices).bottomRows<3>());
  }
  return points;
}

}  // namespace colocate::calib::testing
