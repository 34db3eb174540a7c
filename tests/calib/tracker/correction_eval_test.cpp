// Linear tetrahedral interpolation: exactness, continuity, node values, out-of-grid behaviour.
#include "calib/tracker/correction_eval.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>
#include <random>

#include "calib/tracker/correction_table.hpp"

// Counts heap allocations of this test program, to check that evaluation makes none. (GCC
// cannot see that the replaced new and delete pair malloc with free, hence the pragma.)
static std::atomic<long> g_allocations{0};
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace colocate::calib {
namespace {

GridGeometry TestGrid() {
  GridGeometry g;
  g.origin_mm = Eigen::Vector3d(-210.0, 40.0, 300.0);
  g.spacing_mm = 50.0;
  g.dims = {5, 4, 6};
  return g;
}

Box3 WholeGrid(const GridGeometry& g) { return {g.origin_mm, g.MaxCorner()}; }

// A table whose node values come from a function of the node position; every node supported.
template <typename F>
CorrectionTable TableFrom(const GridGeometry& g, F field) {
  std::vector<NodeCorrection> nodes(g.NodeCount());
  for (int k = 0; k < g.dims[2]; ++k) {
    for (int j = 0; j < g.dims[1]; ++j) {
      for (int i = 0; i < g.dims[0]; ++i) {
        NodeCorrection& n = nodes[g.NodeIndex(i, j, k)];
        const Eigen::Matrix<double, 6, 1> v = field(g.NodePosition(i, j, k));
        n.dp_mm = v.head<3>();
        n.rotation_vector_rad = v.tail<3>();
        n.support = 10.0;
        n.supported = true;
      }
    }
  }
  return CorrectionTable(g, {WholeGrid(g)}, std::move(nodes), TableTrust{});
}

Eigen::Matrix<double, 6, 1> LinearField(const Eigen::Vector3d& p) {
  Eigen::Matrix<double, 6, 1> v;
  v << 1.5 + 0.02 * p.x() - 0.01 * p.y() + 0.005 * p.z(), -2.0 + 0.013 * p.y(),
      0.7 - 0.004 * p.x() + 0.009 * p.z(), 1e-4 * p.x(), -2e-5 * p.y() + 1e-5 * p.z(),
      0.01 + 3e-5 * p.z();
  return v;
}

// A non-linear field (so that neighbouring tetrahedra really differ).
Eigen::Matrix<double, 6, 1> WavyField(const Eigen::Vector3d& p) {
  Eigen::Matrix<double, 6, 1> v;
  v << std::sin(p.x() / 37.0) * 5.0, std::cos(p.y() / 23.0) * p.z() / 100.0, p.x() * p.y() / 1e4,
      std::sin(p.z() / 41.0) * 0.02, p.x() * p.z() / 1e7, 0.0;
  return v;
}

Eigen::Matrix<double, 6, 1> Eval(const CorrectionTableView& view, const Eigen::Vector3d& p) {
  double dp[3], w[3];
  EXPECT_TRUE(view.Interpolate(p.data(), dp, w)) << p.transpose();
  Eigen::Matrix<double, 6, 1> v;
  v << dp[0], dp[1], dp[2], w[0], w[1], w[2];
  return v;
}

TEST(CorrectionEvalTest, ReproducesALinearFieldEverywhereInTheGrid) {
  const GridGeometry g = TestGrid();
  const CorrectionTable table = TableFrom(g, LinearField);
  const CorrectionTableView view = table.View();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector3d extent = g.MaxCorner() - g.origin_mm;
  double worst_mm = 0.0, worst_rad = 0.0;
  for (int t = 0; t < 20000; ++t) {
    const Eigen::Vector3d p =
        g.origin_mm + extent.cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
    const Eigen::Matrix<double, 6, 1> d = Eval(view, p) - LinearField(p);
    worst_mm = std::max(worst_mm, d.head<3>().cwiseAbs().maxCoeff());
    worst_rad = std::max(worst_rad, d.tail<3>().cwiseAbs().maxCoeff());
  }
  // Exact up to the single-precision storage of the nodes (values of a few mm).
  EXPECT_LT(worst_mm, 2e-6);
  EXPECT_LT(worst_rad, 1e-8);
}

TEST(CorrectionEvalTest, ANodeQueryReturnsTheNodeValue) {
  const GridGeometry g = TestGrid();
  const CorrectionTable table = TableFrom(g, WavyField);
  const CorrectionTableView view = table.View();
  for (int k = 0; k < g.dims[2]; ++k) {
    for (int j = 0; j < g.dims[1]; ++j) {
      for (int i = 0; i < g.dims[0]; ++i) {
        const Eigen::Matrix<double, 6, 1> v = Eval(view, g.NodePosition(i, j, k));
        const NodeCorrection& n = table.nodes()[g.NodeIndex(i, j, k)];
        EXPECT_NEAR((v.head<3>() - n.dp_mm).cwiseAbs().maxCoeff(), 0.0, 1e-6) << i << j << k;
        EXPECT_NEAR((v.tail<3>() - n.rotation_vector_rad).cwiseAbs().maxCoeff(), 0.0, 1e-8);
      }
    }
  }
}

TEST(CorrectionEvalTest, IsContinuousAcrossCellAndTetrahedronFaces) {
  const GridGeometry g = TestGrid();
  const CorrectionTable table = TableFrom(g, WavyField);
  const CorrectionTableView view = table.View();
  const double eps = 1e-7;  // mm
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.02, 0.98);
  // Cell faces: x = node plane, y = node plane, z = node plane, approached from both sides.
  for (int t = 0; t < 2000; ++t) {
    const int axis = t % 3;
    Eigen::Vector3d f(1.0 + 2.0 * u(rng), 1.0 + 2.0 * u(rng), 1.0 + 3.0 * u(rng));
    f[axis] = 2.0;  // on an interior node plane
    const Eigen::Vector3d p = g.origin_mm + g.spacing_mm * f;
    Eigen::Vector3d below = p, above = p;
    below[axis] -= eps;
    above[axis] += eps;
    const double jump = (Eval(view, below) - Eval(view, above)).head<3>().cwiseAbs().maxCoeff();
    EXPECT_LT(jump, 1e-5) << "cell face, axis " << axis << " at " << p.transpose();
  }
  // Tetrahedron faces inside a cell are the planes f_a = f_b: cross them.
  for (int t = 0; t < 2000; ++t) {
    const int a = t % 3, b = (a + 1) % 3;
    Eigen::Vector3d f(u(rng), u(rng), u(rng));
    f[b] = f[a];
    const Eigen::Vector3d p = g.origin_mm + g.spacing_mm * (f + Eigen::Vector3d(1, 1, 2));
    Eigen::Vector3d one = p, other = p;
    one[a] += eps, one[b] -= eps;
    other[a] -= eps, other[b] += eps;
    const Eigen::Matrix<double, 6, 1> d = Eval(view, one) - Eval(view, other);
    EXPECT_LT(d.head<3>().cwiseAbs().maxCoeff(), 1e-5) << "tetrahedron face at " << p.transpose();
  }
  // The six tetrahedra really differ from trilinear interpolation for a non-linear field: at
  // the centre of a cell the tetrahedral value is the mean of nodes 000 and 111.
  const Eigen::Vector3d centre = g.origin_mm + g.spacing_mm * Eigen::Vector3d(1.5, 1.5, 2.5);
  const auto& nodes = table.nodes();
  const Eigen::Vector3d expected =
      0.5 * (nodes[g.NodeIndex(1, 1, 2)].dp_mm + nodes[g.NodeIndex(2, 2, 3)].dp_mm);
  EXPECT_LT((Eval(view, centre).head<3>() - expected).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(CorrectionEvalTest, OutsideTheGridOrNotFiniteIsPassedThroughFlagged) {
  const GridGeometry g = TestGrid();
  const CorrectionTable table = TableFrom(g, LinearField);
  const CorrectionTableView view = table.View();
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(g.origin_mm.x() - 0.01, 100.0, 400.0), Eigen::Vector3d(0.0, 100.0, 1e4),
        Eigen::Vector3d(g.MaxCorner().x() + 1e-6, 100.0, 400.0),
        Eigen::Vector3d(nan, 100.0, 400.0)}) {
    const CorrectedPose c = view.Correct(p, q);
    EXPECT_FALSE(c.in_table) << p.transpose();
    if (p.allFinite()) {
      EXPECT_EQ(c.p_transmitter_receiver, p);
    }
    EXPECT_EQ(c.q_transmitter_receiver.coeffs(), q.coeffs());
  }
  // The far corner itself is inside.
  EXPECT_TRUE(view.Correct(g.MaxCorner(), q).in_table);
}

TEST(CorrectionEvalTest, CorrectAppliesThePositionAndRotationCorrection) {
  const GridGeometry g = TestGrid();
  const CorrectionTable table = TableFrom(g, LinearField);
  const CorrectionTableView view = table.View();
  const Eigen::Vector3d p(-100.0, 120.0, 420.0);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.8, Eigen::Vector3d(0, 1, 1).normalized()));
  const CorrectedPose c = view.Correct(p, q);
  ASSERT_TRUE(c.in_table);
  const Eigen::Matrix<double, 6, 1> v = LinearField(p);
  EXPECT_LT((c.p_transmitter_receiver - (p + v.head<3>())).norm(), 1e-5);
  const Eigen::Vector3d w = v.tail<3>();
  const Eigen::Matrix3d expected =
      Eigen::AngleAxisd(w.norm(), w.normalized()) * q.toRotationMatrix();
  EXPECT_LT((c.q_transmitter_receiver.toRotationMatrix() - expected).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(CorrectionEvalTest, QuaternionFromRotationVectorMatchesAngleAxis) {
  for (const double angle : {0.0, 1e-6, 0.01, 0.1, 0.19, 0.21, 0.5, 2.0}) {
    const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
    const Eigen::Vector3d w = angle * axis;
    const Eigen::Quaterniond q = QuaternionFromRotationVector(w.x(), w.y(), w.z());
    const Eigen::Quaterniond expected(Eigen::AngleAxisd(angle, axis));
    EXPECT_LT((q.coeffs() - expected.coeffs()).cwiseAbs().maxCoeff(), 3e-9) << angle;
  }
}

TEST(CorrectionEvalTest, CorrectingMakesNoHeapAllocation) {
  const GridGeometry g = TestGrid();
  const CorrectionTable table = TableFrom(g, WavyField);
  const CorrectionTableView view = table.View();
  std::vector<Eigen::Vector3d> queries;
  for (int i = 0; i < 1000; ++i) {
    queries.push_back(g.origin_mm + Eigen::Vector3d(0.21 * i, 0.15 * i, 0.26 * i - 10.0));
  }
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  double sum = 0.0;
  int inside = 0;
  const long before = g_allocations.load();
  for (const Eigen::Vector3d& p : queries) {
    const CorrectedPose c = view.Correct(p, q);
    sum += c.p_transmitter_receiver.x() + c.q_transmitter_receiver.w();
    inside += c.in_table ? 1 : 0;
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  // The counter is live: an allocation is seen.
  const long probe_before = g_allocations.load();
  auto probe = std::make_unique<std::vector<double>>(16);
  EXPECT_GT(g_allocations.load() - probe_before, 0);
  EXPECT_GT(inside, 500);  // the queries did exercise the table (and some fell outside)
  EXPECT_LT(inside, 1000);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace colocate::calib
