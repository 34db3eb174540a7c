#include "calib/phantom/grid_point_cost.hpp"

namespace colocate::calib {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

}  // namespace

GridPointCost::GridPointCost(const GridSample& sample, bool has_grid_pose,
                             const TableTrigCache* cache)
    : p_grid_(sample.p_grid),
      joints_(ComputeJointTrig(sample.psi_rad)),
      has_grid_pose_(has_grid_pose),
      cache_(cache) {
  set_num_residuals(3);
  mutable_parameter_block_sizes()->push_back(kDhhParameterCount);
  if (has_grid_pose_) {
    mutable_parameter_block_sizes()->push_back(4);
    mutable_parameter_block_sizes()->push_back(3);
  }
}

bool GridPointCost::Evaluate(double const* const* parameters, double* residuals,
                             double** jacobians) const {
  DhhParameters table;
  std::copy(parameters[0], parameters[0] + kDhhParameterCount, table.begin());
  TipJacobian J_tip;
  const bool want_table_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
  const TableTrig* cached = cache_ != nullptr ? cache_->Lookup(table) : nullptr;
  const TableTrig trig = cached != nullptr ? *cached : ComputeTableTrig(table);
  const Eigen::Vector3d tip =
      TipPositionAndJacobian(table, trig, joints_, want_table_jacobian ? &J_tip : nullptr);

  Eigen::Vector3d p_grid1 = p_grid_;
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  double w = 1.0;
  if (has_grid_pose_) {
    // Rotation by a unit quaternion written so that its derivative is simple:
    // R v = v + 2 w (u x v) + 2 u x (u x v).
    u = Eigen::Vector3d(parameters[1][0], parameters[1][1], parameters[1][2]);
    w = parameters[1][3];
    const Eigen::Vector3d t(parameters[2][0], parameters[2][1], parameters[2][2]);
    const Eigen::Vector3d uv = u.cross(p_grid_);
    p_grid1 = p_grid_ + 2.0 * w * uv + 2.0 * u.cross(uv) + t;
  }
  Eigen::Map<Eigen::Vector3d> r(residuals);
  r = p_grid1 - tip;
  if (jacobians == nullptr) return true;

  if (jacobians[0] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 3, kDhhParameterCount, Eigen::RowMajor>> J_table(jacobians[0]);
    J_table = -J_tip;
  }
  if (has_grid_pose_) {
    if (jacobians[1] != nullptr) {
      const Eigen::Vector3d& v = p_grid_;
      Eigen::Map<Eigen::Matrix<double, 3, 4, Eigen::RowMajor>> J_q(jacobians[1]);
      J_q.leftCols<3>() = -2.0 * w * Skew(v) + 2.0 * (u.dot(v) * Eigen::Matrix3d::Identity() +
                                                      u * v.transpose() - 2.0 * v * u.transpose());
      J_q.col(3) = 2.0 * u.cross(v);
    }
    if (jacobians[2] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J_t(jacobians[2]);
      J_t.setIdentity();
    }
  }
  return true;
}

ceres::CostFunction* MakeGridPointCost(const GridSample& sample, bool has_grid_pose, bool automatic,
                                       const TableTrigCache* cache) {
  if (!automatic) return new GridPointCost(sample, has_grid_pose, cache);
  if (has_grid_pose) {
    return new ceres::AutoDiffCostFunction<GridPointAutoDiffResidual, 3, kDhhParameterCount, 4, 3>(
        new GridPointAutoDiffResidual(sample));
  }
  return new ceres::AutoDiffCostFunction<GridPointAutoDiffResidual, 3, kDhhParameterCount>(
      new GridPointAutoDiffResidual(sample));
}

}  // namespace colocate::calib
