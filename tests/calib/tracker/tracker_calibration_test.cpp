// End-to-end accuracy of the tracker calibration against simulated truth: registration error,
// and per region the error of corrected poses against uncorrected ones on held-out samples.
#include "calib/tracker/tracker_calibration.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "calib/geometry/rotation.hpp"
#include "clients/sim/tracker/tracker_sim.hpp"

namespace colocate::calib {
namespace {

using sim::TrackerRegion;

double TranslationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}
double RotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return RadToDeg(RotationAngleBetween(a.linear(), b.linear()));
}

class TrackerCalibrationTest : public ::testing::TestWithParam<std::uint32_t> {};

TEST_P(TrackerCalibrationTest, CorrectsHeldOutPosesWellBelowTheUncorrectedError) {
  sim::TrackerSimOptions fit_options;
  fit_options.seed = GetParam();
  const sim::TrackerSimulation fit_data = sim::SimulateTracker(fit_options);
  const TrackerCalibration cal = CalibrateTracker(sim::ReportedSamples(fit_data.samples));

  // Registration against the truth.
  const double pt_mm = TranslationError(cal.registration.X_phantom_transmitter,
                                        fit_data.truth.X_phantom_transmitter);
  const double pt_deg = RotationErrorDeg(cal.registration.X_phantom_transmitter,
                                         fit_data.truth.X_phantom_transmitter);
  const double sr_mm =
      TranslationError(cal.registration.X_stylus_receiver, fit_data.truth.X_stylus_receiver);
  const double sr_deg =
      RotationErrorDeg(cal.registration.X_stylus_receiver, fit_data.truth.X_stylus_receiver);
  std::printf("seed %u: %zu near-source samples within %.0f mm\n", GetParam(),
              cal.registration.near_indices.size(), cal.registration.near_radius_mm);
  std::printf(
      "  registration error: X_phantom_transmitter %.3f mm %.4f deg, "
      "X_stylus_receiver %.3f mm %.4f deg\n",
      pt_mm, pt_deg, sr_mm, sr_deg);
  EXPECT_LT(pt_mm, 0.5);
  EXPECT_LT(pt_deg, 0.05);
  EXPECT_LT(sr_mm, 0.5);
  EXPECT_LT(sr_deg, 0.05);

  // Held-out samples of the same workbench: noisy (what a user sees) and noise-free (the error
  // of the table itself).
  for (const bool noisy : {true, false}) {
    sim::TrackerSimOptions heldout_options;
    heldout_options.seed = GetParam();
    heldout_options.sample_seed = 1000 + GetParam();
    heldout_options.near_samples = 300;
    heldout_options.interaction_samples = 1000;
    heldout_options.head_samples = 1000;
    if (!noisy) {
      heldout_options.position_noise_mm = 0.0;
      heldout_options.orientation_noise_rad = 0.0;
      heldout_options.stylus_position_error_mm = 0.0;
      heldout_options.stylus_orientation_error_rad = 0.0;
    }
    const auto errors = sim::EvaluateAgainstTruth(cal, sim::SimulateTracker(heldout_options));
    std::printf("  held-out, %s readings, PHANToM frame (rms / max):\n",
                noisy ? "noisy" : "noise-free");
    for (const auto& [region, e] : errors) {
      std::printf(
          "    %-12s n=%4zu out=%3zu  raw %6.2f / %6.2f mm %5.2f / %5.2f deg   "
          "corrected %5.2f / %5.2f mm %5.3f / %5.3f deg\n",
          sim::TrackerRegionName(region), e.corrected.count, e.outside, e.raw.position_rms_mm,
          e.raw.position_max_mm, RadToDeg(e.raw.orientation_rms_rad),
          RadToDeg(e.raw.orientation_max_rad), e.corrected.position_rms_mm,
          e.corrected.position_max_mm, RadToDeg(e.corrected.orientation_rms_rad),
          RadToDeg(e.corrected.orientation_max_rad));
      SCOPED_TRACE(sim::TrackerRegionName(region));
      if (region == TrackerRegion::kNearSource) {
        // Sparse on purpose (these samples serve the registration) and nearly undistorted: the
        // table may leave readings there alone, but must not make them worse than the tracker's
        // own noise can tell (0.1 mm on readings with it). Without noise the margin is a quarter
        // of a millimetre: there the correction's few tenths depend on which samples fall within
        // the near radius, which a compiler's last-bit rounding changes (clang -O1 with ASan
        // took 430 near samples where gcc -O3 took 417: 0.32 mm against raw 0.19 mm, where gcc's
        // gave 0.24 against 0.23; valgrind finds no uninitialised read).
        EXPECT_LT(e.corrected.position_rms_mm, e.raw.position_rms_mm + (noisy ? 0.1 : 0.25));
        continue;
      }
      // Almost every held-out reading inside the sampled regions is corrected.
      EXPECT_GE(e.corrected.count, 0.9 * (e.corrected.count + e.outside));
      // The aim: 2 mm or better inside the sampled regions, far below the uncorrected error.
      // Noisy readings keep their own 0.8 mm / 0.15 deg noise, which no table can remove.
      EXPECT_LT(e.corrected.position_rms_mm, noisy ? 1.2 : 0.5);
      EXPECT_LT(e.corrected.position_max_mm, noisy ? 3.0 : 2.0);
      EXPECT_LT(RadToDeg(e.corrected.orientation_rms_rad), noisy ? 0.2 : 0.08);
      EXPECT_LT(e.corrected.position_rms_mm, (noisy ? 0.2 : 0.1) * e.raw.position_rms_mm);
      EXPECT_LT(e.corrected.orientation_rms_rad, (noisy ? 0.3 : 0.1) * e.raw.orientation_rms_rad);
    }
    ASSERT_EQ(errors.size(), 3u);
    // Head level is where the distortion is worst (tens of mm uncorrected).
    EXPECT_GT(errors.at(TrackerRegion::kHead).raw.position_max_mm, 40.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, TrackerCalibrationTest, ::testing::Values(1u, 2u, 3u));

TEST(TrackerCalibrationPolicyTest, ReadingsOutsideTheTablePassThroughFlagged) {
  sim::TrackerSimOptions options;
  options.seed = 5;
  options.near_samples = 200;
  options.interaction_samples = 800;
  options.head_samples = 0;
  const sim::TrackerSimulation data = sim::SimulateTracker(options);
  const TrackerCalibration cal = CalibrateTracker(sim::ReportedSamples(data.samples));
  const CorrectionTableView view = cal.table->View();
  // At head level there were no samples: the table must not pretend to correct there.
  Eigen::Isometry3d X_raw = Eigen::Isometry3d::Identity();
  X_raw.translation() = Eigen::Vector3d(0.0, 50.0, 800.0);
  X_raw.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const PhantomFramePose c =
      CorrectToPhantomFrame(view, cal.registration.X_phantom_transmitter, X_raw);
  EXPECT_FALSE(c.in_table);
  EXPECT_TRUE(c.X_phantom_receiver.isApprox(cal.registration.X_phantom_transmitter * X_raw, 1e-12));
  // And inside the interaction region it does correct.
  X_raw.translation() = Eigen::Vector3d(0.0, 300.0, 300.0);
  EXPECT_TRUE(CorrectToPhantomFrame(view, cal.registration.X_phantom_transmitter, X_raw).in_table);
}

}  // namespace
}  // namespace colocate::calib
