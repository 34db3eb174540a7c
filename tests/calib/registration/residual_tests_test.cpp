// The chi-square acceptance of pivot, touch and eye solves against the declared noise model:
// seeded simulations with known noise pass it (a right result is not held back), a slip fails
// it, and positions in inches fall far below it (issue 12).
#include "calib/registration/residual_tests.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "calib/registration/eye_calibration.hpp"
#include "calib/registration/pivot_calibration.hpp"
#include "clients/sim/registration/pivot_simulator.hpp"
#include "clients/sim/registration/screen_simulator.hpp"
#include "clients/sim/registration/view_simulator.hpp"

namespace colocate::calib {
namespace {

TEST(ChiSquareTest, UpperQuantilesMatchTheTables) {
  // Reference values from the chi-square tables (Abramowitz and Stegun 26.4).
  EXPECT_NEAR(ChiSquareUpperQuantile(0.05, 10), 18.307, 0.05);
  EXPECT_NEAR(ChiSquareUpperQuantile(0.001, 10), 29.588, 0.3);
  EXPECT_NEAR(ChiSquareUpperQuantile(0.001, 100), 149.449, 0.3);
  EXPECT_NEAR(ChiSquareUpperQuantile(0.5, 50), 49.335, 0.05);
  EXPECT_THROW(ChiSquareUpperQuantile(0.05, 0), std::invalid_argument);
  EXPECT_THROW(ChiSquareUpperQuantile(1.5, 3), std::invalid_argument);
  EXPECT_THROW(TestResiduals(1.0, 0), std::invalid_argument);
}

TEST(NoiseModelTest, ValidatesItselfNamingTheField) {
  std::string why;
  EXPECT_TRUE(NoiseModel{}.IsValid(&why)) << why;
  NoiseModel bad;
  bad.marker_mm = -1.0;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_EQ(why, "marker_mm: expected a finite value >= 0");
}

// Over seeded simulations with the data sheet's noise, the test passes almost always (its
// significance is 0.001), and the normalised chi-square averages about 1.
TEST(PivotResidualTest, SimulatedPivotsWithTheDeclaredNoisePass) {
  const NoiseModel noise;
  int consistent = 0;
  double sum = 0.0;
  const int runs = 50;
  for (int seed = 1; seed <= runs; ++seed) {
    sim::PivotSimulationOptions o;
    o.seed = static_cast<unsigned>(seed);
    o.position_noise_mm = noise.tracker_position_mm;
    o.orientation_noise_rad = noise.tracker_orientation_rad;
    const PivotCalibration pivot = CalibratePivot(sim::SimulatePivoting(o).X_tracker_receiver);
    const ResidualTest t = TestPivotResiduals(pivot, noise);
    consistent += t.consistent ? 1 : 0;
    sum += t.chi2_per_dof;
    EXPECT_FALSE(t.far_below);
  }
  std::printf("pivot: %d of %d consistent, mean chi2/dof %.3f\n", consistent, runs, sum / runs);
  EXPECT_GE(consistent, runs - 1);
  EXPECT_GT(sum / runs, 0.7);
  EXPECT_LT(sum / runs, 1.3);
}

// A noisier tracker (far from its transmitter), declared as such: residual RMS above the old
// fixed 2 mm gate, a correct tip, and the test passes.
TEST(PivotResidualTest, ANoisyTrackerDeclaredAsSuchPassesWhereAFixedGateFailed) {
  NoiseModel noise;
  noise.tracker_position_mm = 1.4;
  sim::PivotSimulationOptions o;
  o.seed = 3;
  o.num_poses = 40;
  o.position_noise_mm = 1.4;
  const sim::PivotSimulation data = sim::SimulatePivoting(o);
  const PivotCalibration pivot = CalibratePivot(data.X_tracker_receiver);
  const ResidualTest t = TestPivotResiduals(pivot, noise);
  std::printf("noisy pivot: rms %.2f mm, tip error %.2f mm, %s\n", pivot.rms_residual_mm,
              (pivot.p_receiver_tip - data.p_receiver_tip).norm(), t.ToString().c_str());
  EXPECT_GT(pivot.rms_residual_mm, 2.0);
  EXPECT_LT((pivot.p_receiver_tip - data.p_receiver_tip).norm(), 1.5);
  EXPECT_TRUE(t.consistent);
}

TEST(PivotResidualTest, ASlipFailsAndInchesFallFarBelow) {
  const NoiseModel noise;
  sim::PivotSimulationOptions o;
  o.seed = 4;
  o.num_poses = 30;
  o.outlier_fraction = 0.1;
  o.outlier_magnitude_mm = 20.0;
  const PivotCalibration slipped = CalibratePivot(sim::SimulatePivoting(o).X_tracker_receiver);
  EXPECT_FALSE(TestPivotResiduals(slipped, noise).consistent);

  o.outlier_fraction = 0.0;
  std::vector<Eigen::Isometry3d> inches = sim::SimulatePivoting(o).X_tracker_receiver;
  for (auto& X : inches) X.translation() /= 25.4;
  const PivotCalibration in_inches = CalibratePivot(inches, [] {
    PivotCalibrationOptions p;
    p.min_angular_spread_rad = 0.0;
    return p;
  }());
  const ResidualTest t = TestPivotResiduals(in_inches, noise);
  std::printf("pivot in inches: tip %.1f mm, %s\n", in_inches.p_receiver_tip.norm(),
              t.ToString().c_str());
  EXPECT_TRUE(t.far_below);
}

// The eye: the tip-to-sight-line residual, normalised per alignment, passes for a correct eye
// even where the eye-to-line distance (which grows with eye-marker over tip-marker distance)
// exceeded the old fixed 3 mm gate.
TEST(EyeResidualTest, SimulatedAlignmentsPassAndTheFigureDoesNotGrowWithDistance) {
  const NoiseModel noise;
  int consistent = 0, over_old_gate = 0;
  const int runs = 50;
  double sum = 0.0;
  for (int seed = 1; seed <= runs; ++seed) {
    sim::ViewSimulationOptions o;
    o.seed = static_cast<unsigned>(seed);
    o.min_tip_fraction = 0.1;  // tips near the markers: long lever from tip to eye
    o.max_tip_fraction = 0.3;
    o.tip_noise_mm = noise.phantom_tip_mm;
    o.head_position_noise_mm = noise.tracker_position_mm;
    const sim::ViewSimulation data = sim::SimulateViewCalibration(o);
    const EyeCalibration eye = CalibrateEye(data.alignments);
    const ResidualTest t = TestEyeResiduals(eye, data.alignments, noise);
    consistent += t.consistent ? 1 : 0;
    over_old_gate += eye.rms_eye_to_line_mm > 3.0 ? 1 : 0;
    sum += t.chi2_per_dof;
    EXPECT_LT((eye.p_receiver_eye - data.p_receiver_eye).norm(), 6.0) << "seed " << seed;
  }
  std::printf(
      "eye: %d of %d consistent, mean chi2/dof %.3f; %d over the old 3 mm eye-to-line "
      "gate\n",
      consistent, runs, sum / runs, over_old_gate);
  EXPECT_GE(consistent, runs - 1);
  EXPECT_GT(over_old_gate, 0);  // the cases the old gate held back
  EXPECT_GT(sum / runs, 0.5);
  EXPECT_LT(sum / runs, 1.3);
}

// Projector grids: 50 seeds read with the declared 0.3 mm pass with the default cubic; the
// projective map alone leaves the raster's bend, which fails; too few intersections leave no
// degrees of freedom and are refused.
TEST(ProjectorResidualTest, GridsWithTheDeclaredNoisePassAndAnUnmodelledBendFails) {
  int consistent = 0, projective_consistent = 0;
  const int runs = 50;
  double sum = 0.0;
  for (int seed = 1; seed <= runs; ++seed) {
    sim::ProjectorGridOptions o;
    o.seed = static_cast<unsigned>(seed);
    const sim::ProjectorGridSimulation data = sim::SimulateProjectorGrid(o);
    const ProjectorLinearization fit = FitProjectorCorrection(data.grid);
    const ResidualTest t = TestProjectorResiduals(data.grid, fit.correction, o.reading_noise_mm);
    consistent += t.consistent && !t.far_below ? 1 : 0;
    sum += t.chi2_per_dof;
    ProjectorLinearizationOptions projective;
    projective.polynomial_degree = 0;
    const ProjectorLinearization keystone_only = FitProjectorCorrection(data.grid, projective);
    projective_consistent +=
        TestProjectorResiduals(data.grid, keystone_only.correction, o.reading_noise_mm).consistent
            ? 1
            : 0;
  }
  std::printf("projector: %d of %d consistent, mean chi2/dof %.3f; projective only: %d\n",
              consistent, runs, sum / runs, projective_consistent);
  EXPECT_GE(consistent, runs - 1);
  EXPECT_GT(sum / runs, 0.7);
  EXPECT_LT(sum / runs, 1.3);
  EXPECT_EQ(projective_consistent, 0);

  sim::ProjectorGridOptions small;
  small.columns = 3;
  small.rows = 3;
  const sim::ProjectorGridSimulation data = sim::SimulateProjectorGrid(small);
  ProjectorLinearizationOptions projective;
  projective.polynomial_degree = 0;
  const ProjectorCorrection c = FitProjectorCorrection(data.grid, projective).correction;
  EXPECT_NO_THROW(TestProjectorResiduals(data.grid, c, 0.3));  // 18 - 8 dof
  ProjectorCorrection cubic = c;
  cubic.polynomial_degree = 3;  // 28 parameters for 18 residual components
  EXPECT_THROW(TestProjectorResiduals(data.grid, cubic, 0.3), std::invalid_argument);
  EXPECT_THROW(TestProjectorResiduals(data.grid, c, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace colocate::calib
