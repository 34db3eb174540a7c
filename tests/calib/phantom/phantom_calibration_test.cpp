// Accuracy of the PHANToM calibration against a simulated device with known truth, and its
// refusals of bad data. Seeds are fixed, so every figure here is repeatable.
#include "calib/phantom/phantom_calibration.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "calib/geometry/rotation.hpp"
#include "calib/phantom/validation.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"

namespace colocate::calib {
namespace {

std::vector<GridSample> OnGrid(const std::vector<GridSample>& samples, int grid) {
  std::vector<GridSample> out;
  for (const auto& s : samples) {
    if (s.grid == grid) out.push_back(s);
  }
  return out;
}

bool HasWarningContaining(const PhantomCalibrationSummary& summary, const std::string& text) {
  for (const auto& w : summary.warnings) {
    if (w.find(text) != std::string::npos) return true;
  }
  return false;
}

// The paper's evaluation (section 6) on several simulated devices: the nominal model is tens of
// millimetres off, joint offsets bring it to a few millimetres, the full model to the level of
// the measurement noise on samples left out of the fit, and against the truth.
class PhantomAccuracyTest : public ::testing::TestWithParam<unsigned> {};

TEST_P(PhantomAccuracyTest, FullCalibrationReachesTheMeasurementNoise) {
  sim::PhantomSimulatorOptions options;
  options.seed = GetParam();
  const sim::PhantomSimulator simulator(options);
  const auto samples = simulator.data().TableConventionSamples();
  const ValidationScheme every_third{ValidationScheme::Kind::kEveryThird, 0};
  ASSERT_GE(samples.size(), 55u);

  PhantomCalibrationOptions offsets_options;
  offsets_options.mode = CalibrationMode::kOffsets;
  const ValidatedCalibration offsets =
      CalibrateAndValidate(simulator.data().model, samples, offsets_options, every_third);
  PhantomCalibrationOptions full_options;
  full_options.mode = CalibrationMode::kFull;
  const ValidatedCalibration full =
      CalibrateAndValidate(simulator.data().model, samples, full_options, every_third);

  EXPECT_TRUE(full.fit.converged) << full.fit.termination;
  EXPECT_EQ(MaskedParameterNames(full.fit.estimated).size(), 27u);
  EXPECT_EQ(MaskedParameterNames(offsets.fit.estimated).size(), 11u);
  // Nominal: tens of millimetres on the held-out third.
  EXPECT_GT(full.validation.nominal.rms_mm, 10.0);
  // Offsets: a large improvement, but far from the noise.
  EXPECT_LT(offsets.validation.calibrated.rms_mm, full.validation.nominal.rms_mm / 4.0);
  EXPECT_GT(offsets.validation.calibrated.rms_mm, 1.5);
  // Full: about 1 mm RMS or better on held-out samples (noise is 0.5 +- 0.5 mm).
  EXPECT_LT(full.validation.calibrated.rms_mm, 1.2);
  EXPECT_LT(full.validation.calibrated.rms_mm, offsets.validation.calibrated.rms_mm / 2.0);

  // Against the truth, noise-free, over the workspace above the bench.
  const ErrorMetrics truth = ComputeErrorMetrics(simulator.TruthDistances(full.fit.table, 200, 7));
  EXPECT_EQ(truth.count, 200);
  EXPECT_LT(truth.rms_mm, 1.0) << truth.ToString();
  const ErrorMetrics nominal_truth =
      ComputeErrorMetrics(simulator.TruthDistances(simulator.data().model.table, 200, 7));
  EXPECT_GT(nominal_truth.rms_mm, 10.0 * truth.rms_mm);
}

INSTANTIATE_TEST_SUITE_P(Seeds, PhantomAccuracyTest, ::testing::Values(1u, 2u, 3u, 4u, 5u));

TEST(PhantomCalibrationTest, PerpendicularGridImprovesTheConditionNumber) {
  sim::PhantomSimulatorOptions options;
  options.seed = 1;
  const sim::PhantomSimulator simulator(options);
  const auto samples = simulator.data().TableConventionSamples();
  const PhantomCalibrationSummary bench_only =
      CalibratePhantom(simulator.data().model, OnGrid(samples, 1));
  const PhantomCalibrationSummary both = CalibratePhantom(simulator.data().model, samples);
  // Measured with seed 1: about 200 against 130 (the paper: above 150 against 70).
  EXPECT_GT(bench_only.observability.condition_number, 150.0);
  EXPECT_LT(both.observability.condition_number, 0.75 * bench_only.observability.condition_number);
  EXPECT_TRUE(HasWarningContaining(bench_only, "second grid"));
  // The second grid's pose is recovered.
  const Eigen::Isometry3d& truth = simulator.data().true_grid_poses.at(2);
  EXPECT_LT((both.grid_poses.at(2).translation() - truth.translation()).norm(), 2.0);
}

TEST(PhantomCalibrationTest, StandardDeviationsCoverTheTruth) {
  sim::PhantomSimulatorOptions options;
  options.seed = 2;
  const sim::PhantomSimulator simulator(options);
  const PhantomCalibrationSummary fit =
      CalibratePhantom(simulator.data().model, simulator.data().TableConventionSamples());
  ASSERT_TRUE(fit.covariance_available);
  // Joint offsets are identifiable one by one: their errors lie within a few sigma.
  for (int joint = 2; joint <= 5; ++joint) {
    const int i = DhhIndex(joint, DhhEntry::kGamma);
    EXPECT_GT(fit.std_dev[i], 0.0);
    EXPECT_LT(std::abs(fit.table[i] - simulator.data().truth[i]), 5.0 * fit.std_dev[i] + 1e-4)
        << DhhParameterName(i);
  }
  for (int i = 0; i < kDhhParameterCount; ++i) {
    if (!fit.estimated[i]) {
      EXPECT_EQ(fit.std_dev[i], 0.0) << DhhParameterName(i);
    }
  }
  EXPECT_GT(fit.residual_sigma_mm, 0.1);
  EXPECT_LT(fit.residual_sigma_mm, 1.0);
}

TEST(PhantomCalibrationTest, AbsoluteThirdEncoderGivesTheSameCalibration) {
  sim::PhantomSimulatorOptions relative_options;
  relative_options.seed = 4;
  sim::PhantomSimulatorOptions absolute_options = relative_options;
  absolute_options.joint3 = Joint3Convention::kAbsolute;
  const sim::PhantomSimulator relative(relative_options), absolute(absolute_options);
  EXPECT_NE(relative.data().samples[0].psi_rad[2], absolute.data().samples[0].psi_rad[2]);
  const auto a = CalibratePhantom(relative.data().model, relative.data().TableConventionSamples());
  const auto b = CalibratePhantom(absolute.data().model, absolute.data().TableConventionSamples());
  EXPECT_NEAR(a.calibrated.rms_mm, b.calibrated.rms_mm, 1e-6);
}

TEST(PhantomCalibrationTest, RobustLossFlagsACorruptedSampleAndResistsIt) {
  sim::PhantomSimulatorOptions options;
  options.seed = 3;
  const sim::PhantomSimulator simulator(options);
  auto samples = simulator.data().TableConventionSamples();
  samples[10].p_grid.x() += 25.0;  // the probe slipped one grid hole... partly
  PhantomCalibrationOptions robust;
  robust.loss = ParseRobustLoss("huber:1.0");
  const PhantomCalibrationSummary fit = CalibratePhantom(simulator.data().model, samples, robust);
  ASSERT_FALSE(fit.outliers.empty());
  EXPECT_EQ(fit.outliers.front(), 10);
  EXPECT_TRUE(fit.residuals[10].outlier);
  const ErrorMetrics truth = ComputeErrorMetrics(simulator.TruthDistances(fit.table, 100, 7));
  EXPECT_LT(truth.rms_mm, 1.5) << truth.ToString();
  const PhantomCalibrationSummary plain = CalibratePhantom(simulator.data().model, samples);
  EXPECT_TRUE(plain.outliers.empty());  // only a robust loss flags outliers
  EXPECT_GT(ComputeErrorMetrics(simulator.TruthDistances(plain.table, 100, 7)).rms_mm,
            truth.rms_mm);
}

TEST(PhantomCalibrationTest, KFoldValidationPredictsEverySampleOnce) {
  sim::PhantomSimulatorOptions options;
  options.seed = 5;
  const sim::PhantomSimulator simulator(options);
  const auto samples = simulator.data().TableConventionSamples();
  const ValidatedCalibration r = CalibrateAndValidate(simulator.data().model, samples, {},
                                                      ValidationSchemeFromString("kfold:5"));
  EXPECT_EQ(r.validation.per_fold.size(), 5u);
  EXPECT_EQ(r.validation.held_out.size(), samples.size());
  EXPECT_EQ(r.training.size(), samples.size());
  EXPECT_LT(r.validation.calibrated.rms_mm, 1.3);
  EXPECT_GT(r.validation.calibrated.rms_mm, r.fit.calibrated.rms_mm);  // held-out is harder
  EXPECT_THROW(ValidationSchemeFromString("kfold:1"), std::invalid_argument);
  EXPECT_THROW(ValidationSchemeFromString("every-second"), std::invalid_argument);
}

TEST(PhantomCalibrationTest, ProbeOnTheStylusAxisIsReportedFixedByNameOrRefused) {
  // A probe with a7 = 0 puts the tip on joint 6's axis: gamma7 has no effect, and joint 6 no
  // longer moves the tip, so row 5 and d7 describe a point relative to axis 5 with two spare
  // entries. Three null directions, each named.
  sim::PhantomSimulatorOptions options;
  options.seed = 1;
  options.probe_offset_mm = 0.0;
  options.probe_error_mm = 0.0;
  const sim::PhantomSimulator simulator(options);
  const auto samples = simulator.data().TableConventionSamples();
  const PhantomCalibrationSummary fixed = CalibratePhantom(simulator.data().model, samples);
  EXPECT_EQ(fixed.fixed_unidentifiable.size(), 3u);
  EXPECT_NE(
      std::find(fixed.fixed_unidentifiable.begin(), fixed.fixed_unidentifiable.end(), "gamma7"),
      fixed.fixed_unidentifiable.end());
  EXPECT_FALSE(fixed.estimated[DhhIndex(7, DhhEntry::kGamma)]);
  EXPECT_TRUE(HasWarningContaining(fixed, "gamma7"));
  // What remains is identifiable and still calibrates the tip, though less well than with an
  // offset probe: the true alpha6 error (about 1 deg) lifts the tip 1-2 mm off axis 6, which the
  // fixed entries can no longer follow.
  const double calibrated =
      ComputeErrorMetrics(simulator.TruthDistances(fixed.table, 100, 7)).rms_mm;
  const double nominal =
      ComputeErrorMetrics(simulator.TruthDistances(simulator.data().model.table, 100, 7)).rms_mm;
  EXPECT_LT(calibrated, 3.0);
  EXPECT_LT(calibrated, nominal / 5.0);

  PhantomCalibrationOptions refuse;
  refuse.on_unidentifiable = UnidentifiablePolicy::kRefuse;
  try {
    CalibratePhantom(simulator.data().model, samples, refuse);
    FAIL() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cannot identify"), std::string::npos) << e.what();
  }
}

TEST(PhantomCalibrationTest, EstimatingRedundantOffsetsIsReported) {
  sim::PhantomSimulatorOptions options;
  options.seed = 2;
  const sim::PhantomSimulator simulator(options);
  PhantomModel model = simulator.data().model;
  model.full_estimate[DhhIndex(6, DhhEntry::kGamma)] = true;  // same axis as gamma7
  const PhantomCalibrationSummary fit =
      CalibratePhantom(model, simulator.data().TableConventionSamples());
  ASSERT_EQ(fit.fixed_unidentifiable.size(), 1u);
  const std::string fixed = fit.fixed_unidentifiable.front();
  EXPECT_TRUE(fixed == "gamma6" || fixed == "gamma7") << fixed;
}

class PhantomBadInputTest : public ::testing::Test {
 protected:
  PhantomBadInputTest() : simulator_(sim::PhantomSimulatorOptions{}) {
    samples_ = simulator_.data().TableConventionSamples();
  }
  std::string ErrorOf(const std::vector<GridSample>& samples) {
    try {
      CalibratePhantom(simulator_.data().model, samples);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  }
  sim::PhantomSimulator simulator_;
  std::vector<GridSample> samples_;
};

// Unit mistakes are refused naming the likely mistake, never fitted (before this check the
// degrees gave "full 212.94 mm" and the metres "full 0.00 mm" with an arm 1000 times too small).
TEST_F(PhantomBadInputTest, JointReadingsInDegreesAreRefusedAsSuch) {
  auto samples = samples_;
  for (auto& s : samples) {
    for (double& psi : s.psi_rad) psi = RadToDeg(psi);
  }
  const std::string error = ErrorOf(samples);
  EXPECT_EQ(error.rfind("joint readings look like degrees: sample ", 0), 0u) << error;
  EXPECT_NE(error.find("give radians (psi*_rad)"), std::string::npos) << error;
}

TEST_F(PhantomBadInputTest, GridPointsInMetresAreRefusedAsSuch) {
  auto samples = samples_;
  for (auto& s : samples) s.p_grid /= 1000.0;
  const std::string error = ErrorOf(samples);
  EXPECT_EQ(error.rfind("grid points look like metres: they span ", 0), 0u) << error;
  // The same data in millimetres is not refused for its units.
  EXPECT_EQ(ErrorOf(samples_).find("look like"), std::string::npos);
}

TEST_F(PhantomBadInputTest, NaNIsRefusedNamingSampleAndField) {
  auto samples = samples_;
  samples[7].psi_rad[4] = std::nan("");
  EXPECT_EQ(ErrorOf(samples), "sample 7: psi5_rad is not finite");
  samples = samples_;
  samples[3].p_grid.y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ErrorOf(samples), "sample 3: qy_mm is not finite");
}

TEST_F(PhantomBadInputTest, AGridWithTooFewPointsIsRefused) {
  auto samples = OnGrid(samples_, 1);
  const auto grid2 = OnGrid(samples_, 2);
  samples.insert(samples.end(), grid2.begin(), grid2.begin() + 3);
  const std::string error = ErrorOf(samples);
  EXPECT_NE(error.find("grid 2 has 3 points, at least 4"), std::string::npos) << error;
}

TEST_F(PhantomBadInputTest, MissingReferenceGridAndBadGridIdsAreRefused) {
  EXPECT_NE(ErrorOf(OnGrid(samples_, 2)).find("no sample on grid 1"), std::string::npos);
  auto samples = samples_;
  samples[0].grid = 0;
  EXPECT_NE(ErrorOf(samples).find("sample 0: grid 0 is invalid"), std::string::npos);
  EXPECT_NE(ErrorOf({}).find("no samples"), std::string::npos);
}

TEST_F(PhantomBadInputTest, EqualProbeOrientationsAreRefused) {
  // The same joint configuration everywhere: the wrist never turns.
  auto samples = OnGrid(samples_, 1);
  for (auto& s : samples) s.psi_rad = samples.front().psi_rad;
  const std::string error = ErrorOf(samples);
  EXPECT_NE(error.find("probe orientations are nearly equal"), std::string::npos) << error;
}

TEST_F(PhantomBadInputTest, TooFewSamplesForTheUnknownsAreRefused) {
  const std::vector<GridSample> few(samples_.begin(), samples_.begin() + 8);
  const std::string error = ErrorOf(few);
  EXPECT_NE(error.find("residuals for"), std::string::npos) << error;
}

}  // namespace
}  // namespace colocate::calib
