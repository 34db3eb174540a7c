#pragma once

// The chained uncertainty tests' first stage: a simulated PHANToM calibrated from its own grids
// (full mode, as the server's solve does), the model with the estimated table and the fit (its
// covariance over the estimated entries included).
#include <gtest/gtest.h>

#include <optional>

#include "calib/phantom/phantom_calibration.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"

namespace colocate::calib::testing {

struct CalibratedTable {
  PhantomModel model;
  PhantomCalibrationSummary fit;
};

// Nothing, with a test failure naming the seed, when the fit has no covariance.
inline std::optional<CalibratedTable> CalibrateFromGrids(const sim::PhantomSimulator& phantom,
                                                         int seed) {
  CalibratedTable out;
  out.fit = CalibratePhantom(phantom.data().model, phantom.data().samples);
  if (!out.fit.covariance_available) {
    ADD_FAILURE() << "seed " << seed << ": the PHANToM fit has no covariance";
    return std::nullopt;
  }
  out.model = phantom.data().model;
  out.model.table = out.fit.table;
  return out;
}

}  // namespace colocate::calib::testing
