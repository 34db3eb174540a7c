// The calibration chain through the server's solves: tracker-link samples in raw form (joint
// readings) are chained through the active PHANToM result, the result records it as its input,
// and re-calibrating the PHANToM makes the tracker result stale until that PHANToM is active again.
#include <iostream>

#include "calib/geometry/error_metrics.hpp"
#include "calib/geometry/rotation.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "clients/sim/tracker/raw_link_sim.hpp"
#include "idl/estimates/phantom_estimates.hpp"
#include "idl/estimates/tracker_estimates.hpp"
#include "tests/server/solve/chain_test_support.hpp"

namespace colocate::server::testing {
namespace {

using storage::MeasurementKind;
using storage::ResultKind;
using storage::ResultStatus;

TEST_F(ChainSolveTest, RawLinkWithoutAnActivePhantomIsRefusedNamingTheStage) {
  const SolveOutcome outcome = Run(Job(ResultKind::kTracker, {"raw-link"}));
  EXPECT_EQ(outcome.status, SolveStatus::kNotFound);
  EXPECT_NE(outcome.message.find("tracker-link samples hold joint readings: calibrate the PHANToM "
                                 "first (colocate solve --kind phantom)"),
            std::string::npos)
      << outcome.message;
  EXPECT_TRUE(outcome.results.empty());
}

TEST_F(ChainSolveTest, RawLinkIsChainedThroughTheActivePhantomAndRecordsItAsInput) {
  const std::int64_t phantom_id = CalibratePhantom();
  const SolveOutcome outcome = Run(Job(ResultKind::kTracker, {"raw-link"}));
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  const storage::ResultRecord& tracker = outcome.results.at(0);
  EXPECT_EQ(tracker.inputs,
            (std::map<ResultKind, std::int64_t>{{ResultKind::kPhantom, phantom_id}}));
  const double calibrated_error_mm = HeldOutReceiverRms(tracker);
  // The calibrated table's stored covariance is carried into the registration's (the stylus
  // poses share its error): the stored rotation uncertainty grows with it.
  const storage::Json& registration = tracker.estimate.at("registration");
  EXPECT_TRUE(registration.at("stylus_pose").at("declared").get<bool>()) << registration;

  // The same raw samples through the uncalibrated (nominal) table: the chain is what makes the
  // link right.
  StorePhantomTable(phantom_->data().model);
  const SolveOutcome nominal = Run(Job(ResultKind::kTracker, {"raw-link"}));
  ASSERT_FALSE(nominal.results.empty()) << nominal.message;
  const double nominal_error_mm = HeldOutReceiverRms(nominal.results.at(0));
  // A table stored without a covariance (as results before it was) declares none.
  EXPECT_FALSE(nominal.results.at(0)
                   .estimate.at("registration")
                   .at("stylus_pose")
                   .at("declared")
                   .get<bool>());
  std::cout << "held-out receiver positions in the phantom frame, RMS vs truth: tracker chained "
               "through the calibrated PHANToM "
            << calibrated_error_mm << " mm, through the nominal table " << nominal_error_mm
            << " mm\n";
  // The Fastrak's own noise is 0.8 mm RMS (3D): the chained result corrects to about that.
  EXPECT_LT(calibrated_error_mm, 1.5);
  EXPECT_GT(nominal_error_mm, 2.0 * calibrated_error_mm);
}

TEST_F(ChainSolveTest, ANewPhantomResultMakesTheTrackerStaleUntilItsInputIsActiveAgain) {
  const std::int64_t phantom_id = CalibratePhantom();
  const std::int64_t tracker_id = StoreAll(Run(Job(ResultKind::kTracker, {"raw-link"}))).at(0);
  storage::ResultRecord tracker = Result(tracker_id);
  EXPECT_EQ(tracker.inputs.at(ResultKind::kPhantom), phantom_id);
  EXPECT_FALSE(tracker.stale);

  const std::int64_t recalibrated = StorePhantomTable(phantom_->data().model);
  EXPECT_EQ(Result(phantom_id).status, ResultStatus::kRetired);
  EXPECT_TRUE(Result(tracker_id).stale);
  // The profile an application reads says so too.
  store_->AddUser("alice");
  storage::ProfileQuery query;
  query.user = "alice";
  query.workbench = kWorkbench;
  const storage::Profile profile = reader_->ActiveProfile(query);
  const storage::ProfileEntry* entry = profile.Find(ResultKind::kTracker);
  ASSERT_NE(entry, nullptr);
  EXPECT_TRUE(entry->result.stale);

  store_->Activate(phantom_id, "chain-test", "back to the calibrated table");
  EXPECT_EQ(Result(recalibrated).status, ResultStatus::kRetired);
  EXPECT_FALSE(Result(tracker_id).stale);
  // A result from pre-composed measurements has no inputs and is never stale.
  storage::ResultRecord plain = Result(phantom_id);
  EXPECT_TRUE(plain.inputs.empty());
  EXPECT_FALSE(plain.stale);
}

TEST_F(ChainSolveTest, AnInputThatIsNotAResultOfItsKindIsRefusedByTheStore) {
  const std::int64_t phantom_id = CalibratePhantom();
  storage::ResultRecord tracker = Run(Job(ResultKind::kTracker, {"raw-link"})).results.at(0);
  tracker.inputs = {{ResultKind::kScreen, phantom_id}};
  try {
    store_->StoreResult(tracker, "chain-test");
    FAIL() << "an input of the wrong kind was stored";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("result.inputs.screen: result " +
                                         std::to_string(phantom_id) + " is a phantom result"),
              std::string::npos)
        << e.what();
  }
  tracker.inputs = {{ResultKind::kPhantom, 9999}};
  EXPECT_THROW(store_->StoreResult(tracker, "chain-test"), std::invalid_argument);
}

TEST_F(ChainSolveTest, AnInputSupersededWhileSolvingKeepsTheResultACandidate) {
  const std::int64_t phantom_id = CalibratePhantom();
  const SolveOutcome outcome = Run(Job(ResultKind::kTracker, {"raw-link"}));
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  StorePhantomTable(phantom_->data().model);  // another PHANToM result, before the store
  const std::int64_t tracker_id = StoreAll(outcome).at(0);
  const storage::ResultRecord tracker = Result(tracker_id);
  EXPECT_EQ(tracker.status, ResultStatus::kCandidate);
  EXPECT_EQ(tracker.status_reason, "input phantom result " + std::to_string(phantom_id) +
                                       " is no longer active (superseded while this result was "
                                       "solved)");
}

TEST_F(ChainSolveTest, InputsOfALaterStageOrAnotherWorkbenchAreRefused) {
  const std::int64_t phantom_id = CalibratePhantom();
  storage::ResultRecord phantom = Result(phantom_id);
  phantom.id = 0;
  phantom.inputs = {{ResultKind::kPhantom, phantom_id}};  // a stage cannot feed itself
  EXPECT_THROW(store_->StoreResult(phantom, "chain-test"), std::invalid_argument);
  store_->AddWorkbench("bench-2");
  store_->AddDevice("bench-2", storage::DeviceKind::kTracker, "tracker-2");
  storage::ResultRecord tracker = Run(Job(ResultKind::kTracker, {"raw-link"})).results.at(0);
  tracker.slot.workbench = "bench-2";
  tracker.slot.device = "tracker-2";
  try {
    store_->StoreResult(tracker, "chain-test");
    FAIL() << "another workbench's PHANToM was accepted as input";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("belongs to workbench 'bench-1', not 'bench-2'"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(ChainSolveTest, TwoPhantomsWithActiveResultsAreNotGuessedBetween) {
  CalibratePhantom();
  store_->AddDevice(kWorkbench, storage::DeviceKind::kPhantom, "phantom-2");
  storage::ResultRecord other;
  other.slot = {ResultKind::kPhantom, storage::Scope::kDevice, kWorkbench, "phantom-2", "", "", {}};
  other.estimate =
      storage::Json::parse(estimates::PhantomModelToJson(phantom_->data().model).dump());
  other.requested_by = "chain-test";
  other.status = ResultStatus::kActive;
  store_->StoreResult(other, "chain-test");
  const SolveOutcome outcome = Run(Job(ResultKind::kTracker, {"raw-link"}));
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_NE(outcome.message.find("has active phantom results of two devices"), std::string::npos)
      << outcome.message;
}

TEST_F(ChainSolveTest, RawReadingsInDegreesAndMixedFormsAreRefused) {
  CalibratePhantom();
  std::vector<storage::Measurement> degrees;
  for (const auto& s : link_.samples) {
    storage::TrackerLinkSample m;
    m.X_transmitter_receiver = io::ToPoseRecord(s.X_transmitter_receiver_measured);
    m.has_joints = true;
    for (std::size_t j = 0; j < 6; ++j) m.psi_rad[j] = calib::RadToDeg(s.psi_rad[j]);
    degrees.push_back(m);
  }
  Record("raw-degrees", MeasurementKind::kTrackerLink, kTracker, degrees);
  SolveOutcome outcome = Run(Job(ResultKind::kTracker, {"raw-degrees"}));
  EXPECT_EQ(outcome.status, SolveStatus::kDegenerateData);
  EXPECT_NE(outcome.message.find("joint readings look like degrees"), std::string::npos)
      << outcome.message;

  std::vector<storage::Measurement> composed;
  for (const auto& s : link_.samples) {
    composed.push_back(
        storage::TrackerLinkSample{io::ToPoseRecord(s.X_phantom_stylus_true),
                                   io::ToPoseRecord(s.X_transmitter_receiver_measured)});
  }
  Record("composed", MeasurementKind::kTrackerLink, kTracker, composed);
  outcome = Run(Job(ResultKind::kTracker, {"raw-link", "composed"}));
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_NE(outcome.message.find("raw (joint readings) and"), std::string::npos) << outcome.message;
}

}  // namespace
}  // namespace colocate::server::testing
