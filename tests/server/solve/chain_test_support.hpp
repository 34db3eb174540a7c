#pragma once

// The fixture of the calibration-chain tests: a simulated workbench (PHANToM seed 1) whose grids
// and raw tracker-link samples are recorded, with helpers to calibrate the PHANToM and store
// results as an administrator would.
#include <map>
#include <memory>

#include "calib/geometry/error_metrics.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "clients/sim/tracker/raw_link_sim.hpp"
#include "idl/estimates/phantom_estimates.hpp"
#include "idl/estimates/tracker_estimates.hpp"
#include "tests/server/solve/solve_test_support.hpp"

namespace colocate::server::testing {

class ChainSolveTest : public SolveTest {
 protected:
  void SetUp() override {
    SolveTest::SetUp();
    phantom_options_.seed = 1;
    phantom_ = std::make_unique<sim::PhantomSimulator>(phantom_options_);
    Record("grids", storage::MeasurementKind::kPhantomGrid, kPhantom,
           GridMeasurements(phantom_->data().samples));
    link_ = sim::SimulateRawLink(*phantom_, phantom_options_, link_options_);
    std::vector<storage::Measurement> raw;
    for (const auto& s : link_.samples) {
      storage::TrackerLinkSample m;
      m.X_transmitter_receiver = io::ToPoseRecord(s.X_transmitter_receiver_measured);
      m.has_joints = true;
      m.psi_rad = s.psi_rad;
      raw.push_back(m);
    }
    Record("raw-link", storage::MeasurementKind::kTrackerLink, kTracker, raw);
  }

  // Calibrates the PHANToM from its grids (full mode) and stores the result; returns its id.
  std::int64_t CalibratePhantom() {
    SolveJob job = Job(storage::ResultKind::kPhantom, {"grids"});
    job.mode = "full";
    job.model_json = estimates::PhantomModelToJson(phantom_->data().model).dump();
    const SolveOutcome outcome = Run(job);
    EXPECT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
    return StoreAll(outcome).at(0);
  }

  // A PHANToM result holding `model` as it is, stored active (what an administrator's activation
  // of another table amounts to).
  std::int64_t StorePhantomTable(const calib::PhantomModel& model) {
    storage::ResultRecord record;
    record.slot.kind = storage::ResultKind::kPhantom;
    record.slot.scope = storage::Scope::kDevice;
    record.slot.workbench = kWorkbench;
    record.slot.device = kPhantom;
    record.estimate = storage::Json::parse(estimates::PhantomModelToJson(model).dump());
    record.requested_by = "chain-test";
    record.created_us = storage::NowMicroseconds();
    record.status = storage::ResultStatus::kActive;
    return store_->StoreResult(record, "chain-test");
  }

  storage::ResultRecord Result(std::int64_t id) {
    storage::HistoryFilter filter;
    filter.limit = 10000;
    for (auto& r : reader_->History(filter).results) {
      if (r.id == id) return r;
    }
    ADD_FAILURE() << "no result " << id;
    return {};
  }

  // What colocation needs of the tracker result: held-out receiver readings (fresh samples of
  // the same workbench) corrected into the phantom frame, against their true positions there.
  // RMS over the readings inside the table, mm. (The stylus frame's orientation is not what the
  // PHANToM calibration determines, so X_stylus_receiver alone is no figure of merit.)
  double HeldOutReceiverRms(const storage::ResultRecord& tracker) const {
    const estimates::LoadedTrackerCalibration loaded = estimates::TrackerCalibrationFromJson(
        estimates::Json::parse(tracker.estimate.dump()), "estimate");
    sim::RawLinkSimOptions options = link_options_;  // the same workbench
    options.seed = 1;
    options.samples = 500;
    options.sample_seed = 2;
    const sim::RawLinkSimulation heldout =
        sim::SimulateRawLink(*phantom_, phantom_options_, options);
    calib::ErrorAccumulator errors;
    for (const auto& s : heldout.samples) {
      const calib::PhantomFramePose corrected = calib::CorrectToPhantomFrame(
          loaded.table.View(), loaded.X_phantom_transmitter, s.X_transmitter_receiver_measured);
      if (!corrected.in_table) continue;
      const Eigen::Vector3d truth =
          (heldout.truth.X_phantom_transmitter * s.X_transmitter_receiver_true).translation();
      errors.Add((corrected.X_phantom_receiver.translation() - truth).norm());
    }
    EXPECT_GT(errors.count(), 250);
    return errors.Rms();
  }

  sim::PhantomSimulatorOptions phantom_options_;
  sim::RawLinkSimOptions link_options_;  // set before SetUp to change the workbench
  std::unique_ptr<sim::PhantomSimulator> phantom_;
  sim::RawLinkSimulation link_;
};

}  // namespace colocate::server::testing
