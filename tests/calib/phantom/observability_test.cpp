#include "calib/phantom/observability.hpp"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <random>

namespace colocate::calib {
namespace {

Eigen::MatrixXd RandomMatrix(int rows, int cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd m(rows, cols);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) m(r, c) = normal(rng);
  }
  return m;
}

TEST(ObservabilityTest, OrthogonalColumnsHaveConditionOne) {
  const Eigen::MatrixXd J = Eigen::MatrixXd::Identity(6, 3) * 7.0;
  const ObservabilityReport report = AnalyzeObservability(J, {"a", "b", "c"});
  EXPECT_NEAR(report.condition_number, 1.0, 1e-12);
  EXPECT_TRUE(report.unidentifiable.empty());
}

TEST(ObservabilityTest, ConditionNumberDoesNotDependOnParameterUnits) {
  Eigen::MatrixXd J = RandomMatrix(30, 4, 1);
  const double before = AnalyzeObservability(J, {"a", "b", "c", "d"}).condition_number;
  J.col(2) *= 1000.0;  // the same parameter in micrometres instead of millimetres
  const double after = AnalyzeObservability(J, {"a", "b", "c", "d"}).condition_number;
  EXPECT_NEAR(before, after, 1e-9 * before);
}

TEST(ObservabilityTest, NamesTheParametersOfANullDirection) {
  Eigen::MatrixXd J = RandomMatrix(30, 4, 2);
  J.col(3) = -2.0 * J.col(1);  // "d" does exactly what "b" does
  const ObservabilityReport report = AnalyzeObservability(J, {"a", "b", "c", "d"});
  ASSERT_EQ(report.unidentifiable.size(), 1u);
  const UnidentifiableCombination& null = report.unidentifiable.front();
  ASSERT_EQ(null.names.size(), 2u);
  EXPECT_TRUE((null.names[0] == "b" && null.names[1] == "d") ||
              (null.names[0] == "d" && null.names[1] == "b"));
  EXPECT_LT(null.relative_singular_value, 1e-7);  // exactly zero, resolved to ~1e-8
  EXPECT_NE(null.ToString().find("b ("), std::string::npos);
  EXPECT_GT(report.condition_number, 1e7);
}

TEST(ObservabilityTest, SingularValuesMatchAnSvdOfTheScaledJacobian) {
  Eigen::MatrixXd J = RandomMatrix(40, 5, 4);
  J.col(4) = J.col(0) + 1e-3 * J.col(4);  // a weak but identifiable direction
  const ObservabilityReport report = AnalyzeObservability(J, {"a", "b", "c", "d", "e"});
  Eigen::MatrixXd scaled = J;
  for (int c = 0; c < 5; ++c) scaled.col(c).normalize();
  const Eigen::VectorXd expected = Eigen::JacobiSVD<Eigen::MatrixXd>(scaled).singularValues();
  ASSERT_EQ(report.singular_values.size(), 5u);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(report.singular_values[k], expected(k), 1e-9);
  EXPECT_NEAR(report.condition_number, expected(0) / expected(4), 1e-6 * report.condition_number);
  EXPECT_TRUE(report.unidentifiable.empty());
}

TEST(ObservabilityTest, AZeroColumnIsUnidentifiable) {
  Eigen::MatrixXd J = RandomMatrix(10, 3, 3);
  J.col(0).setZero();
  const ObservabilityReport report = AnalyzeObservability(J, {"gamma7", "b", "c"});
  ASSERT_EQ(report.unidentifiable.size(), 1u);
  EXPECT_EQ(report.unidentifiable.front().names.front(), "gamma7");
}

TEST(ObservabilityTest, RefusesMismatchedNamesAndTooFewRows) {
  EXPECT_THROW(AnalyzeObservability(Eigen::MatrixXd::Zero(6, 2), {"a"}), std::invalid_argument);
  EXPECT_THROW(AnalyzeObservability(Eigen::MatrixXd::Zero(2, 3), {"a", "b", "c"}),
               std::invalid_argument);
}

}  // namespace
}  // namespace colocate::calib
