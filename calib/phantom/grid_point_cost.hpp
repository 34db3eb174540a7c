#pragma once

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <vector>

#include "calib/phantom/forward_kinematics.hpp"
#include "calib/phantom/grid_sample.hpp"
#include "calib/phantom/phantom_model.hpp"

namespace colocate::calib {

// Which table entries a fit moves (the free ones) and the values of the others. The solver sees
// only the free entries as one parameter block: cheaper than a 40-entry block under a
// ceres::SubsetManifold, whose ambient Jacobian Ceres would multiply out for every residual.
// Invariant: free_indices() is ascending and non-empty.
class TableLayout {
 public:
  // Throws std::invalid_argument when no entry is free.
  TableLayout(const DhhParameters& initial, const ParameterMask& free);
  int free_count() const { return static_cast<int>(free_indices_.size()); }
  const std::vector<int>& free_indices() const { return free_indices_; }
  // The full table: the fixed values with `free_values` (free_count() values) in place.
  DhhParameters Assemble(const double* free_values) const;
  std::vector<double> FreeValues(const DhhParameters& table) const;
  const DhhParameters& fixed_values() const { return fixed_values_; }

 private:
  DhhParameters fixed_values_;
  std::vector<int> free_indices_;
};

// Shares the table's sines and cosines between the costs of all samples at one evaluation point
// (a Ceres EvaluationCallback). Costs check that the cached values belong to the table they are
// evaluated at, and compute their own otherwise, so a cost is correct with or without the cache.
class TableTrigCache final : public ceres::EvaluationCallback {
 public:
  // `free_values` is the solver's free-entry block; it must outlive the cache.
  TableTrigCache(const TableLayout& layout, const double* free_values)
      : layout_(layout), free_values_(free_values) {
    Update();
  }
  void PrepareForEvaluation(bool /*evaluate_jacobians*/, bool new_evaluation_point) override {
    if (new_evaluation_point) Update();
  }
  // The cached trigonometry if it was computed for exactly this table, else nullptr.
  const TableTrig* Lookup(const DhhParameters& table) const {
    return table == values_ ? &trig_ : nullptr;
  }

 private:
  void Update() {
    values_ = layout_.Assemble(free_values_);
    trig_ = ComputeTableTrig(values_);
  }
  const TableLayout& layout_;
  const double* free_values_;
  DhhParameters values_{};
  TableTrig trig_{};
};

// Residual of equation (1) for one sample: the grid point in the grid-1 frame minus the probe
// tip predicted by the table, r = X_grid1_grid * p_grid - p_tip(table, psi), in mm.
//
// Parameter blocks: the free table entries (layout.free_count()), and for grids other than
// grid 1 the grid's rotation as an Eigen quaternion (x, y, z, w; used with
// ceres::EigenQuaternionManifold) and its translation (3, mm). The Jacobian is analytic
// (TipPositionAndJacobian). `layout` and `cache` (optional) must outlive the cost.
class GridPointCost final : public ceres::CostFunction {
 public:
  GridPointCost(const GridSample& sample, bool has_grid_pose, const TableLayout& layout,
                const TableTrigCache* cache = nullptr);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector3d p_grid_;
  JointTrig joints_;
  bool has_grid_pose_;
  const TableLayout& layout_;
  const TableTrigCache* cache_;
};

// The same residual by automatic differentiation (ceres::DynamicAutoDiffCostFunction): the
// benchmark's baseline and a test oracle.
struct GridPointAutoDiffResidual {
  GridPointAutoDiffResidual(const GridSample& sample, bool has_grid_pose,
                            const TableLayout& table_layout)
      : p_grid(sample.p_grid), psi(sample.psi_rad), has_pose(has_grid_pose), layout(table_layout) {}

  template <typename T>
  bool operator()(T const* const* parameters, T* residual) const {
    T table[kDhhParameterCount];
    for (int i = 0; i < kDhhParameterCount; ++i) table[i] = T(layout.fixed_values()[i]);
    for (int c = 0; c < layout.free_count(); ++c)
      table[layout.free_indices()[c]] = parameters[0][c];
    Eigen::Matrix<T, 3, 1> p_grid1 = p_grid.cast<T>();
    if (has_pose) {
      const T* q = parameters[1];
      const T* t = parameters[2];
      p_grid1 = Eigen::Quaternion<T>(q[3], q[0], q[1], q[2]) * p_grid1 +
                Eigen::Matrix<T, 3, 1>(t[0], t[1], t[2]);
    }
    const Eigen::Matrix<T, 3, 1> tip = TipPositionT(table, psi);
    for (int i = 0; i < 3; ++i) residual[i] = p_grid1(i) - tip(i);
    return true;
  }

  Eigen::Vector3d p_grid;
  JointAngles psi;
  bool has_pose;
  const TableLayout& layout;
};

// Creates the cost for one sample; `automatic` selects the autodiff baseline (which ignores
// the cache).
ceres::CostFunction* MakeGridPointCost(const GridSample& sample, bool has_grid_pose,
                                       const TableLayout& layout, bool automatic,
                                       const TableTrigCache* cache = nullptr);

}  // namespace colocate::calib
