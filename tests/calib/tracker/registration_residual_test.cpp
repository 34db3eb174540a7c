// The tracker registration's residual test (issue 12): its near-source residuals against the
// declared tracker noise, chi-square per degree of freedom. Simulated rigid links with known
// noise (the simulator's own noise and distortion, not the code under test) give chi2/dof about
// 1 when the noise is declared as simulated; a slip of the receiver on the stylus, which a fixed
// millimetre gate on the residual RMS lets through, fails it; a noise model declared far too
// high is named.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "calib/tracker/acceptance.hpp"
#include "calib/tracker/registration.hpp"
#include "clients/sim/tracker/tracker_sim.hpp"

namespace colocate::calib {
namespace {

// The declared model the simulations below are drawn with: the simulator's noise is the 3D RMS,
// the model's the per-axis standard deviation (sqrt(3) times less).
NoiseModel Declared() { return NoiseModel{}; }

sim::TrackerSimOptions NearSourceLink(std::uint32_t seed, const NoiseModel& noise) {
  sim::TrackerSimOptions options;
  options.seed = seed;
  options.near_samples = 120;
  options.interaction_samples = 0;
  options.head_samples = 0;
  options.position_noise_mm = noise.tracker_position_mm * std::sqrt(3.0);
  options.orientation_noise_rad = noise.tracker_orientation_rad * std::sqrt(3.0);
  options.stylus_position_error_mm = 0.0;
  options.stylus_orientation_error_rad = 0.0;
  return options;
}

RegistrationOptions WeightedBy(const NoiseModel& noise) {
  RegistrationOptions options;
  options.position_sigma_mm = noise.tracker_position_mm;
  options.orientation_sigma_rad = noise.tracker_orientation_rad;
  return options;
}

TEST(RegistrationResidualTest, TheDeclaredNoiseGivesAChiSquareOfAboutOnePerDof) {
  const NoiseModel noise = Declared();
  double sum = 0.0;
  int consistent = 0;
  int far_below = 0;
  const int seeds = 50;
  double lowest = 1e9, highest = 0.0;
  for (int seed = 1; seed <= seeds; ++seed) {
    const sim::TrackerSimulation data =
        sim::SimulateTracker(NearSourceLink(static_cast<std::uint32_t>(seed), noise));
    const Registration registration =
        RegisterTracker(sim::ReportedSamples(data.samples), WeightedBy(noise));
    const ResidualTest test = TestRegistrationResiduals(registration, noise);
    EXPECT_EQ(test.dof, 6 * 120 - 12);
    sum += test.chi2_per_dof;
    lowest = std::min(lowest, test.chi2_per_dof);
    highest = std::max(highest, test.chi2_per_dof);
    consistent += test.consistent ? 1 : 0;
    far_below += test.far_below ? 1 : 0;
  }
  const double mean = sum / seeds;
  std::printf("registration chi2/dof over %d seeds: mean %.3f, range %.3f..%.3f, %d consistent\n",
              seeds, mean, lowest, highest, consistent);
  // The near-source distortion (0.1-0.5 mm at 100-280 mm) is not declared here: it adds a few
  // per cent above 1.
  EXPECT_GT(mean, 0.9);
  EXPECT_LT(mean, 1.2);
  EXPECT_GE(consistent, seeds - 2);  // 0.001 significance: a good registration is held back
                                     // one time in a thousand
  EXPECT_EQ(far_below, 0);
}

// The simulator's defaults (0.8 mm and 0.15 degree as 3D figures, the calibrated PHANToM's own
// error on the stylus pose) against the model's defaults: consistent, and not so far below as
// to look like inches.
TEST(RegistrationResidualTest, TheDefaultsAreConsistentWithEachOther) {
  for (const std::uint32_t seed : {1u, 2u, 3u}) {
    sim::TrackerSimOptions options;
    options.seed = seed;
    options.interaction_samples = 0;
    options.head_samples = 0;
    const sim::TrackerSimulation data = sim::SimulateTracker(options);
    const Registration registration =
        RegisterTracker(sim::ReportedSamples(data.samples), WeightedBy(NoiseModel{}));
    const ResidualTest test = TestRegistrationResiduals(registration, NoiseModel{});
    std::printf("seed %u, simulator's defaults: %s\n", seed, test.ToString().c_str());
    EXPECT_TRUE(test.consistent) << test.ToString();
    EXPECT_FALSE(test.far_below) << test.ToString();
  }
}

// The receiver slips 2.5 mm on its mount halfway through the near-source samples: the
// registration averages the two mounts, and its residuals (RMS about 1.6 mm, under a fixed 2 mm
// gate) are several times the Fastrak's noise. The residual test names it; the same data without
// the slip passes.
TEST(RegistrationResidualTest, ASlipOfTheReceiverOnTheStylusFailsTheTest) {
  const NoiseModel noise = Declared();
  const sim::TrackerSimulation data = sim::SimulateTracker(NearSourceLink(7, noise));
  std::vector<LinkSample> samples = sim::ReportedSamples(data.samples);
  const Registration clean = RegisterTracker(samples, WeightedBy(noise));
  EXPECT_TRUE(TestRegistrationResiduals(clean, noise).consistent);

  Eigen::Isometry3d slip = Eigen::Isometry3d::Identity();
  slip.translation() = Eigen::Vector3d(2.5, 0.0, 0.0);  // in the receiver's frame
  for (std::size_t i = samples.size() / 2; i < samples.size(); ++i) {
    samples[i].X_transmitter_receiver_measured = samples[i].X_transmitter_receiver_measured * slip;
  }
  const Registration slipped = RegisterTracker(samples, WeightedBy(noise));
  const ResidualTest test = TestRegistrationResiduals(slipped, noise);
  std::printf("slipped 2.5 mm: position rms %.2f mm, %s\n", slipped.residuals.position_rms_mm,
              test.ToString().c_str());
  EXPECT_LT(slipped.residuals.position_rms_mm, 2.0);  // a fixed 2 mm gate would pass it
  EXPECT_FALSE(test.consistent) << test.ToString();

  TrackerCalibration calibration;
  calibration.registration = slipped;
  calibration.heldout_after.count = 100;
  calibration.heldout_after.position_rms_mm = 1.0;
  const AcceptanceVerdict verdict = AcceptTrackerCalibration(calibration, 3, noise);
  EXPECT_FALSE(verdict.accepted());
  EXPECT_EQ(verdict.Reasons().rfind("registration_chi2_per_dof ", 0), 0u) << verdict.Reasons();
  EXPECT_NE(verdict.Reasons().find("larger than the noise model allows"), std::string::npos)
      << verdict.Reasons();
}

// A noise model declared ten times too high leaves residuals a hundredth of it: named, as a
// unit mistake or a model set too high.
TEST(RegistrationResidualTest, ANoiseModelFarTooHighIsNamed) {
  const NoiseModel noise = Declared();
  const Registration registration =
      RegisterTracker(sim::ReportedSamples(sim::SimulateTracker(NearSourceLink(3, noise)).samples),
                      WeightedBy(noise));
  NoiseModel high = noise;
  high.tracker_position_mm *= 10.0;
  high.tracker_orientation_rad *= 10.0;
  const ResidualTest test = TestRegistrationResiduals(registration, high);
  EXPECT_TRUE(test.far_below) << test.ToString();
  TrackerCalibration calibration;
  calibration.registration = registration;
  calibration.heldout_after.count = 100;
  calibration.heldout_after.position_rms_mm = 1.0;
  EXPECT_EQ(AcceptTrackerCalibration(calibration, 3, high)
                .Reasons()
                .rfind("registration_chi2_per_dof 0.0", 0),
            0u)
      << AcceptTrackerCalibration(calibration, 3, high).Reasons();
}

// The declared near-source distortion adds to each residual's variance.
TEST(RegistrationResidualTest, TheDeclaredNearSourceDistortionWidensTheTest) {
  Registration registration;
  for (int i = 0; i < 40; ++i) {
    Registration::SampleResidual residual;
    residual.position_mm = 2.0;
    residual.angle_rad = DegToRad(0.2);
    residual.p_transmitter_receiver_mm = Eigen::Vector3d(1000.0 * i, 0.0, 0.0);  // uncorrelated
    registration.sample_residuals.push_back(residual);
  }
  NoiseModel noise;
  noise.tracker_position_mm = 1.0;
  noise.tracker_orientation_rad = DegToRad(0.1);
  const ResidualTest bare = TestRegistrationResiduals(registration, noise);
  EXPECT_NEAR(bare.chi2, 40 * (4.0 / 1.0 + 4.0), 1e-9);
  registration.near_distortion.position_mm = 1.0;
  registration.near_distortion.rotation_rad = DegToRad(0.1);
  const ResidualTest widened = TestRegistrationResiduals(registration, noise);
  EXPECT_NEAR(widened.chi2, 40 * (4.0 / 2.0 + 2.0), 1e-9);
  EXPECT_EQ(widened.dof, 6 * 40 - 12);

  registration.sample_residuals.resize(2);
  EXPECT_THROW(TestRegistrationResiduals(registration, noise), std::invalid_argument);
}

// Readings at one place share all of the distortion: the test's effective degrees of freedom
// fall from 6 N - 12 to what tr(Z)^2 / tr(Z^2) gives (worked by hand below), so the critical
// value per dof rises.
TEST(RegistrationResidualTest, SharedDistortionLowersTheEffectiveDegreesOfFreedom) {
  const int n = 40;
  Registration registration;
  for (int i = 0; i < n; ++i) {
    Registration::SampleResidual residual;
    residual.position_mm = 1.0;
    residual.angle_rad = DegToRad(0.1);
    residual.p_transmitter_receiver_mm = Eigen::Vector3d(200.0, 0.0, 0.0);  // all at one place
    registration.sample_residuals.push_back(residual);
  }
  NoiseModel noise;
  noise.tracker_position_mm = 1.0;
  noise.tracker_orientation_rad = DegToRad(0.1);
  const ResidualTest white = TestRegistrationResiduals(registration, noise);
  EXPECT_EQ(white.dof, 6 * n - 12);
  registration.near_distortion.position_mm = 1.0;  // as large as the noise, wholly shared
  const ResidualTest shared = TestRegistrationResiduals(registration, noise);
  // Position components: variance 2 each (white 1 + field 1), Z_ii = 1, Z_ij = 1/2 between
  // readings (k = 1); rotation: white only. tr(Z) = 6 n; tr(Z^2) = 3 n (rotation) + 3 n / 4
  // (white^2) + 6 n / 4 (2 white field) + 3 n^2 / 4 (field^2, every pair).
  const double trace_z2 = 3.0 * n + 0.75 * n + 1.5 * n + 0.75 * n * n;
  const double expected = 36.0 * n * n / trace_z2 * (6.0 * n - 12.0) / (6.0 * n);
  EXPECT_EQ(shared.dof, static_cast<int>(std::lround(expected)));  // 39 of 228
  EXPECT_LT(shared.dof, white.dof / 4);
  EXPECT_GT(shared.critical_per_dof, white.critical_per_dof);
  EXPECT_NEAR(shared.chi2_per_dof, (n * (1.0 / 2.0 + 1.0)) / (6.0 * n - 12.0), 1e-12);
}

}  // namespace
}  // namespace colocate::calib
