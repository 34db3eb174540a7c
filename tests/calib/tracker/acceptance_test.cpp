// The tracker stage's acceptance (issue 12): the held-out corrected position and orientation RMS
// against their limits, never a pass when the held-out check was not made, could not be made or
// measured nothing; the reasons worded exactly as the server stores them.
#include "calib/tracker/acceptance.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace colocate::calib {
namespace {

TrackerCalibration WithHeldOut(double rms_mm, std::size_t count) {
  TrackerCalibration calibration;
  calibration.heldout_after.position_rms_mm = rms_mm;
  calibration.heldout_after.orientation_rms_rad = DegToRad(0.3);
  calibration.heldout_after.count = count;
  calibration.fit_after.position_rms_mm = 0.005;  // the in-sample figure: never the gate
  calibration.fit_after.orientation_rms_rad = DegToRad(0.01);
  calibration.fit_after.count = 3 * count;
  // Registration residuals as large as the declared noise: each sample's chi-square 6.
  const NoiseModel noise;
  for (int i = 0; i < 40; ++i) {
    Registration::SampleResidual residual;
    residual.position_mm = noise.tracker_position_mm * std::sqrt(3.0);
    residual.angle_rad = noise.tracker_orientation_rad * std::sqrt(3.0);
    calibration.registration.sample_residuals.push_back(residual);
  }
  return calibration;
}

TEST(TrackerAcceptanceTest, TheHeldOutFigureDecides) {
  const AcceptanceVerdict good = AcceptTrackerCalibration(WithHeldOut(1.4, 500), 3, NoiseModel{});
  EXPECT_TRUE(good.accepted());
  ASSERT_EQ(good.checks.size(), 4u);
  EXPECT_EQ(good.checks[0].name, "heldout_position_rms_mm");
  EXPECT_EQ(good.checks[0].value, 1.4);
  EXPECT_EQ(good.checks[0].limit, 2.0);
  EXPECT_EQ(good.checks[1].name, "heldout_orientation_rms_deg");
  EXPECT_NEAR(good.checks[1].value, 0.3, 1e-12);
  EXPECT_NEAR(good.checks[1].limit, 1.0, 1e-12);
  EXPECT_EQ(good.checks[2].name, "registration_chi2_per_dof");
  EXPECT_NEAR(good.checks[2].value, 240.0 / 228.0, 1e-9);
  EXPECT_EQ(good.checks[3].name, "registration_chi2_per_dof_min");
  EXPECT_EQ(good.Reasons(), "");

  // An overfitted table: perfect on its own samples, 2.9 mm on the others.
  const AcceptanceVerdict overfit =
      AcceptTrackerCalibration(WithHeldOut(2.9, 500), 3, NoiseModel{});
  EXPECT_FALSE(overfit.accepted());
  EXPECT_EQ(overfit.Reasons(), "heldout_position_rms_mm 2.90 > 2.00");

  TrackerAcceptanceLimits tight;
  tight.max_position_rms_mm = 1.0;
  EXPECT_EQ(AcceptTrackerCalibration(WithHeldOut(1.4, 500), 3, NoiseModel{}, tight).Reasons(),
            "heldout_position_rms_mm 1.40 > 1.00");
}

// A Fastrak whose orientations are 8 degrees off (53 times its declared noise) with positions
// corrected well: the position check alone would have activated it.
TEST(TrackerAcceptanceTest, OrientationsFarOffAreHeldBack) {
  TrackerCalibration calibration = WithHeldOut(0.87, 500);
  calibration.heldout_after.orientation_rms_rad = DegToRad(8.2);
  const AcceptanceVerdict verdict = AcceptTrackerCalibration(calibration, 3, NoiseModel{});
  EXPECT_FALSE(verdict.accepted());
  EXPECT_EQ(verdict.Reasons(), "heldout_orientation_rms_deg 8.20 > 1.00");
}

// Without a held-out check nothing says how the table does between its samples: an overfitted
// table is perfect in sample (issue 12: smoothing 0 and 25 mm spacing, 0.002 mm in sample and
// 10.9 mm held out). It stays a candidate, however good its in-sample figures.
TEST(TrackerAcceptanceTest, WithoutAHeldOutCheckItStaysACandidate) {
  TrackerCalibration calibration = WithHeldOut(0.0, 0);
  calibration.fit_after.position_rms_mm = 0.0016;
  calibration.fit_after.count = 900;
  const AcceptanceVerdict verdict = AcceptTrackerCalibration(calibration, 0, NoiseModel{});
  EXPECT_FALSE(verdict.accepted());
  ASSERT_EQ(verdict.checks.size(), 3u);  // one reason: no held-out figure at all
  EXPECT_EQ(verdict.Reasons(), verdict.checks[0].reason);
  EXPECT_EQ(verdict.checks[0].name, "heldout_position_rms_mm");
  EXPECT_EQ(verdict.checks[0].value, 0.0016);
  EXPECT_EQ(verdict.checks[0].reason,
            "heldout_position_rms_mm: no held-out check (holdout_every 0; in sample 0.002): the "
            "fit's own samples say nothing of the readings between them");
}

TEST(TrackerAcceptanceTest, ACheckThatCouldNotBeMadeIsNoPass) {
  TrackerCalibration unavailable = WithHeldOut(0.0, 0);
  unavailable.heldout_unavailable = "too few samples";
  const AcceptanceVerdict verdict = AcceptTrackerCalibration(unavailable, 3, NoiseModel{});
  EXPECT_FALSE(verdict.accepted());
  EXPECT_EQ(verdict.Reasons(),
            "heldout_position_rms_mm: the held-out check was not possible: too few samples");

  // Every held-out sample beyond the table's regions: nothing measured, nothing passed.
  EXPECT_EQ(AcceptTrackerCalibration(WithHeldOut(0.0, 0), 3, NoiseModel{}).Reasons(),
            "heldout_position_rms_mm: no held-out sample lies within the correction table's "
            "regions and margin");
}

// A registration with no residuals (too few near-source samples to test) is no pass.
TEST(TrackerAcceptanceTest, ARegistrationWithoutResidualsIsNoPass) {
  TrackerCalibration calibration = WithHeldOut(1.0, 500);
  calibration.registration.sample_residuals.clear();
  EXPECT_EQ(AcceptTrackerCalibration(calibration, 3, NoiseModel{}).Reasons(),
            "registration_chi2_per_dof: the registration has no residuals to test");
}

}  // namespace
}  // namespace colocate::calib
