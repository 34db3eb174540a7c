#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "calib/phantom/grid_sample.hpp"
#include "calib/tracker/link_sample.hpp"
#include "clients/io/pose_record.hpp"
#include "server/solve/solve.hpp"
#include "storage/reader.hpp"
#include "storage/store.hpp"

// Shared parts of the solve tests: a fresh SQLite file in a temporary directory with workbench
// "bench-1" (devices phantom-1, tracker-1, screen-1), sessions recorded through storage::Store as
// the demo records them, and Solve() run through a storage::Reader on the same file.
namespace colocate::server::testing {

// PHANToM grid samples as storage records (what `colocate record --kind phantom-grid` sends).
// Rigid-link samples (stylus pose and the receiver as reported) as tracker-link measurements.
inline std::vector<storage::Measurement> LinkMeasurements(
    const std::vector<calib::LinkSample>& samples) {
  std::vector<storage::Measurement> out;
  for (const auto& s : samples) {
    out.push_back(storage::TrackerLinkSample{io::ToPoseRecord(s.X_phantom_stylus),
                                             io::ToPoseRecord(s.X_transmitter_receiver_measured)});
  }
  return out;
}

inline std::vector<storage::Measurement> GridMeasurements(
    const std::vector<calib::GridSample>& samples) {
  std::vector<storage::Measurement> out;
  for (const auto& s : samples) {
    storage::PhantomGridSample m;
    m.grid = s.grid;
    m.q_mm = io::ToArray3(s.p_grid);
    std::copy(s.psi_rad.begin(), s.psi_rad.end(), m.psi_rad.begin());
    out.push_back(m);
  }
  return out;
}

class SolveTest : public ::testing::Test {
 public:
  static Eigen::Vector3d Vector(const storage::Json& json) {
    return {json.at(0).get<double>(), json.at(1).get<double>(), json.at(2).get<double>()};
  }

 protected:
  static constexpr const char* kWorkbench = "bench-1";
  static constexpr const char* kPhantom = "phantom-1";
  static constexpr const char* kTracker = "tracker-1";
  static constexpr const char* kScreen = "screen-1";

  void SetUp() override {
    const char* base = std::getenv("TMPDIR");
    std::string pattern = std::string(base ? base : "/tmp") + "/colocate-solve-XXXXXX";
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    store_ = std::make_unique<storage::Store>(dir_ + "/colocate.db");
    store_->AddWorkbench(kWorkbench);
    store_->AddDevice(kWorkbench, storage::DeviceKind::kPhantom, kPhantom);
    store_->AddDevice(kWorkbench, storage::DeviceKind::kTracker, kTracker);
    store_->AddDevice(kWorkbench, storage::DeviceKind::kScreen, kScreen);
    reader_ = std::make_unique<storage::Reader>(dir_ + "/colocate.db");
  }

  void TearDown() override {
    reader_.reset();
    store_.reset();
    std::error_code error;
    std::filesystem::remove_all(dir_, error);
  }

  // Records `measurements` as session `name` in one durable batch (sequence numbers 0, 1, ...).
  void Record(const std::string& name, storage::MeasurementKind kind, const std::string& device,
              const std::vector<storage::Measurement>& measurements,
              const std::optional<std::string>& user = std::nullopt,
              const std::optional<std::string>& application = std::nullopt,
              const std::string& workbench = kWorkbench) {
    storage::SessionSpec spec;
    spec.name = name;
    spec.kind = kind;
    spec.workbench = workbench;
    spec.device = device;
    spec.user = user;
    spec.application = application;
    spec.client = "solve-test";
    spec.started_us = 1'700'000'000'000'000;
    const std::int64_t id = store_->OpenSession(spec);
    std::vector<storage::Sample> batch;
    for (std::size_t i = 0; i < measurements.size(); ++i) {
      batch.push_back({id, static_cast<std::int64_t>(i), spec.started_us, measurements[i]});
    }
    if (!batch.empty()) store_->RecordBatch(batch);
    store_->EndSession(id, spec.started_us + 1);
  }

  SolveJob Job(storage::ResultKind kind, std::vector<std::string> sessions) const {
    SolveJob job;
    job.kind = kind;
    job.sessions = std::move(sessions);
    job.workbench = kWorkbench;
    job.requested_by = "solve-test";
    return job;
  }

  SolveOutcome Run(const SolveJob& job, const ActivationThresholds& thresholds = {},
                   const calib::NoiseModel& workbench_noise = {}) {
    return Solve(*reader_, job, thresholds, workbench_noise);
  }

  // Stores every result of an outcome as the server does; returns their ids.
  std::vector<std::int64_t> StoreAll(const SolveOutcome& outcome) {
    std::vector<std::int64_t> ids;
    for (storage::ResultRecord record : outcome.results) {
      record.created_us = storage::NowMicroseconds();
      ids.push_back(store_->StoreResult(record, "solve-test"));
    }
    return ids;
  }

  static double Metric(const SolveOutcome& outcome, const std::string& name) {
    for (const auto& [key, value] : outcome.metrics) {
      if (key == name) return value;
    }
    ADD_FAILURE() << "no metric " << name;
    return 0.0;
  }

  std::string dir_;
  std::unique_ptr<storage::Store> store_;
  std::unique_ptr<storage::Reader> reader_;
};

}  // namespace colocate::server::testing
