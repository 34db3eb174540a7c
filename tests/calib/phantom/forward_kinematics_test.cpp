#include "calib/phantom/forward_kinematics.hpp"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <random>

#include "calib/geometry/rotation.hpp"
#include "calib/phantom/phantom_model.hpp"

namespace colocate::calib {
namespace {

DhhParameters RandomTable(std::mt19937& rng) {
  std::uniform_real_distribution<double> length(-300.0, 300.0), angle(-3.0, 3.0);
  DhhParameters table;
  for (int i = 0; i < kDhhParameterCount; ++i) {
    table[i] = DhhEntryIsAngle(i) ? angle(rng) : length(rng);
  }
  return table;
}

JointAngles RandomJoints(std::mt19937& rng) {
  std::uniform_real_distribution<double> angle(-2.5, 2.5);
  JointAngles psi;
  for (double& v : psi) v = angle(rng);
  return psi;
}

TEST(ForwardKinematicsTest, FollowsTheRowConventionOnAHandExample) {
  // Only row 7 is non-zero: T_7 = Rot_z(gamma) Trans_z(d) Trans_x(a), tip at Rot_z(g) (a, 0, d).
  DhhParameters table{};
  SetRow(table, 7, {30.0, 10.0, 0.0, 0.0, DegToRad(90.0)});
  const Eigen::Vector3d tip = TipPosition(table, JointAngles{});
  EXPECT_NEAR((tip - Eigen::Vector3d(0.0, 10.0, 30.0)).norm(), 0.0, 1e-12);

  // Row 1 rotates by gamma1 + psi1 before translating; beta rotates about the new y axis last.
  DhhParameters two{};
  SetRow(two, 1, {0.0, 100.0, 0.0, DegToRad(90.0), DegToRad(10.0)});
  SetRow(two, 2, {0.0, 0.0, 0.0, 0.0, 0.0});
  SetRow(two, 7, {50.0, 0.0, 0.0, 0.0, 0.0});
  JointAngles psi{};
  psi[0] = DegToRad(80.0);  // gamma1 + psi1 = 90 deg: x1 along the grid y axis
  // After Rot_z(90) and Trans_x(100) frame 1 sits at (0, 100, 0) with x1 along the grid's y;
  // Rot_y(+90) then turns z1 onto x1, so row 7's d = 50 mm runs along the grid's y axis.
  EXPECT_NEAR((TipPosition(two, psi) - Eigen::Vector3d(0.0, 150.0, 0.0)).norm(), 0.0, 1e-9);
}

TEST(ForwardKinematicsTest, AnalyticJacobianMatchesCentralDifferences) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 20; ++trial) {
    const DhhParameters table = RandomTable(rng);
    const JointAngles psi = RandomJoints(rng);
    TipJacobian J;
    const Eigen::Vector3d tip = TipPositionAndJacobian(table, psi, &J);
    EXPECT_NEAR((tip - TipPosition(table, psi)).norm(), 0.0, 1e-9);
    for (int i = 0; i < kDhhParameterCount; ++i) {
      const double h = DhhEntryIsAngle(i) ? 1e-6 : 1e-4;
      DhhParameters plus = table, minus = table;
      plus[i] += h;
      minus[i] -= h;
      const Eigen::Vector3d numeric = (TipPosition(plus, psi) - TipPosition(minus, psi)) / (2 * h);
      EXPECT_NEAR((J.col(i) - numeric).norm(), 0.0, 1e-5 * (1.0 + numeric.norm()))
          << "column " << DhhParameterName(i) << " trial " << trial;
    }
  }
}

TEST(ForwardKinematicsTest, GenericScalarVersionAgreesWithAnalyticValueAndJacobian) {
  using Jet = ceres::Jet<double, kDhhParameterCount>;
  std::mt19937 rng(3);
  const DhhParameters table = RandomTable(rng);
  const JointAngles psi = RandomJoints(rng);
  std::array<Jet, kDhhParameterCount> jets;
  for (int i = 0; i < kDhhParameterCount; ++i) jets[i] = Jet(table[i], i);
  const Eigen::Matrix<Jet, 3, 1> tip = TipPositionT(jets.data(), psi);
  TipJacobian J;
  const Eigen::Vector3d expected = TipPositionAndJacobian(table, psi, &J);
  for (int r = 0; r < 3; ++r) {
    EXPECT_NEAR(tip(r).a, expected(r), 1e-9);
    EXPECT_NEAR((tip(r).v.transpose() - J.row(r)).norm(), 0.0, 1e-8);
  }
}

TEST(ForwardKinematicsTest, NominalPhantomHasTheTable2Geometry) {
  // With every joint at zero the wrist centre (frame 4) is one upper arm out along x and one
  // forearm up along z: the 457.2 mm links of Table 2 at a right angle.
  const DhhParameters table = Phantom30LNominalJointRows();
  const Eigen::Vector3d wrist = FramePose(table, JointAngles{}, 4).translation();
  EXPECT_NEAR((wrist - Eigen::Vector3d(457.2, 0.0, 457.2)).norm(), 0.0, 1e-9);
}

TEST(ForwardKinematicsTest, AbsoluteThirdEncoderConvertsToRelative) {
  const JointAngles absolute{0.1, 0.4, 1.0, 0.2, 0.3, 0.5};
  const JointAngles relative = ToTableJointAngles(absolute, Joint3Convention::kAbsolute);
  EXPECT_DOUBLE_EQ(relative[2], 1.0 - 0.4);
  EXPECT_DOUBLE_EQ(relative[1], 0.4);
  EXPECT_EQ(ToTableJointAngles(absolute, Joint3Convention::kRelative), absolute);
}

TEST(ForwardKinematicsTest, FramePoseRefusesFramesOutsideTheTable) {
  EXPECT_THROW(FramePose(DhhParameters{}, JointAngles{}, 8), std::invalid_argument);
  EXPECT_THROW(FramePose(DhhParameters{}, JointAngles{}, -1), std::invalid_argument);
}

}  // namespace
}  // namespace colocate::calib
