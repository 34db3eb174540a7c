#pragma once

// The chained screen and world tests' workbench (clients/sim/workbench's arm and screen, without
// its other stages): seed's simulated PHANToM calibrated from its own grids, the bench screen and
// its markers touched with the arm (raw joint readings).
#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include "calib/registration/screen_registration.hpp"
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

// The bench screen's touches as the chained screen solve takes them: each marker's screen
// position with the calibrated table's tip, the readings, and the largest |x| and |y| (half the
// width and height the registration is given).
struct BenchTouches {
  std::vector<ScreenTouch> touches;
  std::vector<JointAngles> psi;
  double x_max = 0.0, y_max = 0.0;
};
inline BenchTouches TouchesOf(const ChainedBench& bench) {
  BenchTouches out;
  for (const auto& t : bench.screen) {
    out.touches.push_back({t.p_screen_mm, TipPositionFromReadings(bench.table->model, t.psi_rad)});
    out.psi.push_back(t.psi_rad);
    out.x_max = std::max(out.x_max, std::abs(t.p_screen_mm.x()));
    out.y_max = std::max(out.y_max, std::abs(t.p_screen_mm.y()));
  }
  return out;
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
