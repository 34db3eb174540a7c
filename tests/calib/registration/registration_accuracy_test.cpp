// Accuracy of pivot and view calibration against simulated truth, as a function of the number
// of poses / alignments, with the default realistic noise (tracker 0.8 mm and 0.15 deg per
// axis, PHANToM tool tip 0.5 mm per axis). Prints the table given in the closing note.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "calib/registration/eye_calibration.hpp"
#include "calib/registration/head_frame.hpp"
#include "calib/registration/pivot_calibration.hpp"
#include "calib/registration/touch_hotspot.hpp"
#include "clients/sim/registration/pivot_simulator.hpp"
#include "clients/sim/registration/touch_simulator.hpp"
#include "clients/sim/registration/view_simulator.hpp"

namespace colocate::calib {
namespace {

constexpr int kSeeds = 20;
const int kSampleCounts[] = {6, 12, 24, 48};

struct Stats {
  double median = 0.0;
  double p90 = 0.0;
  double max = 0.0;
  // mean over seeds of |error|^2 / trace(reported covariance): ~1 when the reported standard
  // deviations are honest.
  double normalised = 0.0;
};

Stats Summarise(std::vector<double> errors, const std::vector<double>& variances) {
  Stats s;
  std::sort(errors.begin(), errors.end());
  s.median = errors[errors.size() / 2];
  s.p90 = errors[static_cast<std::size_t>(0.9 * (errors.size() - 1))];
  s.max = errors.back();
  for (std::size_t i = 0; i < errors.size(); ++i) s.normalised += errors[i] * errors[i];
  double total_variance = 0.0;
  for (const double v : variances) total_variance += v;
  s.normalised /= total_variance;
  return s;
}

struct Row {
  int n = 0;
  Stats tip, eye, separation;
};

std::vector<Row> MeasureAccuracy() {
  std::vector<Row> rows;
  for (const int n : kSampleCounts) {
    Row row;
    row.n = n;
    std::vector<double> tip_errors, tip_variances, eye_errors, eye_variances, sep_errors,
        sep_variances;
    for (int seed = 1; seed <= kSeeds; ++seed) {
      sim::PivotSimulationOptions pivot_options;
      pivot_options.seed = 1000 + seed;
      pivot_options.num_poses = n;
      const auto pivot = sim::SimulatePivoting(pivot_options);
      const PivotCalibration tip = CalibratePivot(pivot.X_tracker_receiver);
      tip_errors.push_back((tip.p_receiver_tip - pivot.p_receiver_tip).norm());
      tip_variances.push_back(tip.covariance_mm2.topLeftCorner<3, 3>().trace());

      EyeCalibration eyes[2];
      Eigen::Vector3d truth[2];
      for (int side = 0; side < 2; ++side) {
        sim::ViewSimulationOptions view_options;
        view_options.seed = 2000 + 2 * seed + side;
        view_options.num_alignments = n;
        view_options.eye = side == 0 ? sim::EyeSide::kLeft : sim::EyeSide::kRight;
        const auto view = sim::SimulateViewCalibration(view_options);
        eyes[side] = CalibrateEye(view.alignments);
        truth[side] = view.p_receiver_eye;
        eye_errors.push_back((eyes[side].p_receiver_eye - truth[side]).norm());
        eye_variances.push_back(eyes[side].covariance_mm2.trace());
      }
      const HeadFrame head = ComputeHeadFrame(eyes[0].p_receiver_eye, eyes[0].covariance_mm2,
                                              eyes[1].p_receiver_eye, eyes[1].covariance_mm2);
      sep_errors.push_back(std::abs(head.eye_separation_mm - (truth[1] - truth[0]).norm()));
      sep_variances.push_back(head.eye_separation_stddev_mm * head.eye_separation_stddev_mm);
    }
    row.tip = Summarise(tip_errors, tip_variances);
    row.eye = Summarise(eye_errors, eye_variances);
    row.separation = Summarise(sep_errors, sep_variances);
    rows.push_back(row);
  }
  return rows;
}

TEST(RegistrationAccuracyTest, ErrorsAgainstSimulatedTruthShrinkWithSamplesAndMeetTheAims) {
  const std::vector<Row> rows = MeasureAccuracy();
  std::printf(
      "\nAccuracy against simulated truth, %d seeds per row (errors in mm: median / 90th pct / "
      "max; 'chi' = mean |err|^2 / trace(reported cov), ~1 if the reported sd are honest)\n",
      kSeeds);
  std::printf("%4s | %-26s %5s | %-26s %5s | %-26s %5s\n", "n", "tip offset |t - t_true|", "chi",
              "eye offset |e - e_true|", "chi", "eye separation |e - e_true|", "chi");
  for (const Row& r : rows) {
    std::printf(
        "%4d | %7.3f / %7.3f / %7.3f %5.2f | %7.3f / %7.3f / %7.3f %5.2f | %7.3f / %7.3f "
        "/ %7.3f %5.2f\n",
        r.n, r.tip.median, r.tip.p90, r.tip.max, r.tip.normalised, r.eye.median, r.eye.p90,
        r.eye.max, r.eye.normalised, r.separation.median, r.separation.p90, r.separation.max,
        r.separation.normalised);
  }
  const Row& dozen = rows[1];
  ASSERT_EQ(dozen.n, 12);
  EXPECT_LT(dozen.tip.median, 1.0) << "aim: sub-millimetre tips";
  EXPECT_LT(dozen.eye.median, 1.5) << "aim: about 1 mm eye offsets with a dozen alignments";
  EXPECT_LT(dozen.separation.median, 1.5);
  EXPECT_LT(rows.back().tip.median, rows.front().tip.median);
  EXPECT_LT(rows.back().eye.median, rows.front().eye.median);
  EXPECT_LT(rows.back().separation.median, rows.front().separation.median);
  for (const Row& r : rows) {
    // The reported covariances must neither hide nor inflate the error by more than ~2x in sd.
    EXPECT_GT(r.tip.normalised, 0.25) << "n = " << r.n;
    EXPECT_LT(r.tip.normalised, 4.0) << "n = " << r.n;
    EXPECT_GT(r.eye.normalised, 0.25) << "n = " << r.n;
    EXPECT_LT(r.eye.normalised, 4.0) << "n = " << r.n;
  }
}

TEST(RegistrationAccuracyTest, PinchSpotByTouchShrinksWithTouches) {
  std::printf(
      "\nPinch spot by touch, %d seeds per row (|c - c_true| in mm: median / 90th pct / "
      "max; chi as above)\n",
      kSeeds);
  double previous_median = 1e9;
  for (const int n : {2, 4, 8, 16}) {
    std::vector<double> errors, variances;
    for (int seed = 1; seed <= kSeeds; ++seed) {
      sim::TouchSimulationOptions options;
      options.seed = 3000 + seed;
      options.num_touches = n;
      const auto sim = sim::SimulateTouches(options);
      const TouchHotspot result = CalibrateHotspotByTouch(sim.touches);
      errors.push_back((result.p_receiver_hotspot - sim.p_receiver_hotspot).norm());
      variances.push_back(result.hotspot_stddev_mm.squaredNorm());
    }
    const Stats s = Summarise(errors, variances);
    std::printf("%4d | %7.3f / %7.3f / %7.3f %5.2f\n", n, s.median, s.p90, s.max, s.normalised);
    EXPECT_LT(s.median, previous_median) << "n = " << n;
    previous_median = s.median;
    if (n == 8) {
      EXPECT_LT(s.median, 1.0);
    }
  }
}

}  // namespace
}  // namespace colocate::calib
