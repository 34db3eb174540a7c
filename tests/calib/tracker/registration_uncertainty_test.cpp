// Issue 12: the tracker registration's reported uncertainty must match its observed error. Over
// 60 seeded simulated workbenches (the simulator's truth, its default distortion: a field
// growing as r^4 and a metal bump, which leaves about 0.2 mm per axis at the near-source
// samples), the mean normalised estimation error squared of each pose, NEES / 6 =
// e^T C^-1 e / 6 with e the perturbation (exp(dr) R, t + dt) from the estimate to the truth and
// C its reported covariance (Registration::covariance), must lie in [0.7, 1.4]; and so without
// distortion, where the declared term must not make it pessimistic.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "calib/geometry/rotation.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "clients/sim/tracker/tracker_sim.hpp"
#include "tests/calib/pose_nees.hpp"

namespace colocate::calib {
namespace {

constexpr int kRuns = 60;

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using testing::NeesPerDof;
using testing::Perturbation;

// Mean NEES / 6 over the seeds, of the reported covariance, of its diagonal alone (what the
// stored standard deviations say) and of the white-noise part alone.
struct PoseFigures {
  double full = 0.0, diagonal = 0.0, white = 0.0;
};
struct Figures {
  PoseFigures phantom_transmitter, stylus_receiver;
  double declared_min_mm = 1e300, declared_max_mm = 0.0;
};

void Add(const Vector6& e, const Eigen::Matrix<double, 12, 12>& c,
         const Eigen::Matrix<double, 12, 12>& white, int at, PoseFigures* f) {
  const Matrix6 block = c.block<6, 6>(at, at);
  f->full += NeesPerDof(e, block) / kRuns;
  f->diagonal += NeesPerDof(e, Matrix6(block.diagonal().asDiagonal())) / kRuns;
  f->white += NeesPerDof(e, white.block<6, 6>(at, at)) / kRuns;
}

sim::TrackerSimOptions Workbench(int seed, bool distortion) {
  sim::TrackerSimOptions o;
  o.seed = static_cast<std::uint32_t>(300 + seed);
  if (!distortion) {
    o.distortion.far_position_mm = o.distortion.far_orientation_rad = 0.0;
    o.distortion.metal_position_error_mm.setZero();
    o.distortion.metal_rotation_error_rad.setZero();
  }
  return o;
}

Figures Measure(bool distortion) {
  Figures f;
  for (int seed = 1; seed <= kRuns; ++seed) {
    const sim::TrackerSimulation data = sim::SimulateTracker(Workbench(seed, distortion));
    const TrackerCalibration cal = CalibrateTracker(sim::ReportedSamples(data.samples));
    const Registration& reg = cal.registration;
    Add(Perturbation(reg.X_phantom_transmitter, data.truth.X_phantom_transmitter), reg.covariance,
        reg.covariance_white, 0, &f.phantom_transmitter);
    Add(Perturbation(reg.X_stylus_receiver, data.truth.X_stylus_receiver), reg.covariance,
        reg.covariance_white, 6, &f.stylus_receiver);
    f.declared_min_mm = std::min(f.declared_min_mm, reg.near_distortion.position_mm);
    f.declared_max_mm = std::max(f.declared_max_mm, reg.near_distortion.position_mm);
  }
  std::printf(
      "tracker registration, %s, %d seeds: mean NEES/6 (diagonal only; white noise only)\n"
      "  X_phantom_transmitter %.2f (%.2f; %.2f)\n"
      "  X_stylus_receiver     %.2f (%.2f; %.2f)\n"
      "  declared near-source distortion %.3f to %.3f mm per axis\n",
      distortion ? "with distortion" : "without distortion", kRuns, f.phantom_transmitter.full,
      f.phantom_transmitter.diagonal, f.phantom_transmitter.white, f.stylus_receiver.full,
      f.stylus_receiver.diagonal, f.stylus_receiver.white, f.declared_min_mm, f.declared_max_mm);
  return f;
}

TEST(TrackerRegistrationUncertaintyTest, TheCovarianceMatchesTheErrorsWithDistortion) {
  const Figures f = Measure(true);
  EXPECT_GE(f.phantom_transmitter.full, 0.7);
  EXPECT_LE(f.phantom_transmitter.full, 1.4);
  EXPECT_GE(f.stylus_receiver.full, 0.7);
  EXPECT_LE(f.stylus_receiver.full, 1.4);
  // The effect the declared term is there for: the white-noise covariance alone is too small.
  EXPECT_GT(f.phantom_transmitter.white, 1.4);
}

TEST(TrackerRegistrationUncertaintyTest, TheCovarianceMatchesTheErrorsWithoutDistortion) {
  const Figures f = Measure(false);
  EXPECT_GE(f.phantom_transmitter.full, 0.7);
  EXPECT_LE(f.phantom_transmitter.full, 1.4);
  EXPECT_GE(f.stylus_receiver.full, 0.7);
  EXPECT_LE(f.stylus_receiver.full, 1.4);
}

// The declared figure is the table's correction at the near-source samples, stored with the
// result and named; turned off, the covariance is the white-noise one; given, it is used as
// given.
TEST(TrackerRegistrationUncertaintyTest, TheDeclaredNearSourceDistortionIsRecorded) {
  const auto samples = sim::ReportedSamples(sim::SimulateTracker(Workbench(1, true)).samples);
  const TrackerCalibration cal = CalibrateTracker(samples);
  const Registration& reg = cal.registration;
  EXPECT_GT(cal.near_source_correction_mm, 0.1);
  EXPECT_LT(cal.near_source_correction_mm, 0.4);
  EXPECT_EQ(reg.near_distortion.position_mm, cal.near_source_correction_mm);
  EXPECT_EQ(reg.near_distortion.rotation_rad, 0.0);
  EXPECT_EQ(reg.near_distortion_source.rfind("table: per-axis RMS of the correction at the ", 0),
            0u)
      << reg.near_distortion_source;
  EXPECT_NE(cal.ToString().find("near-source distortion in the registration's covariance: 0."),
            std::string::npos)
      << cal.ToString();
  for (int i = 0; i < 12; ++i) EXPECT_GT(reg.covariance(i, i), reg.covariance_white(i, i)) << i;
  EXPECT_DOUBLE_EQ(reg.std_dev_phantom_transmitter[3], std::sqrt(reg.covariance(3, 3)));

  TrackerCalibrationOptions off;
  off.near_distortion_from_table = false;
  const TrackerCalibration white = CalibrateTracker(samples, off);
  EXPECT_FALSE(white.registration.near_distortion.Declared());
  EXPECT_TRUE(white.registration.covariance.isApprox(white.registration.covariance_white));
  EXPECT_TRUE(white.registration.covariance_white.isApprox(reg.covariance_white));

  TrackerCalibrationOptions given;
  given.registration.near_distortion.position_mm = 0.5;
  given.registration.near_distortion.rotation_rad = DegToRad(0.02);
  const TrackerCalibration declared = CalibrateTracker(samples, given);
  EXPECT_EQ(declared.registration.near_distortion.position_mm, 0.5);
  EXPECT_EQ(declared.registration.near_distortion_source, "given");
  EXPECT_GT(declared.registration.std_dev_phantom_transmitter[3],
            reg.std_dev_phantom_transmitter[3]);

  given.registration.near_distortion.correlation_length_mm = 0.0;
  std::string why;
  EXPECT_FALSE(given.IsValid(&why));
  EXPECT_NE(why.find("near_distortion"), std::string::npos) << why;
  EXPECT_NE(why.find("correlation_length_mm"), std::string::npos) << why;
}

}  // namespace
}  // namespace colocate::calib
