// The projector stage (paper 4.1) as the server solves and publishes it: grid intersections
// recorded through storage, the fit accepted by its residuals against the declared reading
// noise, held-out points appearing where they are meant, a model too simple for the raster's
// bends and a grid in inches kept as candidates, bad jobs refused naming the field, and the
// published correction the one the fit found.
#include <gtest/gtest.h>

#include <random>

#include "calib/geometry/error_metrics.hpp"
#include "clients/sim/registration/screen_simulator.hpp"
#include "idl/estimates/registration_estimates.hpp"
#include "server/publish/state_messages.hpp"
#include "tests/server/solve/solve_test_support.hpp"

namespace colocate::server::testing {
namespace {

using storage::MeasurementKind;
using storage::ResultKind;

constexpr const char* kProjector = "projector-1";

class SolveProjectorTest : public SolveTest {
 protected:
  void SetUp() override {
    SolveTest::SetUp();
    store_->AddDevice(kWorkbench, storage::DeviceKind::kProjector, kProjector);
    sim::ProjectorGridOptions options;
    options.seed = 5;
    simulation_ = sim::SimulateProjectorGrid(options);
  }

  // The grid as `colocate record --kind projector-grid` sends it, its coordinates scaled.
  void RecordGrid(const std::string& name, double scale = 1.0) {
    std::vector<storage::Measurement> m;
    for (const auto& g : simulation_.grid) {
      m.push_back(
          storage::ProjectorGridPoint{{scale * g.measured_mm.x(), scale * g.measured_mm.y()},
                                      {scale * g.ideal_mm.x(), scale * g.ideal_mm.y()}});
    }
    Record(name, MeasurementKind::kProjectorGrid, kProjector, m);
  }

  sim::ProjectorGridSimulation simulation_;
};

TEST_F(SolveProjectorTest, TheFitIsAcceptedByItsNoiseAndHeldOutPointsAppearWhereMeant) {
  RecordGrid("grid");
  const SolveOutcome outcome = Run(Job(ResultKind::kProjector, {"grid"}));
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  ASSERT_EQ(outcome.results.size(), 1u);
  const storage::ResultRecord& result = outcome.results[0];
  EXPECT_EQ(result.status, storage::ResultStatus::kActive);
  EXPECT_EQ(result.slot.device, kProjector);
  EXPECT_TRUE(result.inputs.empty()) << "the projector stage has no upstream";
  // Residuals against the declared 0.3 mm per axis: chi2/dof near 1 (what the simulated
  // reading noise is).
  const double chi2 = Metric(outcome, "chi2_per_dof");
  std::cout << "projector fit chi2/dof " << chi2 << ", leave-one-out "
            << Metric(outcome, "leave_one_out_rms_mm") << " mm, uncorrected "
            << Metric(outcome, "rms_uncorrected_mm") << " mm\n";
  EXPECT_GT(chi2, 0.5);
  EXPECT_LT(chi2, Metric(outcome, "chi2_critical_per_dof"));
  EXPECT_EQ(result.rms_mm, Metric(outcome, "leave_one_out_rms_mm"));

  // Held out, against the true projector: points drawn through the stored correction appear
  // closer to where they are meant than one reading of the grid is (0.3 mm per axis, 0.42 mm
  // in 2D), where drawn as meant they are off by the keystone and the bend.
  const calib::ProjectorCorrection correction =
      estimates::ProjectorCorrectionFromJson(result.estimate, "estimate");
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> x(-600.0, 600.0), y(-450.0, 450.0);
  calib::ErrorAccumulator before, after;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector2d meant(x(rng), y(rng));
    before.Add((simulation_.distortion.Apply(meant) - meant).norm());
    after.Add((simulation_.distortion.Apply(correction.Apply(meant)) - meant).norm());
  }
  std::cout << "held-out points: " << before.Rms() << " mm as drawn, " << after.Rms()
            << " mm through the correction (max " << after.Metrics().max_mm << " mm)\n";
  EXPECT_GT(before.Rms(), 3.0);
  EXPECT_LT(after.Rms(), 0.3 * std::sqrt(2.0));
}

TEST_F(SolveProjectorTest, AModelTooSimpleOrAGridInInchesStaysACandidateSayingWhy) {
  RecordGrid("grid");
  SolveJob job = Job(ResultKind::kProjector, {"grid"});
  job.options_json = R"({"degree": 0})";  // keystone only: the raster's bend is left over
  SolveOutcome outcome = Run(job);
  EXPECT_EQ(outcome.status, SolveStatus::kValidationFailed);
  ASSERT_EQ(outcome.results.size(), 1u);
  EXPECT_EQ(outcome.results[0].status, storage::ResultStatus::kCandidate);
  EXPECT_NE(outcome.results[0].status_reason.find("larger than the noise model allows"),
            std::string::npos)
      << outcome.results[0].status_reason;

  RecordGrid("grid-in-inches", 1.0 / 25.4);
  outcome = Run(Job(ResultKind::kProjector, {"grid-in-inches"}));
  EXPECT_EQ(outcome.status, SolveStatus::kValidationFailed);
  ASSERT_EQ(outcome.results.size(), 1u);
  EXPECT_NE(outcome.results[0].status_reason.find("far below 1"), std::string::npos)
      << outcome.results[0].status_reason;
}

TEST_F(SolveProjectorTest, BadJobsAreRefusedNamingTheField) {
  RecordGrid("grid");
  SolveJob job = Job(ResultKind::kProjector, {"grid"});
  job.options_json = R"({"degree": 6})";
  EXPECT_EQ(Run(job).message, "options_json.degree: at most 5, got 6");
  job.options_json = R"({"noise": {"marker_mm": 0}})";
  EXPECT_NE(Run(job).message.find("options_json.noise: marker_mm must be > 0"), std::string::npos);
  job.options_json = R"({"smoothing": 1})";
  EXPECT_EQ(Run(job).status, SolveStatus::kInvalidArgument);
  job.options_json.clear();
  job.user = "alice";
  EXPECT_EQ(Run(job).message,
            "user: projector results belong to the workbench's device, not to a user");
  job.user.reset();

  // Fewer intersections than a degree-3 correction has parameters to test.
  std::vector<storage::Measurement> few;
  for (int i = 0; i < 12; ++i) {
    const auto& g = simulation_.grid[static_cast<std::size_t>(i * 10)];
    few.push_back(storage::ProjectorGridPoint{{g.measured_mm.x(), g.measured_mm.y()},
                                              {g.ideal_mm.x(), g.ideal_mm.y()}});
  }
  Record("few", MeasurementKind::kProjectorGrid, kProjector, few);
  const SolveOutcome outcome = Run(Job(ResultKind::kProjector, {"few"}));
  EXPECT_EQ(outcome.status, SolveStatus::kDegenerateData);
  EXPECT_NE(outcome.message.find("session 'few'"), std::string::npos) << outcome.message;
}

TEST_F(SolveProjectorTest, TheDeviceStateCarriesTheStoredCorrection) {
  RecordGrid("grid");
  const SolveOutcome outcome = Run(Job(ResultKind::kProjector, {"grid"}));
  ASSERT_EQ(outcome.status, SolveStatus::kOk) << outcome.message;
  const std::int64_t id = StoreAll(outcome).at(0);
  storage::HistoryFilter filter;
  filter.status = storage::ResultStatus::kActive;
  const DeviceState state = ToWireDeviceState(kWorkbench, reader_->History(filter).results, 1, 0);
  ASSERT_TRUE(state.projector().present());
  EXPECT_EQ(state.projector().result_id(), id);
  EXPECT_EQ(state.projector().polynomial_degree(), 3);
  EXPECT_EQ(state.projector().coefficients().size(), 20u);
  EXPECT_DOUBLE_EQ(state.projector().rms_mm(), Metric(outcome, "leave_one_out_rms_mm"));
  const calib::ProjectorCorrection stored =
      estimates::ProjectorCorrectionFromJson(outcome.results[0].estimate, "estimate");
  EXPECT_DOUBLE_EQ(state.projector().homography()[6], stored.homography(2, 0));
  EXPECT_DOUBLE_EQ(state.projector().coefficients()[13], stored.coefficients(1, 3));
  EXPECT_FALSE(state.screen_registration().present());
}

}  // namespace
}  // namespace colocate::server::testing
