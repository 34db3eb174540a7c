// The PHANToM calibration's acceptance (issue 12) against simulated devices with known truth:
// right calibrations are accepted, the reported tip uncertainty matches the errors against the
// truth, and each kind of wrong one is kept back with a reason naming its likely cause.
#include "calib/phantom/acceptance.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cstdio>
#include <random>

#include "clients/sim/phantom/phantom_simulator.hpp"

namespace colocate::calib {
namespace {

struct Verdict {
  ValidatedCalibration fit;
  PhantomAcceptance acceptance;
};

Verdict Judge(const PhantomModel& model, const std::vector<GridSample>& samples,
              const PhantomAcceptanceOptions& options = {}) {
  Verdict v;
  v.fit = CalibrateAndValidate(model, samples, {}, ValidationSchemeFromString("every-third"));
  v.acceptance = AcceptPhantomCalibration(model, samples, v.fit, options);
  return v;
}

bool Fails(const PhantomAcceptance& acceptance, const std::string& check) {
  for (const auto& c : acceptance.checks) {
    if (c.name == check) return !c.passed;
  }
  ADD_FAILURE() << "no check named " << check;
  return false;
}

// Over 50 simulated devices (both grids, placement error 0.5 +- 0.5 mm): every calibration is
// accepted, and the tip covariance it reports matches its errors against the true tip at poses
// it never saw: mean NEES / 3 within [0.7, 1.4].
TEST(PhantomAcceptanceTest, RightCalibrationsAreAcceptedAndTheirTipUncertaintyIsBelievable) {
  int accepted = 0;
  double nees = 0.0, tip_std_dev = 0.0;
  int poses = 0;
  constexpr int kSeeds = 50;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    sim::PhantomSimulatorOptions options;
    options.seed = static_cast<std::uint32_t>(seed);
    const sim::PhantomSimulator simulator(options);
    const Verdict v = Judge(simulator.data().model, simulator.data().TableConventionSamples());
    if (v.acceptance.accepted()) {
      ++accepted;
    } else {
      ADD_FAILURE() << "seed " << seed << ": " << v.acceptance.Reasons();
    }
    tip_std_dev += v.acceptance.tip_std_dev_mm / kSeeds;
    // Fresh poses over the bench and up to 250 mm above it; the truth is the simulator's.
    std::mt19937 rng(1000 + seed);
    std::uniform_real_distribution<double> x(0.0, 7 * 127.0), y(0.0, 4 * 127.0), z(0.0, 250.0);
    for (int tries = 0, found = 0; tries < 400 && found < 20; ++tries) {
      const Eigen::Vector3d p_true(x(rng), y(rng), z(rng));
      const auto psi = simulator.Reach(p_true, Eigen::Vector3d::UnitZ(), rng);
      if (!psi) continue;
      const Eigen::Vector3d error = TipPosition(v.fit.fit.table, *psi) - p_true;
      nees += error.dot(TipCovariance(v.fit.fit, *psi).ldlt().solve(error));
      ++poses;
      ++found;
    }
  }
  const double mean_nees_per_axis = nees / poses / 3.0;
  std::printf(
      "PHANToM tip: %d of %d accepted; mean NEES/3 %.3f over %d poses; mean tip sigma "
      "%.3f mm\n",
      accepted, kSeeds, mean_nees_per_axis, poses, tip_std_dev);
  EXPECT_EQ(accepted, kSeeds);
  EXPECT_GE(poses, 40 * kSeeds / 4);
  EXPECT_GT(mean_nees_per_axis, 0.7);
  EXPECT_LT(mean_nees_per_axis, 1.4);
}

// The paper's finding: the bench grid alone leaves the table undetermined (condition number
// "larger than 150"); refused, naming the weakest direction and what to add.
TEST(PhantomAcceptanceTest, TheBenchGridAloneIsKeptBackByItsConditionNumber) {
  sim::PhantomSimulatorOptions options;
  options.second_grid = false;
  const sim::PhantomSimulator simulator(options);
  const Verdict v = Judge(simulator.data().model, simulator.data().TableConventionSamples());
  EXPECT_FALSE(v.acceptance.accepted());
  EXPECT_TRUE(Fails(v.acceptance, "condition_number"));
  const std::string reasons = v.acceptance.Reasons();
  EXPECT_NE(reasons.find("weakest direction: "), std::string::npos) << reasons;
  EXPECT_NE(reasons.find("add samples on a second grid"), std::string::npos) << reasons;
  // Its held-out error alone would have let it through.
  EXPECT_LT(v.fit.validation.calibrated.rms_mm, 2.0);
}

// A probe that slipped 4 mm on one held-out point: the held-out RMS still meets the 2 mm
// requirement, the held-out chi-square does not.
TEST(PhantomAcceptanceTest, ASlippedProbeFailsTheHeldOutChiSquare) {
  const sim::PhantomSimulator simulator(sim::PhantomSimulatorOptions{});
  std::vector<GridSample> samples = simulator.data().TableConventionSamples();
  samples[2].p_grid.x() += 4.0;  // sample 2 is held out (every third from index 2)
  const Verdict v = Judge(simulator.data().model, samples);
  EXPECT_LT(v.fit.validation.calibrated.rms_mm, 2.0);
  EXPECT_TRUE(Fails(v.acceptance, "heldout_chi2_per_dof")) << v.acceptance.residual_test.ToString();
  EXPECT_NE(v.acceptance.Reasons().find("a probe that slipped"), std::string::npos);
}

// A noise model declared far too pessimistic (3 mm per axis for a 0.4 mm apparatus) makes every
// residual look tiny: refused as far below, rather than accepted as "consistent".
TEST(PhantomAcceptanceTest, ANoiseModelSetTooHighIsNamed) {
  const sim::PhantomSimulator simulator(sim::PhantomSimulatorOptions{});
  PhantomAcceptanceOptions options;
  options.grid_placement_mm = 3.0;
  const Verdict v =
      Judge(simulator.data().model, simulator.data().TableConventionSamples(), options);
  EXPECT_TRUE(Fails(v.acceptance, "heldout_chi2_per_dof_min"));
  EXPECT_NE(v.acceptance.Reasons().find("a noise model set too high"), std::string::npos)
      << v.acceptance.Reasons();
}

// A model file whose a2 is 50 mm off (another arm's table): the fit recovers the arm, and the
// 50 mm change is refused as no machining tolerance.
TEST(PhantomAcceptanceTest, ALengthFarFromTheModelIsImplausible) {
  const sim::PhantomSimulator simulator(sim::PhantomSimulatorOptions{});
  PhantomModel model = simulator.data().model;
  model.table[DhhIndex(2, DhhEntry::kA)] += 50.0;
  const Verdict v = Judge(model, simulator.data().TableConventionSamples());
  EXPECT_TRUE(Fails(v.acceptance, "a2_change_mm")) << v.acceptance.Reasons();
  // "a2 moved 49.98 mm from the starting model" (50 within the fit's recovery of the arm).
  const std::string reasons = v.acceptance.Reasons();
  const std::size_t at = reasons.find("a2 moved ");
  ASSERT_NE(at, std::string::npos) << reasons;
  EXPECT_NEAR(std::stod(reasons.substr(at + 9)), 50.0, 0.5) << reasons;
}

// Without a hold-out there is nothing to judge by: never accepted, whatever the fit says.
TEST(PhantomAcceptanceTest, AnUnvalidatedCalibrationIsACandidate) {
  const sim::PhantomSimulator simulator(sim::PhantomSimulatorOptions{});
  const std::vector<GridSample> samples = simulator.data().TableConventionSamples();
  const ValidatedCalibration fit =
      CalibrateAndValidate(simulator.data().model, samples, {}, ValidationScheme{});
  const PhantomAcceptance acceptance =
      AcceptPhantomCalibration(simulator.data().model, samples, fit);
  EXPECT_FALSE(acceptance.heldout);
  EXPECT_TRUE(Fails(acceptance, "validated"));
  EXPECT_FALSE(Fails(acceptance, "fit_chi2_per_dof")) << acceptance.residual_test.ToString();
}

// Without a covariance nothing bounds the tip: a candidate saying so, not an error.
TEST(PhantomAcceptanceTest, AFitWithoutACovarianceIsACandidate) {
  const sim::PhantomSimulator simulator(sim::PhantomSimulatorOptions{});
  const std::vector<GridSample> samples = simulator.data().TableConventionSamples();
  PhantomCalibrationOptions options;
  options.compute_covariance = false;
  const ValidatedCalibration fit = CalibrateAndValidate(simulator.data().model, samples, options,
                                                        ValidationSchemeFromString("every-third"));
  const PhantomAcceptance acceptance =
      AcceptPhantomCalibration(simulator.data().model, samples, fit);
  EXPECT_TRUE(Fails(acceptance, "covariance"));
  EXPECT_NE(acceptance.Reasons().find("the tip's uncertainty is unknown"), std::string::npos);
}

// A robust loss does not hide a slip on a held-out point: no loss saw it.
TEST(PhantomAcceptanceTest, ARobustLossDoesNotHideAHeldOutSlip) {
  const sim::PhantomSimulator simulator(sim::PhantomSimulatorOptions{});
  std::vector<GridSample> samples = simulator.data().TableConventionSamples();
  samples[2].p_grid.x() += 4.0;  // held out
  PhantomCalibrationOptions options;
  options.loss = ParseRobustLoss("huber:1.0");
  const ValidatedCalibration fit = CalibrateAndValidate(simulator.data().model, samples, options,
                                                        ValidationSchemeFromString("every-third"));
  const PhantomAcceptance acceptance =
      AcceptPhantomCalibration(simulator.data().model, samples, fit);
  EXPECT_TRUE(Fails(acceptance, "heldout_chi2_per_dof")) << acceptance.residual_test.ToString();
}

TEST(PhantomAcceptanceTest, InvalidOptionsAreNamed) {
  PhantomAcceptanceOptions options;
  std::string why;
  EXPECT_TRUE(options.IsValid(&why)) << why;
  options.condition_limit = -1.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_EQ(why.rfind("condition_limit: ", 0), 0u) << why;
  options = PhantomAcceptanceOptions{};
  options.grid_placement_mm = std::nan("");
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_EQ(why.rfind("grid_placement_mm: ", 0), 0u) << why;
}

}  // namespace
}  // namespace colocate::calib
