// Issue 12, head level on the demo workbench (clients/sim/workbench: a weak far field, 5 mm at
// 1 m, and a metal bump among the link's samples). The link's samples lie where the arm reaches;
// head readings, some 770 mm from the transmitter, lie beyond the correction table. With the
// PHANToM's own error left out (the link calibrated with the true stylus poses), this measures
// what a head reading's error in the PHANToM frame holds against its prediction: the table's
// predicted error (the uncorrected level outside the grid) and the registration's covariance
// propagated to the reading. The registration's part must be believed; the table's is printed
// (calib/tracker/README.md, "Head level").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "calib/geometry/rotation.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "clients/sim/workbench/workbench_sim.hpp"

namespace colocate::calib {
namespace {

constexpr int kSeeds = 7;

// Over kSeeds workbenches: head readings' observed error against the table's prediction, and
// the registration's share of it against its covariance.
struct HeadLevel {
  int n = 0;
  double error_sq = 0, table_sq = 0, ratio_sum = 0, reg_observed_sq = 0, reg_predicted_sq = 0;
};

HeadLevel MeasureHeadLevel(const TrackerCalibrationOptions& options) {
  HeadLevel h;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    sim::WorkbenchSimOptions o;
    o.seed = static_cast<std::uint32_t>(seed);
    o.readings_per_user = 200;
    const sim::SimulatedWorkbench w = sim::SimulateWorkbench(o);
    std::vector<LinkSample> samples;
    for (const auto& s : w.link.samples) {
      samples.push_back({s.X_phantom_stylus_true, s.X_transmitter_receiver_measured});
    }
    const TrackerCalibration cal = CalibrateTracker(samples, options);
    const Registration& reg = cal.registration;
    const Eigen::Isometry3d& X_pt_true = w.link.truth.X_phantom_transmitter;
    const CorrectionTableView view = cal.table->View();
    double seed_error_sq = 0, seed_table_sq = 0;
    int seed_n = 0;
    for (const auto& user : w.readings) {
      for (const sim::HeldOutReading& r : user) {
        const Eigen::Vector3d p_true = (w.truth.X_phantom_screen * r.X_screen_head).translation();
        const PhantomFramePose pose =
            CorrectToPhantomFrame(view, reg.X_phantom_transmitter, r.X_transmitter_head_measured);
        EXPECT_FALSE(pose.in_table);
        const double e2 = (pose.X_phantom_receiver.translation() - p_true).squaredNorm();
        const double t2 = pose.predicted_error_mm * pose.predicted_error_mm;
        // The registration's share: the true position in the transmitter frame through the
        // estimated and the true X_phantom_transmitter; predicted by its covariance, the
        // perturbation (exp(dr) R, t + dt) moving the point by -[R p] dr + dt.
        const Eigen::Vector3d p_transmitter = X_pt_true.inverse() * p_true;
        h.reg_observed_sq += (reg.X_phantom_transmitter * p_transmitter - p_true).squaredNorm();
        Eigen::Matrix<double, 3, 6> J;
        J << -Skew(reg.X_phantom_transmitter.linear() * p_transmitter), Eigen::Matrix3d::Identity();
        h.reg_predicted_sq += (J * reg.covariance.topLeftCorner<6, 6>() * J.transpose()).trace();
        h.error_sq += e2;
        h.table_sq += t2;
        h.ratio_sum += e2 / t2;
        seed_error_sq += e2;
        seed_table_sq += t2;
        ++h.n;
        ++seed_n;
      }
    }
    std::printf(
        "seed %d: range model %s (%.2f mm at 1 m, exponent %.2f); head readings observed rms "
        "%.2f mm, table predicted rms %.2f mm\n",
        seed,
        options.table.declared_range_error.Valid() ? "declared"
        : cal.table_fit.range_error_at_1m_mm > 0   ? "fitted"
                                                   : "none",
        cal.table_fit.range_error_at_1m_mm, cal.table_fit.range_error_exponent,
        std::sqrt(seed_error_sq / seed_n), std::sqrt(seed_table_sq / seed_n));
  }
  std::printf(
      "head readings, %d seeds, %d readings: observed rms %.2f mm, table predicted rms %.2f mm, "
      "mean |e|^2 / predicted^2 %.2f; the registration's share observed rms %.3f mm, predicted "
      "%.3f mm\n",
      kSeeds, h.n, std::sqrt(h.error_sq / h.n), std::sqrt(h.table_sq / h.n), h.ratio_sum / h.n,
      std::sqrt(h.reg_observed_sq / h.n), std::sqrt(h.reg_predicted_sq / h.n));
  return h;
}

TEST(HeadLevelErrorTest, TheRegistrationsShareOfAHeadReadingsErrorIsPredicted) {
  const TrackerCalibrationOptions defaults;
  const HeadLevel h = MeasureHeadLevel(defaults);
  ASSERT_GT(h.n, 2000);
  const double reg_observed = std::sqrt(h.reg_observed_sq / h.n);
  const double reg_predicted = std::sqrt(h.reg_predicted_sq / h.n);
  EXPECT_GT(reg_observed, 0.5 * reg_predicted);
  EXPECT_LT(reg_observed, 1.5 * reg_predicted);
}

// The link's samples near the source hold no far-field signal, so the fitted range model cannot
// give head readings an honest error (mean |e|^2 / predicted^2 1.99 above). A workbench that
// declares its far field (its survey or the tracker's data sheet: here the simulated one, 5 mm
// at 1 m growing as r^4) gets head readings whose predicted error is believed.
TEST(HeadLevelErrorTest, ADeclaredFarFieldGivesHeadReadingsAnHonestError) {
  TrackerCalibrationOptions options;
  options.table.declared_range_error = {5.0, 4.0};
  const HeadLevel h = MeasureHeadLevel(options);
  ASSERT_GT(h.n, 2000);
  const double nees = h.ratio_sum / h.n;
  EXPECT_GT(nees, 0.7) << "the declared far field is predicted too pessimistically";
  EXPECT_LT(nees, 1.4) << "the declared far field is predicted too optimistically";
}

TEST(HeadLevelErrorTest, ADeclaredFarFieldOutOfRangeIsRefusedNamingTheField) {
  TableFitOptions table;
  table.declared_range_error = {5.0, 9.0};
  std::string why;
  EXPECT_FALSE(table.IsValid(&why));
  EXPECT_NE(why.find("declared_range_error.exponent"), std::string::npos) << why;
  table.declared_range_error = {std::nan(""), 4.0};
  EXPECT_FALSE(table.IsValid(&why));
  EXPECT_NE(why.find("declared_range_error.at_1m_mm"), std::string::npos) << why;
}

}  // namespace
}  // namespace colocate::calib
