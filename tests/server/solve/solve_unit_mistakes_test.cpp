// Issue 12, the first table, over the service: each mistake a new user makes is refused or kept
// a candidate by the server's solve, with a reason naming it, never activated and published.
// (The offline commands' refusals are in tests/clients/cli; the detectors' own in tests/calib.)
// Real SQLite files, simulated devices with known truth (fixed seeds).
#include <gtest/gtest.h>

#include "clients/sim/phantom/phantom_simulator.hpp"
#include "clients/sim/registration/pivot_simulator.hpp"
#include "clients/sim/tracker/tracker_sim.hpp"
#include "idl/estimates/phantom_estimates.hpp"
#include "tests/server/solve/solve_test_support.hpp"

namespace colocate::server::testing {
namespace {

using storage::MeasurementKind;
using storage::ResultKind;
using storage::ResultStatus;

std::vector<calib::LinkSample> TrackerLink() {
  sim::TrackerSimOptions options;
  options.seed = 3;
  options.near_samples = 200;
  options.interaction_samples = 800;
  options.head_samples = 0;
  return sim::ReportedSamples(sim::SimulateTracker(options).samples);
}

void ExpectRefusedNaming(const SolveOutcome& outcome, const std::string& words) {
  EXPECT_NE(outcome.status, SolveStatus::kOk) << outcome.message;
  EXPECT_TRUE(outcome.results.empty()) << "a result was made: " << outcome.results.size();
  EXPECT_NE(outcome.message.find(words), std::string::npos) << outcome.message;
}

// Grid points in metres under q*_mm: the arm shrank 1000x (a2 = -0.5 mm) and was activated.
TEST_F(SolveTest, GridPointsInMetresAreRefusedNamingTheUnit) {
  sim::PhantomSimulatorOptions options;
  options.seed = 2;
  const sim::PhantomSimulator simulator(options);
  std::vector<calib::GridSample> samples = simulator.data().samples;
  for (auto& s : samples) s.p_grid /= 1000.0;
  Record("grids-m", MeasurementKind::kPhantomGrid, kPhantom, GridMeasurements(samples));
  SolveJob job = Job(ResultKind::kPhantom, {"grids-m"});
  job.mode = "full";
  job.model_json = estimates::PhantomModelToJson(simulator.data().model).dump();
  ExpectRefusedNaming(Run(job), "grid points look like metres");
}

// Quaternions in x,y,z,w order (ROS, Unity): "orientation rms 38.7 deg", and the tracker result
// was active (its gate checked positions only).
TEST_F(SolveTest, TrackerQuaternionsInXyzwOrderAreRefusedNamingTheOrder) {
  std::vector<calib::LinkSample> samples = TrackerLink();
  std::vector<storage::Measurement> measurements = LinkMeasurements(samples);
  for (auto& m : measurements) {
    auto& q = std::get<storage::TrackerLinkSample>(m).X_transmitter_receiver.q_wxyz;
    q = {q[1], q[2], q[3], q[0]};  // written x, y, z, w; read as w, x, y, z
  }
  Record("link-xyzw", MeasurementKind::kTrackerLink, kTracker, measurements);
  ExpectRefusedNaming(Run(Job(ResultKind::kTracker, {"link-xyzw"})),
                      "quaternions look like x,y,z,w order");
}

// The Fastrak left in inches (its default): "position rms 342 mm", exit 0.
TEST_F(SolveTest, TrackerPositionsInInchesAreRefusedNamingTheFastraksDefault) {
  std::vector<calib::LinkSample> samples = TrackerLink();
  for (auto& s : samples) s.X_transmitter_receiver_measured.translation() /= 25.4;
  Record("link-inches", MeasurementKind::kTrackerLink, kTracker, LinkMeasurements(samples));
  ExpectRefusedNaming(Run(Job(ResultKind::kTracker, {"link-inches"})),
                      "tracker positions look like inches (the Fastrak's default unit)");
}

// Eight landmarks pooled as one pivot (one divot each, 20 mm apart): 34 mm / 18 mm residual,
// "outliers: 0", kept. The residuals are far beyond the tracker's noise: a candidate, named.
TEST_F(SolveTest, LandmarksPooledAsOnePivotAreACandidateNamingTheResiduals) {
  std::vector<storage::Measurement> poses;
  for (int landmark = 0; landmark < 8; ++landmark) {
    sim::PivotSimulationOptions options;
    options.seed = 10 + landmark;
    options.num_poses = 12;
    options.p_tracker_pivot += Eigen::Vector3d(20.0 * (landmark % 4), 20.0 * (landmark / 4), 0.0);
    for (const auto& X : sim::SimulatePivoting(options).X_tracker_receiver) {
      poses.push_back(storage::PivotPose{io::ToPoseRecord(X)});
    }
  }
  Record("pooled", MeasurementKind::kPivot, kTracker, poses);
  const SolveOutcome outcome = Run(Job(ResultKind::kPivot, {"pooled"}));
  ASSERT_FALSE(outcome.results.empty()) << outcome.message;
  const storage::ResultRecord& result = outcome.results[0];
  std::cout << "pooled landmarks: rms " << result.rms_mm.value_or(-1.0) << " mm; "
            << result.status_reason << "\n";
  EXPECT_EQ(outcome.status, SolveStatus::kValidationFailed);
  EXPECT_EQ(result.status, ResultStatus::kCandidate);
  EXPECT_NE(result.status_reason.find("chi2_per_dof "), std::string::npos) << result.status_reason;
  EXPECT_NE(result.status_reason.find("larger than the noise model allows"), std::string::npos);
}

// A "pivot" whose tip lies beyond a tool's reach of its receiver (a receiver on the wrong
// object, or poses of another stage): implausible, a candidate, whatever its residuals.
TEST_F(SolveTest, ATipBeyondAToolsReachIsACandidateNamingTheOffset) {
  sim::PivotSimulationOptions options;
  options.seed = 6;
  options.num_poses = 40;
  options.p_receiver_tip = Eigen::Vector3d(20.0, -30.0, 450.0);
  options.max_tilt_rad = calib::DegToRad(50.0);
  std::vector<storage::Measurement> poses;
  for (const auto& X : sim::SimulatePivoting(options).X_tracker_receiver) {
    poses.push_back(storage::PivotPose{io::ToPoseRecord(X)});
  }
  Record("far-tip", MeasurementKind::kPivot, kTracker, poses);
  const SolveOutcome outcome = Run(Job(ResultKind::kPivot, {"far-tip"}));
  ASSERT_FALSE(outcome.results.empty()) << outcome.message;
  EXPECT_EQ(outcome.results[0].status, ResultStatus::kCandidate);
  EXPECT_NE(outcome.results[0].status_reason.find("tip_offset_mm 451"), std::string::npos)
      << outcome.results[0].status_reason;
  EXPECT_NE(outcome.results[0].status_reason.find("> 400"), std::string::npos)
      << outcome.results[0].status_reason;
}

}  // namespace
}  // namespace colocate::server::testing
