// The tracker stage's acceptance (issue 12): the held-out corrected position RMS against its
// limit, never a pass when the held-out check could not be made or measured nothing; the
// reasons worded exactly as the server has always stored them.
#include "calib/tracker/acceptance.hpp"

#include <gtest/gtest.h>

namespace colocate::calib {
namespace {

TrackerCalibration WithHeldOut(double rms_mm, std::size_t count) {
  TrackerCalibration calibration;
  calibration.heldout_after.position_rms_mm = rms_mm;
  calibration.heldout_after.count = count;
  calibration.fit_after.position_rms_mm = 0.005;  // the in-sample figure: never the gate
  calibration.fit_after.count = 3 * count;
  return calibration;
}

TEST(TrackerAcceptanceTest, TheHeldOutFigureDecides) {
  const AcceptanceVerdict good = AcceptTrackerCalibration(WithHeldOut(1.4, 500), 3);
  EXPECT_TRUE(good.accepted());
  ASSERT_EQ(good.checks.size(), 1u);
  EXPECT_EQ(good.checks[0].name, "heldout_position_rms_mm");
  EXPECT_EQ(good.checks[0].value, 1.4);
  EXPECT_EQ(good.checks[0].limit, 2.0);
  EXPECT_EQ(good.Reasons(), "");

  // An overfitted table: perfect on its own samples, 2.9 mm on the others.
  const AcceptanceVerdict overfit = AcceptTrackerCalibration(WithHeldOut(2.9, 500), 3);
  EXPECT_FALSE(overfit.accepted());
  EXPECT_EQ(overfit.Reasons(), "heldout_position_rms_mm 2.90 > 2.00");

  TrackerAcceptanceLimits tight;
  tight.max_position_rms_mm = 1.0;
  EXPECT_EQ(AcceptTrackerCalibration(WithHeldOut(1.4, 500), 3, tight).Reasons(),
            "heldout_position_rms_mm 1.40 > 1.00");
}

TEST(TrackerAcceptanceTest, WithoutAHeldOutCheckTheInSampleFitIsChecked) {
  TrackerCalibration calibration = WithHeldOut(0.0, 0);
  calibration.fit_after.position_rms_mm = 2.5;
  calibration.fit_after.count = 900;
  const AcceptanceVerdict verdict = AcceptTrackerCalibration(calibration, 0);
  ASSERT_EQ(verdict.checks.size(), 1u);
  EXPECT_EQ(verdict.checks[0].name, "fit_after_position_rms_mm");
  EXPECT_EQ(verdict.Reasons(), "fit_after_position_rms_mm 2.50 > 2.00");
  calibration.fit_after.position_rms_mm = 1.0;
  EXPECT_TRUE(AcceptTrackerCalibration(calibration, 0).accepted());
}

TEST(TrackerAcceptanceTest, ACheckThatCouldNotBeMadeIsNoPass) {
  TrackerCalibration unavailable = WithHeldOut(0.0, 0);
  unavailable.heldout_unavailable = "too few samples";
  const AcceptanceVerdict verdict = AcceptTrackerCalibration(unavailable, 3);
  EXPECT_FALSE(verdict.accepted());
  EXPECT_EQ(verdict.Reasons(),
            "heldout_position_rms_mm: the held-out check was not possible: too few samples");

  // Every held-out sample beyond the table's regions: nothing measured, nothing passed.
  EXPECT_EQ(AcceptTrackerCalibration(WithHeldOut(0.0, 0), 3).Reasons(),
            "heldout_position_rms_mm: no held-out sample lies within the correction table's "
            "regions and margin");
  TrackerCalibration none;
  EXPECT_EQ(AcceptTrackerCalibration(none, 0).Reasons(),
            "fit_after_position_rms_mm: no sample lies within the correction table's regions "
            "and margin");
}

}  // namespace
}  // namespace colocate::calib
