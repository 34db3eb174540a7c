#include "calib/phantom/grid_point_cost.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "calib/phantom/phantom_model.hpp"

namespace colocate::calib {
namespace {

// Evaluates a cost's residual and Jacobians into dense matrices.
struct Evaluation {
  Eigen::Vector3d residual;
  std::vector<Eigen::MatrixXd> jacobians;
};

Evaluation Evaluate(const ceres::CostFunction& cost, const std::vector<double*>& blocks) {
  Evaluation e;
  std::vector<std::vector<double>> storage;
  std::vector<double*> pointers;
  for (const int size : cost.parameter_block_sizes()) {
    storage.emplace_back(3 * static_cast<std::size_t>(size));
  }
  for (auto& s : storage) pointers.push_back(s.data());
  EXPECT_TRUE(cost.Evaluate(blocks.data(), e.residual.data(), pointers.data()));
  for (std::size_t b = 0; b < storage.size(); ++b) {
    const int size = cost.parameter_block_sizes()[b];
    e.jacobians.push_back(Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>>(
        storage[b].data(), 3, size));
  }
  return e;
}

TEST(GridPointCostTest, AnalyticResidualAndJacobiansMatchAutomaticDifferentiation) {
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  DhhParameters table = Phantom30LNominalJointRows();
  for (double& v : table) v += 0.05 * normal(rng);
  GridSample sample;
  sample.grid = 2;
  sample.p_grid = Eigen::Vector3d(254.0, 127.0, 0.0);
  sample.psi_rad = {0.3, 0.8, 0.4, -1.0, 0.5, 2.0};
  Eigen::Quaterniond q(Eigen::AngleAxisd(1.4, Eigen::Vector3d(1, 0.2, -0.3).normalized()));
  double rotation[4] = {q.x(), q.y(), q.z(), q.w()};
  double translation[3] = {50.0, -300.0, 20.0};

  // Every entry free, then the full mode's 27: the Jacobian columns follow the layout.
  ParameterMask all;
  all.fill(true);
  for (const ParameterMask& mask : {all, PhantomFullEstimateMask()}) {
    const TableLayout layout(table, mask);
    std::vector<double> free_values = layout.FreeValues(table);
    const TableTrigCache cache(layout, free_values.data());
    for (const bool has_pose : {false, true}) {
      for (const TableTrigCache* trig : {static_cast<const TableTrigCache*>(nullptr), &cache}) {
        const std::unique_ptr<ceres::CostFunction> analytic(
            MakeGridPointCost(sample, has_pose, layout, false, trig));
        const std::unique_ptr<ceres::CostFunction> automatic(
            MakeGridPointCost(sample, has_pose, layout, true));
        std::vector<double*> blocks = {free_values.data()};
        if (has_pose) {
          blocks.push_back(rotation);
          blocks.push_back(translation);
        }
        const Evaluation a = Evaluate(*analytic, blocks);
        const Evaluation b = Evaluate(*automatic, blocks);
        EXPECT_NEAR((a.residual - b.residual).norm(), 0.0, 1e-9);
        ASSERT_EQ(a.jacobians.size(), b.jacobians.size());
        for (std::size_t k = 0; k < a.jacobians.size(); ++k) {
          EXPECT_NEAR((a.jacobians[k] - b.jacobians[k]).norm(), 0.0,
                      1e-8 * (1.0 + b.jacobians[k].norm()))
              << "block " << k << (has_pose ? " with grid pose" : "") << ", " << layout.free_count()
              << " free entries";
        }
      }
    }
  }
  // The residual is the grid point minus the tip.
  const TableLayout layout(table, all);
  std::vector<double> free_values = layout.FreeValues(table);
  const std::unique_ptr<ceres::CostFunction> cost(MakeGridPointCost(sample, false, layout, false));
  std::vector<double*> blocks = {free_values.data()};
  const Evaluation e = Evaluate(*cost, blocks);
  EXPECT_NEAR((e.residual - (sample.p_grid - TipPosition(table, sample.psi_rad))).norm(), 0.0,
              1e-9);
}

TEST(GridPointCostTest, TableLayoutAssemblesFixedAndFreeEntries) {
  const DhhParameters table = Phantom30LNominalJointRows();
  ParameterMask mask{};
  mask[DhhIndex(2, DhhEntry::kA)] = true;
  mask[DhhIndex(5, DhhEntry::kGamma)] = true;
  const TableLayout layout(table, mask);
  ASSERT_EQ(layout.free_count(), 2);
  const double values[2] = {450.0, 0.25};
  const DhhParameters assembled = layout.Assemble(values);
  EXPECT_EQ(assembled[DhhIndex(2, DhhEntry::kA)], 450.0);
  EXPECT_EQ(assembled[DhhIndex(5, DhhEntry::kGamma)], 0.25);
  EXPECT_EQ(assembled[DhhIndex(4, DhhEntry::kD)], table[DhhIndex(4, DhhEntry::kD)]);
  EXPECT_THROW(TableLayout(table, ParameterMask{}), std::invalid_argument);
}

}  // namespace
}  // namespace colocate::calib
