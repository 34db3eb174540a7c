// Pins the mixed Denavit-Hartenberg-Hayati row convention of the PHANToM model (paper section
// 4.2, Table 2, after Hollerbach & Wampler) with numbers that do not come from the code under
// test: a second forward chain written here from the definition with plain 4x4 matrices, and
// hand-computed points. Every row used below sets alpha AND beta together, so the order of the
// two rotations within a row is observable:
//
//   T_j = Rot_z(theta_j) * Trans_z(d_j) * Trans_x(a_j) * Rot_x(alpha_j) * Rot_y(beta_j),
//   theta_j = gamma_j + psi_j (psi_j the joint reading, j = 1..6; psi_0 = psi_7 = 0),
//   psi_3 relative to link 2 (an absolute third encoder gives psi_3 = psi3_abs - psi_2),
//   tip = origin of frame 7 in the grid-1 frame P_-1 = T_0 T_1 ... T_7 (0, 0, 0, 1)^T.
//
// Swapping the row's last two factors to Rot_y(beta) * Rot_x(alpha) (even with the analytic
// Jacobian changed to match) fails these tests.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "calib/phantom/dhh_table.hpp"
#include "calib/phantom/forward_kinematics.hpp"
#include "calib/phantom/phantom_model.hpp"
#include "clients/sim/phantom/phantom_simulator.hpp"

namespace colocate::calib {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// One row as written in Table 2: lengths in mm, angles in rad.
struct Row {
  double d, a, alpha, beta, gamma;
};
using Rows = std::array<Row, 8>;

// Entry 0..4 of a row in the documented order d, a, alpha, beta, gamma.
double& EntryOf(Row& r, int entry) {
  switch (entry) {
    case 0:
      return r.d;
    case 1:
      return r.a;
    case 2:
      return r.alpha;
    case 3:
      return r.beta;
    default:
      return r.gamma;
  }
}

// The flat parameter vector, by the layout documented in dhh_table.hpp: row j's entries at
// [5 j, 5 j + 5) in the order d, a, alpha, beta, gamma. Written out here on purpose (no SetRow).
DhhParameters ToTable(const Rows& rows) {
  DhhParameters table{};
  for (int j = 0; j < 8; ++j) {
    table[5 * j + 0] = rows[j].d;
    table[5 * j + 1] = rows[j].a;
    table[5 * j + 2] = rows[j].alpha;
    table[5 * j + 3] = rows[j].beta;
    table[5 * j + 4] = rows[j].gamma;
  }
  return table;
}

// ---- The independent chain: textbook elementary homogeneous transforms. ----

Eigen::Matrix4d RotZ(double t) {
  Eigen::Matrix4d m;
  m << std::cos(t), -std::sin(t), 0, 0,  //
      std::sin(t), std::cos(t), 0, 0,    //
      0, 0, 1, 0,                        //
      0, 0, 0, 1;
  return m;
}
Eigen::Matrix4d RotX(double t) {
  Eigen::Matrix4d m;
  m << 1, 0, 0, 0,                      //
      0, std::cos(t), -std::sin(t), 0,  //
      0, std::sin(t), std::cos(t), 0,   //
      0, 0, 0, 1;
  return m;
}
Eigen::Matrix4d RotY(double t) {
  Eigen::Matrix4d m;
  m << std::cos(t), 0, std::sin(t), 0,  //
      0, 1, 0, 0,                       //
      -std::sin(t), 0, std::cos(t), 0,  //
      0, 0, 0, 1;
  return m;
}
Eigen::Matrix4d Trans(double x, double y, double z) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 3) = x;
  m(1, 3) = y;
  m(2, 3) = z;
  return m;
}

// kPaper is the convention pinned here; kSwapped only shows that the chosen numbers tell the
// two orders apart (the tests would be vacuous otherwise).
enum class Order { kPaper, kSwapped };

Eigen::Matrix4d RowTransform(const Row& r, double psi, Order order) {
  const Eigen::Matrix4d head = RotZ(r.gamma + psi) * Trans(0, 0, r.d) * Trans(r.a, 0, 0);
  return order == Order::kPaper ? Eigen::Matrix4d(head * RotX(r.alpha) * RotY(r.beta))
                                : Eigen::Matrix4d(head * RotY(r.beta) * RotX(r.alpha));
}

// Joint readings as the device gives them; joint 3 either relative to link 2 or absolute.
struct Readings {
  std::array<double, 6> psi;
  bool joint3_absolute = false;
};

// psi of row j (0..7) from the readings, by the convention in the file comment.
double RowReading(const Readings& readings, int j) {
  if (j < 1 || j > 6) return 0.0;
  if (j == 3 && readings.joint3_absolute) return readings.psi[2] - readings.psi[1];
  return readings.psi[j - 1];
}

// X_grid1_frame = T_0 ... T_frame.
Eigen::Matrix4d ReferenceFramePose(const Rows& rows, const Readings& readings, int frame,
                                   Order order = Order::kPaper) {
  Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
  for (int j = 0; j <= frame; ++j) X = X * RowTransform(rows[j], RowReading(readings, j), order);
  return X;
}

Eigen::Vector3d ReferenceTip(const Rows& rows, const Readings& readings,
                             Order order = Order::kPaper) {
  return (ReferenceFramePose(rows, readings, 7, order) * Eigen::Vector4d(0, 0, 0, 1)).head<3>();
}

// The code under test is given the table's joint angles (psi_3 relative), converted by its own
// ToTableJointAngles so that the absolute third-encoder path is exercised too.
JointAngles CodeJoints(const Readings& readings) {
  JointAngles raw;
  for (int i = 0; i < 6; ++i) raw[i] = readings.psi[i];
  return ToTableJointAngles(
      raw, readings.joint3_absolute ? Joint3Convention::kAbsolute : Joint3Convention::kRelative);
}

// ---- Tables: alpha, beta, d, a and gamma all non-zero in every row. ----

// The nominal PHANToM 3.0L of Table 2 with every entry perturbed (a realistic "as built" arm),
// a tilted base (row 0) and a probe (row 7).
Rows PerturbedPhantom() {
  const double deg = kDeg;
  return Rows{{
      {-150.0, 320.0, 40.0 * deg, 3.0 * deg, -25.0 * deg},  // 0: grid-1 -> base
      {12.0, 1.5, -88.0 * deg, 2.0 * deg, 1.0 * deg},       // 1
      {0.8, 457.8, 0.7 * deg, 1.2 * deg, -0.5 * deg},       // 2
      {-1.1, 0.9, -91.0 * deg, -0.8 * deg, 0.3 * deg},      // 3
      {-456.8, -0.7, 89.0 * deg, 1.4 * deg, -0.6 * deg},    // 4
      {0.5, 0.3, -92.0 * deg, 2.5 * deg, 91.0 * deg},       // 5
      {-0.4, 0.6, 178.0 * deg, -1.5 * deg, 88.0 * deg},     // 6
      {60.0, 8.0, 5.0 * deg, -4.0 * deg, 15.0 * deg},       // 7: probe
  }};
}

// Large angles: every alpha and beta between 20 and 160 degrees in magnitude.
Rows LargeAngleTable(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> length(20.0, 300.0), angle(20.0 * kDeg, 160.0 * kDeg);
  std::bernoulli_distribution negative(0.5);
  auto sign = [&]() { return negative(rng) ? -1.0 : 1.0; };
  Rows rows;
  for (Row& r : rows) {
    r.d = sign() * length(rng);
    r.a = sign() * length(rng);
    r.alpha = sign() * angle(rng);
    r.beta = sign() * angle(rng);
    r.gamma = sign() * angle(rng);
  }
  return rows;
}

std::vector<Readings> Configurations() {
  const double deg = kDeg;
  std::vector<Readings> out = {
      {{0, 0, 0, 0, 0, 0}, false},
      {{10 * deg, -20 * deg, 35 * deg, 50 * deg, -65 * deg, 80 * deg}, false},
      {{-45 * deg, 30 * deg, -75 * deg, 120 * deg, 15 * deg, -150 * deg}, false},
      {{10 * deg, -20 * deg, 35 * deg, 50 * deg, -65 * deg, 80 * deg}, true},
      {{70 * deg, 60 * deg, 100 * deg, -30 * deg, 40 * deg, 5 * deg}, true},
  };
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> angle(-2.5, 2.5);
  for (int k = 0; k < 6; ++k) {
    Readings r;
    for (double& v : r.psi) v = angle(rng);
    r.joint3_absolute = (k % 2) == 1;
    out.push_back(r);
  }
  return out;
}

std::vector<std::pair<std::string, Rows>> Tables() {
  return {{"perturbed PHANToM", PerturbedPhantom()},
          {"large angles seed 1", LargeAngleTable(1)},
          {"large angles seed 7", LargeAngleTable(7)}};
}

std::string Describe(const std::string& table, std::size_t config) {
  return table + ", configuration " + std::to_string(config);
}

// ---- Hand-computed cases. ----

TEST(DhhConventionTest, HandComputedRightAngleRowWithAlphaAndBeta) {
  // Row 1: gamma1 = 30 deg, d1 = 20, a1 = 100, alpha1 = beta1 = 90 deg; reading psi1 = 60 deg,
  // so theta1 = 90 deg. Row 7 (probe): d7 = 50, a7 = 10. All other rows zero.
  // tip = Rz(90) Tz(20) Tx(100) Rx(90) Ry(90) Tz(50) Tx(10) (0,0,0), from the right:
  //   Tz(50) Tx(10) (0,0,0)          = (10, 0, 50)
  //   Ry(90): (x,y,z) -> (z, y, -x)  = (50, 0, -10)
  //   Rx(90): (x,y,z) -> (x, -z, y)  = (50, 10, 0)
  //   Tx(100), Tz(20)                = (150, 10, 20)
  //   Rz(90): (x,y,z) -> (-y, x, z)  = (-10, 150, 20)
  // (The swapped row Rz Tz Tx Ry(90) Rx(90) would give (50, 100, 10).)
  Rows rows{};
  rows[1] = {20.0, 100.0, 90.0 * kDeg, 90.0 * kDeg, 30.0 * kDeg};
  rows[7] = {50.0, 10.0, 0.0, 0.0, 0.0};
  JointAngles psi{};
  psi[0] = 60.0 * kDeg;
  const Eigen::Vector3d expected(-10.0, 150.0, 20.0);
  EXPECT_NEAR((TipPosition(ToTable(rows), psi) - expected).norm(), 0.0, 1e-9)
      << "code tip " << TipPosition(ToTable(rows), psi).transpose();
  // The reference chain agrees with the hand arithmetic (it is checked, not trusted).
  Readings readings{{60.0 * kDeg, 0, 0, 0, 0, 0}, false};
  EXPECT_NEAR((ReferenceTip(rows, readings) - expected).norm(), 0.0, 1e-12);
  EXPECT_NEAR((ReferenceTip(rows, readings, Order::kSwapped) - Eigen::Vector3d(50, 100, 10)).norm(),
              0.0, 1e-12);
}

TEST(DhhConventionTest, HandComputedObliqueRowWithAlphaAndBeta) {
  // Row 0: alpha0 = 60 deg, beta0 = 30 deg (no joint). Row 7: d7 = 100, a7 = 20.
  // tip = Rx(60) Ry(30) (20, 0, 100), with cos 30 = sin 60 = sqrt3/2, sin 30 = cos 60 = 1/2:
  //   Ry(30): (x,y,z) -> (x cos + z sin, y, -x sin + z cos)
  //           = (20 sqrt3/2 + 100/2, 0, -20/2 + 100 sqrt3/2) = (10 sqrt3 + 50, 0, 50 sqrt3 - 10)
  //   Rx(60): (x,y,z) -> (x, y cos - z sin, y sin + z cos)
  //           = (50 + 10 sqrt3, -(sqrt3/2)(50 sqrt3 - 10), (1/2)(50 sqrt3 - 10))
  //           = (50 + 10 sqrt3, -75 + 5 sqrt3, 25 sqrt3 - 5)
  //           = (67.3205080757, -66.3397459622, 38.3012701892)
  // (Swapped, Ry(30) Rx(60) (20, 0, 100) = (25 + 10 sqrt3, -50 sqrt3, 25 sqrt3 - 10).)
  Rows rows{};
  rows[0] = {0.0, 0.0, 60.0 * kDeg, 30.0 * kDeg, 0.0};
  rows[7] = {100.0, 20.0, 0.0, 0.0, 0.0};
  const double s3 = std::sqrt(3.0);
  const Eigen::Vector3d expected(50.0 + 10.0 * s3, -75.0 + 5.0 * s3, 25.0 * s3 - 5.0);
  EXPECT_NEAR((TipPosition(ToTable(rows), JointAngles{}) - expected).norm(), 0.0, 1e-9)
      << "code tip " << TipPosition(ToTable(rows), JointAngles{}).transpose();
  // Frame 0's z axis is Rx(60) Ry(30) e_z = (sin 30, -sin 60 cos 30, cos 60 cos 30)
  //                                       = (1/2, -3/4, sqrt3/4).
  const Eigen::Isometry3d X0 = FramePose(ToTable(rows), JointAngles{}, 0);
  EXPECT_NEAR((X0.linear().col(2) - Eigen::Vector3d(0.5, -0.75, s3 / 4.0)).norm(), 0.0, 1e-12);
  Readings readings{{0, 0, 0, 0, 0, 0}, false};
  EXPECT_NEAR((ReferenceTip(rows, readings) - expected).norm(), 0.0, 1e-12);
  const Eigen::Vector3d swapped(25.0 + 10.0 * s3, -50.0 * s3, 25.0 * s3 - 10.0);
  EXPECT_NEAR((ReferenceTip(rows, readings, Order::kSwapped) - swapped).norm(), 0.0, 1e-12);
}

TEST(DhhConventionTest, HandComputedAbsoluteThirdEncoder) {
  // Upper arm a2 = 100, forearm a3 = 50, every angle zero but the readings psi2 = 30 deg and the
  // absolute third encoder psi3_abs = 90 deg: the forearm points at 90 deg from the base's x,
  // whatever psi2. tip = 100 (cos 30, sin 30, 0) + 50 (cos 90, sin 90, 0)
  //                    = (50 sqrt3, 50 + 50, 0) = (86.6025403784, 100, 0).
  // (Taken as relative, the forearm would point at 120 deg: (50 sqrt3 - 25, 50 + 25 sqrt3, 0).)
  Rows rows{};
  rows[2] = {0.0, 100.0, 0.0, 0.0, 0.0};
  rows[3] = {0.0, 50.0, 0.0, 0.0, 0.0};
  const Readings readings{{0.0, 30.0 * kDeg, 90.0 * kDeg, 0.0, 0.0, 0.0}, true};
  const Eigen::Vector3d expected(50.0 * std::sqrt(3.0), 100.0, 0.0);
  EXPECT_NEAR((TipPosition(ToTable(rows), CodeJoints(readings)) - expected).norm(), 0.0, 1e-9);
  EXPECT_NEAR((ReferenceTip(rows, readings) - expected).norm(), 0.0, 1e-12);
}

// ---- The code against the independent chain. ----

TEST(DhhConventionTest, ChosenTablesTellTheTwoRotationOrdersApart) {
  // Guards the comparisons below against numbers that cannot see the order of Rot_x Rot_y.
  for (const auto& [name, rows] : Tables()) {
    const std::vector<Readings> configs = Configurations();
    for (std::size_t k = 0; k < configs.size(); ++k) {
      const double gap =
          (ReferenceTip(rows, configs[k]) - ReferenceTip(rows, configs[k], Order::kSwapped)).norm();
      EXPECT_GT(gap, 1.0) << Describe(name, k);
    }
  }
}

TEST(DhhConventionTest, TipPositionMatchesTheIndependentChain) {
  for (const auto& [name, rows] : Tables()) {
    const DhhParameters table = ToTable(rows);
    const std::vector<Readings> configs = Configurations();
    for (std::size_t k = 0; k < configs.size(); ++k) {
      const Eigen::Vector3d expected = ReferenceTip(rows, configs[k]);
      const Eigen::Vector3d tip = TipPosition(table, CodeJoints(configs[k]));
      EXPECT_NEAR((tip - expected).norm(), 0.0, 1e-9)
          << Describe(name, k) << ": code " << tip.transpose() << ", reference "
          << expected.transpose();
    }
  }
}

TEST(DhhConventionTest, EveryTipImplementationMatchesTheIndependentChain) {
  // TipPositionAndJacobian (both overloads) and the generic-scalar TipPositionT have their own
  // copies of the row; each must follow the same convention.
  for (const auto& [name, rows] : Tables()) {
    const DhhParameters table = ToTable(rows);
    const std::vector<Readings> configs = Configurations();
    for (std::size_t k = 0; k < configs.size(); ++k) {
      const Eigen::Vector3d expected = ReferenceTip(rows, configs[k]);
      const JointAngles psi = CodeJoints(configs[k]);
      TipJacobian J;
      EXPECT_NEAR((TipPositionAndJacobian(table, psi, &J) - expected).norm(), 0.0, 1e-9)
          << Describe(name, k);
      EXPECT_NEAR(
          (TipPositionAndJacobian(table, ComputeTableTrig(table), ComputeJointTrig(psi), nullptr) -
           expected)
              .norm(),
          0.0, 1e-9)
          << Describe(name, k);
      EXPECT_NEAR((TipPositionT(table.data(), psi) - expected).norm(), 0.0, 1e-9)
          << Describe(name, k);
    }
  }
}

TEST(DhhConventionTest, EveryFramePoseMatchesTheIndependentChain) {
  for (const auto& [name, rows] : Tables()) {
    const DhhParameters table = ToTable(rows);
    const std::vector<Readings> configs = Configurations();
    for (std::size_t k = 0; k < configs.size(); ++k) {
      for (int frame = 0; frame < 8; ++frame) {
        const Eigen::Matrix4d expected = ReferenceFramePose(rows, configs[k], frame);
        const Eigen::Isometry3d X = FramePose(table, CodeJoints(configs[k]), frame);
        EXPECT_NEAR((X.translation() - expected.block<3, 1>(0, 3)).norm(), 0.0, 1e-9)
            << Describe(name, k) << ", frame " << frame;
        EXPECT_NEAR((X.linear() - expected.block<3, 3>(0, 0)).norm(), 0.0, 1e-12)
            << Describe(name, k) << ", frame " << frame;
      }
    }
  }
}

// The simulators' truth (the raw link's stylus poses) comes from sim::TrueFramePose, the
// simulated arm's own forward model: it follows the same convention, pinned by the same numbers,
// and refuses a frame outside the table.
TEST(DhhConventionTest, TheSimulatorsForwardModelMatchesTheIndependentChain) {
  for (const auto& [name, rows] : Tables()) {
    const DhhParameters table = ToTable(rows);
    const std::vector<Readings> configs = Configurations();
    for (std::size_t k = 0; k < configs.size(); ++k) {
      for (int frame = 0; frame <= 7; ++frame) {
        const Eigen::Matrix4d expected = ReferenceFramePose(rows, configs[k], frame);
        const Eigen::Isometry3d X = sim::TrueFramePose(table, CodeJoints(configs[k]), frame);
        EXPECT_NEAR((X.matrix() - expected).norm(), 0.0, 1e-9)
            << Describe(name, k) << ", frame " << frame;
      }
    }
  }
  EXPECT_THROW(sim::TrueFramePose(DhhParameters{}, JointAngles{}, 8), std::invalid_argument);
  EXPECT_THROW(sim::TrueFramePose(DhhParameters{}, JointAngles{}, -1), std::invalid_argument);
}

TEST(DhhConventionTest, AnalyticJacobianIsTheDerivativeOfTheIndependentChain) {
  // A Jacobian rewritten to match a swapped row is self-consistent but not the derivative of the
  // paper's chain: compare against central differences of the reference, every entry.
  for (const auto& [name, rows] : Tables()) {
    const DhhParameters table = ToTable(rows);
    const std::vector<Readings> configs = Configurations();
    for (std::size_t k = 0; k < configs.size(); ++k) {
      TipJacobian J;
      TipPositionAndJacobian(table, CodeJoints(configs[k]), &J);
      for (int i = 0; i < kDhhParameterCount; ++i) {
        const int entry = i % 5;
        const double h = entry >= 2 ? 1e-6 : 1e-4;  // angles (alpha, beta, gamma) : lengths
        Rows plus = rows, minus = rows;
        EntryOf(plus[i / 5], entry) += h;
        EntryOf(minus[i / 5], entry) -= h;
        const Eigen::Vector3d numeric =
            (ReferenceTip(plus, configs[k]) - ReferenceTip(minus, configs[k])) / (2.0 * h);
        EXPECT_NEAR((J.col(i) - numeric).norm(), 0.0, 1e-5 * (1.0 + numeric.norm()))
            << Describe(name, k) << ", column " << DhhParameterName(i);
      }
    }
  }
}

}  // namespace
}  // namespace colocate::calib
