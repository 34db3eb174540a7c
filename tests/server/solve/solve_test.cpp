// The server's PHANToM and tracker solves against simulated devices with known truth, and the
// refusals every kind shares (unknown session, wrong kind, scope, malformed options).
#include <gtest/gtest.h>

#include <cmath>

#include "calib/geometry/error_metrics.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "clients/io/phantom/phantom_files.hpp"
#include "clients/io/tracker/tracker_files.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"
#include "clients/sim/registration/pivot_simulator.hpp"
#include "clients/sim/tracker/tracker_sim.hpp"
#include "idl/estimates/phantom_estimates.hpp"
#include "storage/names.hpp"
#include "tests/server/solve/solve_test_support.hpp"

namespace colocate::server::testing {
namespace {

using storage::MeasurementKind;
using storage::ResultKind;
using storage::ResultStatus;

class PhantomSolveTest : public SolveTest {
 protected:
  void SetUp() override {
    SolveTest::SetUp();
    sim::PhantomSimulatorOptions options;
    options.seed = 1;
    simulator_ = std::make_unique<sim::PhantomSimulator>(options);
    Record("grids", MeasurementKind::kPhantomGrid, kPhantom,
           GridMeasurements(simulator_->data().samples));
  }

  SolveJob PhantomJob(const std::string& mode) const {
    SolveJob job = Job(ResultKind::kPhantom, {"grids"});
    job.mode = mode;
    job.model_json = estimates::PhantomModelToJson(simulator_->data().model).dump();
    return job;
  }

  // RMS tip error of the result's table against the simulated truth, over 200 random poses.
  double TruthRms(const storage::ResultRecord& result) const {
    const calib::PhantomModel model =
        estimates::ParsePhantomModel(io::Json::parse(result.estimate.dump()), "estimate");
    return calib::ComputeErrorMetrics(simulator_->TruthDistances(model.table, 200, 7)).rms_mm;
  }

  std::unique_ptr<sim::PhantomSimulator> simulator_;
};

TEST_F(PhantomSolveTest, FullCalibrationMeetsTheTargetAndIsActive) {
  const SolveOutcome outcome = Run(PhantomJob("full"));
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  ASSERT_EQ(outcome.results.size(), 1u);
  const storage::ResultRecord& result = outcome.results[0];
  EXPECT_EQ(result.status, ResultStatus::kActive);
  EXPECT_EQ(result.slot.kind, ResultKind::kPhantom);
  EXPECT_EQ(result.slot.scope, storage::Scope::kDevice);
  EXPECT_EQ(result.slot.workbench, kWorkbench);
  EXPECT_EQ(result.slot.device, kPhantom);
  EXPECT_EQ(result.source_sessions, std::vector<std::string>{"grids"});
  EXPECT_EQ(result.requested_by, "solve-test");
  std::cout << "PHANToM full: held-out rms " << Metric(outcome, "heldout_rms_mm") << " mm (nominal "
            << Metric(outcome, "nominal_heldout_rms_mm") << " mm), truth rms " << TruthRms(result)
            << " mm\n";
  EXPECT_LT(Metric(outcome, "heldout_rms_mm"), 1.5);
  EXPECT_LT(TruthRms(result), 1.5) << "tip error against the simulated truth";
  EXPECT_GT(Metric(outcome, "nominal_heldout_rms_mm"), 3.0 * Metric(outcome, "heldout_rms_mm"));
  // The demo's forms: the MODEL.json table, per-entry standard deviations, fit and validation.
  EXPECT_TRUE(result.estimate.contains("links"));
  EXPECT_TRUE(result.uncertainty.at("std_dev").is_array());
  // The covariance of every estimated entry, for the stages chained on the table.
  const auto covariance = estimates::PhantomCovarianceFromUncertainty(
      estimates::Json::parse(result.uncertainty.dump()), "uncertainty");
  ASSERT_TRUE(covariance.has_value());
  EXPECT_EQ(covariance->indices.size(), 27u);
  EXPECT_GT(covariance->matrix.diagonal().minCoeff(), 0.0);
  EXPECT_EQ(result.metrics.at("mode"), "full");
  EXPECT_EQ(result.metrics.at("validation").at("scheme"), "every-third");
  ASSERT_TRUE(result.rms_mm.has_value());
  EXPECT_DOUBLE_EQ(*result.rms_mm, Metric(outcome, "heldout_rms_mm"));
  EXPECT_EQ(result.sample_count, static_cast<std::int64_t>(simulator_->data().samples.size()));
  // The result stores as it is.
  EXPECT_EQ(StoreAll(outcome).size(), 1u);
}

TEST_F(PhantomSolveTest, OffsetsModeStaysACandidateWithItsReason) {
  const SolveOutcome outcome = Run(PhantomJob("offsets"));
  ASSERT_EQ(outcome.status, SolveStatus::kValidationFailed) << outcome.message;
  ASSERT_EQ(outcome.results.size(), 1u);
  const storage::ResultRecord& result = outcome.results[0];
  EXPECT_EQ(result.status, ResultStatus::kCandidate);
  EXPECT_GT(Metric(outcome, "heldout_rms_mm"), 2.0);
  std::cout << "PHANToM offsets: " << result.status_reason << "\n";
  EXPECT_EQ(result.status_reason.rfind("heldout_rms_mm ", 0), 0u) << result.status_reason;
  EXPECT_NE(result.status_reason.find("> 2.00"), std::string::npos) << result.status_reason;
  EXPECT_NE(outcome.message.find("heldout_rms_mm"), std::string::npos) << outcome.message;
}

TEST_F(PhantomSolveTest, StartsFromTheActiveResultOrAsksForAModel) {
  SolveJob job = PhantomJob("full");
  job.model_json.clear();
  const SolveOutcome none = Run(job);
  EXPECT_EQ(none.status, SolveStatus::kNotFound);
  EXPECT_NE(none.message.find("model"), std::string::npos) << none.message;

  const SolveOutcome first = Run(PhantomJob("full"));
  ASSERT_EQ(first.status, SolveStatus::kOk) << first.message;
  const std::int64_t id = StoreAll(first).at(0);
  const SolveOutcome again = Run(job);
  ASSERT_EQ(again.status, SolveStatus::kOk) << again.message;
  EXPECT_EQ(again.results[0].metrics.at("starting_model"), "result " + std::to_string(id));
  EXPECT_LT(TruthRms(again.results[0]), 1.5);
}

TEST_F(PhantomSolveTest, MalformedModelOrModeNamesTheField) {
  SolveJob job = PhantomJob("full");
  job.model_json = "{\"joint3\": \"relative\"";
  SolveOutcome outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_EQ(outcome.message.rfind("model_json", 0), 0u) << outcome.message;

  job.model_json = "{\"joint3\": \"sideways\", \"links\": []}";
  outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_NE(outcome.message.find("model_json"), std::string::npos) << outcome.message;

  job = PhantomJob("most");
  outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_EQ(outcome.message.rfind("mode: 'most'", 0), 0u) << outcome.message;
}

// Issue 12: a solver that stops without converging gives an error, not a result.
TEST_F(PhantomSolveTest, ASolverThatStopsWithoutConvergingStoresNothing) {
  SolveJob job = PhantomJob("full");
  job.options_json = "{\"max_iterations\": 1}";
  const SolveOutcome outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kDegenerateData) << outcome.message;
  EXPECT_NE(outcome.message.find("the solver stopped without converging after 1 iterations "
                                 "(Maximum number of iterations reached"),
            std::string::npos)
      << outcome.message;
  EXPECT_TRUE(outcome.results.empty());
}

TEST_F(PhantomSolveTest, MalformedOptionsNameTheKey) {
  SolveJob job = PhantomJob("full");
  // NaN cannot reach storage; in options it is not even JSON.
  job.options_json = "{\"condition_warning\": NaN}";
  SolveOutcome outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_EQ(outcome.message.rfind("options_json: not valid JSON", 0), 0u) << outcome.message;

  // A number beyond a double is nlohmann's out_of_range, not its parse_error (found by
  // estimate_parsers_fuzz): it was an internal error, not the caller's invalid options.
  job.options_json = "{\"condition_warning\": 1e999}";
  outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument) << outcome.message;
  EXPECT_EQ(outcome.message.rfind("options_json: not valid JSON", 0), 0u) << outcome.message;
  job.options_json.clear();
  job.model_json = "{\"version\": 1e999}";
  outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument) << outcome.message;
  EXPECT_EQ(outcome.message.rfind("model_json: not valid JSON", 0), 0u) << outcome.message;
  job = PhantomJob("full");

  job.options_json = "{\"validate\": \"every-fourth\"}";
  outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_EQ(outcome.message.rfind("options_json.validate:", 0), 0u) << outcome.message;

  job.options_json = "{\"max_iterations\": \"many\"}";
  outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_EQ(outcome.message, "options_json.max_iterations: expected an integer");

  job.options_json = "{\"speed\": 3}";
  outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_NE(outcome.message.find("unknown key 'speed'"), std::string::npos) << outcome.message;

  job.options_json = "[1, 2]";
  outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_EQ(outcome.message, "options_json: expected a JSON object");
}

TEST_F(PhantomSolveTest, DeviceScopeRefusesAUserOrApplication) {
  SolveJob job = PhantomJob("full");
  job.user = "alice";
  SolveOutcome outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_EQ(outcome.message.rfind("user: phantom results", 0), 0u) << outcome.message;
  job.user.reset();
  job.application = "surgery";
  outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_EQ(outcome.message.rfind("application: phantom results", 0), 0u) << outcome.message;
}

TEST_F(SolveTest, UnknownSessionIsNotFound) {
  const SolveOutcome outcome = Run(Job(ResultKind::kPivot, {"no-such-session"}));
  EXPECT_EQ(outcome.status, SolveStatus::kNotFound);
  EXPECT_EQ(outcome.message, "session 'no-such-session': no such session");
  EXPECT_TRUE(outcome.results.empty());
}

TEST_F(SolveTest, SessionOfAnotherKindIsRefused) {
  sim::PivotSimulationOptions options;
  std::vector<storage::Measurement> measurements;
  for (const auto& X : sim::SimulatePivoting(options).X_tracker_receiver) {
    measurements.push_back(storage::PivotPose{io::ToPoseRecord(X)});
  }
  Record("pivot", MeasurementKind::kPivot, kTracker, measurements);
  const SolveOutcome outcome = Run(Job(ResultKind::kTracker, {"pivot"}));
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_EQ(outcome.message,
            "session 'pivot': holds pivot measurements; a tracker solve needs tracker-link");
  const SolveOutcome twice = Run(Job(ResultKind::kPivot, {"pivot", "pivot"}));
  EXPECT_EQ(twice.status, SolveStatus::kInvalidArgument);
  EXPECT_EQ(twice.message, "session 'pivot': listed twice");
  const SolveOutcome none = Run(Job(ResultKind::kPivot, {}));
  EXPECT_EQ(none.status, SolveStatus::kInvalidArgument);
}

TEST_F(SolveTest, SessionsBelongToTheirWorkbenchUserAndDevice) {
  store_->AddWorkbench("bench-2");
  store_->AddDevice("bench-2", storage::DeviceKind::kTracker, kTracker);
  std::vector<storage::Measurement> measurements;
  for (const auto& X : sim::SimulatePivoting({}).X_tracker_receiver) {
    measurements.push_back(storage::PivotPose{io::ToPoseRecord(X)});
  }
  Record("other-bench", MeasurementKind::kPivot, kTracker, measurements, std::nullopt, std::nullopt,
         "bench-2");
  SolveOutcome outcome = Run(Job(ResultKind::kPivot, {"other-bench"}));
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_EQ(outcome.message,
            "session 'other-bench': belongs to workbench 'bench-2', not 'bench-1'");

  Record("alice-pivot", MeasurementKind::kPivot, kTracker, measurements, std::string("alice"));
  SolveJob job = Job(ResultKind::kPivot, {"alice-pivot"});
  outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_NE(outcome.message.find("recorded for user 'alice'"), std::string::npos)
      << outcome.message;
  job.user = "bob";
  outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_EQ(outcome.message, "session 'alice-pivot': recorded for user 'alice', not 'bob'");
  job.user = "alice";
  outcome = Run(job);
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  EXPECT_EQ(outcome.results[0].slot.scope, storage::Scope::kUser);
  EXPECT_EQ(outcome.results[0].slot.user, "alice");
  EXPECT_TRUE(outcome.results[0].slot.device.empty());

  // A device result comes from one device; another scope may pool devices.
  store_->AddDevice(kWorkbench, storage::DeviceKind::kTracker, "tracker-2");
  Record("pivot-1", MeasurementKind::kPivot, kTracker, measurements);
  Record("pivot-2", MeasurementKind::kPivot, "tracker-2", measurements);
  outcome = Run(Job(ResultKind::kPivot, {"pivot-1", "pivot-2"}));
  EXPECT_EQ(outcome.status, SolveStatus::kInvalidArgument);
  EXPECT_EQ(outcome.message.rfind("session 'pivot-2': recorded with device 'tracker-2'", 0), 0u)
      << outcome.message;
  job = Job(ResultKind::kPivot, {"pivot-1", "pivot-2"});
  job.application = "surgery";
  outcome = Run(job);
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  EXPECT_EQ(outcome.results[0].sample_count, 2 * static_cast<std::int64_t>(measurements.size()));
  EXPECT_EQ(outcome.results[0].source_sessions, (std::vector<std::string>{"pivot-1", "pivot-2"}));

  Record("empty", MeasurementKind::kPivot, kTracker, {});
  outcome = Run(Job(ResultKind::kPivot, {"empty"}));
  EXPECT_EQ(outcome.status, SolveStatus::kDegenerateData);
  EXPECT_EQ(outcome.message, "session 'empty': holds no samples");
}

class TrackerSolveTest : public SolveTest {
 protected:
  void SetUp() override {
    SolveTest::SetUp();
    sim::TrackerSimOptions options;
    options.seed = 1;
    simulation_ = sim::SimulateTracker(options);
    Record("link", MeasurementKind::kTrackerLink, kTracker,
           LinkMeasurements(sim::ReportedSamples(simulation_.samples)));
  }
  sim::TrackerSimulation simulation_;
};

TEST_F(TrackerSolveTest, RegistrationAndTableCorrectHeldOutReadings) {
  const SolveOutcome outcome = Run(Job(ResultKind::kTracker, {"link"}));
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  ASSERT_EQ(outcome.results.size(), 1u);
  const storage::ResultRecord& result = outcome.results[0];
  EXPECT_EQ(result.status, ResultStatus::kActive);
  EXPECT_EQ(result.slot.device, kTracker);
  EXPECT_LT(Metric(outcome, "fit_after_position_rms_mm"), 2.0);
  EXPECT_LT(Metric(outcome, "heldout_position_rms_mm"), 2.0);

  // The stored TRACKER.json form reads back, and corrects fresh readings of the same workbench.
  const estimates::LoadedTrackerCalibration loaded =
      estimates::TrackerCalibrationFromJson(io::Json::parse(result.estimate.dump()), "estimate");
  EXPECT_LT((loaded.X_phantom_transmitter.translation() -
             simulation_.truth.X_phantom_transmitter.translation())
                .norm(),
            1.0);
  EXPECT_LT(
      (loaded.X_stylus_receiver.translation() - simulation_.truth.X_stylus_receiver.translation())
          .norm(),
      1.0);
  sim::TrackerSimOptions heldout_options;
  heldout_options.seed = 1;
  heldout_options.sample_seed = 1001;
  const sim::TrackerSimulation heldout = sim::SimulateTracker(heldout_options);
  double raw_sq = 0.0, corrected_sq = 0.0;
  int count = 0;
  for (const auto& s : heldout.samples) {
    if (s.region != sim::TrackerRegion::kInteraction) continue;
    const auto corrected =
        calib::CorrectToPhantomFrame(loaded.table.View(), loaded.X_phantom_transmitter,
                                     s.sample.X_transmitter_receiver_measured);
    if (!corrected.in_table) continue;
    const Eigen::Vector3d truth =
        (simulation_.truth.X_phantom_transmitter * s.X_transmitter_receiver_true).translation();
    raw_sq +=
        ((loaded.X_phantom_transmitter * s.sample.X_transmitter_receiver_measured).translation() -
         truth)
            .squaredNorm();
    corrected_sq += (corrected.X_phantom_receiver.translation() - truth).squaredNorm();
    ++count;
  }
  ASSERT_GT(count, 1000);
  const double raw_rms = std::sqrt(raw_sq / count), corrected_rms = std::sqrt(corrected_sq / count);
  std::cout << "tracker held-out interaction readings: raw " << raw_rms << " mm -> corrected "
            << corrected_rms << " mm (n = " << count << ")\n";
  EXPECT_LT(corrected_rms, 2.0);
  EXPECT_LT(corrected_rms, 0.5 * raw_rms);
}

// Issue 12: the registration's covariance includes the distortion left at the near-source
// samples; the server stores the declared figure with the result, from the table unless the
// job's options give it.
TEST_F(TrackerSolveTest, TheDeclaredNearSourceDistortionIsStoredWithTheResult) {
  SolveJob job = Job(ResultKind::kTracker, {"link"});
  const SolveOutcome from_table = Run(job);
  ASSERT_FALSE(from_table.results.empty()) << from_table.message;
  const auto& table_near = from_table.results[0].estimate.at("registration").at("near_distortion");
  EXPECT_GT(table_near.at("position_mm").get<double>(), 0.1);
  EXPECT_LT(table_near.at("position_mm").get<double>(), 0.4);
  EXPECT_EQ(table_near.at("rotation_deg").get<double>(), 0.0);
  EXPECT_EQ(table_near.at("correlation_length_mm").get<double>(), 150.0);
  EXPECT_EQ(table_near.at("source").get<std::string>().rfind("table: per-axis RMS", 0), 0u)
      << table_near.dump();
  auto sd_tx = [](const SolveOutcome& o) {
    return o.results[0]
        .estimate.at("registration")
        .at("X_phantom_transmitter")
        .at("std_dev")
        .at("translation_mm")[0]
        .get<double>();
  };

  job.options_json = R"({"near_distortion_mm": 0.6, "near_distortion_deg": 0.02})";
  const SolveOutcome given = Run(job);
  ASSERT_FALSE(given.results.empty()) << given.message;
  const auto& given_near = given.results[0].estimate.at("registration").at("near_distortion");
  EXPECT_EQ(given_near.at("position_mm").get<double>(), 0.6);
  EXPECT_NEAR(given_near.at("rotation_deg").get<double>(), 0.02, 1e-12);
  EXPECT_EQ(given_near.at("source").get<std::string>(), "given");
  EXPECT_GT(sd_tx(given), sd_tx(from_table));

  job.options_json = R"({"near_distortion_mm": 0})";
  const SolveOutcome none = Run(job);
  ASSERT_FALSE(none.results.empty()) << none.message;
  EXPECT_EQ(none.results[0]
                .estimate.at("registration")
                .at("near_distortion")
                .at("source")
                .get<std::string>(),
            "none declared");
  EXPECT_LT(sd_tx(none), sd_tx(from_table));

  job.options_json = R"({"near_distortion_mm": -1})";
  EXPECT_EQ(Run(job).message, "options_json.near_distortion_mm: expected a number >= 0");
  job.options_json = R"({"near_distortion_length_mm": 0})";
  EXPECT_EQ(Run(job).message.rfind("options_json.near_distortion_length_mm: ", 0), 0u)
      << Run(job).message;
}

// Issue 12: a table that only reproduces its own samples (no smoothing, cells smaller than the
// samples' spacing) fits them to hundredths of a millimetre; its held-out samples show what it
// is, and the gate is on them.
TEST_F(TrackerSolveTest, AnOverfittedTableIsHeldBackByItsHeldOutSamples) {
  SolveJob job = Job(ResultKind::kTracker, {"link"});
  job.options_json = R"({"smoothing": 0, "spacing_mm": 25})";
  const SolveOutcome overfit = Run(job);
  ASSERT_FALSE(overfit.results.empty()) << overfit.message;
  std::cout << "overfitted table: in-sample " << Metric(overfit, "fit_after_position_rms_mm")
            << " mm, held out " << Metric(overfit, "heldout_position_rms_mm") << " mm\n";
  EXPECT_LT(Metric(overfit, "fit_after_position_rms_mm"), 2.0);  // what used to activate it
  EXPECT_EQ(overfit.results[0].status, ResultStatus::kCandidate);
  EXPECT_EQ(overfit.results[0].status_reason.rfind("heldout_position_rms_mm ", 0), 0u)
      << overfit.results[0].status_reason;
  // The same table without a held-out check: its in-sample figure says nothing, it stays a
  // candidate (it used to be activated by that figure alone).
  job.options_json = R"({"smoothing": 0, "spacing_mm": 25, "holdout_every": 0})";
  const SolveOutcome unchecked = Run(job);
  ASSERT_FALSE(unchecked.results.empty()) << unchecked.message;
  EXPECT_EQ(unchecked.results[0].status, ResultStatus::kCandidate);
  EXPECT_EQ(unchecked.results[0].status_reason.rfind(
                "heldout_position_rms_mm: no held-out check (holdout_every 0; in sample ", 0),
            0u)
      << unchecked.results[0].status_reason;
  job.options_json = R"({"holdout_every": 1})";
  EXPECT_EQ(Run(job).message, "options_json.holdout_every: expected 0 (no held-out check) or >= 2");
}

// Issue 12: a Fastrak whose orientations are 8 degrees off (53 times its declared 0.15 degree
// noise) was activated, its positions corrected well: the gate checked positions only.
TEST_F(SolveTest, ATrackerWithOrientationsFarOffIsHeldBack) {
  sim::TrackerSimOptions options;
  options.seed = 1;
  options.orientation_noise_rad = calib::DegToRad(8.0);
  const sim::TrackerSimulation simulation = sim::SimulateTracker(options);
  std::vector<storage::Measurement> measurements;
  for (const auto& s : sim::ReportedSamples(simulation.samples)) {
    measurements.push_back(storage::TrackerLinkSample{
        io::ToPoseRecord(s.X_phantom_stylus), io::ToPoseRecord(s.X_transmitter_receiver_measured)});
  }
  Record("link-8deg", MeasurementKind::kTrackerLink, kTracker, measurements);
  const SolveOutcome outcome = Run(Job(ResultKind::kTracker, {"link-8deg"}));
  ASSERT_FALSE(outcome.results.empty()) << outcome.message;
  std::cout << "8 degree orientations: held out " << Metric(outcome, "heldout_position_rms_mm")
            << " mm, " << calib::RadToDeg(Metric(outcome, "heldout_orientation_rms_rad"))
            << " deg; " << outcome.results[0].status_reason << "\n";
  EXPECT_EQ(outcome.results[0].status, ResultStatus::kCandidate);
  EXPECT_NE(outcome.results[0].status_reason.find("heldout_orientation_rms_deg "),
            std::string::npos)
      << outcome.results[0].status_reason;
}

// Issue 12: spacing_mm 5 needed 4.3 million nodes, 47 s and 8.6 GB before the store refused the
// result; the table is now refused before it is fitted, naming the spacing, within what the
// store holds.
TEST_F(TrackerSolveTest, ATableTooLargeToStoreIsRefusedBeforeItIsFitted) {
  SolveJob job = Job(ResultKind::kTracker, {"link"});
  job.options_json = R"({"spacing_mm": 5})";
  const SolveOutcome outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kDegenerateData);
  EXPECT_NE(outcome.message.find("a grid of spacing 5.000000 mm over the region boxes needs"),
            std::string::npos)
      << outcome.message;
  EXPECT_NE(outcome.message.find("choose a larger spacing"), std::string::npos) << outcome.message;
  // The bound holds: the default table's stored form takes fewer bytes a node than it assumes.
  const SolveOutcome fine = Run(Job(ResultKind::kTracker, {"link"}));
  ASSERT_FALSE(fine.results.empty()) << fine.message;
  const std::size_t nodes = fine.results[0].estimate.at("table").at("nodes").size();
  ASSERT_GT(nodes, 0u);
  EXPECT_LT(fine.results[0].estimate.dump().size() / nodes, storage::kStoredBytesPerCorrectionNode);
}

TEST_F(TrackerSolveTest, TightThresholdKeepsACandidateAndBadOptionsAreRefused) {
  ActivationThresholds strict;
  strict.tracker_fit_rms_mm = 0.1;
  const SolveOutcome outcome = Run(Job(ResultKind::kTracker, {"link"}), strict);
  ASSERT_EQ(outcome.status, SolveStatus::kValidationFailed) << outcome.message;
  EXPECT_EQ(outcome.results[0].status, ResultStatus::kCandidate);
  EXPECT_EQ(outcome.results[0].status_reason.rfind("heldout_position_rms_mm ", 0), 0u)
      << outcome.results[0].status_reason;
  EXPECT_NE(outcome.results[0].status_reason.find("> 0.10"), std::string::npos);

  SolveJob job = Job(ResultKind::kTracker, {"link"});
  job.options_json = R"({"regions": [[0, 0, 0, -1, 1, 1]]})";
  const SolveOutcome bad = Run(job);
  EXPECT_EQ(bad.status, SolveStatus::kInvalidArgument);
  EXPECT_EQ(bad.message.rfind("options_json.regions[0]:", 0), 0u) << bad.message;
  job.options_json = R"({"near_mm": -3})";
  EXPECT_EQ(Run(job).message, "options_json.near_mm: expected a positive number, got -3.00");
  // A whole solve past its budget (issue 12) is a failed solve that stores nothing.
  job.options_json = R"({"max_solve_seconds": 1e-9})";
  const SolveOutcome late = Run(job);
  EXPECT_EQ(late.status, SolveStatus::kDegenerateData);
  EXPECT_TRUE(late.results.empty());
  EXPECT_EQ(late.message.rfind("session 'link': the solve's deadline of 1e-09 s passed", 0), 0u)
      << late.message;
  job.options_json = R"({"near_mm": 50})";
  const SolveOutcome degenerate = Run(job);
  EXPECT_EQ(degenerate.status, SolveStatus::kDegenerateData) << degenerate.message;
  EXPECT_EQ(degenerate.message.rfind("session 'link': ", 0), 0u) << degenerate.message;
}

}  // namespace
}  // namespace colocate::server::testing
