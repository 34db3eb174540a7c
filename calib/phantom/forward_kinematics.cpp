#include "calib/phantom/forward_kinematics.hpp"

#include <stdexcept>

namespace colocate::calib {
namespace {

double JointReading(const JointAngles& psi, int row) {
  return row >= 1 && row <= kJointCount ? psi[row - 1] : 0.0;
}

Eigen::Matrix3d RotZ(double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).matrix();
}
Eigen::Matrix3d RotX(double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()).matrix();
}
Eigen::Matrix3d RotY(double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).matrix();
}

}  // namespace

Eigen::Isometry3d FramePose(const DhhParameters& table, const JointAngles& psi, int frame) {
  if (frame < 0 || frame >= kDhhRowCount) {
    throw std::invalid_argument("FramePose: frame " + std::to_string(frame) + " out of range 0..7");
  }
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d o = Eigen::Vector3d::Zero();
  for (int j = 0; j <= frame; ++j) {
    const DhhRow row = RowOf(table, j);
    const Eigen::Matrix3d R1 = R * RotZ(row.gamma_rad + JointReading(psi, j));
    o += R1.col(2) * row.d_mm + R1.col(0) * row.a_mm;
    R = R1 * RotX(row.alpha_rad) * RotY(row.beta_rad);
  }
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = o;
  return X;
}

Eigen::Vector3d TipPosition(const DhhParameters& table, const JointAngles& psi) {
  return FramePose(table, psi, kDhhRowCount - 1).translation();
}

Eigen::Vector3d TipPositionAndJacobian(const DhhParameters& table, const JointAngles& psi,
                                       TipJacobian* jacobian) {
  // Per row: the axes and points of its elementary motions, expressed in the grid-1 frame.
  std::array<Eigen::Vector3d, kDhhRowCount> z_axis, x_axis, y_axis, gamma_origin, alpha_origin;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d o = Eigen::Vector3d::Zero();
  for (int j = 0; j < kDhhRowCount; ++j) {
    const DhhRow row = RowOf(table, j);
    z_axis[j] = R.col(2);
    gamma_origin[j] = o;
    const Eigen::Matrix3d R1 = R * RotZ(row.gamma_rad + JointReading(psi, j));
    x_axis[j] = R1.col(0);
    o += R1.col(2) * row.d_mm + R1.col(0) * row.a_mm;
    alpha_origin[j] = o;
    const Eigen::Matrix3d R3 = R1 * RotX(row.alpha_rad);
    y_axis[j] = R3.col(1);
    R = R3 * RotY(row.beta_rad);
  }
  const Eigen::Vector3d p = o;
  if (jacobian != nullptr) {
    for (int j = 0; j < kDhhRowCount; ++j) {
      jacobian->col(DhhIndex(j, DhhEntry::kD)) = z_axis[j];
      jacobian->col(DhhIndex(j, DhhEntry::kA)) = x_axis[j];
      jacobian->col(DhhIndex(j, DhhEntry::kAlpha)) = x_axis[j].cross(p - alpha_origin[j]);
      jacobian->col(DhhIndex(j, DhhEntry::kBeta)) = y_axis[j].cross(p - alpha_origin[j]);
      jacobian->col(DhhIndex(j, DhhEntry::kGamma)) = z_axis[j].cross(p - gamma_origin[j]);
    }
  }
  return p;
}

}  // namespace colocate::calib
