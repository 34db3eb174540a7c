#include "calib/phantom/forward_kinematics.hpp"

#include <stdexcept>

namespace colocate::calib {
namespace {

// Applies row j to the running pose (R, o): R <- R Rz Rx Ry, o <- o + d z + a x, with the
// row's sines and cosines given. Optionally records the axes and the point that the row's
// elementary motions act about, for the Jacobian. A zero beta (every row but Hayati's) is skipped.
void ApplyRow(const DhhParameters& table, int j, double cos_theta, double sin_theta,
              const TableTrig& trig, Eigen::Matrix3d& R, Eigen::Vector3d& o,
              Eigen::Vector3d* x_axis = nullptr, Eigen::Vector3d* alpha_origin = nullptr,
              Eigen::Vector3d* y_axis = nullptr) {
  RotateAboutZ(R, cos_theta, sin_theta);
  o += R.col(2) * table[DhhIndex(j, DhhEntry::kD)] + R.col(0) * table[DhhIndex(j, DhhEntry::kA)];
  if (x_axis != nullptr) *x_axis = R.col(0);
  if (alpha_origin != nullptr) *alpha_origin = o;
  RotateAboutX(R, trig.cos_alpha[j], trig.sin_alpha[j]);
  if (y_axis != nullptr) *y_axis = R.col(1);
  if (table[DhhIndex(j, DhhEntry::kBeta)] != 0.0) {
    RotateAboutY(R, trig.cos_beta[j], trig.sin_beta[j]);
  }
}

// cos and sin of gamma_j + psi_j.
void RowAngle(const TableTrig& trig, const JointTrig& joints, int j, double* c, double* s) {
  if (j < 1 || j > kJointCount) {
    *c = trig.cos_gamma[j];
    *s = trig.sin_gamma[j];
    return;
  }
  const double cp = joints.cos[j - 1], sp = joints.sin[j - 1];
  *c = trig.cos_gamma[j] * cp - trig.sin_gamma[j] * sp;
  *s = trig.sin_gamma[j] * cp + trig.cos_gamma[j] * sp;
}

// Runs the chain up to and including row `last`.
void Chain(const DhhParameters& table, const TableTrig& trig, const JointTrig& joints, int last,
           Eigen::Matrix3d& R, Eigen::Vector3d& o) {
  R.setIdentity();
  o.setZero();
  for (int j = 0; j <= last; ++j) {
    double c, s;
    RowAngle(trig, joints, j, &c, &s);
    ApplyRow(table, j, c, s, trig, R, o);
  }
}

}  // namespace

Eigen::Isometry3d FramePose(const DhhParameters& table, const JointAngles& psi, int frame) {
  if (frame < 0 || frame >= kDhhRowCount) {
    throw std::invalid_argument("FramePose: frame " + std::to_string(frame) + " out of range 0..7");
  }
  Eigen::Matrix3d R;
  Eigen::Vector3d o;
  Chain(table, ComputeTableTrig(table), ComputeJointTrig(psi), frame, R, o);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = o;
  return X;
}

Eigen::Vector3d TipPosition(const DhhParameters& table, const JointAngles& psi) {
  Eigen::Matrix3d R;
  Eigen::Vector3d o;
  Chain(table, ComputeTableTrig(table), ComputeJointTrig(psi), kDhhRowCount - 1, R, o);
  return o;
}

TableTrig ComputeTableTrig(const DhhParameters& table) {
  TableTrig trig;
  for (int j = 0; j < kDhhRowCount; ++j) {
    trig.cos_gamma[j] = std::cos(table[DhhIndex(j, DhhEntry::kGamma)]);
    trig.sin_gamma[j] = std::sin(table[DhhIndex(j, DhhEntry::kGamma)]);
    trig.cos_alpha[j] = std::cos(table[DhhIndex(j, DhhEntry::kAlpha)]);
    trig.sin_alpha[j] = std::sin(table[DhhIndex(j, DhhEntry::kAlpha)]);
    trig.cos_beta[j] = std::cos(table[DhhIndex(j, DhhEntry::kBeta)]);
    trig.sin_beta[j] = std::sin(table[DhhIndex(j, DhhEntry::kBeta)]);
  }
  return trig;
}

JointTrig ComputeJointTrig(const JointAngles& psi) {
  JointTrig trig;
  for (int j = 0; j < kJointCount; ++j) {
    trig.cos[j] = std::cos(psi[j]);
    trig.sin[j] = std::sin(psi[j]);
  }
  return trig;
}

Eigen::Vector3d TipPositionAndJacobian(const DhhParameters& table, const JointAngles& psi,
                                       TipJacobian* jacobian) {
  return TipPositionAndJacobian(table, ComputeTableTrig(table), ComputeJointTrig(psi), jacobian);
}

Eigen::Vector3d TipPositionAndJacobian(const DhhParameters& table, const TableTrig& trig,
                                       const JointTrig& joints, TipJacobian* jacobian) {
  // Per row: the axes and points of its elementary motions, expressed in the grid-1 frame.
  std::array<Eigen::Vector3d, kDhhRowCount> z_axis, x_axis, y_axis, gamma_origin, alpha_origin;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d o = Eigen::Vector3d::Zero();
  for (int j = 0; j < kDhhRowCount; ++j) {
    z_axis[j] = R.col(2);
    gamma_origin[j] = o;
    double c, s;
    RowAngle(trig, joints, j, &c, &s);
    ApplyRow(table, j, c, s, trig, R, o, &x_axis[j], &alpha_origin[j], &y_axis[j]);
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
