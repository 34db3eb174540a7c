// Issue 12, the chain: a tracker link recorded as joint readings is registered on the stylus
// poses of the *calibrated* PHANToM table, whose error every pose shares. Over 50 seeded
// workbenches (each its own true arm, grids and link; the PHANToM calibrated from its grids as
// the server does, full mode), the registration's X_phantom_transmitter must be as uncertain as
// its covariance says: mean NEES / 6 (e^T C^-1 e / 6, e the perturbation (exp(dr) R, t + dt) from
// the estimate to the truth) in [0.7, 1.4] with the stylus poses' declared uncertainty
// (DeclareStylusPoseUncertainty, the table's covariance carried by StylusPoseJacobian, as
// server/solve/solve_tracker.cpp composes it); without it, the test shows how far too small the
// rest is. X_stylus_receiver is the receiver in the calibrated table's stylus frame, which
// differs from the true arm's by a turn that tip positions cannot see: its truth here is the
// true receiver's pose in that frame (the simulator's own forward model at the calibrated
// table), averaged over the near-source poses, and it too must be as uncertain as its covariance
// says. The registration's residual test (TestRegistrationResiduals) against the simulator's
// tracker noise passes with the same term in each residual's variance. The truth here is the
// simulator's own (its true table and link), never the code under
// test.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

#include "calib/geometry/rotation.hpp"
#include "calib/phantom/phantom_calibration.hpp"
#include "calib/phantom/phantom_model.hpp"
#include "calib/tracker/acceptance.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "clients/acquire/stillness.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"
#include "clients/sim/tracker/raw_link_sim.hpp"
#include "tests/calib/phantom/calibrated_table.hpp"
#include "tests/calib/pose_nees.hpp"

namespace colocate::calib {
namespace {

constexpr int kRuns = 50;

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using testing::NeesPerDof;
using testing::Perturbation;

struct Figures {
  double declared = 0.0;  // mean NEES / 6 with the stylus poses' term
  // X_stylus_receiver against its truth in the calibrated table's stylus frame: mean NEES / 6
  // with the stylus poses' term, its RMS rotation error and the predicted one; and the RMS turn
  // between that frame and the true arm's (which X_stylus_receiver absorbs).
  double stylus_receiver = 0.0;
  double stylus_receiver_rotation_deg = 0.0;
  double stylus_receiver_predicted_rotation_deg = 0.0;
  double frame_turn_deg = 0.0;
  double undeclared = 0.0;    // without it (white noise and near-source distortion)
  double rotation_deg = 0.0;  // RMS rotation error of X_phantom_transmitter
  double predicted_rotation_deg = 0.0;
  // The registration's residual test (TestRegistrationResiduals) against the simulator's own
  // tracker noise: mean chi2/dof with the stylus poses' term, without it, and how many of the
  // runs pass with it.
  double chi2_declared = 0.0;
  double chi2_undeclared = 0.0;
  int consistent = 0;
  int runs = 0;
};

// The true receiver's pose in the stylus frame of `model`'s table (the simulated arm's own forward
// model), averaged over the near-source poses (MeanPose: the mean position and the normalised
// sum of the quaternions). `turn_sq` receives the mean squared turn between that frame and the true
// arm's.
Eigen::Isometry3d ReceiverInTableFrame(const sim::RawLinkSimulation& link,
                                       const std::vector<std::size_t>& near_indices,
                                       const PhantomModel& model, double* turn_sq) {
  std::vector<Eigen::Isometry3d> poses;
  *turn_sq = 0.0;
  for (const std::size_t i : near_indices) {
    const sim::SimulatedRawLinkSample& s = link.samples[i];
    const Eigen::Isometry3d X_table_stylus =
        sim::TrueFramePose(model.table, ToTableJointAngles(s.psi_rad, model.joint3), 7);
    poses.push_back(X_table_stylus.inverse() * s.X_phantom_stylus_true *
                    link.truth.X_stylus_receiver);
    *turn_sq +=
        std::pow(RotationAngleBetween(X_table_stylus.linear(), s.X_phantom_stylus_true.linear()),
                 2) /
        static_cast<double>(near_indices.size());
  }
  return acquire::MeanPose(poses);
}

// The simulator's tracker noise as a declared model: per axis, its 3D RMS / sqrt(3).
NoiseModel SimulatedNoise(const sim::RawLinkSimOptions& link) {
  NoiseModel noise;
  noise.tracker_position_mm = link.position_noise_mm / std::sqrt(3.0);
  noise.tracker_orientation_rad = link.orientation_noise_rad / std::sqrt(3.0);
  return noise;
}

Figures Measure() {
  Figures f;
  double rotation_sq = 0.0, predicted_rotation_sq = 0.0;
  double sr_rotation_sq = 0.0, sr_predicted_rotation_sq = 0.0, turn_sq = 0.0;
  double sr_translation_sq = 0.0, sr_predicted_translation_sq = 0.0;
  for (int seed = 1; seed <= kRuns; ++seed) {
    sim::PhantomSimulatorOptions phantom_options;
    phantom_options.seed = static_cast<std::uint32_t>(seed);
    const sim::PhantomSimulator phantom(phantom_options);
    const std::optional<testing::CalibratedTable> table =
        testing::CalibrateFromGrids(phantom, seed);
    if (!table) continue;
    const PhantomModel& calibrated = table->model;
    const PhantomCalibrationSummary& fit = table->fit;

    sim::RawLinkSimOptions link_options;
    link_options.seed = static_cast<std::uint32_t>(seed);
    const sim::RawLinkSimulation link =
        sim::SimulateRawLink(phantom, phantom_options, link_options);
    std::vector<LinkSample> samples;
    for (const auto& s : link.samples) {
      samples.push_back({StylusPose(calibrated, s.psi_rad), s.X_transmitter_receiver_measured});
    }
    TrackerCalibrationOptions options;
    const NoiseModel noise = SimulatedNoise(link_options);
    options.registration.position_sigma_mm = noise.tracker_position_mm;
    options.registration.orientation_sigma_rad = noise.tracker_orientation_rad;
    TrackerCalibration cal = CalibrateTracker(samples, options);
    f.chi2_undeclared += TestRegistrationResiduals(cal.registration, noise).chi2_per_dof;
    const Vector6 e =
        Perturbation(cal.registration.X_phantom_transmitter, link.truth.X_phantom_transmitter);
    f.undeclared += NeesPerDof(e, cal.registration.covariance.topLeftCorner<6, 6>()) / kRuns;

    StylusPoseUncertainty stylus;
    stylus.parameter_covariance = fit.covariance;
    for (const std::size_t i : cal.registration.near_indices) {
      stylus.jacobians.push_back(
          StylusPoseJacobian(calibrated, link.samples[i].psi_rad, fit.covariance_indices));
    }
    DeclareStylusPoseUncertainty(samples, options.registration, stylus, &cal.registration);
    const ResidualTest residuals = TestRegistrationResiduals(cal.registration, noise);
    f.chi2_declared += residuals.chi2_per_dof;
    f.consistent += residuals.consistent ? 1 : 0;
    ++f.runs;
    const Matrix6 C = cal.registration.covariance.topLeftCorner<6, 6>();
    f.declared += NeesPerDof(e, C) / kRuns;
    rotation_sq += e.head<3>().squaredNorm() / kRuns;
    double seed_turn_sq = 0.0;
    const Eigen::Isometry3d X_stylus_receiver_in_table =
        ReceiverInTableFrame(link, cal.registration.near_indices, calibrated, &seed_turn_sq);
    const Vector6 e_sr =
        Perturbation(cal.registration.X_stylus_receiver, X_stylus_receiver_in_table);
    const Matrix6 C_sr = cal.registration.covariance.block<6, 6>(6, 6);
    f.stylus_receiver += NeesPerDof(e_sr, C_sr) / kRuns;
    sr_rotation_sq += e_sr.head<3>().squaredNorm() / kRuns;
    sr_predicted_rotation_sq += C_sr.topLeftCorner<3, 3>().trace() / kRuns;
    sr_translation_sq += e_sr.tail<3>().squaredNorm() / kRuns;
    sr_predicted_translation_sq += C_sr.bottomRightCorner<3, 3>().trace() / kRuns;
    turn_sq += seed_turn_sq / kRuns;
    predicted_rotation_sq += C.topLeftCorner<3, 3>().trace() / kRuns;
  }
  f.chi2_declared /= f.runs;
  f.chi2_undeclared /= f.runs;
  std::printf(
      "registration residuals against the simulated noise: mean chi2/dof %.2f with the stylus "
      "poses' term (%d of %d runs consistent), %.2f without\n",
      f.chi2_declared, f.consistent, f.runs, f.chi2_undeclared);
  f.stylus_receiver_rotation_deg = RadToDeg(std::sqrt(sr_rotation_sq));
  f.stylus_receiver_predicted_rotation_deg = RadToDeg(std::sqrt(sr_predicted_rotation_sq));
  f.frame_turn_deg = RadToDeg(std::sqrt(turn_sq));
  std::printf(
      "X_stylus_receiver in the calibrated table's stylus frame: mean NEES/6 %.2f; rotation "
      "error rms %.3f deg, predicted %.3f deg; translation error rms %.3f mm, predicted %.3f mm; "
      "that frame is turned %.2f deg rms from the true arm's\n",
      f.stylus_receiver, f.stylus_receiver_rotation_deg, f.stylus_receiver_predicted_rotation_deg,
      std::sqrt(sr_translation_sq), std::sqrt(sr_predicted_translation_sq), f.frame_turn_deg);
  f.rotation_deg = RadToDeg(std::sqrt(rotation_sq));
  f.predicted_rotation_deg = RadToDeg(std::sqrt(predicted_rotation_sq));
  std::printf(
      "chained tracker registration, %d seeds: X_phantom_transmitter mean NEES/6 %.2f with the "
      "stylus poses' uncertainty declared, %.2f without; rotation error rms %.3f deg, predicted "
      "%.3f deg\n",
      kRuns, f.declared, f.undeclared, f.rotation_deg, f.predicted_rotation_deg);
  return f;
}

TEST(ChainedRegistrationUncertaintyTest, TheCalibratedTablesErrorIsInTheRegistrationsCovariance) {
  const Figures f = Measure();
  ASSERT_EQ(f.runs, kRuns);  // the means are over kRuns
  EXPECT_GE(f.declared, 0.7);
  EXPECT_LE(f.declared, 1.4);
  // What the declared term is there for: without it the covariance is far too small.
  EXPECT_GT(f.undeclared, 1.4);
  // The link's other half, in the frame it is used in. The turn it absorbs is there (degrees),
  // or this would not test the frame's motion with the table's error.
  EXPECT_GE(f.stylus_receiver, 0.7);
  EXPECT_LE(f.stylus_receiver, 1.4);
  EXPECT_GT(f.frame_turn_deg, 1.0);
  // And the residual test: with the table's share in each residual's variance a right chained
  // registration passes (0.001 significance; the effective dof allow for the shared errors);
  // without it the residuals look twice as large as the noise model allows, and a right
  // registration would be held back.
  EXPECT_GE(f.chi2_declared, 0.7);
  EXPECT_LE(f.chi2_declared, 1.4);
  EXPECT_GE(f.consistent, f.runs - 2);
  EXPECT_GT(f.chi2_undeclared, 1.4);
}

// The default simulated link, on the true arm's stylus poses (no table error of its own).
std::vector<LinkSample> DefaultLinkOnTrueStylusPoses() {
  const sim::PhantomSimulator phantom{sim::PhantomSimulatorOptions{}};
  const sim::RawLinkSimulation link = sim::SimulateRawLink(phantom, sim::PhantomSimulatorOptions{});
  std::vector<LinkSample> samples;
  for (const auto& s : link.samples) {
    samples.push_back({s.X_phantom_stylus_true, s.X_transmitter_receiver_measured});
  }
  return samples;
}

// The frame's own motion, exactly: a table error that turns and shifts the stylus frame alike at
// every pose (6 parameters, a constant body twist, S_n = diag(R_n, R_n)) is no error of the
// receiver in that frame, nor of X_phantom_transmitter, and leaves no residual: the
// registration takes it all up (X_stylus_receiver -> E^-1 X_stylus_receiver). Counted as the
// receiver's error, its 0.01 rad and 0.5 mm would be in X_stylus_receiver's covariance whole.
TEST(ChainedRegistrationUncertaintyTest, AStylusFrameMovedAlikeAtEveryPoseIsNoErrorOfTheLink) {
  const std::vector<LinkSample> samples = DefaultLinkOnTrueStylusPoses();
  Registration registration = RegisterTracker(samples);
  StylusPoseUncertainty stylus;
  Vector6 prior_sd;
  prior_sd << 0.01, 0.01, 0.01, 0.5, 0.5, 0.5;  // rad, then mm
  stylus.parameter_covariance = prior_sd.array().square().matrix().asDiagonal();
  for (const std::size_t i : registration.near_indices) {
    const Eigen::Matrix3d R = samples[i].X_phantom_stylus.linear();
    Eigen::Matrix<double, 6, Eigen::Dynamic> S = Eigen::Matrix<double, 6, 6>::Zero();
    S.topLeftCorner<3, 3>() = R;
    S.bottomRightCorner<3, 3>() = R;
    stylus.jacobians.push_back(S);
  }
  DeclareStylusPoseUncertainty(samples, {}, stylus, &registration);
  const Eigen::Matrix<double, 12, 1> sd =
      registration.covariance_stylus_pose.diagonal().cwiseSqrt();
  for (int k = 0; k < 12; ++k) {
    EXPECT_LT(sd[k], 1e-3 * prior_sd[k % 6]) << "parameter " << k << ": " << sd[k];
  }
  for (const auto& r : registration.sample_residuals) {
    EXPECT_LT(r.stylus_jacobian.cwiseAbs().maxCoeff(), 1e-3) << "sample " << r.sample_index;
  }
}

// Sizes that do not match are refused naming the field, before anything changes.
TEST(ChainedRegistrationUncertaintyTest, MismatchedSizesAreRefusedNamingTheField) {
  const std::vector<LinkSample> samples = DefaultLinkOnTrueStylusPoses();
  // The registration alone: the refusal needs no correction table (whose fit takes minutes
  // under the sanitizers).
  Registration registration = RegisterTracker(samples);
  const Eigen::Matrix<double, 12, 12> before = registration.covariance;
  StylusPoseUncertainty stylus;
  stylus.parameter_covariance = Eigen::MatrixXd::Identity(3, 3);
  try {
    DeclareStylusPoseUncertainty(samples, {}, stylus, &registration);
    FAIL() << "no jacobians accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0 jacobians for the "), std::string::npos) << e.what();
  }
  stylus.jacobians.assign(registration.near_indices.size(),
                          Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 2));
  try {
    DeclareStylusPoseUncertainty(samples, {}, stylus, &registration);
    FAIL() << "6 x 2 jacobians accepted for 3 parameters";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("jacobians[0] must be finite, 6 x 3, is 6 x 2"),
              std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(registration.covariance.isApprox(before));
}

}  // namespace
}  // namespace colocate::calib
