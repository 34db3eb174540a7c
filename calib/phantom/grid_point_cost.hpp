#pragma once

#include <ceres/ceres.h>

#include <Eigen/Geometry>

#include "calib/phantom/forward_kinematics.hpp"
#include "calib/phantom/grid_sample.hpp"

namespace colocate::calib {

// Shares the table's sines and cosines between the costs of all samples at one evaluation point
// (a Ceres EvaluationCallback on the table block). Costs check that the cached values belong to
// the table they are evaluated at, and compute their own otherwise, so a cost is correct with or
// without the cache.
class TableTrigCache final : public ceres::EvaluationCallback {
 public:
  explicit TableTrigCache(const double* table) : table_(table) { Update(); }
  void PrepareForEvaluation(bool /*evaluate_jacobians*/, bool new_evaluation_point) override {
    if (new_evaluation_point) Update();
  }
  // The cached trigonometry if it was computed for exactly these entries, else nullptr.
  const TableTrig* Lookup(const DhhParameters& table) const {
    return table == values_ ? &trig_ : nullptr;
  }

 private:
  void Update() {
    std::copy(table_, table_ + kDhhParameterCount, values_.begin());
    trig_ = ComputeTableTrig(values_);
  }
  const double* table_;
  DhhParameters values_{};
  TableTrig trig_{};
};

// Residual of equation (1) for one sample: the grid point in the grid-1 frame minus the probe
// tip predicted by the table, r = X_grid1_grid * p_grid - p_tip(table, psi), in mm.
//
// Parameter blocks: the table (kDhhParameterCount), and for grids other than grid 1 the grid's
// rotation as an Eigen quaternion (x, y, z, w; used with ceres::EigenQuaternionManifold) and its
// translation (3, mm). The Jacobian is analytic (TipPositionAndJacobian).
class GridPointCost final : public ceres::CostFunction {
 public:
  GridPointCost(const GridSample& sample, bool has_grid_pose,
                const TableTrigCache* cache = nullptr);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector3d p_grid_;
  JointTrig joints_;
  bool has_grid_pose_;
  const TableTrigCache* cache_;
};

// The same residual by automatic differentiation: the benchmark's baseline and a test oracle.
struct GridPointAutoDiffResidual {
  GridPointAutoDiffResidual(const GridSample& sample)
      : p_grid(sample.p_grid), psi(sample.psi_rad) {}

  template <typename T>
  bool operator()(const T* table, T* residual) const {
    const Eigen::Matrix<T, 3, 1> tip = TipPositionT(table, psi);
    for (int i = 0; i < 3; ++i) residual[i] = T(p_grid(i)) - tip(i);
    return true;
  }
  template <typename T>
  bool operator()(const T* table, const T* q_xyzw, const T* t, T* residual) const {
    const Eigen::Quaternion<T> q(q_xyzw[3], q_xyzw[0], q_xyzw[1], q_xyzw[2]);
    const Eigen::Matrix<T, 3, 1> p_grid1 =
        q * p_grid.cast<T>() + Eigen::Matrix<T, 3, 1>(t[0], t[1], t[2]);
    const Eigen::Matrix<T, 3, 1> tip = TipPositionT(table, psi);
    for (int i = 0; i < 3; ++i) residual[i] = p_grid1(i) - tip(i);
    return true;
  }

  Eigen::Vector3d p_grid;
  JointAngles psi;
};

// Creates the cost for one sample; `automatic` selects the autodiff baseline (which ignores
// the cache).
ceres::CostFunction* MakeGridPointCost(const GridSample& sample, bool has_grid_pose, bool automatic,
                                       const TableTrigCache* cache = nullptr);

}  // namespace colocate::calib
