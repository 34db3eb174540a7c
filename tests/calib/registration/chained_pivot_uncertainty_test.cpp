// Issue 12, the chain: a tool's pivot recorded as raw Fastrak readings is corrected with the
// tracker's calibrated table before it is solved (server/solve/solve_hotspot.cpp). What the table
// leaves of the distortion near the divot is shared by the poses and smooth over the sweep, which
// the residuals cannot show; does the tip's white-noise covariance still hold? Over 50 seeded
// workbenches (each its own distortion, link and table; clients/sim's truth) it does: mean NEES / 3
// in [0.7, 1.4] with nothing declared. Declaring the correction's own predicted error at the
// readings (CorrectToPhantomFrame's predicted_error_mm) as the model error would make it far too
// conservative, which is why the server's chained pivot does not (measured here too).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "calib/registration/pivot_calibration.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"
#include "clients/sim/tracker/raw_link_sim.hpp"
#include "clients/sim/workbench/raw_stage_sim.hpp"

namespace colocate::calib {
namespace {

constexpr int kRuns = 50;

double Nees(const Eigen::Vector3d& error, const Eigen::Matrix3d& covariance) {
  return error.dot(covariance.ldlt().solve(error)) / 3.0;
}

struct Figures {
  double declared = 0.0, undeclared = 0.0;  // mean NEES / 3, with and without the model error
  double tip_mm = 0.0, predicted_mm = 0.0;  // RMS of the tip error, and its white prediction
  double model_error_mm = 0.0;              // the declared per-axis figure, mean
};

Figures Measure() {
  Figures f;
  double tip_sq = 0.0, predicted_sq = 0.0;
  for (int seed = 1; seed <= kRuns; ++seed) {
    sim::PhantomSimulatorOptions phantom_options;
    phantom_options.seed = static_cast<std::uint32_t>(seed);
    const sim::PhantomSimulator phantom(phantom_options);
    sim::RawLinkSimOptions link_options;
    link_options.seed = static_cast<std::uint32_t>(seed);
    link_options.samples = 2000;
    const sim::RawLinkSimulation link =
        sim::SimulateRawLink(phantom, phantom_options, link_options);
    std::vector<LinkSample> samples;
    for (const auto& s : link.samples) {
      samples.push_back({s.X_phantom_stylus_true, s.X_transmitter_receiver_measured});
    }
    const TrackerCalibration cal = CalibrateTracker(samples);

    sim::RawWorkbenchTruth truth;
    truth.X_phantom_transmitter = link.truth.X_phantom_transmitter;
    truth.distortion = link_options.distortion;
    truth.position_noise_mm = link_options.position_noise_mm;
    truth.orientation_noise_rad = link_options.orientation_noise_rad;
    sim::RawPivotSimOptions pivot_options;
    pivot_options.seed = static_cast<std::uint32_t>(seed);
    const sim::RawPivotSimulation raw = sim::SimulateRawPivot(truth, pivot_options);
    std::vector<Eigen::Isometry3d> poses;
    double predicted_sq_sum = 0.0;
    for (const Eigen::Isometry3d& X : raw.X_transmitter_receiver_measured) {
      const PhantomFramePose p =
          CorrectToPhantomFrame(cal.table->View(), cal.registration.X_phantom_transmitter, X);
      poses.push_back(p.X_phantom_receiver);
      predicted_sq_sum += p.predicted_error_mm * p.predicted_error_mm;
    }
    const double model_error_mm =
        std::sqrt(predicted_sq_sum / static_cast<double>(poses.size()) / 3.0);
    const PivotCalibration white = CalibratePivot(poses, PivotCalibrationOptions{});
    PivotCalibrationOptions declared_options;
    declared_options.model_error_mm = model_error_mm;
    const PivotCalibration declared = CalibratePivot(poses, declared_options);
    const Eigen::Vector3d e = white.p_receiver_tip - pivot_options.p_receiver_tip_mm;
    f.undeclared += Nees(e, white.covariance_mm2.topLeftCorner<3, 3>()) / kRuns;
    f.declared += Nees(declared.p_receiver_tip - pivot_options.p_receiver_tip_mm,
                       declared.covariance_mm2.topLeftCorner<3, 3>()) /
                  kRuns;
    f.model_error_mm += model_error_mm / kRuns;
    tip_sq += e.squaredNorm() / kRuns;
    predicted_sq += white.covariance_mm2.topLeftCorner<3, 3>().trace() / kRuns;
  }
  f.tip_mm = std::sqrt(tip_sq);
  f.predicted_mm = std::sqrt(predicted_sq);
  std::printf(
      "chained pivot, %d workbenches: tip offset mean NEES/3 %.2f (white noise), %.2f with the "
      "correction's predicted error declared as model error (%.2f mm per axis on average); tip "
      "error rms %.2f mm, predicted %.2f mm\n",
      kRuns, f.undeclared, f.declared, f.model_error_mm, f.tip_mm, f.predicted_mm);
  return f;
}

TEST(ChainedPivotUncertaintyTest, TheWhiteNoiseCovarianceHoldsAfterTheCorrection) {
  const Figures f = Measure();
  EXPECT_GE(f.undeclared, 0.7);
  EXPECT_LE(f.undeclared, 1.4);
  // The correction's predicted error is no model error for the tip: far too conservative.
  EXPECT_LT(f.declared, 0.7);
}

}  // namespace
}  // namespace colocate::calib
